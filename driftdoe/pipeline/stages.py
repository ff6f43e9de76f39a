"""The pipeline's stages. Each takes its validated config and the context, calls the package's
modules, and returns a report Section. No analysis lives here; only wiring and presentation.
A stage hands its headline results to the report's summary with `ctx.publish` (the keys and
types are in driftdoe.report.summary).
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any, Callable

from driftdoe import alignment
from driftdoe.pipeline.config import (CapabilityStage, PlantVsRoadtestStage, RoadtestStage,
                                      ThesisStatisticsStage, ToleranceStudyStage,
                                      ToleranceWindowStage, ValidationStage, VehicleCheckStage)
from driftdoe.plotting import bin_tooltips, drift_histogram, pyplot
from driftdoe.render.html import details, figure_svg, table_html
from driftdoe.report import Section, thesis_figures
from driftdoe.report.summary import PlantSkill, ToleranceRanking, VerdictShares, WindowResult
from driftdoe.sim.session import PlantChoice

_TWO_LEVEL = ("full2", "fracfact", "pb")


def _describe(frame, label: str):
    import pandas as pd

    return pd.DataFrame({label: frame.columns, "mean": frame.mean().values,
                         "sd": frame.std().values, "min": frame.min().values,
                         "max": frame.max().values})


def _drift_histogram(times, *, what: str, caption: str):
    """Histogram of drift times per lane change with the thesis' verdict bands behind it."""
    from driftdoe import data

    bands = data.load_verdicts()
    ax = drift_histogram(times, bands, what=what)
    return figure_svg(ax.figure, caption, tooltips=bin_tooltips(ax, bands, what=what))


def _residual_figure(result, frame, name: str, caption: str):
    """Residuals versus fits and their normal probability plot, each point named by the row
    of `frame` it is ("vehicle 12", "run 7": `name` is the column) among the rows the fit used
    (the model leaves out rows with a missing value)."""
    from driftdoe.stats import plots

    model = result.model
    used = frame[[model.response, *model.factors]].notna().all(axis=1)
    labels = [f"{name.replace('_id', '')} {v}" for v in frame.loc[used, name]]
    fig, axes = pyplot().subplots(1, 2, figsize=(10, 3.6))
    tips = {}
    for ax, kind in zip(axes, ("fits", "normal")):
        plots.residuals(result, ax=ax, kind=kind)
        tips[f"residuals-{kind}"] = plots.residual_tooltips(result, kind, labels)
    fig.tight_layout()
    return figure_svg(fig, caption, tooltips=tips)


def _verdict_sentence(drift_times, horizon_s: float | None = None) -> str:
    """'reject 9, acceptable 27, good 29' with censored runs (NaN) counted as good when the
    horizon reaches the good band; otherwise they are reported as unknown."""
    from driftdoe import data

    bands = data.load_verdicts()
    good_from = float(bands["min_s"].iloc[-1])
    censored = drift_times.isna()
    known = drift_times[~censored].map(data.verdict).value_counts()
    counts = {str(k): int(known.get(k, 0)) for k in bands.index}
    tail = ""
    if censored.any():
        if horizon_s is not None and horizon_s >= good_from:
            counts[str(bands.index[-1])] += int(censored.sum())
            tail = (f" ({int(censored.sum())} runs did not change lane within the "
                    f"{horizon_s:g} s horizon and count as {bands.index[-1]})")
        else:
            tail = (f"; {int(censored.sum())} runs did not change lane within the "
                    f"{horizon_s:g} s horizon, too short to give them a verdict")
    return ", ".join(f"{k} {v}" for k, v in counts.items()) + tail


def _verdict_counts(drift_times) -> dict[str, int]:
    from driftdoe import data

    known = drift_times.dropna().map(data.verdict).value_counts()
    return {str(k): int(known.get(k, 0)) for k in data.load_verdicts().index}


def _tolerance_label(factor: str) -> str:
    """The Table 3.10 tolerance a design factor belongs to ('camber_rl' -> 'rear camber')."""
    from driftdoe.doe.factors import ALIGNMENT_PARAMETERS, DIFFERENCES

    if factor in DIFFERENCES:
        return DIFFERENCES[factor][0].replace("_", " ")
    if factor in ALIGNMENT_PARAMETERS:
        return ALIGNMENT_PARAMETERS[factor][0].replace("_", " ")
    return factor


def _tolerance_order(factors) -> tuple[str, ...]:
    """Factors in order of importance -> tolerances in that order (each at its first place)."""
    out: list[str] = []
    for f in factors:
        label = _tolerance_label(f)
        if label not in out:
            out.append(label)
    return tuple(out)


def _roadtest(stage: RoadtestStage, ctx: Any) -> Section:
    from driftdoe import data

    path = stage.path or data.ROADTEST_CSV
    df = data.load_roadtest(path)
    ctx.record_input(path)
    text = (f"<p>{len(df)} vehicles were driven hands off at 80 km/h until they had drifted one "
            f"lane (thesis Tables 3.1-3.9). Verdicts by the thesis' criteria (section 3.1): "
            f"{html.escape(_verdict_sentence(df['drift_time_s']))}.</p>"
            "<h3>Alignment as measured (degrees)</h3>"
            + table_html(_describe(df[list(alignment.COLUMNS)], "column"))
            + "<h3>Side-to-side differences F1-F5 (LH - RH, degrees)</h3>"
            + table_html(_describe(data.side_differences(df), "factor"))
            + details(f"The {len(df)} vehicles as measured (thesis Tables 3.1-3.9)",
                      table_html(df)))
    fig = _drift_histogram(df["drift_time_s"], what="vehicles",
                           caption=f"Drift time per lane change of the {len(df)} road-tested "
                                   "vehicles, with the thesis' verdict bands.")
    ctx.publish("verdicts", VerdictShares(f"road test, {len(df)} vans",
                                          _verdict_counts(df["drift_time_s"])))
    return Section(title=stage.title, html=text, figures=[fig])


def _thesis_statistics(stage: ThesisStatisticsStage, ctx: Any) -> Section:
    from driftdoe import data
    from driftdoe.stats.thesis import LABELS, thesis_analysis

    path = stage.path or data.ROADTEST_CSV
    result = thesis_analysis(path, selection_loo=stage.selection_loo)
    road = data.load_roadtest(path)
    ctx.record_input(path)
    frame = data.side_differences(road).assign(vehicle=road["vehicle"],
                                               drift_time_s=road["drift_time_s"])
    figure = _residual_figure(result.regression, frame, "vehicle",
                              f"Residuals of the Table 3.11 model (F1-F5 and their two-way "
                              f"interactions) fitted to the {result.n}-vehicle road test.")
    fit = result.regression.fit
    y = fit.fitted + fit.resid
    loo = y - fit.resid / (1 - fit.leverage)
    fig21, tips = thesis_figures.regression_vs_road(road["vehicle"].to_numpy(), y, fit.fitted,
                                                    loo)
    fig_3_21 = figure_svg(fig21, f"Figure 3.21 redone: the Table 3.11 regression (F1-F5 and "
                                 f"their two-way interactions) against the road test, per "
                                 f"vehicle; in sample (R-sq {result.regression.r_sq:.1%}) "
                                 f"and left out one at a time (R-sq(pred) "
                                 f"{result.regression.r_sq_pred:.1%}).", tooltips=tips)
    ctx.publish("ranking", ToleranceRanking(
        f"road test ({result.n} vans)", tuple(LABELS[f] for f in result.ranking_road()),
        "backward elimination of F1..F5, alpha 0.1: last removed = most important",
        source="road test"))
    ctx.publish("ranking", ToleranceRanking(
        "thesis, Table 3.14", tuple(LABELS[f] for f in result.ranking_published()),
        "the thesis' backward elimination (n = 24), last removed = most important",
        source="thesis"))
    return Section(title=stage.title, html=result.to_html(), figures=[fig_3_21, figure])


def _simulate(design_file: Path, *, name: str, stage: Any, ctx: Any,
              trace_step_s: float | None = None):
    """Simulate a design file (resuming any earlier partial batch); return batch and results.
    With `trace_step_s`, the results keep each run's y(t) at that step (trace_* columns)."""
    import pandas as pd

    from driftdoe.sim import SimSettings, simulate
    from driftdoe.sim.store import StaleResults, remove_results

    trace = {"trace": True, "trace_step_s": trace_step_s} if trace_step_s else {}
    settings = SimSettings(lane_width_m=stage.lane_width_m, horizon_s=stage.horizon_s,
                           stop_at_crossing=stage.stop_at_crossing, **trace)
    results_file = design_file.with_name("results.parquet")
    def run():
        return simulate(design_file, results_file, settings, executor=stage.executor,
                        workers=stage.workers, params=ctx.params)

    try:
        batch = run()
    except StaleResults:
        # the report folder is the pipeline's own: results of another plant, calibration or
        # design (an earlier run of a changed pipeline) are replaced, not resumed
        remove_results(results_file)
        batch = run()
    ctx.settings.setdefault(name, {})["simulation"] = settings.to_dict()
    ctx.artifacts += [str(design_file), str(results_file)]
    return batch, pd.read_parquet(results_file), results_file


def _failure_notes(results) -> list[str]:
    failed = results[results["status"] != "ok"]
    notes = [f"run {r.run_id} failed: {r.error}" for r in failed.head(10).itertuples()]
    if len(failed) > 10:
        notes.append(f"... and {len(failed) - 10} more failed runs (see the results file)")
    return notes


def _design_text(text: str, shown: int = 30) -> str:
    """The design's description; a long one (a large alias table) folded after its factors."""
    lines = text.splitlines()
    if len(lines) <= shown:
        return "<pre>" + html.escape(text) + "</pre>"
    return ("<pre>" + html.escape("\n".join(lines[:shown])) + "</pre>"
            + details(f"The rest of the design's description ({len(lines) - shown} more "
                      "lines: generators, defining relation, aliases)",
                      "<pre>" + html.escape("\n".join(lines[shown:])) + "</pre>"))


def _tolerance_study(stage: ToleranceStudyStage, ctx: Any) -> Section:
    from driftdoe import stats
    from driftdoe.doe.designfile import write_design
    from driftdoe.doe.request import design_from_request

    design = design_from_request(dict(stage.design), source=f"stage {stage.name}, key design")
    folder = ctx.out_dir / stage.name
    folder.mkdir(parents=True, exist_ok=True)
    design_file = write_design(design, folder / "design.parquet")
    ctx.seeds[stage.name] = design.spec.seed
    ctx.settings[stage.name] = {"design": design.summary(), "response": stage.response}
    batch, results, results_file = _simulate(design_file, name=stage.name, stage=stage, ctx=ctx)
    ok = results[results["status"] == "ok"]
    factors = [f.name for f in design.factors]
    parts = [f"<p>{html.escape(stage.intro)}</p>" if stage.intro else "",
             f"<p>{batch.ok} of {batch.runs} runs simulated ({batch.failed} failed), "
             f"{stage.horizon_s:g} s hands off at the set speed, lane width "
             f"{stage.lane_width_m:g} m. Verdicts: "
             f"{html.escape(_verdict_sentence(ok['drift_time_s'], stage.horizon_s))}.</p>",
             _design_text(design.to_text())]
    figures = []
    crossed = ok["drift_time_s"].dropna()
    if len(crossed):
        figures.append(_drift_histogram(crossed, what="runs", caption=(
            f"Drift time per lane change of the {len(crossed)} runs that changed lane.")))
    if design.spec.design in _TWO_LEVEL:
        result = stats.effects(ok, stage.response, factors, interactions=stage.interactions,
                               alpha=stage.alpha, source=str(results_file))
        fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.2))
        result.plot(ax=axes[0], kind="pareto")
        result.plot(ax=axes[1], kind="halfnormal")
        tips = {**stats.plots.pareto_tooltips(result),
                "effects-halfnormal": stats.plots.effects_tooltips(result, "halfnormal")}
        figures.append(figure_svg(fig, f"Standardized effects on {stage.response} "
                                       "(Lenth's method) and their half-normal plot.",
                                  tooltips=tips))
    else:
        result = stats.regress(ok, stage.response, factors, interactions=stage.interactions,
                               source=str(results_file))
        figures.append(_residual_figure(result, ok, "run_id", f"Residuals of the coded "
                                                              f"regression of {stage.response}."))
    ranking = stats.rank_factors(result)
    parts += [result.to_html(), "<h3>Ranking of the factors</h3>", ranking.to_html()]
    ctx.publish("ranking", ToleranceRanking(
        f"plant DOE: {stage.name}", _tolerance_order(ranking.order("effect")),
        f"{ranking.score_name} of {stage.response} over the design's windows"))
    return Section(title=stage.title, html="".join(parts), figures=figures,
                   notes=_failure_notes(results))


def _plant_vs_roadtest(stage: PlantVsRoadtestStage, ctx: Any) -> Section:
    import numpy as np
    import pandas as pd

    from driftdoe import data
    from driftdoe.calibration.run import relative_to_repo
    from driftdoe.calibration.validate import scores
    from driftdoe.metrics.road import road_runs, road_time

    path = stage.path or data.ROADTEST_CSV
    road = data.load_roadtest(path)
    ctx.record_input(path)
    # One run per vehicle, its measured alignment as the plant's parameters (the rear tables
    # read as the calibration reads them).
    folder = ctx.out_dir / stage.name
    folder.mkdir(parents=True, exist_ok=True)
    design = pd.DataFrame(alignment.vehicle_parameters(road, stage.rear_sides))
    design.insert(0, "run_id", road["vehicle"].to_numpy())
    design_file = folder / "design.parquet"
    design.to_parquet(design_file, index=False)
    batch, results, _ = _simulate(design_file, name=stage.name, stage=stage, ctx=ctx,
                                  trace_step_s=thesis_figures.TRACE_STEP_S)
    sim = results.set_index("run_id").loc[road["vehicle"].to_numpy()]
    measured = road["drift_time_s"].to_numpy(float)
    simulated = sim["drift_time_s"].to_numpy(float)
    ok = sim["status"].to_numpy() == "ok"
    # what the road test would record (driftdoe.metrics.road): a censored run by its y at the
    # horizon, every run with the road's random pull
    runs = road_runs(sim[ok].to_dict("records"), stage.lane_width_m, stage.horizon_s)
    a_noise = float(ctx.params.road.get("value", 0.0)) if ctx.params is not None else 0.0
    predicted = np.full(len(sim), np.nan)
    predicted[ok] = road_time(runs.pull, a_noise, stage.lane_width_m)
    s = scores(measured, predicted)
    vehicles = road["vehicle"].to_numpy()
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    shown = ok & np.isfinite(predicted)
    ax.scatter(measured[shown], predicted[shown], color="#4c78a8", gid="vehicles")
    hi = float(max(measured.max(), np.nanmax(predicted, initial=0.0)))
    ax.plot([0, hi], [0, hi], color="#8c8c8c", lw=1, label="predicted = measured")
    ax.set_xlabel("road test: drift time per lane change [s]")
    ax.set_ylabel("plant FMU [s]" + (", calibrated" if ctx.params is not None else
                                     ", default parameters"))
    ax.legend(frameon=False, fontsize=8)
    which = (f"the calibration {html.escape(relative_to_repo(Path(ctx.params.source)))} "
             f"(fleet-wide values fitted on "
             f"these same vehicles, so this is in sample; the validation section has the "
             f"out-of-sample figures{_roadtest_fixed(ctx.params)})" if ctx.params is not None else
             "its default (uncalibrated) vehicle, tyre and steering parameters, no crown")
    text = (f"<p>Each of the {len(road)} road-tested vehicles' measured alignment (rear tables "
            f"read {stage.rear_sides}) simulated on the plant with {which}, "
            f"{stage.horizon_s:g} s hands off at 80 km/h. {batch.ok} runs ok, {batch.failed} "
            f"failed; {int((~np.isfinite(simulated)).sum())} did not change lane within the "
            f"horizon (their time extrapolated from y at the horizon as a constant pull"
            + (f", and every time combined with the road's random pull of {a_noise:.3g} m/s2"
               if a_noise else "")
            + f"). R-sq = {s['r2']:.3f} (1 - SSE/SST), trend-line R-sq {s['r2_trend']:.3f} "
            f"(the thesis reports 0.45 for its ADAMS model, Figure 3.20), RMSE "
            f"{s['rmse_s']:.2f} s.</p>")
    table = pd.DataFrame({"vehicle": vehicles, "road test (s)": measured,
                          "plant (s)": simulated, "plant with road pull (s)": predicted,
                          "direction": sim["drift_direction"].to_numpy(object),
                          "road verdict": [data.verdict(t) for t in measured],
                          "plant verdict": [data.verdict(t) if np.isfinite(t) else "*"
                                            for t in predicted]})
    text += details(f"Per vehicle: road test, plant and verdicts ({len(table)} vehicles)",
                    table_html(table))
    tips = [f"vehicle {v}: road {m:g} s, plant {x:.2f} s"
            for v, m, x in zip(vehicles[shown], measured[shown], predicted[shown])]
    figures = [
        thesis_figures.lateral_displacement(sim, vehicles, measured, stage.lane_width_m,
                                            calibrated=ctx.params is not None),
        figure_svg(fig, "Plant against measured drift time per lane change, one point per "
                        "vehicle (after Figure 3.20, in sample).",
                   tooltips={"vehicles": tips})]
    return Section(title=stage.title, html=text, notes=_failure_notes(results), figures=figures)


def _validation(stage: ValidationStage, ctx: Any) -> Section:
    import pandas as pd

    from driftdoe import data
    from driftdoe.calibration import validate_roadtest
    from driftdoe.calibration.plots import (per_vehicle, per_vehicle_tooltips,
                                            predicted_vs_measured,
                                            predicted_vs_measured_tooltips)

    path = stage.path or data.ROADTEST_CSV
    ctx.record_input(path)
    v = validate_roadtest(path, cv=stage.cv, rear_sides=stage.rear_sides, base=ctx.params,
                          seed=stage.seed, plant=PlantChoice(workers=stage.workers))
    folder = ctx.out_dir / stage.name
    folder.mkdir(parents=True, exist_ok=True)
    table = folder / "predictions.csv"
    v.per_vehicle().to_csv(table, index=False)
    ctx.artifacts.append(str(table))
    ctx.settings[stage.name] = {"cv": stage.cv, "seed": stage.seed,
                                "rear_sides": stage.rear_sides}
    s = v.score
    ctx.publish("plant-skill", PlantSkill(
        r2=s["r2"], r2_trend=s["r2_trend"], rmse_s=s["rmse_s"], coverage_90=s["coverage_90"],
        n=len(v.measured), cv=_cv_phrase(stage.cv, len(v.measured)),
        vehicles=tuple(int(x) for x in v.vehicles), measured=tuple(v.measured),
        predicted=tuple(v.predicted)))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(11, 3.8))
    per_vehicle(v, ax=ax)
    tips_19 = per_vehicle_tooltips(v)
    fig2, ax2 = plt.subplots(figsize=(5.2, 4.4))
    predicted_vs_measured(v, ax=ax2)
    tips_20 = predicted_vs_measured_tooltips(v)
    lead = (f"<p>Out of sample, the calibrated plant predicts the road-test drift times with "
            f"R-sq {s['r2']:.2f} (1 - SSE/SST on held-out seconds; trend-line R-sq "
            f"{s['r2_trend']:.2f}, the measure of the thesis' Figure 3.20, where its ADAMS model "
            f"reached 0.45 in sample), RMSE {s['rmse_s']:.2f} s, and {s['coverage_90']:.0%} "
            f"of the vans inside their 90 % prediction interval. Every fold calibrates on its "
            f"own training vans only.</p>")
    other = ""
    if stage.compare_rear_sides:
        alt = "as-printed" if stage.rear_sides == "mirrored" else "mirrored"
        w = validate_roadtest(path, cv=stage.cv, rear_sides=alt, base=ctx.params,
                              seed=stage.seed, plant=PlantChoice(workers=stage.workers),
                              probabilistic=False).score
        rows = [(stage.rear_sides, s), (alt, w)]
        other = ("<h4>The rear tables' LH/RH, read both ways (same folds)</h4>"
                 "<p>The thesis states no side convention. Read as printed, rear toe and rear "
                 "camber pull against the textbook rules relative to the front; read mirrored "
                 "(the rear LH column as the right wheel), every difference pulls the textbook "
                 "way. The data favour the reading with the higher held-out R-sq.</p>"
                 + table_html(pd.DataFrame(
                     [{"rear tables read": name, "R-sq": x["r2"], "trend R-sq": x["r2_trend"],
                       "RMSE (s)": x["rmse_s"], "90 % coverage": x["coverage_90"]}
                      for name, x in rows])))
    return Section(title=stage.title, html=lead + v.to_html() + other, figures=[
        figure_svg(fig, "Drift time per vehicle: road test and held-out prediction with its "
                        "90 % interval (after the thesis' Figure 3.19).", tooltips=tips_19),
        figure_svg(fig2, "Held-out prediction against road test (after Figure 3.20).",
                   tooltips=tips_20), *_probability_figures(v)])


def _probability_figures(v) -> list:
    """The PIT histogram and reliability diagram of the held-out predictive distributions."""
    from driftdoe.calibration.plots import (pit_histogram, pit_tooltips, reliability_diagram,
                                            reliability_tooltips)

    if not v.pooled:
        return []
    plt = pyplot()
    fig3, ax3 = plt.subplots(figsize=(5.2, 3.6))
    pit_histogram(v, ax=ax3)
    fig4, ax4 = plt.subplots(figsize=(5.2, 4.4))
    reliability_diagram(v, ax=ax4)
    return [figure_svg(fig3, "PIT histogram of the held-out road-test times (flat if the "
                             "predictive distributions are calibrated).",
                       tooltips=pit_tooltips(v)),
            figure_svg(fig4, "Reliability of the held-out verdict probabilities (on the "
                             "diagonal if reliable; point size = vans in the bin).",
                       tooltips=reliability_tooltips(v))]


def _cv_phrase(cv: str, n: int) -> str:
    if cv == "loo":
        return "leave-one-out"
    k = int(cv.split(":")[1])
    return "leave-one-out" if k >= n else f"{k}-fold cross-validation"


def _vehicle_check(stage: VehicleCheckStage, ctx: Any) -> Section:
    from driftdoe import data
    from driftdoe.calibration import CALIBRATION_TOML, load_params
    from driftdoe.quality import check_vehicles, read_alignments

    path = stage.path or data.ROADTEST_CSV
    ctx.record_input(path)
    params = ctx.params or load_params(CALIBRATION_TOML)
    if ctx.params is None:
        ctx.record_input(CALIBRATION_TOML)
    result = check_vehicles(read_alignments(path), params,
                            plant=PlantChoice(workers=stage.workers), source=path,
                            rear_sides=stage.rear_sides)
    folder = ctx.out_dir / stage.name
    folder.mkdir(parents=True, exist_ok=True)
    out_csv = folder / "check.csv"
    result.to_df().to_csv(out_csv, index=False)
    ctx.artifacts.append(str(out_csv))
    road_tested = path == data.ROADTEST_CSV
    ctx.publish("verdicts", _check_shares(result, road_tested))
    measured = (_verdict_counts(data.load_roadtest()["drift_time_s"])
                if road_tested and result.expected else None)
    ax = result.plot()
    tips = bin_tooltips(ax, data.load_verdicts(), what="vans")
    return Section(title=stage.title, html=result.to_html(list_file=out_csv.name,
                                                          measured=measured), figures=[
        figure_svg(ax.figure, "Predicted drift time per lane change of the checked vans (the "
                              "predictive median), with the verdict bands.", tooltips=tips)])


def _check_shares(result: Any, road_tested: bool) -> VerdictShares:
    """The summary's bar of a check: the expected shares (mean of the vans' probabilities,
    with the interval over replicated road tests) or, without a posterior, the verdict counts."""
    vans = f"the same {len(result)} vans" if road_tested else f"{len(result)} checked vans"
    if not result.expected:
        return VerdictShares(f"calibrated plant, {vans}", dict(result.counts()))
    span = result.expected_interval or {}
    ranges = ", ".join(f"{k} {100 * span[k][0]:.0f}-{100 * span[k][1]:.0f}"
                       for k in ("reject", "acceptable", "good") if k in span)
    pct = round(100 * result.level)
    return VerdictShares(f"calibrated plant, mean P(verdict) of {vans}"
                         + (f" ({pct} % of replicated road tests: {ranges} %)" if ranges else ""),
                         dict(result.expected), predicted=True)


def _capability(stage: CapabilityStage, ctx: Any) -> Section:
    import math

    from driftdoe import data
    from driftdoe.calibration.run import relative_to_repo
    from driftdoe.quality import read_alignments, sixpack
    from driftdoe.quality.capability import fleet_capability
    from driftdoe.quality.windowspec import load_window, table_3_10

    path = stage.path or data.ROADTEST_CSV
    ctx.record_input(path)
    window = load_window(stage.window) if stage.window else table_3_10()
    ctx.record_input(Path(window.path))
    jobs = alignment.vehicle_parameters(read_alignments(path), stage.rear_sides)
    result = fleet_capability(jobs, window, subgroup_size=stage.subgroup_size,
                              rear_sides=stage.rear_sides)
    chars = result.characteristics
    worst = min(chars, key=lambda n: (chars[n].stats["ppk"]
                                      if math.isfinite(chars[n].stats["ppk"]) else math.inf))
    capable = [n for n, c in chars.items() if c.stats["ppk"] >= 1.33]
    stable = [n for n, c in chars.items() if c.stable]
    normal = [n for n, c in chars.items() if c.normal]
    lead = (f"{result.n} vans of {relative_to_repo(Path(path))} in production order. "
            f"{len(stable)} of {len(chars)} characteristics are stable, {len(normal)} normal; "
            f"{len(capable)} reach Ppk 1.33; the least capable is {result.label(worst)}: Ppk "
            f"{chars[worst].stats['ppk']:.2f}, {100 * chars[worst].stats['share_out']:.1f} % "
            f"outside. The {result.reading()}.")
    figures = [figure_svg(result.sixpack(n), _sixpack_caption(result, n),
                          tooltips=sixpack.tooltips(chars[n]))
               for n in chars]
    return Section(title=stage.title, html=f"<p>{html.escape(lead)}</p>" + result.to_html(),
                   figures=figures, notes=list(result.notes))


def _sixpack_caption(result: Any, name: str) -> str:
    fitted = result.characteristics[name].fitted
    density = f" and the fitted {fitted.name} density (dotted)" if fitted else ""
    return (f"Capability sixpack of {result.label(name)}: {result.chart} chart with the failing "
            "tests (red, test number), last 25 vans, histogram with the limits (red), the nominal "
            f"(green) and the within (dashed) and overall (solid) normal curves{density}, normal "
            "probability plot with the Anderson-Darling test, capability plot.")


def _roadtest_fixed(params) -> str:
    """What the calibration sets on every road-test run besides its estimates (its driver), as
    a clause of the report's sentence; empty for a calibration that records none."""
    src = params.provenance.get("roadtest_fixed")
    return f"; set on every run: {html.escape(str(src))}" if src else ""


def _road_summary(r) -> dict:
    """The WindowResult fields of the road test's shares and the ranking's probabilities."""
    if r.road is None:
        return {}
    road, tf = r.road, r.road.get("tighten_first")
    out = {"road_shares": dict(road["road_share"]),
           "road_interval": {k: tuple(v) for k, v in road["road_share_interval"].items()},
           "road_level": float(road["road_share_level"])}
    if tf:
        if tf.get("ST_median"):  # the figure beside the answer: the same posterior's indices
            out.update(sensitivity=dict(tf["ST_median"]), sensitivity_name=(
                "total Sobol index of the lateral pull (posterior median)"))
        out.update(tighten_probability=dict(tf["probability"]),
                   tighten_first=f"{tf['answer']}" + ("" if tf["tie"] else
                                                      f" ({_tolerance_label(tf['answer'])})"),
                   tighten_first_probability=float(tf["answer_probability"]))
    return out


def _search_summary(opt) -> dict:
    """The WindowResult fields of the search: the recommended window and its cost ratio."""
    if opt is None:
        return {}
    out = {"target_good": float(opt.target_good), "on_the_road": opt.objective == "road"}
    if not opt.feasible or not opt.recommended:
        return {**out, "unreachable": opt.reason or "out of reach within the search's bounds"}
    good = opt.road_share if opt.road_share is not None else opt.share
    return {**out, "recommended": {n: float(x["tolerance"]) for n, x in opt.recommended.items()},
            "given": {n: float(x["given_tolerance"]) for n, x in opt.recommended.items()},
            "cost_ratio": float(opt.cost_ratio), "meets_target": opt.meets_target,
            "recommended_good": float(good["good"]) if good else None,
            "resolution_deg": opt.resolution_deg, "per_side": bool(opt.per_side)}


def _tolerance_window(stage: ToleranceWindowStage, ctx: Any) -> Section:
    from driftdoe.calibration import CALIBRATION_TOML, load_params
    from driftdoe.data import load_verdicts
    from driftdoe.jsonio import to_json
    from driftdoe.quality.check import Calibrated
    from driftdoe.quality.window import (Study, load_cost, physical_calibration, score_window,
                                         stored_posterior)
    from driftdoe.quality.window_result import CAPTIONS
    from driftdoe.quality.windowspec import load_window, table_3_10

    window = load_window(stage.window) if stage.window else table_3_10()
    ctx.record_input(Path(window.path))
    params = ctx.params or load_params(CALIBRATION_TOML)
    if ctx.params is None:
        ctx.record_input(CALIBRATION_TOML)
    opt = None
    if stage.target_good is not None:
        opt = load_cost(stage.cost, window)
        opt.update(target_good=stage.target_good, resolution=stage.resolution,
                   per_side=stage.per_side)
        if stage.cost:
            ctx.record_input(stage.cost)
    study = Study(cal=Calibrated.from_params(params), bands=load_verdicts(), seed=stage.seed,
                  n=stage.n, direct=stage.direct, sobol_n=stage.sobol_n, workers=stage.workers,
                  executor=stage.executor, posterior=stored_posterior(params),
                  physical_cal=physical_calibration(params),
                  calibration=str(params.source or ""))
    r = score_window(window, study, optimize=opt)
    ctx.seeds[stage.name] = stage.seed
    folder = ctx.out_dir / stage.name
    folder.mkdir(parents=True, exist_ok=True)
    out_json = folder / "window.json"
    out_json.write_text(to_json(r) + "\n", encoding="utf-8")
    ctx.artifacts.append(str(out_json))
    tighten = r.sobol.get("tighten_first")
    # the estimate's answer and indices, replaced by the posterior's where the road model ran
    fields = {"tighten_first": f"{_tolerance_label(tighten)} ({tighten})" if tighten else None,
              "sensitivity": dict(r.sobol["ST"]) or None,
              "sensitivity_name": "total Sobol index of the lateral pull",
              **_road_summary(r), **_search_summary(r.optimize)}
    ctx.publish("window", WindowResult(
        window=r.label, shares=dict(r.share), ci={k: tuple(v) for k, v in r.ci.items()},
        n=int(r.n), method=str(r.method), **fields))
    ctx.publish("verdicts", VerdictShares(f"production in {r.label} (predicted)", dict(r.share),
                                          predicted=True))
    kinds = r.figure_kinds()
    figures = []
    for k in kinds:
        if k not in ("tradeoff", "tolerances"):
            ax = r.plot(kind=k)
            figures.append(figure_svg(ax.figure, CAPTIONS[k], tooltips=r.tooltips(k, ax)))
    if "tradeoff" in kinds:
        figures.append(_tradeoff_figure(r, "tolerances" in kinds))
    return Section(title=stage.title, html=r.to_html(), figures=figures)


def _tradeoff_figure(r: Any, with_tolerances: bool):
    """The search's trade-off curve with, beside it, the given against the recommended
    tolerances (when the target was reached)."""
    from driftdoe.quality.window_result import CAPTIONS

    if not with_tolerances:
        return figure_svg(r.plot(kind="tradeoff").figure, CAPTIONS["tradeoff"],
                          tooltips=r.tooltips("tradeoff"))
    n = len(r.optimize.recommended)
    fig, (ax, bx) = pyplot().subplots(1, 2, figsize=(12, max(3.8, 0.32 * n + 1.3)),
                                      gridspec_kw={"width_ratios": [1.25, 1]})
    r.plot(ax=ax, kind="tradeoff")
    r.plot(ax=bx, kind="tolerances")
    fig.tight_layout(w_pad=2.0)
    return figure_svg(fig, CAPTIONS["tradeoff"] + " Beside it: " + CAPTIONS["tolerances"][0]
                      .lower() + CAPTIONS["tolerances"][1:],
                      tooltips={**r.tooltips("tradeoff"), **r.tooltips("tolerances")})


_STAGES: dict[str, Callable[[Any, Any], Section]] = {
    "roadtest": _roadtest,
    "thesis-statistics": _thesis_statistics,
    "tolerance-study": _tolerance_study,
    "plant-vs-roadtest": _plant_vs_roadtest,
    "validation": _validation,
    "vehicle-check": _vehicle_check,
    "capability": _capability,
    "tolerance-window": _tolerance_window,
}


def run_stage(stage: Any, ctx: Any) -> Section:
    return _STAGES[stage.kind](stage, ctx)
