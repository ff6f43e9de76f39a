"""The report's summary: the answers a plant-quality engineer came for, on one screen.

Four questions, each answered from the results a stage hands over, each with a link to the
section it comes from:

1. Will our vans drift?             VerdictShares  (road test; vehicle-check; tolerance-window)
2. Which tolerance matters most?    ToleranceRanking (thesis-statistics: road test and the
                                    thesis' Table 3.14; tolerance-study: the plant's DOE)
3. Does the plant predict the road? PlantSkill     (validation)
4. What does the window reject, and
   which tolerance to tighten first? WindowResult  (tolerance-window)

The interface. A stage hands a result to the summary with

    ctx.publish(KEY, value)

where KEY and the value's type are one of `PARTS` below ("verdicts": VerdictShares, "ranking":
ToleranceRanking, "plant-skill": PlantSkill, "window": WindowResult). The runner records which
stage (name and title) published it, so the summary links to that stage's section. A stage may
publish several values under one key (two plant DOEs give two ranking columns). When no stage of
a question's kinds is in the pipeline, the question gets no card, only one muted line under the
cards ("Does the plant predict the road? Not run in this pipeline (stage kind validation; ...)").

A tolerance-window stage (issue 9) publishes one WindowResult:

    ctx.publish("window", WindowResult(
        window="Table 3.10",                            # which window, as the reader knows it
        shares={"reject": 0.12, "acceptable": 0.41, "good": 0.47},   # predicted, sum 1
        ci={"reject": (0.115, 0.125), ...},             # confidence intervals, or None
        n=100_000,                                      # vans in the Monte Carlo
        method="surrogate (validated on 200 plant runs)",
        tighten_first="rear camber",                    # a tolerance, as in ToleranceRanking
        sensitivity={"rear camber": 0.41, ...},         # tolerance -> index, or None
        sensitivity_name="total Sobol index",
        # with a search (target_good): the recommended window, the answer the pipeline asked
        target_good=0.80, recommended={"toe_fl": 0.04, ...},   # parameter -> +- deg
        given={"toe_fl": 0.07, ...}, cost_ratio=2.3, recommended_good=0.81,
        resolution_deg=0.01, per_side=False))

and, if it wants the window's shares beside the road test's, also a VerdictShares.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass, field
from typing import Any, Sequence

from driftdoe.alignment import sides_phrase
from driftdoe.data import load_verdicts
from driftdoe.plotting import VERDICT_COLOURS, pyplot, verdict_spans
from driftdoe.render.html import figure_svg, link
from driftdoe.report.html import Section

VERDICTS = ("reject", "acceptable", "good")


@dataclass(frozen=True)
class VerdictShares:
    """Vans per verdict class: counted (a road test, a check) or predicted shares (a window)."""

    what: str                      # the bar's label: "road test, 65 vans"
    counts: dict[str, float]       # verdict -> number of vans (or share, when `predicted`)
    predicted: bool = False        # a model's prediction rather than a count of real vans

    @property
    def total(self) -> float:
        return float(sum(self.counts.get(k, 0) for k in VERDICTS))

    def share(self, verdict: str) -> float:
        return self.counts.get(verdict, 0) / self.total if self.total else math.nan


@dataclass(frozen=True)
class ToleranceRanking:
    """The tolerances in order of importance for drift, the most important first."""

    what: str                      # column header: "road test (65 vans)"
    order: tuple[str, ...]         # "rear camber", "front caster", ...
    basis: str = ""                # how it was ranked, one phrase
    source: str = "plant"          # "road test", "plant" or "thesis": the columns' order


@dataclass(frozen=True)
class PlantSkill:
    """How well the plant predicts road-test drift times it was not calibrated on."""

    r2: float
    r2_trend: float
    rmse_s: float
    coverage_90: float
    n: int
    cv: str                        # "3-fold", "leave-one-out", "train/test"
    vehicles: tuple = ()           # for the summary's small Figure 3.20
    measured: tuple = ()
    predicted: tuple = ()


@dataclass(frozen=True)
class WindowResult:
    """What a tolerance-window stage predicts for the vans produced inside a window."""

    window: str
    shares: dict[str, float]
    n: int
    ci: dict[str, tuple[float, float]] | None = None
    method: str = ""
    tighten_first: str | None = None
    sensitivity: dict[str, float] | None = None
    sensitivity_name: str = "total Sobol index"
    # the road test's shares (its scatter and the calibration's posterior) and their interval;
    # `shares` then are the shares by expected road time
    road_shares: dict[str, float] | None = None
    road_interval: dict[str, tuple[float, float]] | None = None
    road_level: float = 0.90
    tighten_probability: dict[str, float] | None = None  # P(each is the one to tighten first)
    tighten_first_probability: float | None = None  # of the answer (a tie: both wheels')
    # the search (a target share of good vans): the cheapest window meeting it
    target_good: float | None = None
    recommended: dict[str, float] | None = None   # parameter -> recommended +- tolerance, deg
    given: dict[str, float] | None = None         # parameter -> the given window's +-, deg
    cost_ratio: float | None = None               # the recommended window's cost / the given's
    recommended_good: float | None = None         # its share of good vans (fresh Monte Carlo)
    on_the_road: bool = False                     # that share is the road test's
    meets_target: bool | None = None
    resolution_deg: float | None = None
    per_side: bool = False
    unreachable: str = ""                         # why no window meets the target


@dataclass(frozen=True)
class Published:
    stage: str                     # the stage's name: its section's id
    title: str                     # its section's title
    value: Any


@dataclass(frozen=True)
class Part:
    key: str
    question: str
    kinds: tuple[str, ...]         # stage kinds that publish it
    type: type


PARTS = (
    Part("verdicts", "Will our vans drift?", ("roadtest",), VerdictShares),
    Part("ranking", "Which tolerance matters most?", ("thesis-statistics", "tolerance-study"),
         ToleranceRanking),
    Part("plant-skill", "Does the plant predict the road?", ("validation",), PlantSkill),
    Part("window", "What will the window reject, and what to tighten first?",
         ("tolerance-window",), WindowResult),
)
PART_TYPES = {p.key: p.type for p in PARTS}


@dataclass
class Findings:
    """What the stages of one pipeline run handed to the summary, in the order published."""

    items: dict[str, list[Published]] = field(default_factory=dict)

    def add(self, key: str, value: Any, *, stage: str, title: str) -> None:
        expected = PART_TYPES.get(key)
        if expected is None:
            raise KeyError(f"summary key {key!r}: use one of {', '.join(PART_TYPES)}")
        if not isinstance(value, expected):
            raise TypeError(f"summary key {key!r} takes a {expected.__name__}, "
                            f"not {type(value).__name__}")
        self.items.setdefault(key, []).append(Published(stage, title, value))

    def get(self, key: str) -> list[Published]:
        return self.items.get(key, [])


# ---- the four cards -----------------------------------------------------------------------
def _pct(x: float) -> str:
    return "*" if not math.isfinite(x) else f"{100 * x:.0f} %"


def _sources(items: Sequence[Published]) -> str:
    """'From <a href="#roadtest">The road test</a>.': links to the publishing sections."""
    seen: dict[str, str] = {}
    for p in items:
        seen.setdefault(p.stage, p.title)
    return "From " + ", ".join(link(k, v) for k, v in seen.items()) + "."


def _from(items: Sequence[Published]) -> str:
    return f'<p class="from">{_sources(items)}</p>'


# The section a missing stage kind would have written (its default title), for the one line
# the summary gives instead. The runner replaces these with the pipeline classes' defaults.
SECTION_TITLES = {"roadtest": "The road test",
                  "thesis-statistics": "The thesis' statistics, reproduced",
                  "tolerance-study": "Tolerance study on the plant",
                  "validation": "Does the plant predict the road?",
                  "tolerance-window": "Tolerance window"}


def _missing(kind: str, what: str) -> str:
    title = SECTION_TITLES.get(kind, kind)
    return (f'<p class="not-run">Section “{html.escape(title)}”: not run in this '
            f"pipeline (stage kind {html.escape(kind)}; {html.escape(what)}).</p>")


# what each question would have shown, for its one line when no stage of its kinds ran
_NOT_RUN_WHAT = {"verdicts": "the road test's verdicts",
                 "ranking": "the road test's, Table 3.14's and the plant's DOE ranking",
                 "plant-skill": "the out-of-sample R-sq",
                 "window": "the window's reject share, the tolerance to tighten first and the "
                           "recommended window"}


def _part_not_run(part: "Part") -> str:
    """The one muted line of a question no stage of this pipeline answers."""
    kinds = ", ".join(part.kinds)
    plural = "s" if len(part.kinds) > 1 else ""
    return (f'<p class="not-run" id="summary-{part.key}">{html.escape(part.question)} Not run '
            f"in this pipeline (stage kind{plural} {html.escape(kinds)}; "
            f"{html.escape(_NOT_RUN_WHAT[part.key])}).</p>")


def _figure(fig, caption_html: str, *, tooltips=None) -> str:
    f = figure_svg(fig, "", tooltips=tooltips)
    return f"<figure>{f.svg}<figcaption>{caption_html}</figcaption></figure>"


def _bands_sentence() -> str:
    """'Reject under 7 s per lane change, acceptable 7-10 s, good from 10 s', from
    data/thesis/verdicts.toml."""
    b = load_verdicts()
    lo = {k: f"{b.loc[k, 'min_s']:g}" for k in b.index}
    hi = {k: f"{b.loc[k, 'max_s']:g}" for k in b.index}
    first, *middle, last = list(b.index)
    parts = [f"{first.capitalize()} under {hi[first]} s per lane change"]
    parts += [f"{k} {lo[k]}-{hi[k]} s" for k in middle]
    parts.append(f"{last} from {lo[last]} s")
    return ", ".join(parts)


def _verdict_card(items: list[Published], kinds_run: set[str]) -> str:
    road = "" if "roadtest" in kinds_run else _missing("roadtest", "the road test's verdicts")
    first = items[0].value
    lead = ", ".join(f"{k} {_pct(first.share(k))}" + ("" if first.predicted else
                                                       f" ({int(first.counts.get(k, 0))})")
                     for k in VERDICTS)
    text = (f'<p class="answer">{html.escape(first.what)}: {html.escape(lead)}.</p>'
            f"<p>{html.escape(_bands_sentence())} (thesis section 3.1).</p>" + road)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 0.45 + 0.42 * len(items)))
    labels = []
    for row, p in enumerate(reversed(items)):
        v = p.value
        left = 0.0
        for k in VERDICTS:
            s = v.share(k)
            bar = ax.barh(row, s, left=left, color=VERDICT_COLOURS[k], height=0.62,
                          label=k if row == 0 else None)
            bar[0].set_gid(f"verdict-{row}-{k}")
            if s >= 0.07:
                ax.text(left + s / 2, row, f"{100 * s:.0f} %", ha="center", va="center",
                        color="white", fontsize=9, fontweight="bold")
            left += s
        labels.append(v.what)
    ax.set_yticks(range(len(items)), labels, fontsize=9)
    ax.set_xlim(0, 1)
    ax.set_xticks([0, 0.25, 0.5, 0.75, 1.0], ["0", "25 %", "50 %", "75 %", "100 %"], fontsize=8)
    ax.legend(ncol=3, fontsize=8, frameon=False, loc="lower center",
              bbox_to_anchor=(0.5, 1.0))
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    tips = {}
    for row, p in enumerate(reversed(items)):
        v = p.value
        for k in VERDICTS:
            amount = (f"{_pct(v.share(k))}" if v.predicted else
                      f"{int(v.counts.get(k, 0))} of {int(v.total)} ({_pct(v.share(k))})")
            tips[f"verdict-{row}-{k}"] = f"{v.what}: {k} {amount}"
    return text + _figure(fig, "Verdict shares. " + _sources(items),
                          tooltips=tips)


def _posterior_ranking(columns: list[ToleranceRanking], windows: list[Published]) -> str:
    """The window's answer over the calibration's posterior beside the DOE columns, which rank
    at the calibration's estimate: one sentence of the card's footer, saying so where the two
    name different firsts (a reader of both cards should not have to guess why they differ)."""
    found = next((p for p in windows if p.value.tighten_first
                  and p.value.tighten_first_probability is not None), None)
    if found is None:
        return ""
    w = found.value
    other = [c.what for c in columns if c.source == "plant" and c.order
             and not w.tighten_first.startswith(c.order[0])]
    text = f"Over the posterior: {w.tighten_first} first ({w.tighten_first_probability:.2f})"
    if other:
        text += f"; the plant DOE{'s rank' if len(other) > 1 else ' ranks'} at the estimate"
    return html.escape(text) + ". "


def _ranking_card(items: list[Published], kinds_run: set[str],
                  windows: list[Published] = ()) -> str:
    parts = []
    # road-test statistics beside the plant's DOEs beside the thesis' Table 3.14
    rank = {"road test": 0, "plant": 1, "thesis": 2}
    columns = sorted((p.value for p in items), key=lambda c: rank.get(c.source, 1))
    depth = max(len(c.order) for c in columns)
    # each column's basis as its header's tooltip (the summary has no line to spare for it)
    head = "".join(f'<th title="{html.escape(c.basis)}">{html.escape(c.what)}</th>'
                   if c.basis else f"<th>{html.escape(c.what)}</th>" for c in columns)
    rows = "".join("<tr><td>" + str(i + 1) + "</td>" + "".join(
        f"<td>{html.escape(c.order[i]) if i < len(c.order) else ''}</td>" for c in columns)
        + "</tr>" for i in range(min(depth, 6)))
    by_first: dict[str, list[str]] = {}
    for c in columns:
        if c.order:
            by_first.setdefault(c.order[0], []).append(c.what)
    firsts = "; ".join(f"{t} ({', '.join(w)})" for t, w in by_first.items())
    parts.append(f'<p class="answer">Most important: {html.escape(firsts)}.</p>')
    parts.append(f"<table><thead><tr><th>rank</th>{head}</tr></thead><tbody>{rows}</tbody>"
                 "</table>")
    if depth > 6:
        parts.append(f"<p>Ranks beyond 6 (of {depth}) in the sections.</p>")
    if "tolerance-study" not in kinds_run:
        parts.append(_missing("tolerance-study", "the plant's DOE"))
    if "thesis-statistics" not in kinds_run:
        parts.append(_missing("thesis-statistics", "the road test's and Table 3.14's ranking"))
    parts.append(f'<p class="from">{_posterior_ranking(columns, list(windows))}'
                 f"{_sources(items)}</p>")
    return "".join(parts)


def _skill_card(items: list[Published]) -> str:
    s: PlantSkill = items[0].value
    text = (f'<p class="answer">Out of sample ({html.escape(s.cv)}, {s.n} vans): R-sq '
            f"{s.r2:.2f}, RMSE {s.rmse_s:.2f} s, {_pct(s.coverage_90)} inside their 90 % "
            f"interval.</p><p>The thesis' ADAMS model: trend-line R-sq 0.45, in sample "
            f"(Figure 3.20); here {s.r2_trend:.2f} held out.</p>")
    for other in items[1:]:
        o: PlantSkill = other.value
        text += (f"<p>{html.escape(o.cv[:1].upper() + o.cv[1:])}: R-sq {o.r2:.2f}, RMSE "
                 f"{o.rmse_s:.2f} s, {_pct(o.coverage_90)} inside.</p>")
    if not s.vehicles:
        return text + _from(items)
    import numpy as np

    plt = pyplot()
    m, p = np.asarray(s.measured, float), np.asarray(s.predicted, float)
    ok = np.isfinite(m) & np.isfinite(p)
    fig, ax = plt.subplots(figsize=(3.3, 1.75))
    hi = float(max(m[ok].max(), p[ok].max())) * 1.05
    verdict_spans(ax, load_verdicts(), upper=hi)
    pts = ax.scatter(m[ok], p[ok], s=12, color="#4c78a8")
    pts.set_gid("skill-points")
    ax.plot([0, hi], [0, hi], color="#8c8c8c", lw=1)
    ax.set_xlim(0, hi)
    ax.set_ylim(0, hi)
    ax.set_xlabel("road test [s]", fontsize=8)
    ax.set_ylabel("plant, held out [s]", fontsize=8)
    ax.tick_params(labelsize=7)
    tips = [f"vehicle {v}: road {mm:.3g} s, plant {pp:.3g} s"
            for v, mm, pp, good in zip(s.vehicles, m, p, ok) if good]
    caption = ("Held-out prediction against the road test, one point per van (after Figure "
               "3.20). " + _sources(items))
    return text + _figure(fig, caption, tooltips={"skill-points": tips})


def _window_card(items: list[Published]) -> str:
    w: WindowResult = items[0].value
    reject = w.shares.get("reject", math.nan)
    ci = ""
    if w.ci and "reject" in w.ci:
        lo, hi = w.ci["reject"]
        ci = f" (95 % CI {100 * lo:.1f}-{100 * hi:.1f} %)"
    tighten = (f" Tighten {w.tighten_first} first" if w.tighten_first else "")
    if tighten and w.tighten_first_probability is not None:
        tighten += f" (probability {w.tighten_first_probability:.2f} over the calibration)"
    tighten += "." if tighten else ""
    if w.road_shares:
        lo, hi = (w.road_interval or {}).get("reject", (math.nan, math.nan))
        head = (f"{html.escape(w.window)}: {100 * w.road_shares['reject']:.1f} % of produced "
                f"vans reject on the road test ({100 * w.road_level:.0f} % interval "
                f"{100 * lo:.1f}-{100 * hi:.1f} %; by expected road time "
                f"{100 * reject:.1f} %{html.escape(ci)}).")
    else:
        head = (f"{html.escape(w.window)}: {100 * reject:.1f} % of produced vans predicted "
                f"reject{html.escape(ci)}.")
    recommended = _recommended_html(w)
    probs = ""
    if w.tighten_probability:  # the three likeliest: the section has them all
        probs = (" P(first to tighten): "
                 + ", ".join(
            f"{k} {p:.2f}" for k, p in sorted(w.tighten_probability.items(),
                                              key=lambda kv: -kv[1])[:3] if p > 0) + ".")
    shares = w.road_shares or w.shares
    text = (f'<p class="answer">{head}{html.escape(tighten)}</p>'
            f"<p>{w.n:,} vans"
            + (f", {html.escape(w.method)}" if w.method else "") + "; "
            + ("on the road test " if w.road_shares else "")
            + html.escape(", ".join(f"{k} {100 * shares.get(k, math.nan):.1f} %"
                                    for k in VERDICTS)) + "." + html.escape(probs) + "</p>"
            + recommended)
    if not w.sensitivity:
        return text + _from(items)
    plt = pyplot()
    names = sorted(w.sensitivity, key=lambda k: w.sensitivity[k])
    fig, ax = plt.subplots(figsize=(3.6, 0.4 + 0.13 * len(names)))
    bars = ax.barh(names, [w.sensitivity[k] for k in names], color="#4c78a8")
    for b, k in zip(bars, names):
        b.set_gid(f"sens-{names.index(k)}")
    ax.set_xlabel(w.sensitivity_name, fontsize=8)
    ax.tick_params(labelsize=7)
    tips = {f"sens-{i}": f"{k}: {w.sensitivity[k]:.3g}" for i, k in enumerate(names)}
    # the axis names the index; the caption only what a bar is (the card has no line to spare)
    return text + _figure(fig, "One bar per parameter of the window. " + _sources(items),
                          tooltips=tips)


def _recommended_html(w: WindowResult) -> str:
    """The search's answer: the recommended window beside the given one, and its cost as a
    multiple of the given window's (empty without a search)."""
    if w.target_good is None:
        return ""
    goal = f"{100 * w.target_good:.0f} % good" + (" on the road test" if w.on_the_road else "")
    if not w.recommended:
        return (f'<p class="answer">No window reaches {html.escape(goal)}'
                + (f": {html.escape(w.unreachable)}" if w.unreachable else "") + ".</p>")
    grid = (f" ({w.resolution_deg:g} deg grid, {sides_phrase(w.per_side, w.recommended)})"
            if w.resolution_deg else "")
    got = (f"; {100 * w.recommended_good:.1f} % good" if w.recommended_good is not None else "")
    miss = "" if w.meets_target is not False else "; the grid misses the target"
    head = (f'<p class="answer">Recommended window for {html.escape(goal)}: '
            f"{w.cost_ratio:.1f}x the given window's cost{html.escape(grid + got + miss)}.</p>")
    rows = "".join(f"<tr><td>{html.escape(label)}</td><td>&plusmn;{given:.3g}</td>"
                   f"<td><strong>&plusmn;{rec:.3g}</strong></td></tr>"
                   for label, given, rec in _tolerance_rows(w))
    return (head + "<table><thead><tr><th>tolerance</th><th>given (deg)</th>"
            f"<th>recommended (deg)</th></tr></thead><tbody>{rows}</tbody></table>")


def _tolerance_rows(w: WindowResult) -> list[tuple[str, float, float]]:
    """One row per Table 3.10 tolerance whose wheels agree ('front toe (toe_fl, toe_fr)'),
    else one per parameter: the summary stays short."""
    from driftdoe import alignment

    groups: dict[str, list[str]] = {}
    for name in w.recommended:
        v = alignment.BY_NAME.get(name)
        groups.setdefault(v.row if v else name, []).append(name)
    rows = []
    for row, names in groups.items():
        given = {round((w.given or {}).get(n, math.nan), 9) for n in names}
        rec = {round(w.recommended[n], 9) for n in names}
        if len(names) > 1 and len(given) == 1 and len(rec) == 1:
            rows.append((f"{row.replace('_', ' ')} ({', '.join(names)})",
                         (w.given or {}).get(names[0], math.nan), w.recommended[names[0]]))
        else:
            rows += [(n, (w.given or {}).get(n, math.nan), w.recommended[n]) for n in names]
    return rows


def build_summary(findings: Findings, kinds_run: Sequence[str],
                  titles: dict[str, str] | None = None,
                  rests_on: dict[str, str] | None = None) -> Section:
    """The summary section (id `summary`) from what the stages published. `titles`: the
    default section title of each stage kind, for the lines about stages not run. `rests_on`:
    the calibration's flags by parameter (driftdoe.calibration.params.flags: a value outside
    its physical range, an empirical term), said under the answers that depend on them."""
    if titles:
        SECTION_TITLES.update(titles)
    kinds = set(kinds_run)
    render = {"verdicts": lambda items: _verdict_card(items, kinds),
              "ranking": lambda items: _ranking_card(items, kinds,
                                                     findings.get("window") or ()),
              "plant-skill": _skill_card, "window": _window_card}
    answered = [p for p in PARTS if findings.get(p.key)]
    body = "".join(f'<div class="card" id="summary-{p.key}"><h3>{html.escape(p.question)}</h3>'
                   f"{render[p.key](findings.get(p.key))}</div>" for p in answered)
    not_run = "".join(_part_not_run(p) for p in PARTS if p not in answered)
    caveats = ""
    if rests_on:
        items = "".join(f"<li><code>{html.escape(n)}</code>: {html.escape(why)}</li>"
                        for n, why in rests_on.items())
        caveats = ('<details class="rests-on" id="summary-rests-on"><summary>The plant\'s '
                   f"answers rest on {len(rests_on)} fitted term{'s' if len(rests_on) > 1 else ''}"
                   " outside their physical range</summary><ol>" + items +
                   "</ol><p>Ranges and sources: fmus/README.md; the calibration file records "
                   "each flag.</p></details>")
    return Section(title="Summary", name="summary",
                   html=f'<div class="cards">{body}</div>{not_run}{caveats}')
