"""`driftdoe window`: a tolerance window's verdict shares on the calibrated plant (real FMU),
the surrogate's validation, Sobol indices, and the cheapest window for a target."""

from __future__ import annotations

import html
import json
from dataclasses import replace

import numpy as np
import pytest

from driftdoe.calibration import CALIBRATION_TOML, load_params
from driftdoe.calibration.params import flags
from driftdoe.data import load_tolerances, load_verdicts
from driftdoe.jsonio import to_json
from driftdoe.quality.check import Calibrated
from driftdoe.quality.window import Study, draw_production, fleet_notes, score_window, wilson
from driftdoe.quality.windowspec import DIFFERENCES, load_window, table_3_10
from tests.conftest import REPO

TABLE = REPO / "data" / "windows" / "table-3.10.toml"


@pytest.fixture(scope="module")
def study():
    return Study(cal=Calibrated.from_params(load_params(CALIBRATION_TOML)),
                 bands=load_verdicts(), seed=11, n=20_000, sobol_n=1024)


@pytest.fixture(scope="module")
def scored(study):
    return score_window(table_3_10(), study)


def test_table_3_10_window_is_the_thesis_table():
    tol = load_tolerances()
    w = table_3_10()
    rows = {"toe_f": "front_toe", "camber_f": "front_camber", "caster_f": "front_caster",
            "toe_r": "rear_toe", "camber_r": "rear_camber"}
    assert len(w.parameters) == 10 and not w.differences
    for name, p in w.parameters.items():
        row = tol.loc[rows[name[:-1]]]
        assert (p.low, p.high, p.nominal) == (row["low_deg"], row["high_deg"],
                                              row["nominal_deg"])
        assert p.spread == "uniform"


def test_shares_intervals_and_surrogate(scored):
    s = scored
    assert sum(s.share.values()) == pytest.approx(1.0)
    for c in ("good", "acceptable", "reject"):
        lo, hi = s.ci[c]
        assert lo <= s.share[c] <= hi
    sur = s.surrogate
    assert sur["check_runs"] == 200 and sur["design_runs"] >= sur["terms"]
    assert sur["pull_r2"] > 0.999
    assert sur["verdict_agreement"] >= 0.97
    assert s.plant_runs == sur["design_runs"] + sur["check_runs"]
    assert s.reset_share == 0.0  # uniform inside the window, no difference limits


def test_sobol_indices(scored):
    sob = scored.sobol
    assert set(sob["ST"]) == set(table_3_10().parameters)
    for n in sob["ST"]:
        assert sob["ST"][n] >= 0 and sob["S1_conf"][n] > 0
        assert sob["S1"][n] <= sob["ST"][n] + sob["S1_conf"][n] + sob["ST_conf"][n]
    # each left wheel matters as its right one, but for the front toes: the calibration's front
    # trail asymmetry (fmus/README.md, "Front trail asymmetry") weighs the two front tyres'
    # aligning moments unequally, so a toe difference pulls too and the right toe weighs more
    for left, right in (("camber_fl", "camber_fr"), ("caster_fl", "caster_fr"),
                        ("camber_rl", "camber_rr")):
        assert abs(sob["ST"][left] - sob["ST"][right]) <= sob["ST_conf"][left] + \
            sob["ST_conf"][right] + 0.01
    # the pull is nearly additive: first-order indices sum to about 1
    assert sum(sob["S1"].values()) == pytest.approx(1.0, abs=0.08)
    assert sob["tighten_first"] == max(sob["ST"], key=sob["ST"].get)


@pytest.mark.slow  # 400 vans run directly on the plant besides a surrogate study
def test_surrogate_agrees_with_direct_plant_runs(study):
    small = replace(study, n=400, sobol_n=16)
    direct = score_window(table_3_10(), replace(small, direct=True))
    surrogate = score_window(table_3_10(), small)
    assert direct.surrogate is None and direct.plant_runs >= 400
    for c in ("good", "acceptable", "reject"):  # the same 400 vans: at most a few disagree
        assert abs(direct.share[c] - surrogate.share[c]) <= 0.02


@pytest.mark.slow  # starts a Dask LocalCluster for 200 vans
def test_dask_runs_give_the_same_vans_as_local(study):
    small = replace(study, n=200, sobol_n=16, direct=True, workers=2)
    local = score_window(table_3_10(), small)
    dask = score_window(table_3_10(), replace(small, executor="dask"))
    assert "dask LocalCluster" in dask.plant
    assert dask.share == local.share
    np.testing.assert_allclose(dask.drift_times_s, local.drift_times_s, rtol=1e-12)


def test_another_seed_lands_inside_the_stated_intervals(study, scored):
    # each share of a rerun lands in its 95 % rerun interval with probability 0.95 (over
    # seeds; benchmarks/bench_window.py measures it over many); these seeds are fixed
    other = score_window(table_3_10(), replace(study, seed=13, sobol_n=256))
    for c in ("good", "acceptable", "reject"):
        lo, hi = scored.rerun_interval[c]
        assert lo <= scored.ci[c][0] and scored.ci[c][1] <= hi
        assert lo <= other.share[c] <= hi, c


@pytest.mark.slow  # two more window studies (20,000 vans, a surrogate each)
def test_a_tighter_window_never_predicts_fewer_good_vans(study, scored):
    w = table_3_10()
    previous = scored.share["good"]
    for factor in (0.8, 0.5):
        tighter = w.scaled({n: factor for n in w.parameters})
        got = score_window(tighter, replace(study, sobol_n=64)).share["good"]
        assert got >= previous
        previous = got


@pytest.mark.slow  # three more window studies (20,000 vans, a surrogate each)
def test_normal_spread_cpk_and_difference_limits(study, tmp_path):
    def window(cpk, limit=None):
        text = "".join(f'[parameters.{n}]\nnominal = {p.nominal}\ntolerance = {p.tolerance}\n'
                       f'spread = "normal"\ncpk = {cpk}\n'
                       for n, p in table_3_10().parameters.items())
        if limit is not None:
            text += f"[differences.F5]\nlimit = {limit}\n"
        path = tmp_path / f"w{cpk}{limit}.toml"
        path.write_text(text)
        return load_window(path)

    s = replace(study, sobol_n=64)
    low, high = score_window(window(0.5), s), score_window(window(1.33), s)
    # Cpk 0.5: 3 sd = twice the half-window, P(|z| > 1.5) = 13.4 % of each parameter reset
    per = 2 * (1 - 0.9331928)
    assert low.reset_share == pytest.approx(1 - (1 - per) ** 10, abs=0.01)
    assert high.share["good"] > low.share["good"]
    limited = score_window(window(0.5, 0.1), s)
    assert limited.reset_share > low.reset_share
    assert limited.share["good"] > low.share["good"]  # rear camber split limited


def test_fleet_spread(study, tmp_path):
    path = tmp_path / "fleet.toml"
    roadtest = REPO / "data" / "roadtest" / "vehicles.csv"
    path.write_text("".join(
        f'[parameters.{n}]\nnominal = {p.nominal}\ntolerance = {2 * p.tolerance}\n'
        f'spread = "fleet"\nfleet = "{roadtest}"\n' for n, p in table_3_10().parameters.items()))
    vans, reset = draw_production(load_window(path), 5000, np.random.default_rng(1))
    road = load_window(path)
    assert 0 < reset < 1
    for n, p in road.parameters.items():
        assert vans[n].between(p.low, p.high).all()
    # the note names each fleet-spread parameter by its CSV column and says the reading
    note, = fleet_notes(road, "mirrored")
    assert "camber_rl (CSV rear_camber_rh, rear sides mirrored)" in note
    assert "vehicles.csv" in note and "the rear LH columns are the right wheel" in note
    assert fleet_notes(table_3_10(), "mirrored") == []


def test_wilson_interval():
    # Wilson 95 % interval of 5/10 (Brown, Cai & DasGupta 2001): 0.2366 - 0.7634
    lo, hi = wilson(5, 10)
    assert (round(lo, 4), round(hi, 4)) == (0.2366, 0.7634)


OPT = {"weights": {}, "min_scale": 0.1, "max_scale": 2.0, "target_good": 0.9}


@pytest.fixture(scope="module")
def optimized(study):
    return score_window(table_3_10(), replace(study, n=20_000, sobol_n=64), optimize=OPT)


@pytest.mark.slow  # an optimisation and a fresh study of its window
def test_optimize_meets_the_target_cheaper_than_tightening_all_alike(study, optimized):
    w = table_3_10()
    r = optimized.optimize
    assert r.feasible and r.good_crn >= 0.9
    assert r.share["good"] >= 0.9 - 0.01  # a fresh Monte Carlo of the recommended window
    # tightening every tolerance by one common factor until 90 % good costs more; that
    # factor is where a fresh study of its window finds about 90 % good
    common = r.common_scale
    assert r.cost < common["cost"]
    assert common["cost"] == pytest.approx(len(w.parameters) / common["scale"])
    alike = score_window(w.scaled({n: common["scale"] for n in w.parameters}),
                         replace(study, n=20_000, sobol_n=16))
    assert alike.share["good"] == pytest.approx(0.9, abs=0.01)
    # issue 18 item 6: the recommendation is a spec, whole 0.01 deg steps, left = right,
    # re-scored on the grid; its cost a multiple of the given window's
    assert r.resolution_deg == 0.01 and not r.per_side and r.meets_target
    tol = {n: x["tolerance"] for n, x in r.recommended.items()}
    for n, t in tol.items():
        assert t == pytest.approx(round(t / 0.01) * 0.01, abs=1e-12) and t >= 0.01
    for left, right in DIFFERENCES.values():
        assert tol[left] == tol[right]
    assert r.cost_ratio == pytest.approx(r.cost / r.cost_given)
    assert r.exact["good_crn"] >= 0.9 and r.exact["recommended"] != r.recommended
    costs = [c["cost"] for c in r.curve]
    goods = [c["good"] for c in r.curve]
    assert costs == sorted(costs, reverse=True)  # widening along the curve: cheaper ...
    assert goods[0] >= goods[-1]                   # ... and fewer good vans


def test_the_given_window_does_not_depend_on_a_search_following(study, optimized):
    # issue 18 item 5: `window --seed 1` and the same with --optimize gave 64.93 % and 64.42 %
    # good (the search widened the surrogate's box); the given window's study is now the same
    alone = score_window(table_3_10(), replace(study, n=20_000, sobol_n=64))
    assert optimized.share == alone.share and optimized.ci == alone.ci
    assert optimized.sobol == alone.sobol and optimized.surrogate == alone.surrogate
    np.testing.assert_array_equal(optimized.drift_times_s, alone.drift_times_s)
    # the search ran on its own surrogate over the widest window it may recommend, validated
    # on the same vans; its design runs are the extra plant runs
    search = optimized.optimize.surrogate
    assert search["check_runs"] == alone.surrogate["check_runs"] and search["pull_r2"] > 0.999
    assert optimized.plant_runs == alone.plant_runs + search["design_runs"]


@pytest.mark.parametrize("per_side", [False, True])
def test_the_grid_meets_the_target_and_no_single_step_wider_does(per_side):
    from driftdoe.quality.optimize import _groups, _on_grid

    names = ["toe_fl", "toe_fr", "camber_fl", "camber_fr", "toe_rl"]
    given = np.array([0.07, 0.07, 0.5, 0.5, 0.15])
    weight = np.array([1.0, 1.0, 2.0, 1.5, 0.5])  # the share falls with a weighted tolerance

    def share(s):
        return float(1.0 - 0.5 * np.sum(weight * s * given))

    def cost(s):
        return float(np.sum(1.0 / s))

    target = 0.8
    exact = np.array([0.05, 0.045, 0.06, 0.055, 0.10]) / given  # an optimum off the grid
    assert share(exact) >= target
    groups = _groups(names, per_side)
    assert groups == ([[0], [1], [2], [3], [4]] if per_side else [[0, 1], [2, 3], [4]])
    s, meets = _on_grid(exact, given, groups, 0.01, (0.1, 2.0), share, cost, target)
    tol = s * given
    assert meets and share(s) >= target
    np.testing.assert_allclose(tol, np.round(tol / 0.01) * 0.01, atol=1e-12)
    if not per_side:
        assert tol[0] == tol[1] and tol[2] == tol[3]
    for g in groups:  # one step wider in any group misses the target (or passes max_scale)
        wider = s.copy()
        wider[g] += 0.01 / given[g]
        assert share(wider) < target or np.any(wider > 2.0)
    assert np.all(s >= 0.1 - 1e-12)


def test_window_study_renderings(optimized):
    import matplotlib.pyplot as plt

    r = optimized
    doc = r.to_dict()
    assert list(doc) == ["window", "n", "seed", "method", "plant", "plant_runs", "share", "ci",
                         "ci_level", "rerun_interval", "reset_share", "drift_time_s",
                         "drift_left_share", "sobol", "surrogate", "verdicts", "notes",
                         "fitted_terms", "optimize"]
    assert doc["notes"] == []  # no tolerance of 0 in Table 3.10
    # the calibration's flagged terms the shares and the ranking rest on, said in every output
    assert doc["fitted_terms"] == flags(load_params(CALIBRATION_TOML)) != {}
    assert r.fitted_sentence().startswith(f"These answers rest on {len(doc['fitted_terms'])} "
                                          "fitted terms")
    assert r.fitted_sentence() in r.to_text() and html.escape(r.fitted_sentence()) in r.to_html()
    assert "_times" not in doc and doc["optimize"]["recommended"] == r.optimize.recommended
    assert doc["drift_time_s"]["median"] == pytest.approx(np.median(r.drift_times_s))
    json.loads(to_json(r))  # strict JSON
    shares = r.to_df()
    assert list(shares.index) == ["good", "acceptable", "reject"]
    assert shares.loc["good", "share"] == r.share["good"]
    assert (shares["ci_low"] <= shares["share"]).all() and (shares["share"] <= shares["ci_high"]).all()
    sob = r.sobol_df()
    assert sob.index[0] == r.sobol["tighten_first"] and sob["ST"].is_monotonic_decreasing
    rec = r.optimize.to_df()
    assert list(rec.index) == list(table_3_10().parameters)
    assert np.allclose(rec["tolerance"], rec["given_tolerance"] * rec["scale"])
    assert f"{r.optimize.cost_ratio:.1f}x the given window" in r.to_text()
    assert len(r.optimize.curve_df()) == len(r.optimize.curve)
    text = r.to_text()
    assert f"{'good':<10} {100 * r.share['good']:6.2f} %" in text
    assert f"Tighten first: {r.sobol['tighten_first']}" in text
    assert "Cheapest window for 90.0 % good" in text
    page = r.to_html()
    assert "Table 3.10" in page and "<strong>" in page and page.count("<table>") == 3
    assert f"{100 * r.optimize.share['good']:.2f} % good" in page
    assert r.figure_kinds() == ["distribution", "sobol", "tradeoff", "tolerances"]
    for kind in r.figure_kinds():
        _, ax = plt.subplots()
        assert r.plot(ax=ax, kind=kind) is ax and ax.has_data()
        plt.close(ax.figure)
    ax = r.plot(kind="sobol")
    assert [t.get_text() for t in ax.get_yticklabels()][-1] == r.sobol["tighten_first"]
    plt.close(ax.figure)
    with pytest.raises(ValueError, match="kind 'pareto'"):
        r.plot(kind="pareto")
    ax = r.plot(kind="tolerances")  # given against recommended, the first parameter on top
    assert [t.get_text() for t in ax.get_yticklabels()][::-1] == list(r.optimize.recommended)
    widths = sorted(round(p.get_width(), 9) for p in ax.patches)
    assert widths == sorted(round(x[k], 9) for x in r.optimize.recommended.values()
                            for k in ("tolerance", "given_tolerance"))
    plt.close(ax.figure)
    fig = r.figure()
    assert len(fig.subfigs) == 4 and len(fig.get_axes()) == 4
    plt.close(fig)


def test_window_rules_name_the_option_or_the_key():
    from driftdoe.quality.window_options import window_option_problem as rule

    base = {"n": 1000, "sobol_n": 64}
    assert rule(**base) is None and rule(**base, optimize=True, target_good=0.9) is None
    cases = [  # (values, the CLI's line, the pipeline's text after "key stages[i].KEY: ")
        ({"n": 5}, "--n 5: at least 100 vans", ("n", "at least 100 vans (got 5)")),
        ({"n": 10**9}, "--n 1000000000: at most 2,000,000 vans", ("n", "at most 2,000,000")),
        ({"sobol_n": 8}, "--sobol-n 8: at least 16", ("sobol_n", "at least 16")),
        ({"workers": 0}, "--workers 0: at least 1", ("workers", "at least 1 (got 0)")),
        ({"target_good": 1.5, "optimize": True}, "--target-good 1.5: expected a share in (0, 1)",
         ("target_good", "expected a share in (0, 1) (got 1.5)")),
        ({"optimize": True}, "--optimize: needs --target-good", None),
        ({"target_good": 0.9, "optimize": False}, "--target-good 0.9: is for --optimize", None),
        ({"cost": "c.toml", "optimize": False},
         "--cost c.toml: a cost is for the optimisation; give --optimize too",
         ("cost", "a cost is for the optimisation; give target_good too")),
        ({"scheduler": "tcp://x:1"}, "--scheduler tcp://x:1: is for --executor dask", None),
    ]
    for values, cli_line, file_text in cases:
        got = rule(**{**base, **values})
        assert got.for_cli().startswith(cli_line), got.for_cli()
        if file_text is not None:
            file_values = {k: v for k, v in {**base, **values}.items() if k != "optimize"}
            in_file = rule(**file_values)
            assert in_file.key == file_text[0] and in_file.for_file().startswith(file_text[1])


@pytest.mark.slow  # 100,000-van study through the CLI
def test_window_cli_json(cli, tmp_path):
    import xml.etree.ElementTree as ET

    svg = tmp_path / "w.svg"
    res = cli("window", str(TABLE), "--n", "2000", "--sobol-n", "64", "--format", "json",
              "--optimize", "--target-good", "0.75", "--plot", str(svg))
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    assert set(doc) >= {"share", "ci", "sobol", "n", "surrogate", "optimize"}
    assert set(doc["share"]) == {"good", "acceptable", "reject"} and doc["n"] == 2000
    rec = doc["optimize"]["recommended"]
    assert set(rec) == set(table_3_10().parameters)
    # one SVG document, one panel per figure: the distribution, the Sobol bars, the trade-off
    # curve and, beside it, the given tolerances against the recommended ones (issue 18, item 8)
    root = ET.parse(svg).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    assert root.tag == f"{ns}svg" and sum(1 for _ in root.iter(f"{ns}svg")) == 1
    axes = [g.get("id") for g in root.iter(f"{ns}g") if (g.get("id") or "").startswith("axes_")]
    assert axes == ["axes_1", "axes_2", "axes_3", "axes_4"]
    text = cli("window", str(TABLE), "--n", "2000", "--sobol-n", "64")
    assert text.returncode == 0 and "Tighten first:" in text.stdout
    # the command names the calibration whose flags it says
    assert doc["fitted_terms"] and "data/calibration/roadtest.toml says why" in text.stdout


def test_a_zero_tolerance_is_said_not_dropped_silently(cli, tmp_path):
    """issue 18 item 3: a tolerance of 0 holds the parameter: it leaves the Sobol list, and the
    user is told so on stderr before the work and in the result."""
    path = tmp_path / "w.toml"
    path.write_text("[parameters.toe_fl]\nnominal = 0.11\ntolerance = 0.07\n"
                    "[parameters.toe_fr]\nnominal = 0.11\ntolerance = 0\n"
                    "[parameters.camber_rl]\nnominal = -1.0\ntolerance = 0.25\n")
    res = cli("window", str(path), "--n", "100", "--sobol-n", "16", "--format", "json")
    assert res.returncode == 0, res.stderr
    assert res.stderr.strip().splitlines() == [
        f"warning: {path}, parameters.toe_fr: tolerance 0 (held at 0.11 deg): not varied, so "
        "it has no Sobol index, cannot be the tolerance to tighten first, and --optimize "
        "leaves it fixed"]
    doc = json.loads(res.stdout)
    assert set(doc["sobol"]["ST"]) == {"toe_fl", "camber_rl"}
    assert len(doc["notes"]) == 1 and doc["notes"][0].startswith("toe_fr: tolerance 0")
    text = cli("window", str(path), "--n", "100", "--sobol-n", "16").stdout
    assert "Note: toe_fr: tolerance 0" in text
    # the optimised window says which wheels it could not set alike with their pair
    text = cli("window", str(path), "--n", "100", "--sobol-n", "16", "--optimize",
               "--target-good", "0.6").stdout
    assert ("left and right alike except toe_fl and camber_rl, whose pairs are not varied"
            in text), text


def test_the_sides_phrase_names_the_wheels_set_alone():
    from driftdoe.alignment import sides_phrase

    both = ["toe_fl", "toe_fr", "camber_rl", "camber_rr"]
    assert sides_phrase(False, both) == "left and right alike"
    assert sides_phrase(True, ["toe_fl"]) == "each wheel apart"
    assert sides_phrase(False, both[1:]) == ("left and right alike except toe_fr, whose pair "
                                            "is not varied")


BAD = {
    "min above max": ('[parameters.toe_fl]\nmin = 0.2\nmax = 0.1\n', "parameters.toe_fl.min"),
    "negative tolerance": ('[parameters.toe_fl]\nnominal = 0.1\ntolerance = -0.1\n',
                           "parameters.toe_fl.tolerance"),
    "cpk zero": ('[parameters.toe_fl]\nnominal = 0.1\ntolerance = 0.1\nspread = "normal"\n'
                 'cpk = 0\n', "parameters.toe_fl.cpk"),
    "not a number": ('[parameters.toe_fl]\nnominal = "a lot"\ntolerance = 0.1\n',
                     "parameters.toe_fl.nominal"),
    "unknown parameter": ('[parameters.toe_front]\nnominal = 0.1\ntolerance = 0.1\n',
                          "parameters.toe_front"),
    "unknown key": ('[parameters.toe_fl]\nnominal = 0.1\ntolerance = 0.1\nsigma = 2\n',
                    "parameters.toe_fl.sigma"),
    "unknown spread": ('[parameters.toe_fl]\nnominal = 0.1\ntolerance = 0.1\nspread = "beta"\n',
                       "parameters.toe_fl.spread"),
    "unknown difference": ('[parameters.toe_fl]\nnominal = 0.1\ntolerance = 0.1\n'
                           '[differences.F9]\nlimit = 0.1\n', "differences.F9"),
    "missing fleet": ('[parameters.toe_fl]\nnominal = 0.1\ntolerance = 0.1\nspread = "fleet"\n'
                      'fleet = "nowhere.csv"\n', "parameters.toe_fl.fleet"),
    "outside the plant": ('[parameters.toe_fl]\nnominal = 0.1\ntolerance = 5\n',
                          "parameters.toe_fl"),
    "not TOML": ('[parameters.toe_fl\n', "not valid TOML"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_window_bad_file(cli, tmp_path, case):
    text, says = BAD[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    svg = tmp_path / "out.svg"
    res = cli("window", str(path), "--n", "200", "--plot", str(svg))
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and says in lines[0], lines
    assert not svg.exists()


@pytest.mark.parametrize("args, says", [
    (["--optimize", "--target-good", "1.2"], "--target-good 1.2"),
    (["--optimize", "--target-good", "0"], "--target-good 0"),
    (["--optimize"], "--target-good"),
    (["--target-good", "0.9"], "--optimize"),
    (["--n", "5"], "--n 5"),
    (["--n", "1000000000"], "--n 1000000000"),
    (["--cost", "c.toml"], "--cost c.toml"),
    (["--optimize", "--target-good", "0.9", "--resolution", "0"], "--resolution 0"),
    (["--optimize", "--target-good", "0.9", "--resolution", "0.5"], "--resolution 0.5: coarser"),
    (["--per-side"], "--per-side: is for --optimize"),
])
def test_window_bad_options(cli, tmp_path, args, says):
    svg = tmp_path / "out.svg"
    res = cli("window", str(TABLE), "--plot", str(svg), *args)
    assert res.returncode == 2 and says in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and not svg.exists()


def test_cost_file_errors(cli, tmp_path):
    cost = tmp_path / "cost.toml"
    cost.write_text("[weights]\ntoe_fl = -1\n")
    res = cli("window", str(TABLE), "--optimize", "--target-good", "0.9", "--cost", str(cost))
    assert res.returncode == 2 and f"{cost}, key weights.toe_fl" in res.stderr


@pytest.mark.slow  # pipelines/tolerance.toml end to end: 100,000 vans and an optimisation
def test_tolerance_pipeline(cli, tmp_path):
    """pipelines/tolerance.toml: vehicle-check, capability and tolerance-window sections."""
    out = tmp_path / "report"
    res = cli("run", str(REPO / "pipelines" / "tolerance.toml"), "--out", str(out))
    assert res.returncode == 0, res.stderr
    page = (out / "report.html").read_text()
    for title in ("Checking vans off the line", "Capability of the alignment process",
                  "Scoring the tolerance window"):
        assert title in page
    assert page.count("<svg") >= 5  # check histogram, capability, distribution, Sobol, curve
    doc = json.loads((out / "tolerance-window" / "window.json").read_text())
    assert doc["n"] == 100_000 and doc["optimize"]["objective"] == "road"
    # 75 % good on the road test (the pipeline's target: the road's scatter alone caps any
    # window near 79 %): met by the recommended window, or beyond what the road's scatter lets
    # any window do (issue 16), and the page says which
    opt = doc["optimize"]
    if opt["feasible"]:
        assert "Cheapest window for 75.0 % good vans" in page
        assert opt["road_share"]["good"] >= 0.73
    else:
        assert opt["unreachable"] and opt["reachable_good"] < 0.75
        assert "out of reach: the road&#x27;s scatter alone" in page or \
            "out of reach: the road's scatter alone" in page
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["seeds"]["tolerance-window"] == 20261215


@pytest.mark.parametrize("stage, key", [
    ('kind = "tolerance-window"\ntarget_good = 1.5', "stages[1].target_good"),
    ('kind = "tolerance-window"\nn = 10', "stages[1].n: at least 100 vans (got 10)"),
    ('kind = "tolerance-window"\nsobol_n = 8', "stages[1].sobol_n: at least 16"),
    ('kind = "tolerance-window"\nworkers = 0', "stages[1].workers: at least 1"),
    ('kind = "tolerance-window"\ncost = "c.toml"', "stages[1].cost: a cost is for the "
                                                  "optimisation; give target_good too"),
    ('kind = "tolerance-window"\ntarget_good = 0.9\nresolution = 1.0',
     "stages[1].resolution: coarser than toe_fl's widest tolerance"),
    ('kind = "capability"\nsubgroup_size = 0', "stages[1].subgroup_size"),
    ('kind = "capability"\nwindw = "x.toml"', "stages[1].windw"),
])
def test_bad_window_stages(cli, tmp_path, stage, key):
    pipeline = tmp_path / "p.toml"
    pipeline.write_text(f'title = "t"\n[[stages]]\n{stage}\n')
    out = tmp_path / "out"
    res = cli("run", str(pipeline), "--out", str(out))
    assert res.returncode == 2 and f"{pipeline}, key {key}" in res.stderr
    assert not out.exists()


def test_the_ranking_with_the_coupling_at_its_physical_value_is_given_beside(study):
    """Issue 17: the rear-camber answer rests on an empirical axle-steer coupling; the study
    gives the ranking with the coupling at its leaf-geometry value beside the calibrated one."""
    from driftdoe.quality.window import physical_calibration

    params = load_params(CALIBRATION_TOML)
    small = replace(study, n=2000, sobol_n=256, physical_cal=physical_calibration(params))
    r = score_window(table_3_10(), small)
    p = r.physical_ranking
    assert p["physical"] < 0.2 < p["calibrated"]  # the leaf geometry's 0.066 against ~1.6
    rear = ("camber_rl", "camber_rr")
    # without the coupling, rear camber pulls only by camber thrust: its share of the variance
    # falls, and it is no longer the tolerance to tighten first
    assert sum(p["ST"][n] for n in rear) < 0.5 * sum(r.sobol["ST"][n] for n in rear)
    assert p["tighten_first"] not in rear
    doc = json.loads(to_json(r))
    assert doc["ranking_physical_coupling"]["tighten_first"] == p["tighten_first"]
    assert "rests on an empirical coupling" in r.to_text()
    assert "rests on an empirical coupling" in r.to_html()
