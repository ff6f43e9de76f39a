"""Design files: the run table as CSV or Parquet, plus the manifest that regenerates it.

The manifest (JSON) holds the design spec with its seed, the factor table, the alias
structure, the column convention and the versions of the libraries the numbers depend on. It
is written next to the table as `<file>.manifest.json` and, for Parquet, also into the file's
schema metadata under the key `driftdoe.design`. Files are written to a temporary name in the
same folder and renamed, so a failure never leaves a partial design behind.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from driftdoe.doe.designs import Design, DesignSpec, build_design
from driftdoe.doe.factors import Factor
from driftdoe.errors import InputError
from driftdoe.versions import versions

FORMATS = (".csv", ".parquet")
METADATA_KEY = b"driftdoe.design"
INT_COLUMNS = ("run_id", "std_order", "replicate")
COLUMNS_NOTE = ("run_id, std_order, replicate; FMU variables in physical units named as in "
                "the FMU; F1..F5 physical differences (LH - RH, deg) when used; coded_<factor> "
                "coded values (-1 = low, +1 = high)")


def manifest_path(path: str | os.PathLike) -> Path:
    return Path(str(path) + ".manifest.json")


def manifest(design: Design) -> dict:
    """Everything needed to explain the design and to rebuild it bit for bit."""
    return {"kind": "driftdoe design", "seed": design.spec.seed, "spec": design.spec.to_dict(),
            "factors": [f.to_dict() for f in design.factors],
            "summary": design.summary(), "columns": COLUMNS_NOTE, "versions": versions()}


def regenerate(doc: dict) -> Design:
    """Rebuild a design from its manifest (same spec, seed and factor windows)."""
    try:
        factors = [Factor(**f) for f in doc["factors"]]
        spec = DesignSpec.from_dict(doc["spec"])
    except (KeyError, TypeError) as exc:
        raise InputError(f"design manifest: missing or malformed entry ({exc})") from None
    return build_design(factors, spec)


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"{path}: design files end in .csv or .parquet, not {suffix or '(none)'}")
    return suffix


def check_out_path(path: str | os.PathLike) -> str:
    """Raise InputError unless `path` can take a design file; return its suffix."""
    path = Path(path)
    suffix = _suffix(path)
    if not path.parent.is_dir():
        raise InputError(f"{path}: folder {path.parent} does not exist")
    if path.is_dir():
        raise InputError(f"{path}: is a folder")
    return suffix


def write_design(design: Design, path: str | os.PathLike) -> Path:
    """Write the table (format by extension) and its manifest, atomically; return the path."""
    path = Path(path)
    suffix = check_out_path(path)
    doc = manifest(design)
    text = json.dumps(doc, indent=2, allow_nan=False)
    tmp_table = tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.",
                                            suffix=suffix, delete=False)
    tmp_table.close()
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_table.name, 0o666 & ~umask)  # a temp file is 0600; the design is not secret
    tmp_man = Path(tmp_table.name + ".manifest.json")
    try:
        if suffix == ".csv":
            design.table.to_csv(tmp_table.name, index=False, float_format="%.17g")
        else:
            import pyarrow as pa
            import pyarrow.parquet as pq

            table = pa.Table.from_pandas(design.table, preserve_index=False)
            meta = dict(table.schema.metadata or {})
            meta[METADATA_KEY] = text.encode()
            pq.write_table(table.replace_schema_metadata(meta), tmp_table.name)
        tmp_man.write_text(text + "\n")
        os.replace(tmp_man, manifest_path(path))
        os.replace(tmp_table.name, path)
    except BaseException:
        for p in (Path(tmp_table.name), tmp_man):
            p.unlink(missing_ok=True)
        raise
    return path


def read_design(path: str | os.PathLike):
    """(table, manifest or None) of a design file written by write_design."""
    import pandas as pd

    from driftdoe.tables import read_table

    path = Path(path)
    _suffix(path)
    table = read_table(path, "design")
    doc = None
    if path.suffix.lower() == ".csv":
        # CSV loses the dtype of whole-number floats (coded -1, 0, 1): every design column but
        # the three counters is float, as written.
        floats = [c for c in table.columns if c not in INT_COLUMNS
                  and pd.api.types.is_numeric_dtype(table[c])]
        table[floats] = table[floats].astype("float64")
    else:
        import pyarrow.parquet as pq

        raw = (pq.read_schema(path).metadata or {}).get(METADATA_KEY)
        doc = json.loads(raw) if raw else None
    side = manifest_path(path)
    if doc is None and side.is_file():
        doc = json.loads(side.read_text())
    if "run_id" not in table.columns:
        raise InputError(f"{path}: no run_id column; not a design file")
    return table, doc
