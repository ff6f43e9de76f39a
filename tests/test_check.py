"""`driftdoe check`: vans off the line against the calibrated plant, on the real FMU."""

from __future__ import annotations

import html
import json

import numpy as np
import pandas as pd
import pytest

from driftdoe.calibration import CALIBRATION_TOML, load_params
from driftdoe.calibration.params import flags
from driftdoe.data import ROADTEST_CSV, load_roadtest
from driftdoe.jsonio import to_json
from driftdoe.quality import check_vehicles, read_alignments


@pytest.fixture(scope="module")
def fleet_check():
    return check_vehicles(read_alignments(ROADTEST_CSV), load_params(CALIBRATION_TOML),
                          source=ROADTEST_CSV)


def old_calibration(tmp_path):
    """The calibration as `driftdoe calibrate` wrote it before issue 16: no [posterior]."""
    text = CALIBRATION_TOML.read_text()
    path = tmp_path / "old.toml"
    path.write_text(text[:text.index("\n[posterior]")] + "\n")
    return path


def test_an_old_calibration_gives_its_own_predictions_with_a_warning(tmp_path,
                                                                    road_calibration):
    road = load_roadtest()
    old = load_params(old_calibration(tmp_path))
    assert not old.posterior
    cal = road_calibration.calibration  # calibrated on all 65 vans, mirrored (conftest.py)
    t, lo, hi = cal.interval(0.90)
    got = check_vehicles(read_alignments(ROADTEST_CSV), old, source=ROADTEST_CSV)
    table = got.to_df()
    assert list(table["vehicle"]) == list(road["vehicle"])
    np.testing.assert_allclose(table["drift_time_s"], t, rtol=1e-6)
    np.testing.assert_allclose(table["lower_90_s"], lo, rtol=1e-3)
    np.testing.assert_allclose(table["upper_90_s"], hi, rtol=1e-3)
    assert all(v.probabilities is None for v in got) and got.expected is None
    for r in got:  # the verdict of the predicted time, as before
        assert r.verdict == ("reject" if r.drift_time_s < 7 else "acceptable"
                             if r.drift_time_s < 10 else "good")
    assert len(got.notes) == 1 and "no [posterior]" in got.notes[0]
    assert "driftdoe calibrate" in got.notes[0] and str(old.source) in got.notes[0]


def test_an_old_calibration_on_the_command_line_warns_in_one_line(cli, tmp_path):
    load_roadtest().head(3).to_csv(tmp_path / "a.csv", index=False)
    old = old_calibration(tmp_path)
    res = cli("check", str(tmp_path / "a.csv"), "--params", str(old), "--format", "json")
    assert res.returncode == 0, res.stderr
    warning = res.stderr.strip().splitlines()
    assert len(warning) == 1 and warning[0].startswith("warning: ") and str(old) in warning[0]
    assert all(r["probabilities"] is None for r in json.loads(res.stdout))
    refused = cli("check", str(tmp_path / "a.csv"), "--params", str(old), "--target-good", "0.6")
    assert refused.returncode == 2 and "--target-good needs" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1


def test_verdicts_directions_and_windows(fleet_check):
    for r in fleet_check:
        lo, hi = r.interval_s
        assert lo <= r.drift_time_s <= hi
        assert r.direction in ("left", "right")
        p = r.probabilities
        assert list(p) == ["reject", "acceptable", "good"]
        assert all(0.0 <= x <= 1.0 for x in p.values()) and sum(p.values()) == pytest.approx(1)
        assert r.verdict == max(p, key=p.get)   # the most probable class
        for o in r.out_of_window:
            assert not o["low"] <= o["value"] <= o["high"]
        if r.verdict == "good":
            assert r.toe_fix is None
    v4 = next(r for r in fleet_check if r.vehicle == 4)   # caster LH 0.98 < 1.35
    assert {"parameter": "front_caster_lh", "column": "front_caster_lh",
            "plant_parameter": "caster_fl", "value": 0.98, "low": 1.35,
            "high": 1.85} in v4.out_of_window


def test_a_toe_fix_raises_p_good_and_holds_when_checked_again(fleet_check):
    fixed = [r for r in fleet_check if r.toe_fix]
    assert fixed, "some road-test van is helped at the tie rods"
    road = load_roadtest().set_index("vehicle")
    rows = []
    for r in fixed:
        van = road.loc[r.vehicle].copy()
        assert r.verdict != "good"
        after = r.toe_fix["probabilities"]
        assert sum(after.values()) == pytest.approx(1.0)
        assert after["good"] >= r.probabilities["good"] + 0.01 - 1e-12  # never lowers P(good)
        for side in ("front_toe_lh", "front_toe_rh"):
            change = r.toe_fix["change_deg"][side]
            assert r.toe_fix[side] == pytest.approx(van[side] + change, abs=2e-3)
            assert 0.04 <= r.toe_fix[side] <= 0.18            # inside the front-toe window
            van[side] = r.toe_fix[side]
        # the total toe is kept: the change moves the difference only
        assert sum(r.toe_fix["change_deg"].values()) == pytest.approx(0.0, abs=1e-9)
        rows.append({"vehicle": r.vehicle, **van.to_dict()})
    again = check_vehicles(pd.DataFrame(rows), load_params(CALIBRATION_TOML))
    for r, a in zip(fixed, again):   # the adjusted van checked afresh: what the fix promised
        # (the confirmation keeps the unfixed van's Jacobian columns that the toe difference
        # leaves alone, toe_fix.TOE_DEPENDENT: P(good) to 0.005, the median to 0.02 s)
        assert a.probabilities["good"] == pytest.approx(r.toe_fix["probabilities"]["good"],
                                                        abs=0.005)
        assert a.drift_time_s == pytest.approx(r.toe_fix["drift_time_s"], abs=0.02)


def test_check_result_renderings(fleet_check):
    import matplotlib.pyplot as plt

    r = fleet_check
    doc = r.to_dict()
    assert len(doc) == len(r) == 65 and doc[0] == {**r.vans[0].to_dict(),
                                                   "rear_sides": "mirrored",
                                                   "fitted_terms": list(r.fitted_terms)}
    assert list(doc[0]) == ["vehicle", "drift_time_s", "interval_s", "direction", "verdict",
                            "out_of_window", "toe_fix", "probabilities", "rear_sides",
                            "fitted_terms"]
    assert r.fitted_terms == flags(load_params(CALIBRATION_TOML))
    assert json.loads(to_json(r)) == json.loads(to_json(doc))
    counts = r.counts()
    assert sum(counts.values()) == 65
    table = r.to_df()
    assert list(table.columns) == ["vehicle", "drift_time_s", "lower_90_s", "upper_90_s",
                                   "direction", "verdict", "out_of_window", "toe_change_lh_deg",
                                   "toe_change_rh_deg", "drift_time_after_fix_s", "p_reject",
                                   "p_acceptable", "p_good", "p_good_after_fix"]
    assert (table["verdict"].value_counts().reindex(list(counts), fill_value=0)
            == pd.Series(counts)).all()
    fixable = [v for v in r if v.toe_fix]
    assert table["toe_change_lh_deg"].notna().sum() == len(fixable)
    text = r.to_text()
    assert text.splitlines()[-1] == r.fitted_sentence() != ""
    assert text.splitlines()[-2] == r.reading() and "rear tables read mirrored" in r.reading()
    assert text.splitlines()[-3] == ", ".join(f"{k}: {n}" for k, n in counts.items())
    assert text.splitlines()[-4] == r.expected_sentence()
    v1 = r.vans[0]
    assert f"{v1.probabilities['good']:6.2f}" in text.splitlines()[1]
    v4 = next(v for v in r if v.vehicle == 4)
    assert "out of window: front_caster_lh 0.98" in v4.note() and v4.note() in text
    page = r.to_html(list_file="check.csv", measured={"reject": 9, "acceptable": 27,
                                                      "good": 29})
    # a report may come from a pipeline's rear_sides key: the reading, not the CLI option
    assert "(rear sides mirrored)" in page and "--rear-sides" not in page
    assert page.startswith("<p>65 vans of data/roadtest/vehicles.csv checked on the "
                           "calibrated plant (data/calibration/roadtest.toml): the "
                           "probabilities of the road test's verdicts average to reject "
                           f"{100 * r.expected['reject']:.0f} %")
    assert "The full list is check.csv." in page and "<details>" in page
    assert "rear tables read mirrored" in page  # the reading, as in the text
    assert html.escape(r.fitted_sentence()) in page  # and the fitted terms
    assert ("Vans a tie-rod turn helps" in page) == bool(fixable)
    shares = r.shares_table({"reject": 9, "acceptable": 27, "good": 29})
    assert list(shares["verdict"]) == ["reject", "acceptable", "good"]
    assert list(shares["road test, measured"]) == ["9 (14 %)", "27 (42 %)", "29 (45 %)"]
    assert "road test, measured" in page and "90 % of replicated road tests" in page
    ax = r.plot()
    assert ax.get_ylabel() == "vans"
    assert sum(bar.get_height() for bar in ax.containers[0]) == 65  # every van in a 1 s bin
    plt.close(ax.figure)


def test_cli_json_is_the_documented_list(cli, tmp_path):
    load_roadtest().head(5).to_csv(tmp_path / "shift.csv", index=False)
    res = cli("check", str(tmp_path / "shift.csv"), "--format", "json")
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    assert [r["vehicle"] for r in rows] == [1, 2, 3, 4, 5]
    assert set(rows[0]) == {"vehicle", "drift_time_s", "interval_s", "direction", "verdict",
                            "out_of_window", "toe_fix", "probabilities", "rear_sides",
                            "fitted_terms"}
    assert {r["rear_sides"] for r in rows} == {"mirrored"}  # the calibration's reading
    # the calibration's flagged terms every answer rests on, as the file flags them
    why = flags(load_params(CALIBRATION_TOML))
    flagged = list(why)
    assert flagged and all(r["fitted_terms"] == flagged for r in rows)
    for r in rows:
        assert set(r["probabilities"]) == {"reject", "acceptable", "good"}
        if r["toe_fix"]:
            assert set(r["toe_fix"]) == {"front_toe_lh", "front_toe_rh", "change_deg",
                                         "drift_time_s", "probabilities"}
    text = cli("check", str(tmp_path / "shift.csv"))
    assert text.returncode == 0 and "verdict" in text.stdout and "good:" in text.stdout
    said = [ln for ln in text.stdout.splitlines() if ln.startswith("These answers rest on")]
    assert len(said) == 1 and f"{len(flagged)} fitted terms" in said[0], text.stdout
    for name in flagged:  # each with its value, as the file's flag gives it (a term at its
        # bound too is flagged "X = v is at its search bound; X = v is outside ...")
        assert why[name].split(" is outside")[0].split("; ")[-1] in said[0], name
    assert "road_crown = " in said[0] and "(physical [0, 0])" in said[0]  # a crown-free road
    assert "data/calibration/roadtest.toml says why" in said[0]


def test_check_names_values_by_column_and_says_the_rear_reading(cli, tmp_path):
    """issue 18 item 1: the value outside the window is named by its CSV column beside the
    wheel it is under the reading; the reading is said in text and JSON, and --rear-sides
    (capability's option) changes the wheels the rear columns go to."""
    road = load_roadtest().head(2).assign(rear_camber_rh=[-0.2, -0.2], rear_camber_lh=-0.9)
    road.to_csv(tmp_path / "a.csv", index=False)
    text = cli("check", str(tmp_path / "a.csv"))
    assert text.returncode == 0, text.stderr
    assert "out of window: " in text.stdout and "rear_camber_rh -0.2" in text.stdout
    assert "rear tables read mirrored" in text.stdout and "--rear-sides mirrored" in text.stdout
    assert text.stderr == ""  # the calibration's own reading: nothing to warn about
    mirrored = json.loads(cli("check", str(tmp_path / "a.csv"), "--format", "json").stdout)
    res = cli("check", str(tmp_path / "a.csv"), "--rear-sides", "as-printed", "--format", "json")
    assert res.returncode == 0
    assert res.stderr.startswith("warning: --rear-sides as-printed: ") and \
        "calibrated on its road test read mirrored" in res.stderr
    printed = json.loads(res.stdout)
    out = {o["column"]: o for o in mirrored[0]["out_of_window"]}["rear_camber_rh"]
    assert (out["parameter"], out["plant_parameter"], out["value"]) == ("rear_camber_rh",
                                                                        "camber_rl", -0.2)
    out = {o["column"]: o for o in printed[0]["out_of_window"]}["rear_camber_rh"]
    assert out["plant_parameter"] == "camber_rr" and printed[0]["rear_sides"] == "as-printed"
    # the wheels differ, so does the plant's answer: the reading is used, not only printed
    assert printed[0]["drift_time_s"] != pytest.approx(mirrored[0]["drift_time_s"], rel=1e-6)


@pytest.mark.parametrize("edit, word", [
    (lambda d: d.drop(columns="rear_toe_rh"), "missing column rear_toe_rh"),
    (lambda d: d.assign(front_toe_lh=["x"] + [0.1] * (len(d) - 1)),
     "row 1, column front_toe_lh: 'x' is not a number"),
    (lambda d: d.assign(vehicle=[7] * len(d)), "vehicle 7 appears more than once"),
    # found before any plant run, not as an FMU error mid-batch (issue 18)
    (lambda d: d.assign(rear_camber_rh=[-0.9, 4.5, -0.9]),
     "row 2, column rear_camber_rh: 4.5 deg is outside the plant's range"),
    (lambda d: d.assign(vehicle=[1, None, 3]), "row 2, column vehicle: empty cell"),
    (lambda d: d.assign(front_caster_rh=[1.5, 1.6, None]),
     "row 3, column front_caster_rh: empty cell"),
])
def test_bad_alignment_file_is_one_line_exit_2(cli, tmp_path, edit, word):
    edit(load_roadtest().head(3)).to_csv(tmp_path / "bad.csv", index=False)
    res = cli("check", str(tmp_path / "bad.csv"))
    assert res.returncode == 2 and word in res.stderr, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_a_semicolon_csv_with_decimal_commas_reads_as_the_comma_csv(tmp_path):
    """A European spreadsheet export: ';' between fields, ',' as the decimal mark."""
    road = load_roadtest().head(4).drop(columns="drift_time_s")
    road.to_csv(tmp_path / "comma.csv", index=False)
    road.to_csv(tmp_path / "semi.csv", index=False, sep=";", decimal=",")
    assert ";" in (tmp_path / "semi.csv").read_text()
    pd.testing.assert_frame_equal(read_alignments(tmp_path / "semi.csv"),
                                  read_alignments(tmp_path / "comma.csv"))


def test_params_that_are_not_a_calibration_are_refused(cli, tmp_path):
    load_roadtest().head(2).to_csv(tmp_path / "a.csv", index=False)
    (tmp_path / "p.toml").write_text("[fixed]\nroad_crown = 0.2\n")
    res = cli("check", str(tmp_path / "a.csv"), "--params", str(tmp_path / "p.toml"))
    assert res.returncode == 2 and "not a calibration" in res.stderr


def test_vehicle_check_stage_writes_its_list_and_section(cli, tmp_path):
    load_roadtest().head(6).to_csv(tmp_path / "shift.csv", index=False)
    pipeline = tmp_path / "p.toml"
    pipeline.write_text(f"title = 'Shift'\n[[stages]]\nkind = 'vehicle-check'\n"
                        f"path = '{tmp_path / 'shift.csv'}'\nrear_sides = 'as-printed'\n")
    res = cli("run", str(pipeline), "--out", str(tmp_path / "out"))
    assert res.returncode == 0, res.stderr
    html = (tmp_path / "out" / "report.html").read_text()
    assert "Checking vans off the line" in html and "6 vans of" in html and "<svg" in html
    # the stage's rear_sides key, as check's --rear-sides: said, and warned against the fit's
    assert "rear tables read as printed" in html and "calibrated on its road test read" in html
    # the answer says what it rests on: the shipped calibration's empirical terms (issue 17)
    assert 'id="summary-rests-on"' in html and "rear_axle_steer_coupling" in html
    assert "mean P(verdict) of 6 checked vans" in html   # the summary's bar, as probabilities
    assert "road test, measured" not in html             # not the road-tested vans
    listed = pd.read_csv(tmp_path / "out" / "vehicle-check" / "check.csv")
    assert list(listed["vehicle"]) == [1, 2, 3, 4, 5, 6]
    direct = check_vehicles(read_alignments(tmp_path / "shift.csv"), load_params(CALIBRATION_TOML),
                            rear_sides="as-printed")
    np.testing.assert_allclose(listed["drift_time_s"], [r.drift_time_s for r in direct])
