"""Reading a user's table (designs, statistics data, alignment files): CSV or Parquet by the
file's suffix, with one wording for every error a user can meet. The one table reader of the
package: the design files of `driftdoe doe`, the designs `driftdoe simulate` runs, the data of
`driftdoe stats` and the alignment files of `driftdoe check` all come through here."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from driftdoe.errors import InputError

FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


def table_format(path: str | Path) -> str:
    """'csv' or 'parquet' from the suffix; anything else is an InputError."""
    p = Path(path)
    fmt = FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise InputError(f"{p}: unknown file type '{p.suffix or '(none)'}'; use .csv or .parquet")
    return fmt


def read_table(path: str | Path, kind: str = "table") -> pd.DataFrame:
    """The table at `path` (column names stripped of blanks); missing, unreadable, of another
    type or without rows is an InputError naming the file."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file; the {kind} must be a CSV (.csv) or Parquet "
                         "(.parquet) file")
    fmt = table_format(p)
    try:
        df = pd.read_csv(p) if fmt == "csv" else pd.read_parquet(p)
    except (ValueError, OSError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"{p}: cannot be read as {fmt}: {first}") from None
    if df.empty:
        raise InputError(f"{p}: the {kind} has no rows")
    df.columns = [str(c).strip() for c in df.columns]
    return df
