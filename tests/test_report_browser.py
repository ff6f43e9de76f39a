"""The report as a person sees it: the default pipeline's report (what `make report` writes;
tests/conftest.py runs it once per session) opened in a real headless Chromium (Debian's,
driven by Playwright). It opens with the summary, renders every figure, its links resolve, it
logs no errors, it asks the network for nothing, it prints to PDF within the page, and text
from a pipeline or data file stays text."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from conftest import REPO, run_cli_in_process
from driftdoe.data import load_verdicts

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
# The flags this closed network needs: no background connections, no sandbox as root.
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
VIEWPORT = {"width": 1200, "height": 900}


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api")
    assert Path(CHROMIUM).exists(), "chromium is installed by `make system-deps`"
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


def _open(browser, report: Path):
    """A page on the report that records console errors, page errors, dialogs and every
    request that is not the file itself (those are refused)."""
    problems: list[str] = []
    page = browser.new_page(viewport=VIEWPORT)
    page.on("console", lambda m: problems.append(f"console: {m.text}")
            if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("dialog", lambda d: (problems.append(f"dialog: {d.message}"), d.dismiss()))

    def route(r):
        if r.request.url == report.as_uri():
            r.continue_()
        else:
            problems.append(f"request: {r.request.url}")
            r.abort()

    page.route("**/*", route)
    page.goto(report.as_uri())
    return page, problems


# ------------------------------------------------------------------ figures a reader can use
WIDE = {"width": 1400, "height": 900}  # a laptop's browser window: the page must fit it

# What every figure and table of a report must satisfy, measured in the page (issue 18 item 8).
# Data marks are what a reader hovers: markers (<use>, or one <path> per point of a small
# collection) and the paths of lines, outside ticks, legends and text.
_READABLE = """() => {
  const out = {untitled: [], bare: [], texts: [], frames: [], emptyColumns: [], outside: []};
  const skip = e => e.closest('defs, [id*="tick_"], [id*="legend"], [id*="text_"]');
  const titled = e => { for (let p = e; p && p.tagName !== 'svg'; p = p.parentElement)
      if ([...p.children].some(c => c.tagName === 'title')) return true; return false; };
  const overlap = (a, b, m) => Math.min(a.right, b.right) - Math.max(a.left, b.left) > m &&
                               Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top) > m;
  document.querySelectorAll('figure svg').forEach((svg, k) => {
    const where = ((svg.closest('section') || {}).id || '?') + ' figure ' + k;
    const marks = [...svg.querySelectorAll('use, [id*="PathCollection"] path, [id*="line2d"] path')]
      .filter(e => !skip(e));
    if (marks.length && !svg.querySelector('title')) out.bare.push(where);
    marks.filter(e => e.tagName === 'use' && !titled(e))
      .forEach(e => out.untitled.push(where + ' ' + (e.closest('g[id]') || {}).id));
    // no two texts of a figure on top of each other, and no axes' text (tick labels, axis
    // labels, titles) inside the frame of another axes
    const texts = [...svg.querySelectorAll('text')].filter(t => t.textContent.trim())
      .map(t => [t, t.getBoundingClientRect(), t.closest('[id*="axes_"]')]);
    texts.forEach(([t, a], i) => texts.slice(i + 1).forEach(([u, b]) => {
      if (overlap(a, b, 1))
        out.texts.push(where + ': ' + t.textContent + ' | ' + u.textContent); }));
    const frames = [...svg.querySelectorAll('[id*="axes_"]')]
      .map(g => [g, g.querySelector('[id*="patch_"] path')])
      .filter(([, p]) => p).map(([g, p]) => [g, p.getBoundingClientRect()]);
    texts.forEach(([t, a, own]) => frames.forEach(([g, f]) => {
      if (own && g !== own && !g.contains(own) && !own.contains(g) && overlap(a, f, 1))
        out.frames.push(where + ': ' + t.textContent); }));
  });
  document.querySelectorAll('table').forEach((t, k) => {
    const where = ((t.closest('section') || {}).id || '?') + ' table ' + k;
    const rows = [...t.querySelectorAll('tbody tr')]
      .map(r => [...r.children].map(c => c.textContent.trim()));
    const heads = [...t.querySelectorAll('thead th')].map(h => h.textContent.trim());
    heads.forEach((h, j) => { if (rows.length && rows.every(r => !r[j]))
      out.emptyColumns.push(where + ': ' + h); });
    const box = t.parentElement.getBoundingClientRect(), r = t.getBoundingClientRect();
    if (t.getClientRects().length && r.right > box.right + 1) out.outside.push(where);
  });
  // whatever makes the page scroll sideways, named (the innermost elements past its edge)
  const w = document.documentElement.clientWidth;
  const past = [...document.body.querySelectorAll('*')].filter(e => e.getClientRects().length
    && !(e.parentElement && e.parentElement.closest('svg'))
    && e.getBoundingClientRect().right > w + 1);
  out.wider = past.filter(e => !past.some(f => f !== e && e.contains(f)))
    .map(e => e.tagName + ' in ' + ((e.closest('section') || {}).id || '?') + ': '
         + e.textContent.trim().slice(0, 60));
  out.scroll = document.documentElement.scrollWidth - w;
  return out;
}"""


def assert_readable(page) -> None:
    """Every table inside its box and no sideways scroll at 1400 px, folds open; no empty
    column; every figure with points or lines has tooltips, every marker one of its own; no
    text of a figure over another text or over another axes."""
    page.set_viewport_size(WIDE)
    page.evaluate("document.querySelectorAll('details').forEach(d => d.open = true)")
    found = page.evaluate(_READABLE)
    page.evaluate("document.querySelectorAll('details').forEach(d => d.open = false)")
    assert found.pop("scroll") <= 0, found["wider"]
    assert found == {k: [] for k in found}, {k: v[:8] for k, v in found.items() if v}


def _svg_texts(page, section: str) -> list[str]:
    return page.locator(f"#{section} figure svg text").all_text_contents()


def _apart(a: dict, b: dict) -> bool:
    return (a["right"] <= b["left"] or b["right"] <= a["left"] or a["bottom"] <= b["top"]
            or b["bottom"] <= a["top"])


def assert_residuals_with_units(page, section: str, unit: str) -> None:
    texts = _svg_texts(page, section)
    assert f"residual [{unit}]" in texts, texts
    assert any(t.startswith("fitted ") and t.endswith(f"[{unit}]") for t in texts), texts
    assert "normal score [standard deviations]" in texts
    tips = page.locator(f"#{section} [id$='residuals-fits'] title").all_text_contents()
    assert tips and all("residual" in t and unit in t for t in tips), tips[:3]


def assert_pareto_lines_visible(page, section: str) -> None:
    """The ME and SME lines stand apart from each other and from the axis' origin, inside
    the frame, however large the effects."""
    svg = page.locator(f"#{section} figure svg").filter(has=page.locator("[id$='pareto-me']"))
    assert svg.count() == 1
    me, sme, frame = svg.evaluate("""svg => [
        svg.querySelector('[id$="pareto-me"] path'), svg.querySelector('[id$="pareto-sme"] path'),
        svg.querySelector('[id$="axes_1"] [id*="patch_"] path')]
        .map(e => e.getBoundingClientRect().toJSON())""")
    width = frame["right"] - frame["left"]
    for line in (me, sme):
        assert frame["left"] + 0.05 * width < line["left"] < frame["right"], (line, frame)
    assert sme["left"] - me["left"] > 0.03 * width, (me, sme)
    tips = svg.locator("[id$='pareto-me'] title").all_text_contents()
    assert tips and tips[0].startswith("ME = ")


def assert_verdict_bins(page, section: str, bands) -> None:
    """Each bar of the section's drift-time histogram lies inside one verdict band of
    data/thesis/verdicts.toml (its tooltip reads the bin off the figure)."""
    tips = page.locator(f"#{section} [id*='drift-bin-'] title").all_text_contents()
    assert tips, section
    for t in tips:
        m = re.match(r"([\d.]+)-([\d.]+) s: \d+ \w+, (\w+)$", t)
        assert m, t
        lo, hi, band = float(m[1]), float(m[2]), m[3]
        assert bands.loc[band, "min_s"] <= lo and hi <= bands.loc[band, "max_s"], t
    edges = {float(re.match(r"([\d.]+)-", t)[1]) for t in tips}
    inner = [e for e in (*bands["min_s"], *bands["max_s"]) if 0 < e < max(edges)]
    assert set(inner) <= edges, (inner, sorted(edges))


def assert_lane_change_panels(page, vans: int) -> None:
    """Figures 3.8-3.18: each panel's legend clear of its lane lines, every van's road-test
    time marked."""
    section = "#plant-vs-roadtest"
    legends = page.locator(f"{section} [id*='-legend-']").all()
    assert len(legends) == -(-vans // 6)
    for legend in legends:
        k = legend.get_attribute("id").rsplit("-", 1)[1]
        box = legend.bounding_box()
        for side in ("left", "right"):
            line = page.locator(f"{section} [id$='-lane-{k}-{side}'] path").first.bounding_box()
            assert _apart(_edges(box), _edges(line)), (k, side, box, line)
    marks = page.locator(f"{section} [id*='-road-'] title").all_text_contents()
    assert len(marks) == vans and all("road test" in t for t in marks), marks[:3]


def _edges(box: dict) -> dict:
    return {"left": box["x"], "right": box["x"] + box["width"], "top": box["y"],
            "bottom": box["y"] + box["height"]}


def assert_capability_histograms(page) -> None:
    """Each sixpack's histogram: an x label naming the characteristic in degrees, the limits
    and the nominal marked."""
    figures = page.locator("#capability figure svg").count()
    texts = _svg_texts(page, "capability")
    labels = [t for t in texts if t.endswith(" [deg]") and not t.startswith("value ")]
    assert figures >= 1 and len(labels) == figures, labels
    for mark in ("LSL", "USL", "nominal"):
        assert texts.count(mark) == figures, mark


def assert_tolerance_chart(page, section: str, parameters: int) -> None:
    """The given against the recommended tolerances, beside the trade-off curve, in one
    figure."""
    svg = page.locator(f"#{section} figure svg").filter(
        has=page.locator("[id$='tradeoff-curve']"))
    assert svg.count() == 1
    for kind in ("given", "recommended"):
        assert svg.locator(f"[id*='-tolerance-{kind}-'] title").count() == parameters
    curve = svg.locator("[id$='tradeoff-curve'] path").first.bounding_box()
    bar = svg.locator("[id*='-tolerance-given-']").first.bounding_box()
    assert bar["x"] > curve["x"] + curve["width"], (curve, bar)  # beside it, to the right


@pytest.mark.slow  # the default report: the whole default pipeline
def test_default_report_in_chromium(default_report, browser, tmp_path):
    page, problems = _open(browser, default_report)
    assert page.title() == "driftdoe: hands-off drift of the Transit Connect"

    # the summary comes first and answers on one screen
    sections = page.locator("body > section")
    assert sections.first.get_attribute("id") == "summary"
    box = page.locator("#summary").bounding_box()
    assert box["y"] < 200 and box["height"] <= VIEWPORT["height"], box
    summary = page.locator("#summary").inner_text()
    # the road test's verdicts (thesis Table 3.9 by the criteria of section 3.1)
    assert "reject 14 % (9), acceptable 42 % (27), good 45 % (29)" in summary
    # Table 3.14 read as the thesis reads it: the last removed is the most important
    table = page.locator("#summary-ranking table")
    head = [h.strip() for h in table.locator("thead th").all_inner_texts()]
    assert head == ["rank", "road test (65 vans)", "plant DOE: screening", "plant DOE: window",
                    "thesis, Table 3.14"]
    column = [c.strip() for c in table.locator("tbody tr td:nth-child(5)").all_inner_texts()]
    assert column == ["rear toe", "front toe", "front camber", "front caster", "rear camber"]
    assert re.search(r"Out of sample \(3-fold cross-validation, 65 vans\): R-sq 0\.\d\d", summary)
    # the window's reject share (100,000 vans) and the tolerance to tighten first
    # on the road test (the calibration's posterior and the road's scatter), with the share by
    # expected road time beside it, labelled; the ranking as a probability (issue 16)
    assert re.search(r"Table 3\.10: \d+\.\d % of produced vans reject on the road test \(90 % "
                     r"interval [\d.]+-[\d.]+ %; by expected road time [\d.]+ % \(95 % CI "
                     r"[\d.]+-[\d.]+ %\)\)\. Tighten \w[\w ,]+(?: \([\w ]+\))? first "
                     r"\(probability 0\.\d\d over the calibration\)\.", summary), summary
    # a tie names the row ("front camber, both wheels"), one wheel its parameter and row
    # the window card's bars are the same posterior's indices as its answer (their medians),
    # and the ranking card says that answer beside its DOE columns, which rank at the estimate
    tf = json.loads((default_report.parent / "tolerance-window" / "window.json").read_text())[
        "tighten_first"]
    bars = page.locator("#summary-window [id*='-sens-'] title").all_text_contents()
    assert sorted(bars) == sorted(f"{k}: {v:.3g}" for k, v in tf["ST_median"].items())
    assert f"Over the posterior: {tf['answer']} first ({tf['answer_probability']:.2f})" in \
        page.locator("#summary-ranking").inner_text()
    assert "not run in this pipeline" not in summary
    # each part links to the section it comes from
    for part in ("verdicts", "ranking", "plant-skill", "window"):
        assert page.locator(f"#summary-{part} a[href^='#']").count() >= 1, part

    # every in-page link (contents and summary) resolves to exactly one element
    links = page.locator("a[href^='#']").all()
    assert len(links) >= 12
    for link in links:
        target = link.get_attribute("href")
        assert page.locator(target).count() == 1, target

    # every figure renders with a box
    figures = page.locator("figure svg").all()
    assert len(figures) >= 12
    for svg in figures:
        svg.scroll_into_view_if_needed()
        b = svg.bounding_box()
        assert b is not None and b["width"] > 150 and b["height"] > 60, b

    # the thesis' figures, their points carrying the vehicle ids
    def titles(section: str) -> list[str]:
        return page.locator(f"#{section} figure svg title").all_text_contents()

    vans = [t for t in titles("plant-vs-roadtest") if t.startswith("vehicle ")]
    assert {int(re.match(r"vehicle (\d+):", t)[1]) for t in vans} == set(range(1, 66))
    assert any("crosses the lane line" in t for t in vans)  # Figures 3.8-3.18
    assert sum("regression" in t for t in titles("thesis-statistics")) >= 65  # Figure 3.21
    assert sum("held out" in t for t in titles("validation")) >= 2 * 65  # 3.19, 3.20

    # long tables folded, the manifest too
    assert page.locator("#manifest details pre").count() == 1
    assert not page.locator("#manifest pre").is_visible()
    assert page.locator("#thesis-statistics details table").count() >= 1
    assert page.locator("#validation details table").count() >= 1
    assert problems == []

    # figures a reader can use (issue 18 item 8), at a laptop's 1400 px
    assert_readable(page)
    assert_residuals_with_units(page, "thesis-statistics", "s")
    assert_residuals_with_units(page, "window", "m")
    assert_pareto_lines_visible(page, "screening")
    bands = load_verdicts()
    for section in ("roadtest", "vehicle-check", "tolerance-window"):
        assert_verdict_bins(page, section, bands)
    assert_lane_change_panels(page, 65)
    titled = page.locator("#validation figure svg").filter(has=page.locator("title"))
    assert titled.count() == page.locator("#validation figure svg").count()
    assert problems == []

    # print: A4 through Chromium's own PDF writer, nothing wider than the page
    page.emulate_media(media="print")
    page.set_viewport_size({"width": 700, "height": 990})  # A4 less the @page margins, 96 dpi
    overflow = page.evaluate("""() => {
        const w = document.documentElement.clientWidth;
        return [...document.querySelectorAll('figure, table, pre, p, h1, h2, h3')]
          .filter(e => !e.closest('details:not([open])'))  // folded: not printed
          .filter(e => e.getClientRects().length && e.getBoundingClientRect().right > w + 1)
          .map(e => e.tagName + ' ' + (e.closest('section') || {}).id);
    }""")
    assert overflow == []
    assert not page.locator("nav").is_visible()
    pdf = tmp_path / "report.pdf"
    page.pdf(path=str(pdf), format="A4", print_background=False)
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF")
    pages = len(re.findall(rb"/Type\s*/Page[^s]", data))
    assert 8 <= pages <= 60, pages
    page.close()
    assert problems == []


@pytest.mark.slow  # the default report: the whole default pipeline
def test_default_report_manifest_paths(default_report):
    manifest = json.loads((default_report.parent / "manifest.json").read_text())
    assert manifest["pipeline"]["file"] == "pipelines/default.toml"
    assert set(manifest["inputs"]) == {"pipelines/default.toml", "data/roadtest/vehicles.csv",
                                       "data/calibration/roadtest.toml",
                                       "data/windows/table-3.10.toml"}
    assert "screening/design.parquet" in manifest["artifacts"]
    assert all(not a.startswith("/") for a in manifest["artifacts"])
    assert manifest["settings"]["params"]["file"] == "data/calibration/roadtest.toml"


# The two sections the default report lacks (capability, a window search) beside the cheap
# ones: the figures of issue 18 item 8 on a small budget.
SMALL_PIPELINE = """
title = "driftdoe: figures on a small budget"
params = "driftdoe:data/calibration/roadtest.toml"
[[stages]]
kind = "roadtest"
[[stages]]
kind = "tolerance-study"
name = "screening"
response = "y_end_m"
horizon_s = 10.0
stop_at_crossing = false
interactions = 2
design = { design = "fracfact", resolution = 5, factors = ["differences"] }
[[stages]]
kind = "capability"
[[stages]]
kind = "tolerance-window"
n = 5000
sobol_n = 512
seed = 20261215
target_good = 0.75
"""


@pytest.fixture(scope="module")
def small_report(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("small")
    (folder / "small.toml").write_text(SMALL_PIPELINE)
    res = run_cli_in_process("run", str(folder / "small.toml"), "--out", str(folder / "out"),
                             "--format", "json")
    assert res.returncode == 0, res.stderr
    return Path(json.loads(res.stdout)["report"])


@pytest.mark.slow  # a window search on the plant (a surrogate of some 250 plant runs)
def test_small_report_figures_in_chromium(small_report, browser):
    """Capability histograms, the Pareto chart's ME/SME lines, verdict-band bins and the
    given-against-recommended tolerances beside the trade-off curve, read in Chromium."""
    page, problems = _open(browser, small_report)
    assert_readable(page)
    assert_pareto_lines_visible(page, "screening")
    bands = load_verdicts()
    for section in ("roadtest", "tolerance-window"):
        assert_verdict_bins(page, section, bands)
    assert_capability_histograms(page)
    parameters = page.locator("#tolerance-window table").filter(
        has_text="recommended +-").locator("tbody tr").count()
    assert parameters == 10  # Table 3.10's ten values
    assert_tolerance_chart(page, "tolerance-window", parameters)
    # the screening's ranking: effects only, so only the effect's rank column
    head = page.locator("#screening table").filter(has_text="Ranking of the factors") \
        .locator("thead th").all_inner_texts()
    assert [h.strip() for h in head] == ["Factor", "|Effect/PSE|", "Rank (effect)"]
    page.close()
    assert problems == []


HOSTILE = "<script>alert(1)</script>"


def test_pipeline_and_data_text_is_escaped(cli, browser, tmp_path):
    """A pipeline's title, description, stage title and intro, a design's units and a data
    file's vehicle ids that look like HTML are shown as text: no element, no script runs."""
    vans = tmp_path / "vans.csv"
    road = (REPO / "data" / "roadtest" / "vehicles.csv").read_text().splitlines()
    head, rows = road[0], road[1:3]
    cols = head.split(",")
    at = cols.index("vehicle")
    rows = [",".join(['"<img src=x onerror=alert(2)>"' if i == at else v
                      for i, v in enumerate(r.split(","))]) if k == 0 else r
            for k, r in enumerate(rows)]
    vans.write_text("\n".join([head, *rows]) + "\n")
    pipeline = tmp_path / "p.toml"
    pipeline.write_text(f"""
title = "{HOSTILE}"
description = "<b onmouseover=alert(3)>bold</b> & <i>more</i>"
[[stages]]
kind = "roadtest"
title = "Road {HOSTILE}"
[[stages]]
kind = "tolerance-study"
name = "study"
title = "<style>body {{ display: none }}</style>study"
intro = "<iframe src='https://example.com'></iframe>"
response = "y_end_m"
horizon_s = 2.0
interactions = 1
[stages.design]
design = "fracfact"
resolution = 3
factors = ["differences"]
ranges = {{ road_crown = [0.0, 0.5] }}
units = {{ road_crown = "<u>deg</u>" }}
[[stages]]
kind = "vehicle-check"
path = "{vans}"
""")
    res = cli("run", str(pipeline), "--out", str(tmp_path / "out"), "--format", "json")
    assert res.returncode == 0, res.stderr
    report = Path(json.loads(res.stdout)["report"])
    page, problems = _open(browser, report)
    assert page.title() == HOSTILE
    assert page.locator("h1").inner_text() == HOSTILE
    assert page.locator("#roadtest h2").inner_text() == f"Road {HOSTILE}"
    assert "<iframe src='https://example.com'></iframe>" in page.locator("#study").inner_text()
    assert "<u>deg</u>" in page.locator("#study").inner_text()
    page.locator("#vehicle-check details summary").first.click()
    assert "<img src=x onerror=alert(2)>" in page.locator("#vehicle-check").inner_text()
    counts = page.evaluate("""() => ['script', 'img', 'iframe', 'b', 'i', 'u', 'style']
        .map(t => document.body.getElementsByTagName(t).length)""")
    assert counts == [0] * 7, counts
    assert page.locator("body").is_visible()
    page.close()
    assert problems == []
