"""A failing FMU call or a worker killed by its FMU costs only that run; the batch goes on."""

from __future__ import annotations

import pandas as pd
import pytest

from test_sim_common import alignment_design, build_stub_fmu, plant_fmu, stub_drift_time

from driftdoe.errors import InputError
from driftdoe.sim import SimSettings, load_mapping, simulate


@pytest.fixture(scope="module")
def stub(tmp_path_factory):
    return build_stub_fmu(tmp_path_factory.mktemp("stub"))


def _design(path, crash_ids=(), error_ids=()):
    rows = [{"run_id": i, "toe_fl": 0.2 * i, "accel": 0.05,
             "crash_at": 1.0 if i in crash_ids else 0.0,
             "error_at": 2.0 if i in error_ids else 0.0} for i in range(1, 13)]
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


@pytest.mark.parametrize("executor", ["local", "dask"])
def test_segfaulting_and_erroring_runs_are_recorded_and_the_rest_run(tmp_path, stub, executor):
    design = _design(tmp_path / "d.csv", crash_ids=(3, 4, 9), error_ids=(6,))
    summary = simulate(design, tmp_path / "r.parquet", mapping=load_mapping(stub),
                       executor=executor, workers=2)
    table = pd.read_parquet(tmp_path / "r.parquet").set_index("run_id")
    assert (summary.runs, summary.ok, summary.failed) == (12, 8, 4)
    crashed = table.loc[[3, 4, 9]]
    assert (crashed["status"] == "failed").all()
    if executor == "local":
        assert crashed["error"].str.contains("worker process died (SIGSEGV)", regex=False).all()
    else:  # distributed retries the task on fresh workers, then gives up on it
        assert crashed["error"].str.contains("KilledWorker").all()
    error = table.loc[6, "error"]
    assert table.loc[6, "status"] == "failed"
    assert "fmi2DoStep (t = 1.95 s) returned error" in error
    assert "the stub failed on purpose at t = 2 s" in error  # the FMU's own log message
    ok = table[table["status"] == "ok"]
    assert len(ok) == 8 and ok["error"].isna().all()
    for run_id, row in ok.iterrows():
        exact = stub_drift_time(0.05, 0.2 * run_id)
        assert abs(row["drift_time_s"] - exact) < 1e-3  # chord interpolation of t^2


def test_out_of_range_value_for_the_real_plant_is_refused_before_any_run(tmp_path):
    # the FMU would refuse it at fmi2SetReal (plant.md check 7); the runner reads the range
    # from the modelDescription and refuses the design instead of recording failed runs
    plant_fmu()
    design = alignment_design(3, seed=5)
    design.loc[1, "toe_fl"] = 5.0  # plant.md: toe_fl in [-2, 2] deg
    design.to_csv(tmp_path / "d.csv", index=False)
    with pytest.raises(InputError, match=r"row 2, column toe_fl \(run_id 2\): 5 is outside "
                                         r"the range of toe_fl, \[-2, 2\]"):
        simulate(tmp_path / "d.csv", tmp_path / "r.parquet", SimSettings(horizon_s=2.0),
                 workers=1)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.csv"]
