"""The FMU build: CLI and Python call, rebuild-on-change, clear failures, a valid FMI 2.0 file
with both interfaces, sources another tool can rebuild from, and one source of truth for the
variable list and the Table 3.10 defaults."""

from __future__ import annotations

import json
import shutil
import zipfile
from pathlib import Path

import pytest

from driftdoe.errors import RunFailure
from driftdoe.fmu import build, build_fmu, fmu_path, generate


@pytest.fixture(scope="module")
def fmu() -> Path:
    return build_fmu()


def test_cli_build_reports_json_and_does_not_rebuild_unchanged(cli, fmu):
    stamp_before = build.STAMP.stat().st_mtime_ns
    proc = cli("fmu", "build", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["fmu"] == str(fmu_path()) and out["rebuilt"] is False
    assert build.STAMP.stat().st_mtime_ns == stamp_before
    assert "Example:" in cli("fmu", "build", "--help").stdout


def test_fmpy_validate_finds_no_problem(fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu)) == []


def test_fmu_holds_both_interfaces_binary_and_listed_sources(fmu):
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    assert md.fmiVersion == "2.0" and md.modelExchange and md.coSimulation
    names = set(zipfile.ZipFile(fmu).namelist())
    assert "binaries/linux64/DriftVehicle.so" in names
    listed = [f for bc in md.buildConfigurations for fs in bc.sourceFileSets
              for f in fs.sourceFiles]
    assert sorted(set(listed)) == sorted(build.C_SOURCES)
    for name in listed:
        assert f"sources/{name}" in names
    for header in ("model.h", "tyre.h", "model_variables.h"):
        assert f"sources/{header}" in names
    assert float(md.defaultExperiment.stopTime) == 30.0
    assert md.numberOfContinuousStates == 14


def test_sources_rebuild_the_binary_in_another_tool(fmu, tmp_path):
    """From the FMU alone (sources/ and the files modelDescription.xml lists) plus the FMI
    headers any importer has, a plain compiler rebuilds a binary that gives the same results."""
    import subprocess

    import fmpy
    from fmpy import read_model_description, simulate_fmu

    md = read_model_description(str(fmu))
    listed = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    unzipped = tmp_path / "unzipped"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzipped)
    lib = unzipped / "binaries" / "linux64" / "DriftVehicle.so"
    lib.unlink()
    src = unzipped / "sources"
    subprocess.run(["cc", "-O2", "-shared", "-fPIC", f"-I{src}",
                    f"-I{Path(fmpy.__file__).parent / 'c-code'}",
                    *[str(src / f) for f in listed], "-o", str(lib), "-lm"], check=True)
    a = simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.5, start_values={"toe_fl": 0.3})
    b = simulate_fmu(str(unzipped), stop_time=1.0, output_interval=0.5,
                     start_values={"toe_fl": 0.3}, model_description=md)
    assert b["y"][-1] == pytest.approx(a["y"][-1], rel=1e-12, abs=1e-15)


def test_every_variable_has_unit_description_and_parameters_a_range(fmu):
    from fmpy import read_model_description

    for v in read_model_description(str(fmu)).modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, v.name
        if v.causality in ("parameter", "input") and v.type == "Real":
            assert v.min is not None and v.max is not None, v.name
            assert float(v.min) <= float(v.start) <= float(v.max), v.name


def test_alignment_defaults_are_table_3_10_nominals(fmu):
    from fmpy import read_model_description

    from driftdoe.data import load_tolerances

    tol = load_tolerances()
    start = {v.name: float(v.start) for v in read_model_description(str(fmu)).modelVariables
             if v.causality == "parameter" and v.type == "Real"}
    pairs = {"toe_fl": "front_toe", "toe_fr": "front_toe", "camber_fl": "front_camber",
             "camber_fr": "front_camber", "caster_fl": "front_caster",
             "caster_fr": "front_caster", "toe_rl": "rear_toe", "toe_rr": "rear_toe",
             "camber_rl": "rear_camber", "camber_rr": "rear_camber"}
    for name, row in pairs.items():
        assert start[name] == pytest.approx(float(tol.loc[row, "nominal_deg"])), name


def test_header_and_xml_come_from_the_same_list():
    model = generate.load_model()
    header = generate.c_header(model, "{g}")
    xml = generate.model_description_xml(model, "{g}", list(build.C_SOURCES))
    for v in model.variables:
        assert f'valueReference="{v.vr}"' in xml
        assert f'"{v.name}", {v.vr}u,' in header


def _isolated_build(tmp_path: Path, monkeypatch) -> Path:
    model_dir = tmp_path / "DriftVehicle"
    shutil.copytree(generate.MODEL_DIR, model_dir)
    monkeypatch.setattr(generate, "MODEL_DIR", model_dir)
    monkeypatch.setattr(generate, "VARIABLES_TOML", model_dir / "variables.toml")
    monkeypatch.setattr(build, "FMUS_DIR", tmp_path)
    monkeypatch.setattr(build, "BUILD_DIR", tmp_path / "build")
    monkeypatch.setattr(build, "STAMP", tmp_path / "build" / "DriftVehicle.stamp")
    return model_dir


def test_rebuilds_when_a_source_changes(tmp_path, monkeypatch):
    model_dir = _isolated_build(tmp_path, monkeypatch)
    first = build_fmu()
    digest = build.STAMP.read_text()
    assert build_fmu() == first and build.STAMP.read_text() == digest
    with (model_dir / "model.c").open("a") as fh:
        fh.write("\n/* a change */\n")
    build_fmu()
    assert build.STAMP.read_text() != digest


def test_compile_error_is_one_clear_run_failure(tmp_path, monkeypatch):
    model_dir = _isolated_build(tmp_path, monkeypatch)
    with (model_dir / "tyre.c").open("a") as fh:
        fh.write("\nthis is not C;\n")
    with pytest.raises(RunFailure, match=r"compiling DriftVehicle failed .*error"):
        build_fmu(force=True)
    assert not (tmp_path / "DriftVehicle.fmu").exists()


def test_missing_compiler_is_one_clear_run_failure(tmp_path, monkeypatch):
    _isolated_build(tmp_path, monkeypatch)
    monkeypatch.setattr(build.shutil, "which", lambda name: None)
    with pytest.raises(RunFailure, match="no C compiler found"):
        build_fmu(force=True)


def test_two_concurrent_builds_in_one_checkout_leave_a_valid_fmu(fmu):
    # both rebuild (--force); the lock on fmus/build/.lock makes the second wait for the first
    import subprocess
    import sys

    from fmpy.validation import validate_fmu

    procs = [subprocess.Popen([sys.executable, "-m", "driftdoe", "fmu", "build", "--force"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    assert validate_fmu(str(fmu)) == []
    assert build.STAMP.read_text().strip() == build.source_digest()
