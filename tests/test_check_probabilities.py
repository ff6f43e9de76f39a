"""`driftdoe check` as probabilities (issue 16): the laws its numbers obey, on the real FMU and
the stored posterior of data/calibration/roadtest.toml. No calibrated number is pinned: a
recalibration moves them; the relations below hold for any calibration."""

from __future__ import annotations

import json

import numpy as np
import pytest

from driftdoe.calibration import CALIBRATION_TOML, load_params
from driftdoe.calibration import posterior as posterior_mod
from driftdoe.calibration.fleet import Fleet
from driftdoe.calibration.predictive import predictive
from driftdoe.data import ROADTEST_CSV, load_roadtest
from driftdoe.quality import check_vehicles, read_alignments
from driftdoe.quality.check import _most_probable
from driftdoe.quality.toe_fix import toe_range
from driftdoe.alignment import vehicle_parameters
from driftdoe.sim.session import PlantSession

CLASSES = ("reject", "acceptable", "good")


@pytest.fixture(scope="module")
def fleet_check():
    return check_vehicles(read_alignments(ROADTEST_CSV), load_params(CALIBRATION_TOML),
                          source=ROADTEST_CSV)


def test_expected_shares_are_near_the_road_tests_measured_shares(fleet_check):
    """The issue's complaint: point verdicts 8 / 68 / 25 % against the road test's 14 / 42 /
    45 %. The mean probabilities must come within 10 points of what the road test measured."""
    t = load_roadtest()["drift_time_s"].to_numpy(float)
    measured = {"reject": np.mean(t < 7), "acceptable": np.mean((t >= 7) & (t < 10)),
                "good": np.mean(t >= 10)}
    e = fleet_check.expected
    assert sum(e.values()) == pytest.approx(1.0)
    for k in CLASSES:
        assert abs(e[k] - measured[k]) <= 0.10, (k, e[k], measured[k])
        mean_p = np.mean([v.probabilities[k] for v in fleet_check])
        assert e[k] == pytest.approx(mean_p)
        lo, hi = fleet_check.expected_interval[k]   # replicated road tests bracket the mean
        assert 0.0 <= lo <= e[k] <= hi <= 1.0


def test_probabilities_agree_with_a_brute_force_monte_carlo_of_the_road(fleet_check):
    """Per van: a posterior draw, a road run through the noise model, the stopwatch's reading;
    the class frequencies and the median of 400 x 500 such runs against the check's numbers."""
    params = load_params(CALIBRATION_TOML)
    post = posterior_mod.from_params(params)
    jobs = vehicle_parameters(read_alignments(ROADTEST_CSV).head(6), "mirrored")
    with PlantSession() as session:
        pull, dpull = posterior_mod.plant_linearisation(Fleet(session, jobs), post,
                                                        dict(params.values))
    pulls = predictive(post, pull, dpull).pulls                     # (draws, vans)
    rng = np.random.default_rng(3)
    reps = 500
    t = post.model.sample_time(np.repeat(pulls, reps, axis=0),
                               np.repeat(post.draws[:, -1], reps)[:, None], rng)
    printed = post.model.read(t)
    for i, van in enumerate(fleet_check.vans[:6]):
        freq = {"reject": np.mean(printed[:, i] < 7), "good": np.mean(printed[:, i] >= 10)}
        freq["acceptable"] = 1.0 - freq["reject"] - freq["good"]
        for k in CLASSES:   # 200,000 runs: Monte Carlo sd under 0.0012
            assert van.probabilities[k] == pytest.approx(freq[k], abs=0.006)
        assert van.drift_time_s == pytest.approx(np.median(t[:, i]), abs=0.05)
        lo, hi = van.interval_s
        assert np.mean((t[:, i] >= lo) & (t[:, i] <= hi)) == pytest.approx(0.90, abs=0.005)


def test_p_good_is_over_a_half_exactly_when_the_median_reaches_good(fleet_check):
    """The printed time is good when the true time reaches the stopwatch's edge of 10 s, so
    P(good) > 1/2 exactly when the predictive median is past that edge (reject likewise)."""
    model = posterior_mod.from_params(load_params(CALIBRATION_TOML)).model
    for v in fleet_check:
        assert (v.probabilities["good"] > 0.5) == (v.drift_time_s > model.edge(10.0))
        assert (v.probabilities["reject"] > 0.5) == (v.drift_time_s < model.edge(7.0))
    t = np.array([v.drift_time_s for v in fleet_check])
    good = np.array([v.probabilities["good"] for v in fleet_check])
    assert np.corrcoef(np.argsort(np.argsort(t)), np.argsort(np.argsort(good)))[0, 1] > 0.95


def test_a_tie_goes_to_the_worse_class():
    p = np.array([[0.4, 0.4, 0.2], [0.2, 0.4, 0.4], [0.3, 0.3, 0.4], [0.1, 0.6, 0.3]])
    assert _most_probable(p, CLASSES) == ["reject", "acceptable", "good", "acceptable"]


def test_the_toe_range_keeps_both_wheels_in_the_window():
    lo_d, hi_d = toe_range({"toe_fl": 0.10, "toe_fr": 0.06}, (0.04, 0.18))
    for d in (lo_d, hi_d):
        assert 0.04 - 1e-12 <= 0.10 + d / 2 <= 0.18 + 1e-12
        assert 0.04 - 1e-12 <= 0.06 - d / 2 <= 0.18 + 1e-12
    assert (lo_d, hi_d) == pytest.approx((-0.12, 0.04))
    assert toe_range({"toe_fl": 0.30, "toe_fr": 0.30}, (0.04, 0.18))[0] > 0.0 > \
        toe_range({"toe_fl": 0.30, "toe_fr": 0.30}, (0.04, 0.18))[1] - 0.28


def test_a_toe_fixs_probabilities_after_are_those_of_a_full_linearisation(fleet_check):
    """The fix's confirmation differences only the TOE_DEPENDENT columns at the adjusted van
    and keeps the unfixed van's others: the reported P(each class) after must be what a full
    linearisation (all six columns) of the fixed van gives, to 0.005."""
    params = load_params(CALIBRATION_TOML)
    post = posterior_mod.from_params(params)
    table = read_alignments(ROADTEST_CSV)
    fixed = [(i, v.toe_fix) for i, v in enumerate(fleet_check.vans) if v.toe_fix]
    assert len(fixed) >= 5, "the road test's vans should need some toe fixes"
    after = table.iloc[[i for i, _ in fixed]].copy()
    for col in ("front_toe_lh", "front_toe_rh"):
        after[col] = [f[col] for _, f in fixed]
    with PlantSession() as session:
        pull, dpull = posterior_mod.plant_linearisation(
            Fleet(session, vehicle_parameters(after, "mirrored")), post, dict(params.values))
    full = predictive(post, pull, dpull).class_probabilities((7.0, 10.0))
    for (i, fix), p in zip(fixed, full):
        for k, name in enumerate(CLASSES):
            assert fix["probabilities"][name] == pytest.approx(p[k], abs=0.005), (i, name)


def test_target_good_is_reached_when_reported_as_reached(cli, tmp_path):
    road = load_roadtest()
    road.iloc[:10].to_csv(tmp_path / "shift.csv", index=False)
    target = 0.45
    res = cli("check", str(tmp_path / "shift.csv"), "--target-good", str(target),
              "--format", "json")
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    fixes = [r for r in rows if r["toe_fix"]]
    assert fixes, "some of the first ten vans get a fix toward P(good) 0.45"
    for r in rows:
        fix = r["toe_fix"]
        if fix is None:
            continue
        assert r["probabilities"]["good"] < target    # only vans below the target are fixed
        assert fix["target_good"] == target
        assert fix["reaches_target"] == (fix["probabilities"]["good"] >= target)
        assert fix["probabilities"]["good"] > r["probabilities"]["good"]
    default = {r["vehicle"]: r["toe_fix"] for r in json.loads(
        cli("check", str(tmp_path / "shift.csv"), "--format", "json").stdout)}
    for r in fixes:   # the smallest change that reaches it: never more than the best's
        best = default.get(r["vehicle"])
        if best and r["toe_fix"]["reaches_target"]:
            assert (abs(r["toe_fix"]["change_deg"]["front_toe_lh"])
                    <= abs(best["change_deg"]["front_toe_lh"]) + 1e-9)


@pytest.mark.parametrize("value", ["0", "1", "1.5", "-0.2"])
def test_target_good_outside_0_1_is_refused(cli, tmp_path, value):
    load_roadtest().head(2).to_csv(tmp_path / "a.csv", index=False)
    res = cli("check", str(tmp_path / "a.csv"), "--target-good", value)
    assert res.returncode == 2 and "--target-good" in res.stderr
