"""The report's summary and figures: each part reads what its stage published (or says in one
line that the stage did not run), the window part reads the documented WindowResult, figures
carry tooltips and ids unique in the page; and the shipped pipelines are valid and run."""

from __future__ import annotations

import json
import re

import pytest

from conftest import REPO
from driftdoe.report import figure_svg
from driftdoe.report.summary import (Findings, PlantSkill, ToleranceRanking, VerdictShares,
                                     WindowResult, build_summary)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def test_summary_says_which_stages_did_not_run():
    findings = Findings()
    findings.add("verdicts", VerdictShares("road test, 65 vans",
                                           {"reject": 9, "acceptable": 27, "good": 29}),
                 stage="roadtest", title="The road test")
    html = build_summary(findings, ["roadtest"]).html
    assert "reject 14 % (9), acceptable 42 % (27), good 45 % (29)" in html
    assert 'href="#roadtest"' in html
    # a question no stage answers is one muted line, not a card (issue 18 item 7)
    assert html.count('class="not-run"') == 3 and 'class="missing"' not in html
    assert re.search(r'<p class="not-run" id="summary-ranking">Which tolerance matters most\? '
                     r"Not run in this pipeline \(stage kinds thesis-statistics, "
                     r"tolerance-study;", html)
    for key, kind in (("plant-skill", "validation"), ("window", "tolerance-window")):
        assert re.search(rf'id="summary-{key}">[^<]* Not run in this pipeline \(stage kind '
                         rf"{kind};", html), kind
    assert html.count('class="card"') == 1


def test_window_part_reads_a_window_result():
    """The interface a tolerance-window stage publishes through (driftdoe.report.summary)."""
    findings = Findings()
    findings.add("window", WindowResult(
        window="Table 3.10", shares={"reject": 0.123, "acceptable": 0.40, "good": 0.477},
        ci={"reject": (0.118, 0.128)}, n=100_000, method="quadratic surrogate",
        tighten_first="rear camber",
        sensitivity={"rear camber": 0.52, "front caster": 0.31, "rear toe": 0.1}),
        stage="window", title="The Table 3.10 window")
    findings.add("plant-skill", PlantSkill(r2=0.54, r2_trend=0.55, rmse_s=1.8, coverage_90=0.88,
                                           n=65, cv="leave-one-out"),
                 stage="validation", title="Does the plant predict the road?")
    findings.add("ranking", ToleranceRanking("road test (65 vans)", ("rear camber", "front toe")),
                 stage="thesis-statistics", title="Statistics")
    html = build_summary(findings, ["tolerance-window", "validation",
                                    "thesis-statistics"]).html
    assert ("Table 3.10: 12.3 % of produced vans predicted reject (95 % CI 11.8-12.8 %). "
            "Tighten rear camber first.") in html
    assert "100,000 vans, quadratic surrogate; reject 12.3 %, acceptable 40.0 %, good 47.7 %" \
        in html
    assert 'href="#window"' in html and 'href="#validation"' in html
    assert "<title>rear camber: 0.52</title>" in html
    assert "Out of sample (leave-one-out, 65 vans): R-sq 0.54" in html
    assert "not run in this pipeline (stage kind tolerance-study;" in html
    assert "tolerance-window;" not in html


def test_ranking_part_gives_the_posteriors_tolerance_beside_the_estimates_columns():
    """The plant-DOE columns rank at the calibration's estimate; the window's tolerance to
    tighten first is a probability over its posterior. Where they name different firsts, the
    ranking card says both and why, so that its two cards do not seem to disagree."""
    def findings(first):
        f = Findings()
        f.add("ranking", ToleranceRanking("plant DOE: window", (first, "front caster")),
              stage="window-doe", title="Drift over the window")
        f.add("ranking", ToleranceRanking("road test (65 vans)", ("rear camber",),
                                          source="road test"),
              stage="thesis-statistics", title="Statistics")
        f.add("window", WindowResult(
            window="Table 3.10", shares={"reject": 0.005, "acceptable": 0.28, "good": 0.715},
            n=100_000, tighten_first="front camber, both wheels",
            tighten_first_probability=0.69), stage="tolerance-window", title="The window")
        return build_summary(f, ["tolerance-study", "thesis-statistics",
                                 "tolerance-window"]).html

    html = findings("rear camber")
    card = html[html.index('id="summary-ranking"'):html.index('id="summary-window"')]
    assert ("Over the posterior: front camber, both wheels first (0.69); the plant DOE ranks "
            "at the estimate. From ") in card
    same = findings("front camber")
    assert "both wheels first (0.69). From " in same and "the estimate" not in same


def test_window_part_gives_the_recommended_window_and_its_cost_ratio():
    """The tolerance pipeline's question (issue 18 item 7): the window the search recommends,
    beside the given one, one row per tolerance whose wheels agree, and its cost ratio."""
    given = {"toe_fl": 0.07, "toe_fr": 0.07, "camber_rl": 0.25, "camber_rr": 0.25}
    findings = Findings()
    findings.add("window", WindowResult(
        window="Table 3.10", shares={"reject": 0.1, "acceptable": 0.3, "good": 0.6}, n=2000,
        target_good=0.8, on_the_road=True, given=given, cost_ratio=3.71,
        recommended={"toe_fl": 0.04, "toe_fr": 0.04, "camber_rl": 0.1, "camber_rr": 0.12},
        recommended_good=0.812, meets_target=True, resolution_deg=0.01, per_side=True),
        stage="tolerance-window", title="Scoring the tolerance window")
    html = build_summary(findings, ["tolerance-window"]).html
    assert ("Recommended window for 80 % good on the road test: 3.7x the given window's cost "
            "(0.01 deg grid, each wheel apart); 81.2 % good.") in html
    assert ("<tr><td>front toe (toe_fl, toe_fr)</td><td>&plusmn;0.07</td>"
            "<td><strong>&plusmn;0.04</strong></td></tr>") in html
    assert "<td>camber_rl</td><td>&plusmn;0.25</td><td><strong>&plusmn;0.1</strong>" in html
    assert "<td>camber_rr</td>" in html
    out_of_reach = Findings()
    out_of_reach.add("window", WindowResult(
        window="Table 3.10", shares={"reject": 0.1, "acceptable": 0.3, "good": 0.6}, n=2000,
        target_good=0.95, on_the_road=True, unreachable="the road's scatter alone caps it"),
        stage="tolerance-window", title="Scoring the tolerance window")
    html = build_summary(out_of_reach, ["tolerance-window"]).html
    assert ("No window reaches 95 % good on the road test: the road&#x27;s scatter alone caps "
            "it.") in html and "Recommended window" not in html


@pytest.mark.slow  # a window study with a search on the plant (about a minute)
def test_a_small_tolerance_pipeline_summary_answers_its_question(cli, tmp_path):
    """pipelines/tolerance.toml's stages on a small window: the summary gives the recommended
    window and its cost ratio, and the questions no stage answers are one muted line each."""
    window = tmp_path / "w.toml"
    window.write_text("title = 'two tolerances'\n"
                      "[parameters.toe_fl]\nnominal = 0.11\ntolerance = 0.07\n"
                      "[parameters.camber_rl]\nnominal = -1.0\ntolerance = 0.25\n")
    pipeline = tmp_path / "p.toml"
    pipeline.write_text("title = 'small tolerance'\n"
                        "[[stages]]\nkind = 'capability'\n"
                        f"[[stages]]\nkind = 'tolerance-window'\nwindow = '{window}'\n"
                        "n = 2000\nsobol_n = 64\nseed = 3\ntarget_good = 0.6\n")
    out = tmp_path / "out"
    res = cli("run", str(pipeline), "--out", str(out))
    assert res.returncode == 0, res.stderr
    page = (out / "report.html").read_text()
    summary = page[page.index('id="summary"'):page.index('id="contents"')] \
        if 'id="contents"' in page else page
    opt = json.loads((out / "tolerance-window" / "window.json").read_text())["optimize"]
    assert opt["feasible"], opt.get("reason")
    assert (f"Recommended window for 60 % good on the road test: {opt['cost_ratio']:.1f}x the "
            "given window's cost") in summary
    rec = opt["recommended"]["camber_rl"]["tolerance"]
    assert f"<td>camber_rl</td><td>&plusmn;0.25</td><td><strong>&plusmn;{rec:.3g}</strong>" \
        in summary
    for key in ("ranking", "plant-skill"):
        assert re.search(rf'<p class="not-run" id="summary-{key}">', summary), key
    assert 'id="summary-window"' in summary and 'class="card" id="summary-window"' in summary
    # the capability section names camber_rl by the column it came from (issue 18 item 1)
    assert "the least capable is camber_rl (CSV rear_camber_rh, rear sides mirrored)" in page


def test_findings_refuse_what_the_summary_cannot_read():
    findings = Findings()
    with pytest.raises(TypeError, match="takes a WindowResult"):
        findings.add("window", VerdictShares("x", {}), stage="s", title="t")
    with pytest.raises(KeyError, match="use one of"):
        findings.add("windows", None, stage="s", title="t")


def test_figure_tooltips_and_unique_ids():
    plt = _pyplot()
    svgs = []
    for _ in range(2):
        fig, ax = plt.subplots()
        ax.scatter([1, 2, 3], [3, 1, 2], gid="pts")
        ax.plot([1, 2, 3], [1, 2, 3], gid="line")
        svgs.append(figure_svg(fig, "c", tooltips={"pts": ["vehicle 1", "vehicle <2>", "v 3"],
                                                   "line": "the trend"}).svg)
    a, b = svgs
    assert a.count("<title>") == 4 and "<title>vehicle &lt;2&gt;</title>" in a
    assert "<title>the trend</title>" in a
    ids_a = set(re.findall(r'\bid="([^"]+)"', a))
    ids_b = set(re.findall(r'\bid="([^"]+)"', b))
    assert ids_a and not ids_a & ids_b
    # every internal reference points at an id of the same figure
    for svg, ids in ((a, ids_a), (b, ids_b)):
        refs = re.findall(r'(?:href="#|url\(#)([^")]+)', svg)
        assert refs and set(refs) <= ids
    assert "<style" not in a  # matplotlib's global '*{...}' sheet moved onto the figure


def test_figure_tooltips_refuse_a_count_mismatch():
    plt = _pyplot()
    fig, ax = plt.subplots()
    ax.scatter([1, 2, float("nan")], [1, 2, 3], gid="pts")
    with pytest.raises(ValueError, match="drew 2 markers for 3 tooltips"):
        figure_svg(fig, "c", tooltips={"pts": ["a", "b", "c"]})


@pytest.mark.parametrize("name", ["default", "screening", "tolerance", "validation"])
def test_shipped_pipelines_pass_every_check(name):
    from driftdoe.pipeline.config import load_pipeline
    from driftdoe.pipeline.preflight import check_pipeline

    path = REPO / "pipelines" / f"{name}.toml"
    check_pipeline(load_pipeline(path), path)  # its paths: relative to it, or driftdoe:...


def test_screening_pipeline_runs(cli, tmp_path):
    """pipelines/screening.toml end to end: a 24-run Plackett-Burman over the alignment, crown,
    wind and tyre residuals on the calibrated plant, ranked beside the road test and Table 3.14."""
    out = tmp_path / "out"
    res = cli("run", "pipelines/screening.toml", "--out", str(out), "--format", "json",
              cwd=REPO)
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    import pandas as pd

    results = pd.read_parquet(out / "screening" / "results.parquet")
    assert len(results) == 24 and (results["status"] == "ok").all()
    for column in ("road_crown", "wind_force", "residual_force_fl", "residual_torque_rr"):
        assert results[column].nunique() == 2, column
    text = open(doc["report"], encoding="utf-8").read()
    assert "Plackett-Burman (pb): 24 runs, 20 factors" in text
    summary = text[text.index('<section id="summary">'):text.index("</section>")]
    assert "plant DOE: screening" in summary and "thesis, Table 3.14" in summary
    assert "Ranks beyond 6 (of 15)" in summary  # 5 tolerances and the 10 road and tyre factors


def test_statistics_section_says_each_finding_once():
    """The subset verdict was printed as a paragraph and again as finding 2."""
    import html as _html

    from driftdoe.stats.thesis import thesis_analysis

    res = thesis_analysis(selection_loo=False)
    page = res.to_html()
    verdict = _html.escape(res.subset["verdict"])
    assert verdict and page.count(verdict) == 1
    for finding in res.findings:
        assert page.count(_html.escape(finding)) == 1, finding
    assert "<details><summary>Published tables: 45 of 45 internal checks agree" in page


def test_summary_without_the_road_test_says_so_beside_the_plants_verdicts():
    findings = Findings()
    findings.add("verdicts", VerdictShares("calibrated plant, 12 checked vans",
                                           {"reject": 1, "acceptable": 5, "good": 6}),
                 stage="vehicle-check", title="Checking vans off the line")
    for cv, r2 in (("leave-one-out", 0.54), ("3-fold cross-validation", 0.48)):
        findings.add("plant-skill", PlantSkill(r2=r2, r2_trend=r2, rmse_s=1.9, coverage_90=0.9,
                                               n=65, cv=cv),
                     stage=cv[:3], title=cv)
    html = build_summary(findings, ["vehicle-check", "validation"]).html
    assert "calibrated plant, 12 checked vans: reject 8 % (1)" in html
    assert "not run in this pipeline (stage kind roadtest;" in html
    assert "Out of sample (leave-one-out, 65 vans): R-sq 0.54" in html
    assert "3-fold cross-validation: R-sq 0.48" in html


def test_the_verdict_card_states_the_bands_of_verdicts_toml(monkeypatch):
    """The bands sentence is read from data/thesis/verdicts.toml, never written as literals
    (issue 15 item 2): other bands give another sentence."""
    import pandas as pd

    import driftdoe.report.summary as summary

    assert summary._bands_sentence() == ("Reject under 7 s per lane change, acceptable 7-10 s, "
                                         "good from 10 s")
    other = pd.DataFrame({"min_s": [0.0, 6.5, 11.0], "max_s": [6.5, 11.0, float("inf")]},
                         index=["reject", "acceptable", "good"])
    monkeypatch.setattr(summary, "load_verdicts", lambda: other)
    assert summary._bands_sentence() == ("Reject under 6.5 s per lane change, acceptable "
                                         "6.5-11 s, good from 11 s")
