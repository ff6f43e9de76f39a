"""What `driftdoe check` finds for each van, as one result object with the renderings of the
statistics results (driftdoe.stats): `to_dict()` (the CLI's JSON: a list, one object per van),
`to_text()`, `to_html()` (the report's section), `to_df()` (one row per van, the pipeline's
check.csv) and `plot(ax=None)` (the predicted drift times against the verdict bands).

On a calibration with a posterior each van carries its class probabilities and the result the
expected verdict shares (their mean over the vans) with the central interval of the shares over
replicated road tests; on an older calibration those are None and `notes` says why.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

VERDICT_ORDER = ("good", "acceptable", "reject")


@dataclass(frozen=True)
class VanCheck:
    """One van: its drift time (the predictive median) with its interval, direction, verdict
    (the most probable class), class probabilities, the values outside the window and the
    tie-rod toe fix (None: none that raises P(good) inside the window)."""

    vehicle: Any
    drift_time_s: float
    interval_s: tuple[float, float]
    direction: str
    verdict: str
    out_of_window: tuple[dict, ...] = ()   # {"parameter", "value", "low", "high"}
    toe_fix: dict | None = None            # {"front_toe_lh", "front_toe_rh", "change_deg",
    #                      "drift_time_s", "probabilities"[, "target_good", "reaches_target"]}
    probabilities: dict | None = None      # {"reject", "acceptable", "good"}: None without a
    #                                         posterior

    def to_dict(self) -> dict:
        return {"vehicle": self.vehicle, "drift_time_s": self.drift_time_s,
                "interval_s": list(self.interval_s), "direction": self.direction,
                "verdict": self.verdict, "out_of_window": list(self.out_of_window),
                "toe_fix": self.toe_fix, "probabilities": self.probabilities}

    def note(self) -> str:
        """The fix (or why there is none) and the values outside the window, one phrase."""
        fix = self.toe_fix
        note = _fix_note(fix) if fix else ("no toe fix within the window"
                                           if self.verdict != "good" else "")
        if self.out_of_window:
            note += ("; " if note else "") + "out of window: " + _outside(self)
        return note


def _fix_note(fix: dict) -> str:
    change = (f"toe LH {fix['change_deg']['front_toe_lh']:+.3f}, RH "
              f"{fix['change_deg']['front_toe_rh']:+.3f} deg -> ")
    if "probabilities" not in fix:
        return change + f"{fix['drift_time_s']:.1f} s"
    got = (f"P(good) {fix['probabilities']['good']:.2f}, {fix['drift_time_s']:.1f} s")
    if "reaches_target" in fix and not fix["reaches_target"]:
        got += f" (short of {fix['target_good']:g})"
    return change + got


def _outside(van: VanCheck, sep: str = ", ") -> str:
    return sep.join(f"{o['parameter']} {o['value']:g}" for o in van.out_of_window)


_FIX_HEADERS = {"drift_time_s": "drift time (s)", "p_good": "P(good)",
                "toe_change_lh_deg": "toe LH change (deg)",
                "toe_change_rh_deg": "toe RH change (deg)",
                "drift_time_after_fix_s": "after the fix (s)", "p_good_after_fix": "P(good) after"}


@dataclass
class CheckResult:
    """Every checked van, in the file's order, and what they were checked with."""

    vans: list[VanCheck]
    level: float = 0.90                      # of the intervals
    source: str = ""                         # the alignment file
    calibration: str = ""                    # the PARAMS.toml the plant ran with
    bands: pd.DataFrame | None = field(default=None, repr=False)  # the verdicts used
    expected: dict | None = None             # class -> the mean of the vans' probabilities
    expected_interval: dict | None = None    # class -> [low, high] over replicated road tests
    target_good: float | None = None         # --target-good of the toe fixes
    noise_model: str = ""                    # the road's measurement model of the posterior
    notes: tuple[str, ...] = ()              # warnings for the user (the CLI's stderr)
    rear_sides: str = ""                     # how the table's rear columns were read
    fitted_terms: dict = field(default_factory=dict)  # the calibration's flags by parameter

    def fitted_sentence(self) -> str:
        """The fitted terms every answer here rests on, one line ('' when none)."""
        from driftdoe.calibration.params import fitted_terms_sentence
        from driftdoe.calibration.run import relative_to_repo

        src = relative_to_repo(Path(self.calibration)) if self.calibration else ""
        return fitted_terms_sentence(self.fitted_terms, src)

    def reading(self, cli: bool = True) -> str:
        """The sentence on the rear reading and on the names used (empty when unknown); it
        names the command's option (cli) or only the reading (a report, which a pipeline's
        `rear_sides` key or the command may have made)."""
        from driftdoe.alignment import reading_with_source

        if not self.rear_sides:
            return ""
        return (f"Values are named by the CSV column they came from; "
                f"{reading_with_source(self.rear_sides, cli)}.")

    def __len__(self) -> int:
        return len(self.vans)

    def __iter__(self):
        return iter(self.vans)

    def counts(self) -> dict[str, int]:
        """Vans per verdict (good, acceptable, reject)."""
        got = pd.Series([v.verdict for v in self.vans], dtype=object).value_counts()
        return {k: int(got.get(k, 0)) for k in VERDICT_ORDER}

    def to_dict(self) -> list[dict]:
        """One object per van; `rear_sides` in each says how its rear columns were read,
        `fitted_terms` which of the calibration's flagged terms its answer rests on (the
        calibration file says why each is flagged)."""
        extra = {"rear_sides": self.rear_sides} if self.rear_sides else {}
        if self.fitted_terms:
            extra["fitted_terms"] = list(self.fitted_terms)
        return [{**v.to_dict(), **extra} for v in self.vans]

    def to_df(self) -> pd.DataFrame:
        """One row per van: the interval as two columns, the toe fix as its changes, the class
        probabilities (before and P(good) after the fix; empty without a posterior)."""
        pct = round(100 * self.level)
        return pd.DataFrame([{
            "vehicle": v.vehicle, "drift_time_s": v.drift_time_s,
            f"lower_{pct}_s": v.interval_s[0], f"upper_{pct}_s": v.interval_s[1],
            "direction": v.direction, "verdict": v.verdict, "out_of_window": _outside(v, "; "),
            "toe_change_lh_deg": v.toe_fix["change_deg"]["front_toe_lh"] if v.toe_fix else None,
            "toe_change_rh_deg": v.toe_fix["change_deg"]["front_toe_rh"] if v.toe_fix else None,
            "drift_time_after_fix_s": v.toe_fix["drift_time_s"] if v.toe_fix else None,
            **{f"p_{k}": (v.probabilities or {}).get(k) for k in PROBABILITY_ORDER},
            "p_good_after_fix": (v.toe_fix.get("probabilities", {}).get("good")
                                 if v.toe_fix else None)}
            for v in self.vans])

    def to_text(self) -> str:
        pct = f"{round(100 * self.level)} % interval"
        lines = [f"{'vehicle':>8} {'drift s':>8} {pct:>15} {'dir':>5}  {'P rej':>5} "
                 f"{'P acc':>5} {'P good':>6}  {'verdict':<10} fix / out of window"]
        for v in self.vans:
            lo, hi = v.interval_s
            p = [(v.probabilities or {}).get(k) for k in PROBABILITY_ORDER]
            shown = [f"{x:{w}.2f}" if x is not None else f"{'-':>{w}}"
                     for x, w in zip(p, (5, 5, 6))]
            lines.append(f"{v.vehicle!s:>8} {v.drift_time_s:8.1f} {lo:7.1f}-{hi:<7.1f} "
                         f"{v.direction:>5}  {' '.join(shown)}  {v.verdict:<10} {v.note()}")
        lines.append("")
        if self.expected:
            lines.append(self.expected_sentence())
        lines.append(", ".join(f"{k}: {n}" for k, n in self.counts().items()))
        if self.reading():
            lines.append(self.reading())
        if self.fitted_sentence():
            lines.append(self.fitted_sentence())
        return "\n".join(lines) + "\n"

    def expected_sentence(self) -> str:
        """The expected verdict shares with their interval, one line (empty without them)."""
        if not self.expected:
            return ""
        pct = round(100 * self.level)
        parts = []
        for k in PROBABILITY_ORDER:
            part = f"{k} {100 * self.expected[k]:.0f} %"
            if self.expected_interval:
                lo, hi = self.expected_interval[k]
                part += f" ({100 * lo:.0f}-{100 * hi:.0f})"
            parts.append(part)
        return (f"expected shares (mean probability): {', '.join(parts)}"
                + (f"; {pct} % of replicated road tests in brackets"
                   if self.expected_interval else ""))

    def shares_table(self, measured: dict | None = None) -> pd.DataFrame:
        """Per class: the expected share, its interval over replicated road tests, the share of
        most probable verdicts and (`measured`: counts per class) the measured share."""
        c, n = self.counts(), len(self)
        pct = round(100 * self.level)
        rows = []
        for k in PROBABILITY_ORDER:
            row = {"verdict": k, "expected share (mean P)": _pct(self.expected[k])}
            if self.expected_interval:
                lo, hi = self.expected_interval[k]
                row[f"{pct} % of replicated road tests"] = f"{_pct(lo)} - {_pct(hi)}"
            row["most probable verdict"] = f"{c[k]} ({_pct(c[k] / n)})"
            if measured:
                total = sum(measured.values())
                got = measured.get(k, 0)
                row["road test, measured"] = f"{got} ({_pct(got / total)})"
            rows.append(row)
        return pd.DataFrame(rows)

    def to_html(self, list_file: str | None = None, measured: dict | None = None) -> str:
        """The report's section: what was found, the expected verdict shares (beside the road
        test's `measured` counts per class, when the vans are the road-tested ones), the vans a
        tie-rod turn makes good, and every van folded. `list_file`: where the full list was
        written, named in the text."""
        from driftdoe.calibration.run import relative_to_repo
        from driftdoe.render.html import details, table_html

        table = self.to_df()
        c = self.counts()
        fixable = table["toe_change_lh_deg"].notna()
        where = html.escape(relative_to_repo(Path(self.source))) if self.source else "the file"
        by = (f" ({html.escape(relative_to_repo(Path(self.calibration)))})"
              if self.calibration else "")
        listed = (f" The full list is {html.escape(list_file)}." if list_file else "")
        lever = ("raises P(good) by a front-toe change at the tie rods inside the toe window"
                 if self.expected else "can be made good by a front-toe change at the tie "
                 "rods inside the toe window")
        if self.expected:
            e = self.expected
            found = (f"the probabilities of the road test's verdicts average to reject "
                     f"{_pct(e['reject'])}, acceptable {_pct(e['acceptable'])}, good "
                     f"{_pct(e['good'])} (the expected shares); the most probable verdict is "
                     f"good for {c['good']}, acceptable for {c['acceptable']}, reject for "
                     f"{c['reject']}")
        else:
            found = f"predicted {c['good']} good, {c['acceptable']} acceptable, {c['reject']} reject"
        text = (f"<p>{len(table)} vans of {where} checked on the calibrated plant{by}: "
                f"{found}; for {int(fixable.sum())} of the {len(table) - c['good']} that are "
                f"not good a fix {lever} (checked on the plant); "
                f"{int((table['out_of_window'] != '').sum())} have a value outside Table "
                f"3.10.{listed} {html.escape(self.reading(cli=False))}</p>")
        parts = [text]
        if self.expected:
            parts.append(_probability_note(self, measured))
            parts.append(table_html(self.shares_table(measured)))
        parts += [f"<p>Note: {html.escape(n)}</p>" for n in self.notes]
        if self.fitted_sentence():
            parts.append(f"<p>{html.escape(self.fitted_sentence())}</p>")
        fixes = table[fixable][["vehicle", "drift_time_s", "verdict", "p_good",
                                "toe_change_lh_deg", "toe_change_rh_deg",
                                "drift_time_after_fix_s", "p_good_after_fix"]]
        if len(fixes):  # headers a reader (and an A4 page) can take
            fixes = fixes.dropna(axis=1, how="all").rename(columns=_FIX_HEADERS)
            parts += ["<h4>Vans a tie-rod turn helps</h4>", table_html(fixes)]
        pct = round(100 * self.level)
        parts.append(details(f"Every checked van ({len(table)}): drift time, {pct} % "
                             "interval, verdict, probabilities, values outside Table 3.10",
                             table_html(table.fillna({"out_of_window": ""}))))
        return "".join(parts)

    def plot(self, ax=None):
        """Histogram of the vans' drift times with the verdict bands; returns the axes."""
        from driftdoe.data import load_verdicts
        from driftdoe.plotting import drift_histogram

        bands = self.bands if self.bands is not None else load_verdicts()
        return drift_histogram([v.drift_time_s for v in self.vans], bands, what="vans", ax=ax)


PROBABILITY_ORDER = ("reject", "acceptable", "good")


def _pct(x: float) -> str:
    return f"{100 * x:.0f} %"


def _probability_note(r: CheckResult, measured: dict | None) -> str:
    pct = round(100 * r.level)
    model = f" ({html.escape(r.noise_model)})" if r.noise_model else ""
    beside = (" The road test's own verdicts of these vans are beside them." if measured
              else "")
    return ("<p>Each van's probabilities are those of the road test's printed time under the "
            "calibration's posterior predictive: the stored posterior of the fleet parameters "
            f"times the road's scatter{model}. The drift time is the predictive median, the "
            f"interval its central {pct} %; a van's verdict is its most probable class (a tie "
            f"to the worse). The expected share of a class is the mean of its probability over "
            f"the vans; the {pct} % interval is that of the class's share over replicated road "
            f"tests of the same vans (a posterior draw, then every van's road run).{beside}</p>")
