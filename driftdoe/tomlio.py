"""Reading a user's TOML file (pipelines, params): one wording for the errors a user can meet."""

from __future__ import annotations

import tomllib
from pathlib import Path

from driftdoe.errors import InputError


def read_toml(path: str | Path, kind: str) -> dict:
    """The file's tables; a missing, non-UTF-8 or invalid file is an InputError naming it."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such {kind} file")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a UTF-8 text file") from None
