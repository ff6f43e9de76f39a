"""The one table reader (driftdoe.tables): the same wording for the same bad file, whichever
command reads it (simulate's design, stats' data, check's alignment file, doe's design file)."""

from __future__ import annotations

import pytest

from driftdoe.doe import read_design
from driftdoe.errors import InputError
from driftdoe.tables import read_table

COMMANDS = {
    "simulate": lambda f, tmp: ("simulate", str(f), "--out", str(tmp / "r.parquet")),
    "stats": lambda f, tmp: ("stats", "regress", "--data", str(f), "--response", "y",
                             "--terms", "a"),
    "check": lambda f, tmp: ("check", str(f)),
}


def _bad(tmp_path, case):
    if case == "missing":
        return tmp_path / "nope.csv", "no such file"
    if case == "suffix":
        (tmp_path / "t.xlsx").write_text("a,b\n1,2\n")
        return tmp_path / "t.xlsx", "unknown file type '.xlsx'; use .csv or .parquet"
    if case == "empty":
        (tmp_path / "t.csv").write_text("run_id,toe_fl\n")
        return tmp_path / "t.csv", "has no rows"
    (tmp_path / "t.parquet").write_bytes(b"not parquet at all")
    return tmp_path / "t.parquet", "cannot be read as parquet"


@pytest.mark.parametrize("case", ["missing", "suffix", "empty", "unreadable"])
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_same_bad_table_same_one_line_error_everywhere(cli, tmp_path, command, case):
    path, words = _bad(tmp_path, case)
    before = sorted(p.name for p in tmp_path.iterdir())
    res = cli(*COMMANDS[command](path, tmp_path))
    assert res.returncode == 2, res.stderr
    assert words in res.stderr and str(path) in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("case", ["missing", "empty", "unreadable"])
def test_python_readers_raise_the_same_input_error(tmp_path, case):
    path, words = _bad(tmp_path, case)
    for reader in (lambda p: read_table(p, "design"), read_design):
        with pytest.raises(InputError, match=words):
            reader(path)
