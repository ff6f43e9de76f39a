"""The thesis analysis (issue 5, item 4) on the road test, next to the published tables."""

from __future__ import annotations

import json

import pytest

from driftdoe.stats.thesis import N_PUBLISHED, thesis_analysis


@pytest.fixture(scope="module")
def res():
    return thesis_analysis(selection_loo=False)


def test_models_are_the_thesis_models(res):
    assert res.n == 65
    assert len(res.regression.rows) == 15          # 5 main + 10 two-way, Table 3.11
    assert res.anova.row("Total").df == 64
    assert res.stepwise.forced == ["F1", "F5", "F3:F4"]
    assert res.stepwise.alpha_enter == 0.1 and res.backward.alpha_remove == 0.1
    assert res.backward.steps[0].terms == ["F1", "F2", "F3", "F4", "F5"]


def test_published_tables_are_consistent_with_24_observations(res):
    assert N_PUBLISHED == 24
    assert res.checks and all(c.ok for c in res.checks), [c for c in res.checks if not c.ok]


def test_no_24_of_the_whole_second_times_give_the_published_total_ss(res):
    assert res.subset["road_test_whole_seconds"] is True
    assert res.subset["consistent"] is False
    assert res.subset["possible_sums"] == [178]


def test_side_by_side_tables_hold_published_and_ours(res):
    t11 = res.table_3_11()
    assert len(t11) == 16 and t11.loc[t11.term == "F3:F4", "pub_coef"].item() == -3.729
    assert t11.loc[t11.term == "F3:F4", "coef"].notna().all()
    t12 = res.table_3_12()
    assert t12.set_index("source").loc["Total", "pub_df"] == 23
    assert t12.set_index("source").loc["Total", "df"] == 64
    assert set(res.table_3_14().step) == {1, 2, 3, 4, 5, 6}


def test_loo_r_sq_for_every_model_is_below_in_sample(res):
    assert res.loo["Table 3.11 model (15 terms), road test"] < res.regression.r_sq
    assert all(v < 1 for v in res.loo.values())
    assert len(res.loo) >= 6


def test_renderings(res):
    text = res.to_text()
    assert "Table 3.12" in text and "Findings" in text
    d = json.loads(json.dumps(res.to_dict()))
    assert d["n_published"] == 24 and d["regression"]["terms"]["F3:F4"]["coef"] is not None
    assert "<table" in res.to_html()


def test_cli_thesis_json(cli):
    out = cli("stats", "thesis", "--format", "json")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert "stepwise 3.13 procedure, selection redone in each fold" in d["loo_r_sq"]


def test_beyond_the_thesis_the_sums_of_the_wheel_values_are_tested(res):
    """F1..F5 are the differences LH - RH; the ten wheel values also carry the sums LH + RH.
    Their partial F test against F1..F5 alone is the extra sum of squares, recomputed here from
    an independent least-squares fit."""
    import numpy as np
    from scipy import stats as sps

    from driftdoe.data import load_roadtest, side_differences, side_sums

    s = res.sums
    road = load_roadtest()
    y = road["drift_time_s"].to_numpy(float)
    F, S = side_differences(road).to_numpy(), side_sums(road).to_numpy()
    sse = {}
    for name, X in (("five", F), ("ten", np.column_stack([F, S]))):
        X1 = np.column_stack([np.ones(len(y)), X])
        r = y - X1 @ np.linalg.lstsq(X1, y, rcond=None)[0]
        sse[name] = float(r @ r)
    f = ((sse["five"] - sse["ten"]) / 5) / (sse["ten"] / (65 - 11))
    assert s["df"] == [5, 54] and s["partial_f"] == pytest.approx(f, rel=1e-9)
    assert s["p"] == pytest.approx(sps.f.sf(f, 5, 54), rel=1e-9) and s["p"] < 1e-6
    terms = {r["term"]: r for r in s["terms"]}
    assert list(terms) == ["F1", "F2", "F3", "F4", "F5", "S1", "S2", "S3", "S4", "S5"]
    assert terms["S1"]["what"] == "total front toe" and terms["S1"]["t"] > 5  # toe-in steadies
    assert s["r_sq"] > s["r_sq_differences"] and s["r_sq_pred"] < s["r_sq"]
    assert res.loo["main effects F1..F5 and the sums S1..S5 (beyond the thesis), road test"] \
        == s["r_sq_pred"]
    assert any(f.startswith("Beyond the thesis: the differences F1..F5 are not all")
               for f in res.findings)
    assert "Beyond the thesis: main effects of F1..F5 and of the sums" in res.to_text()
    assert "total front toe" in res.to_html()
    assert json.loads(json.dumps(res.to_dict()))["sums"]["terms"][5]["term"] == "S1"

