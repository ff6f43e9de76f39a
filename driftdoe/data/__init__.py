"""The thesis data as validated pandas DataFrames: road test, tolerances, verdicts, hardpoints
and the published Minitab tables.

Every loader takes an optional path (default: the shipped file under data/, see
driftdoe.resources),
checks the file against its schema in `driftdoe.data.schema` and raises InputError naming the
file, row (data row counted from 1 under the header, with the file line) and column on the
first problem. Column names and plausible ranges live only in the schema module.
"""

from __future__ import annotations

import functools
import math
import tomllib
from pathlib import Path

import pandas as pd

from driftdoe import resources
from driftdoe.data import schema as _schema
from driftdoe.data.schema import FACTORS, PUBLISHED
from driftdoe.data.validate import load_table, read_text
from driftdoe.errors import InputError

DATA_DIR = resources.path("data")
ROADTEST_CSV = DATA_DIR / "roadtest" / "vehicles.csv"
TOLERANCES_CSV = DATA_DIR / "thesis" / "tolerances.csv"
VERDICTS_TOML = DATA_DIR / "thesis" / "verdicts.toml"
HARDPOINTS_CSV = DATA_DIR / "thesis" / "hardpoints.csv"

__all__ = ["load_roadtest", "load_tolerances", "load_verdicts", "load_hardpoints",
           "load_published", "side_differences", "side_sums", "verdict", "DATA_DIR"]


def load_roadtest(path: str | Path | None = None) -> pd.DataFrame:
    """The road test of Tables 3.1-3.9: one row per vehicle, columns as in the data contract
    (vehicle int64, angles in degrees float64, drift_time_s float64), sorted by vehicle."""
    path = Path(path) if path is not None else ROADTEST_CSV
    df = load_table(path, _schema.ROADTEST)
    return df.sort_values("vehicle", kind="stable").reset_index(drop=True)


def load_tolerances(path: str | Path | None = None) -> pd.DataFrame:
    """Table 3.10, indexed by parameter (front_toe ... rear_camber): nominal_deg, low_deg,
    high_deg per wheel (caster per side). Checks low <= nominal <= high and all five present."""
    path = Path(path) if path is not None else TOLERANCES_CSV
    df = load_table(path, _schema.TOLERANCES)
    for row, rec in enumerate(df.itertuples(index=False), start=1):
        if not rec.low_deg < rec.high_deg:
            raise InputError(f"{path}, row {row}, column low_deg: {rec.parameter} window "
                             f"[{rec.low_deg:g}, {rec.high_deg:g}] is empty or reversed; "
                             "expected low_deg < high_deg")
        if not rec.low_deg <= rec.nominal_deg <= rec.high_deg:
            raise InputError(f"{path}, row {row}, column nominal_deg: {rec.parameter} nominal "
                             f"{rec.nominal_deg:g} is outside its window "
                             f"[{rec.low_deg:g}, {rec.high_deg:g}]")
    missing = [p for p in _schema.TOLERANCE_PARAMETERS if p not in set(df["parameter"])]
    if missing:
        raise InputError(f"{path}: no row for parameter {missing[0]}; expected one row each for "
                         + ", ".join(_schema.TOLERANCE_PARAMETERS))
    out = df.set_index("parameter")
    return out.loc[list(_schema.TOLERANCE_PARAMETERS)]


def load_verdicts(path: str | Path | None = None) -> pd.DataFrame:
    """Section 3.1 verdict bands, indexed by verdict (reject, acceptable, good): min_s
    (inclusive), max_s (exclusive; inf for the last). Bands must be contiguous from 0."""
    path = Path(path) if path is not None else VERDICTS_TOML
    try:
        doc = tomllib.loads(read_text(path))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({exc})") from None
    bands = doc.get("verdict")
    if not isinstance(bands, list) or not bands:
        raise InputError(f"{path}: no [[verdict]] tables; expected reject, acceptable, good")
    rows = []
    for i, band in enumerate(bands, start=1):
        loc = f"{path}, [[verdict]] {i}"
        if not isinstance(band.get("name"), str) or not band["name"]:
            raise InputError(f"{loc}, key name: missing or not text")
        lo, hi = band.get("min_s"), band.get("max_s", math.inf)
        for key, val in (("min_s", lo), ("max_s", hi)):
            if isinstance(val, bool) or not isinstance(val, (int, float)) or math.isnan(val):
                raise InputError(f"{loc}, key {key}: {val!r} is not a number of seconds")
        rows.append((band["name"], float(lo), float(hi)))
    df = pd.DataFrame(rows, columns=["verdict", "min_s", "max_s"])
    expected_lo = 0.0
    for i, (name, lo, hi) in enumerate(rows, start=1):
        if lo != expected_lo or not lo < hi:
            raise InputError(f"{path}, [[verdict]] {i}, key min_s: band {name} "
                             f"[{lo:g}, {hi:g}) does not start where the previous ends "
                             f"({expected_lo:g}) or is empty; bands must be contiguous from 0")
        expected_lo = hi
    if expected_lo != math.inf:
        raise InputError(f"{path}: the last band ends at {expected_lo:g} s; it must be open "
                         "above (no max_s)")
    if df["verdict"].duplicated().any():
        raise InputError(f"{path}: verdict {df['verdict'][df['verdict'].duplicated()].iloc[0]!r}"
                         " appears twice")
    return df.set_index("verdict")


@functools.lru_cache(maxsize=1)
def _default_verdicts() -> pd.DataFrame:
    return load_verdicts()  # read once: verdict() is called per run


def verdict(drift_time_s: float, verdicts: pd.DataFrame | None = None) -> str:
    """'reject', 'acceptable' or 'good' for a drift time per lane change (s). A run that never
    changed lane (censored) may be passed as math.inf: good."""
    bands = verdicts if verdicts is not None else _default_verdicts()
    t = float(drift_time_s)
    if math.isnan(t) or t < 0:
        raise InputError(f"drift time {drift_time_s!r} s: expected a number >= 0 "
                         "(math.inf for a run that never changed lane)")
    for name, band in bands.iterrows():
        if band["min_s"] <= t < band["max_s"] or (t == math.inf and band["max_s"] == math.inf):
            return str(name)
    raise InputError(f"drift time {t:g} s is in no verdict band")  # unreachable when validated


def load_hardpoints(path: str | Path | None = None) -> pd.DataFrame:
    """Tables 2.1-2.3: one row per (subsystem, name) hardpoint, ADAMS frame (x rearward, left
    wheels at negative y), mm. Right-side columns are NaN for single (centre-line) points."""
    path = Path(path) if path is not None else HARDPOINTS_CSV
    return load_table(path, _schema.HARDPOINTS)


def load_published(table: str, path: str | Path | None = None) -> pd.DataFrame:
    """A published Minitab table: 'table-3.11' (coefficients), 'table-3.12' (ANOVA),
    'table-3.13' and 'table-3.14' (stepwise steps, one row per step and term) or
    'table-3.13-fit' (S, R-Sq, R-Sq(adj) per step). '3.11' is accepted for 'table-3.11'."""
    key = table if table.startswith("table-") else f"table-{table}"
    if key not in PUBLISHED:
        raise InputError(f"unknown published table {table!r}; expected one of "
                         + ", ".join(PUBLISHED))
    name, table_schema = PUBLISHED[key]
    return load_table(Path(path) if path is not None else DATA_DIR / "thesis" / name,
                      table_schema)


def side_differences(df: pd.DataFrame) -> pd.DataFrame:
    """The thesis' factors F1..F5 = LH - RH of front toe, front camber, front caster, rear toe
    and rear camber (degrees), same index as `df`. Rounded to 1e-10 so that differences of
    printed two-decimal values come out as the printed difference (0.17 - 0.15 = 0.02)."""
    _check_pairs(df, "side_differences")
    return pd.DataFrame({f: (df[lh] - df[rh]).round(10) for f, (lh, rh) in FACTORS.items()},
                        index=df.index)


def side_sums(df: pd.DataFrame) -> pd.DataFrame:
    """S1..S5 = LH + RH of the same pairs as side_differences (S1 the total front toe), which
    a symmetric van does not pull by; same index and rounding as side_differences."""
    _check_pairs(df, "side_sums")
    return pd.DataFrame({f"S{f[1:]}": (df[lh] + df[rh]).round(10)
                         for f, (lh, rh) in FACTORS.items()}, index=df.index)


def _check_pairs(df: pd.DataFrame, who: str) -> None:
    missing = [c for pair in FACTORS.values() for c in pair if c not in df.columns]
    if missing:
        raise InputError(f"{who}: missing column {missing[0]}; expected the road-test "
                         "columns of driftdoe.data.schema.ROADTEST_COLUMNS")
