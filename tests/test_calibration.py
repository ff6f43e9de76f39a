"""Calibration and validation of the plant against the road test, on the real FMU.

The checked-in calibration (data/calibration/roadtest.toml) must be what `driftdoe calibrate`
produces from the checked-in road test; the params files drive simulate, fmu build and the
pipeline; bad input is one line and exit 2 with nothing written.
"""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pandas as pd
import pytest

from driftdoe.calibration import CALIBRATION_TOML, load_params
from driftdoe.alignment import vehicle_parameters
from driftdoe.calibration.validate import make_folds, parse_ids, scores
from driftdoe.data import load_roadtest
from driftdoe.errors import InputError
from driftdoe.metrics.road import road_time

IDS = list(range(1, 66))


# ------------------------------------------------------------------ pieces
def test_vehicle_parameters_map_columns_and_mirror_only_the_rear():
    road = load_roadtest()
    printed = vehicle_parameters(road, "as-printed")
    mirrored = vehicle_parameters(road, "mirrored")
    row = road.iloc[0]
    assert printed[0]["toe_fl"] == row["front_toe_lh"] == mirrored[0]["toe_fl"]
    assert printed[0]["caster_fr"] == row["front_caster_rh"] == mirrored[0]["caster_fr"]
    assert printed[0]["toe_rl"] == row["rear_toe_lh"] == mirrored[0]["toe_rr"]
    assert printed[0]["camber_rr"] == row["rear_camber_rh"] == mirrored[0]["camber_rl"]
    with pytest.raises(InputError, match="rear sides"):
        vehicle_parameters(road, "sideways")


def test_road_time_is_the_constant_pull_time_and_finite_at_zero_pull():
    # t = sqrt(2W/|a|) without road noise; a zero pull gives sqrt(2W / a_n)
    assert road_time(7.0 / 64.0, 0.0) == pytest.approx(8.0)
    assert road_time(0.0, 0.07) == pytest.approx(10.0)
    assert road_time(-0.05, 0.0) == road_time(0.05, 0.0)


def test_ids_and_folds():
    assert parse_ids("1-3,7", IDS, "--train") == [1, 2, 3, 7]
    for text, word in (("1,1", "more than once"), ("66", "not in the road test"),
                       ("a", "not a vehicle id"), ("5-2", "not a vehicle id")):
        with pytest.raises(InputError, match=word):
            parse_ids(text, IDS, "--train")
    with pytest.raises(InputError, match="overlap: vehicle 5"):
        make_folds(IDS, train=[1, 2, 3, 4, 5, 6, 7, 8], test=[5, 9])
    folds = make_folds(IDS, cv="kfold:3", seed=4)
    tested = np.sort(np.concatenate([te for _, te in folds]))
    assert np.array_equal(tested, np.arange(65))           # every van tested once
    assert all(len(np.intersect1d(tr, te)) == 0 for tr, te in folds)
    assert len(make_folds(IDS, cv="loo")) == 65
    for bad in ("kfold:1", "kfold:x", "jackknife"):
        with pytest.raises(InputError, match="--cv"):
            make_folds(IDS, cv=bad)


def test_scores_match_their_definitions():
    m = np.array([5.0, 8.0, 11.0, 14.0])
    p = np.array([6.0, 7.0, 12.0, 13.0])
    s = scores(m, p, p - 1.5, p + 1.5)
    assert s["r2"] == pytest.approx(1 - 4.0 / 45.0)
    assert s["rmse_s"] == pytest.approx(1.0) and s["bias_s"] == pytest.approx(0.0)
    assert s["spearman_rho"] == pytest.approx(1.0) and s["coverage_90"] == 1.0


# ------------------------------------------------------------------ the checked-in calibration
@pytest.fixture(scope="module")
def recalibrated(road_calibration):
    return road_calibration.params  # calibrate_roadtest(), once per session (conftest.py)


def test_checked_in_calibration_is_what_calibrate_produces(recalibrated):
    stored = load_params(CALIBRATION_TOML)
    assert set(stored.estimated) == set(recalibrated.estimated)
    for name, info in recalibrated.estimated.items():
        assert stored.estimated[name]["value"] == pytest.approx(info["value"], rel=1e-6,
                                                                abs=1e-9), name
        assert stored.estimated[name]["sd"] == pytest.approx(info["sd"], rel=1e-4), name
    assert stored.road["value"] == pytest.approx(recalibrated.road["value"], rel=1e-5)
    for key in ("data", "data_sha256", "train_ids", "rear_sides", "objective",
                "plant_sources_sha256", "plant_communication_step_s", "plant_solver_step_s"):
        assert stored.provenance[key] == recalibrated.provenance[key], key


def test_calibration_beats_the_uncalibrated_plant_in_sample(recalibrated):
    # the in-sample fit is the calibration's own residual sd: well under the road test's spread
    road = load_roadtest()
    assert recalibrated.provenance["residual_sd_s"] < 0.8 * road["drift_time_s"].std()
    assert len(recalibrated.provenance["train_ids"]) == 65
    # every estimate has a finite uncertainty, and the covariance is symmetric
    cov = np.array(recalibrated.covariance["matrix"])
    assert np.allclose(cov, cov.T) and all(math.isfinite(v["sd"])
                                           for v in recalibrated.estimated.values())


def test_every_estimate_has_a_physical_range_and_the_empirical_ones_are_flagged(recalibrated):
    """Issue 17: each calibrated value beside its physical range and source; outside it or at a
    search bound is a flag, in the file and in calibrate's output (the CLI test below)."""
    from driftdoe.calibration.params import flags

    for name, info in {**recalibrated.estimated, "road_noise_pull": recalibrated.road}.items():
        lo, hi = info["physical_range"]
        assert lo <= hi and len(info["physical_source"]) > 20, name
        inside = lo <= info["value"] <= hi
        assert inside == (name not in recalibrated.provenance["outside_physical_range"]), name
        at_bound = name in recalibrated.provenance["at_bounds"]
        assert ("flag" in info) == (not inside or at_bound), name
    # the rear-camber answer rests on an empirical coupling, about 20x the leaf's roll steer
    coupling = recalibrated.estimated["rear_axle_steer_coupling"]
    assert coupling["physical_value"] == pytest.approx(45.84 / 694.0, abs=1e-3)  # Table 2.3
    assert coupling["value"] > 10 * coupling["physical_value"]
    assert "empirical" in flags(recalibrated)["rear_axle_steer_coupling"]
    assert "rear-camber answer" in flags(recalibrated)["rear_axle_steer_coupling"]
    # the thesis' test road has no camber angle (section 3.1): the fleet's common pull, which
    # the plant carries as a crown, is a fitted term too
    crown = recalibrated.estimated["road_crown"]
    assert crown["physical_range"] == [0.0, 0.0] and crown["physical_value"] == 0.0
    assert "no camber angle" in crown["physical_source"]
    assert abs(crown["value"]) > 2 * crown["sd"]  # the road test needs it beside the driver
    assert "a pull every van shares" in flags(recalibrated)["road_crown"]


def test_the_road_test_carries_its_driver_and_a_params_file_may_move_him(recalibrated):
    """The road test's vans had a driver in the left seat (README, "What is calibrated", item 6):
    every road-test calibration sets him, the file records him under [fixed] with his source,
    and a --params file's value replaces him (0: the symmetric van)."""
    from driftdoe.calibration.fit import ROADTEST_FIXED
    from driftdoe.calibration.params import ParamSet
    from driftdoe.calibration.run import _fixed

    offset = ROADTEST_FIXED["cg_lateral_offset"]
    assert offset == pytest.approx(75.0 * 0.37 / 1650.0)
    assert recalibrated.values["cg_lateral_offset"] == offset
    assert "cg_lateral_offset" not in recalibrated.estimated  # set, not fitted
    assert "driver" in recalibrated.provenance["roadtest_fixed"]
    stored = load_params(CALIBRATION_TOML)
    assert stored.values["cg_lateral_offset"] == offset
    assert _fixed(None) == ROADTEST_FIXED
    moved = _fixed(ParamSet(values={"cg_lateral_offset": 0.0, "road_crown": 0.1, "mass": 1700.0}))
    assert moved == {"cg_lateral_offset": 0.0, "mass": 1700.0}  # the estimated crown starts over


def test_calibrate_output_says_which_estimates_are_flagged():
    from driftdoe.cli.calibrate_cmd import calibration_result, calibration_text

    stored = load_params(CALIBRATION_TOML)
    result = calibration_result(stored, "roadtest.toml")
    assert "rear_axle_steer_coupling" in result["outside_physical_range"]
    assert result["estimated"]["tyre_trail_scale"]["physical_range"] == [0.31, 0.79]
    text = calibration_text(result)
    assert "Notes:" in text and "empirical coupling" in text
    row = next(line for line in text.splitlines() if line.startswith("rear_axle_steer"))
    assert "[0, 0.1]" in row


def test_the_coupling_at_its_physical_value_is_a_param_set_beside_the_calibration():
    from driftdoe.calibration.params import with_physical_values

    stored = load_params(CALIBRATION_TOML)
    physical = with_physical_values(stored)
    assert physical.values["rear_axle_steer_coupling"] == pytest.approx(0.066)
    for name, value in stored.values.items():
        if name != "rear_axle_steer_coupling":
            assert physical.values[name] == value, name
    assert "physical value" in physical.estimated["rear_axle_steer_coupling"]["flag"]
    assert stored.values["rear_axle_steer_coupling"] > 1.0  # the original is untouched
    with pytest.raises(InputError, match="no physical_value"):
        with_physical_values(stored, ("tyre_trail_scale",))
    flat = with_physical_values(stored, ("road_crown",))  # the alignment alone, on a flat road
    assert flat.values["road_crown"] == 0.0
    assert flat.values["rear_axle_steer_coupling"] == stored.values["rear_axle_steer_coupling"]


def test_the_fitted_terms_sentence_gives_each_flag_its_value_and_range():
    """check and window say, in one line, the flagged terms their answers rest on."""
    from driftdoe.calibration.params import fitted_terms_sentence, flags

    why = flags(load_params(CALIBRATION_TOML))
    line = fitted_terms_sentence(why, "data/calibration/roadtest.toml")
    assert line.startswith(f"These answers rest on {len(why)} fitted terms outside their "
                           "physical range; data/calibration/roadtest.toml says why: ")
    assert line.count("(physical [") == len(why) and line.endswith(").")
    one = fitted_terms_sentence({"road_crown": "road_crown = 0.3 deg is outside its physical "
                                               "range [0, 0]: a pull every van shares"})
    assert one == ("These answers rest on 1 fitted term outside its physical range: "
                   "road_crown = 0.3 deg (physical [0, 0]).")
    # a flag of another kind (at a search bound) is given up to its reason
    bound = fitted_terms_sentence({"x": "x = 2 is at its search bound: not identified"})
    assert bound.endswith(": x = 2 is at its search bound.")
    # a term at a bound and outside its range (calibrate joins the two with "; ") is named once
    both = fitted_terms_sentence({"t": "t = 1e-08 is at its search bound; t = 1e-08 is outside "
                                       "its physical range [0.5, 1.2]: switched off"})
    assert both.endswith(": t = 1e-08 (physical [0.5, 1.2], at its search bound).")
    assert fitted_terms_sentence({}) == ""


# ------------------------------------------------------------------ CLI: calibrate, validate
@pytest.fixture(scope="module")
def split_validation(tmp_path_factory):
    """`driftdoe validate --train 1-43 --test 44-65 --format json --plot` run once, and the
    Validation object the command rendered: its text and HTML renderings are asserted on the
    same numbers as its JSON, without recalibrating."""
    import driftdoe.calibration
    from conftest import run_cli_in_process

    svg = tmp_path_factory.mktemp("validate") / "v.svg"
    rendered = []

    def spy(*args, **kw):
        rendered.append(validate_roadtest(*args, **kw))
        return rendered[-1]

    validate_roadtest = driftdoe.calibration.validate_roadtest
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(driftdoe.calibration, "validate_roadtest", spy)
        res = run_cli_in_process("validate", "--train", "1-43", "--test", "44-65",
                                 "--format", "json", "--plot", str(svg))
    assert res.returncode == 0, res.stderr
    assert len(rendered) == 1
    return res, svg, rendered[0]


def test_validate_split_reports_held_out_scores_and_baselines(split_validation):
    res, svg, _ = split_validation
    out = json.loads(res.stdout)
    assert out["scheme"] == "split" and out["n_test"] == 22 and "cv_r2" not in out
    for key in ("test_r2", "rmse_s", "bias_s", "spearman_rho", "coverage_90", "params",
                "baselines", "confusion"):
        assert key in out, key
    assert set(out["params"]) >= {"road_crown", "steering_centring_stiffness"}
    assert {"linear regression on F1..F5", "constant pull 1/sqrt|b0 + b.F|",
            "uncalibrated plant (FMU defaults)"} <= set(out["baselines"])
    assert [v["vehicle"] for v in out["vehicles"]] == list(range(44, 66))
    assert all(v["lower_90_s"] <= v["predicted_s"] <= v["upper_90_s"] for v in out["vehicles"])
    assert sum(sum(r.values()) for r in out["confusion"].values()) == 22
    assert svg.read_text().lstrip().startswith("<?xml")


def test_validate_compares_every_baseline_with_the_plant_van_by_van(split_validation):
    """Each baseline's score minus the plant's on the same 22 held-out vans, with the paired
    standard error of the per-van differences."""
    from driftdoe.calibration.probvalidate import PLANT

    res, _, validation = split_validation
    out = json.loads(res.stdout)
    y = validation.observed_class
    plant = validation.pooled[PLANT].per_van(y)
    for name, pooled in validation.pooled.items():
        if name == PLANT:
            continue
        vs = out["baselines"][name]["versus_plant"]
        base = pooled.per_van(y)
        assert set(vs) == ({"rps", "brier", "log_score"} if pooled.has_time
                           else {"rps", "brier"}), name
        for score, d in vs.items():
            diff = base[score] - plant[score]
            assert d["difference"] == pytest.approx(
                out["baselines"][name]["scores"][score] - out["scores"][score])
            assert d["se"] == pytest.approx(np.std(diff, ddof=1) / np.sqrt(22))
    table = validation.proper_score_table()
    assert np.isnan(table.loc[PLANT, "RPS - plant's"])


def test_validate_split_text_is_the_same_validation(split_validation, capsys):
    """What `driftdoe validate --train 1-43 --test 44-65` prints (the command's emit, text)."""
    from driftdoe.cli._output import emit, to_json

    res, _, validation = split_validation
    out = json.loads(res.stdout)
    assert json.loads(to_json(validation)) == out  # the JSON is this object's
    emit(validation, "text")
    text = capsys.readouterr().out
    assert f"test R-sq: {out['test_r2']:.3f}" in text
    assert "Per vehicle (held out):" in text and "linear regression" in text
    # the fitted terms the held-out skill rests on: each fold's own flags, counted
    flagged = validation.calibrations[0].flags()
    assert out["fitted_terms"] == {k: {"folds": 1, "of": 1} for k in flagged} != {}
    assert "road_crown" in flagged  # the test road has no crown (thesis section 3.1)
    assert text.splitlines()[-1] == validation.fitted_sentence()
    assert "road_crown 1 of 1" in validation.fitted_sentence()


@pytest.mark.parametrize("args, word", [
    (("validate", "--train", "1-20", "--test", "15-30"), "overlap: vehicle 15"),
    (("validate", "--train", "1-20,3"), "vehicle 3 is given more than once"),
    (("validate", "--test", "70"), "vehicle 70 is not in the road test"),
    (("validate", "--cv", "kfold:0"), "--cv kfold:0"),
    (("validate", "--cv", "loo", "--train", "1-20"), "cannot be combined"),
    (("calibrate", "--train", "1-5", "--out", "OUT"), "too few"),
    (("calibrate", "--out", "OUT.txt"), "must end in .toml"),
])
def test_bad_ids_are_one_line_exit_2_and_write_nothing(cli, tmp_path, args, word):
    args = tuple(str(tmp_path / "p.toml") if a == "OUT" else
                 str(tmp_path / "p.txt") if a == "OUT.txt" else a for a in args)
    res = cli(*args)
    assert res.returncode == 2, res.stderr
    assert word in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def _params_file(tmp_path, body: str):
    p = tmp_path / "bad.toml"
    p.write_text(body)
    return p


@pytest.mark.parametrize("body, word", [
    ("[fixed]\nno_such_thing = 1.0\n", "fixed.no_such_thing: 'no_such_thing' is not a parameter"),
    ("[parameters.road_crown]\nvalue = 12.0\n", "parameters.road_crown.value: 12 is outside the "
                                                "range of road_crown, [-10, 10]"),
    ("[fixed]\nmass = 'heavy'\n", "fixed.mass: 'heavy' is not a finite number"),
    ("[fixed]\nsteering_locked = 1.0\n", "steering_locked is Boolean"),
    ("[extra]\nx = 1\n", "key extra: unknown table"),
    ("[fixed\n", "not valid TOML"),
])
def test_bad_params_file_is_refused_everywhere(cli, tmp_path, body, word):
    params = _params_file(tmp_path, body)
    design = tmp_path / "d.csv"
    design.write_text("run_id,toe_fl\n1,0.1\n")
    for args in (("simulate", str(design), "--out", str(tmp_path / "r.parquet"),
                  "--params", str(params)),
                 ("fmu", "build", "--params", str(params), "--out", str(tmp_path / "x.fmu")),
                 ("calibrate", "--params", str(params), "--out", str(tmp_path / "c.toml"))):
        res = cli(*args)
        assert res.returncode == 2, (args, res.stderr)
        assert str(params) in res.stderr and word in res.stderr, res.stderr
        assert len(res.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "d.csv"]


# ------------------------------------------------------------------ params drive the plant
def test_calibrated_fmu_runs_calibrated_with_no_set_up(cli, tmp_path):
    from fmpy import read_model_description, simulate_fmu

    from driftdoe.fmu import build_fmu

    params = load_params(CALIBRATION_TOML)
    out = tmp_path / "van.fmu"
    res = cli("fmu", "build", "--params", str(CALIBRATION_TOML), "--out", str(out))
    assert res.returncode == 0, res.stderr
    md = read_model_description(str(out))
    starts = {v.name: v.start for v in md.modelVariables}
    for name, value in params.values.items():
        assert float(starts[name]) == pytest.approx(value, rel=1e-15), name
    assert md.guid != read_model_description(str(build_fmu())).guid
    van = {"toe_rl": 0.05, "toe_rr": 0.25, "caster_fr": 1.4}  # rear toe and caster pull right
    baked = simulate_fmu(str(out), stop_time=8.0, output_interval=0.05, start_values=van,
                         output=["y"])["y"][-1]
    set_up = simulate_fmu(str(build_fmu()), stop_time=8.0, output_interval=0.05,
                          start_values={**van, **params.values}, output=["y"])["y"][-1]
    assert baked == set_up and abs(baked) > 0.5


def test_simulate_with_params_equals_the_values_in_the_design(cli, tmp_path):
    params = load_params(CALIBRATION_TOML)
    plain = pd.DataFrame({"run_id": [1, 2], "toe_rl": [0.25, 0.1], "camber_fl": [-0.9, -0.3]})
    plain.to_csv(tmp_path / "plain.csv", index=False)
    full = plain.assign(**params.values)
    full.to_csv(tmp_path / "full.csv", index=False)
    a = cli("simulate", str(tmp_path / "plain.csv"), "--out", str(tmp_path / "a.parquet"),
            "--params", str(CALIBRATION_TOML), "--workers", "1")
    b = cli("simulate", str(tmp_path / "full.csv"), "--out", str(tmp_path / "b.parquet"),
            "--workers", "1")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    ra, rb = pd.read_parquet(tmp_path / "a.parquet"), pd.read_parquet(tmp_path / "b.parquet")
    assert np.array_equal(ra["drift_time_s"], rb["drift_time_s"], equal_nan=True)
    assert np.array_equal(ra["y_end_m"], rb["y_end_m"])
    manifest = json.loads((tmp_path / "a.manifest.json").read_text())
    assert manifest["inputs"]["params"] == str(CALIBRATION_TOML)
    # the runs carry the calibration's values, and so rest on its flagged terms: said
    from driftdoe.calibration.params import flags

    said = [ln for ln in a.stdout.splitlines() if ln.startswith("fitted_terms: ")]
    assert len(said) == 1 and said[0].startswith("fitted_terms: These runs rest on "
                                                 f"{len(flags(params))} fitted terms"), a.stdout
    assert "fitted_terms" not in b.stdout  # no calibration, nothing fitted
    js = cli("simulate", str(tmp_path / "plain.csv"), "--out", str(tmp_path / "a.parquet"),
             "--params", str(CALIBRATION_TOML), "--workers", "1", "--format", "json")
    assert json.loads(js.stdout)["fitted_terms"] == flags(params)


def test_pipeline_params_key_is_checked_before_anything_is_written(cli, tmp_path):
    bad = _params_file(tmp_path, "[fixed]\nno_such_thing = 1.0\n")
    pipeline = tmp_path / "p.toml"
    pipeline.write_text(f"title = 'x'\nparams = '{bad}'\n[[stages]]\nkind = 'roadtest'\n")
    res = cli("run", str(pipeline), "--out", str(tmp_path / "out"))
    assert res.returncode == 2
    assert f"{pipeline}, key params" in res.stderr and "no_such_thing" in res.stderr
    assert not (tmp_path / "out").exists()


def test_stored_calibration_file_is_valid_toml_with_its_provenance():
    raw = tomllib.loads(CALIBRATION_TOML.read_text())
    prov = raw["provenance"]
    assert prov["train_ids"] == IDS and prov["rear_sides"] == "mirrored"
    assert len(prov["data_sha256"]) == 64 and "least squares" in prov["objective"]
    assert raw["covariance"]["order"][-1] == "road_noise_pull"


@pytest.mark.slow  # reads the default report (the whole default pipeline, a third of the suite)
def test_validation_stage_predicts_held_out_vans_with_intervals_that_hold(default_report):
    """The report's validation (pipelines/default.toml, calibrated plant): 3-fold, every fold
    recalibrated; quality from its own table."""
    out = default_report.parent
    html = default_report.read_text()
    section = html[html.index('<section id="validation">'):]
    section = section[:section.index("</section>")]
    assert "Does the plant predict the road?" in section and "as-printed" in section
    assert section.count("<svg") >= 2
    pred = pd.read_csv(out / "validation" / "predictions.csv")
    assert sorted(pred["vehicle"]) == IDS and set(pred["fold"]) == {1, 2, 3}
    s = scores(pred["measured_s"], pred["predicted_s"], pred["lower_90_s"], pred["upper_90_s"])
    assert s["r2"] >= 0.45                      # issue 8's out-of-sample target
    assert 0.8 <= s["coverage_90"] <= 0.97
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["settings"]["validation"]["cv"] == "kfold:3"
    assert "data/calibration/roadtest.toml" in manifest["inputs"]  # relative to the repository
    # the plant-against-road section says what the calibration sets on every run: its driver
    plant = html[html.index('<section id="plant-vs-roadtest">'):]
    plant = plant[:plant.index("</section>")]
    assert "set on every run: cg_lateral_offset: a 75 kg driver" in plant


def test_run_params_option_is_checked_too(cli, tmp_path):
    bad = _params_file(tmp_path, "[fixed]\nmass = 9000.0\n")
    pipeline = tmp_path / "p.toml"
    pipeline.write_text("title = 'x'\n[[stages]]\nkind = 'roadtest'\n")
    res = cli("run", str(pipeline), "--params", str(bad), "--out", str(tmp_path / "out"))
    assert res.returncode == 2
    assert res.stderr.startswith("driftdoe: error: --params: ") and "[1200, 2600]" in res.stderr
    assert not (tmp_path / "out").exists()


def test_rerun_of_a_changed_pipeline_replaces_its_stale_results(cli, tmp_path):
    # the same report folder, first the default plant, then the calibration: the stage's old
    # results (another batch) are replaced, not refused and not mixed in
    out = tmp_path / "out"
    stage = "[[stages]]\nkind = 'plant-vs-roadtest'\nhorizon_s = 10.0\n"
    plain, calibrated = tmp_path / "a.toml", tmp_path / "b.toml"
    plain.write_text("title = 'a'\n" + stage)
    calibrated.write_text(f"title = 'b'\nparams = '{CALIBRATION_TOML}'\n" + stage)
    for pipeline in (plain, calibrated):
        res = cli("run", str(pipeline), "--out", str(out))
        assert res.returncode == 0, res.stderr
    manifest = json.loads((out / "plant-vs-roadtest" / "results.manifest.json").read_text())
    assert manifest["inputs"]["params"] == str(CALIBRATION_TOML)
    # the report's manifest names a params file given by its absolute path relative to the
    # repository (the default pipeline names it driftdoe:...)
    assert "data/calibration/roadtest.toml" in json.loads((out / "manifest.json").read_text())[
        "inputs"]
    assert "calibrated" in (out / "report.html").read_text()
