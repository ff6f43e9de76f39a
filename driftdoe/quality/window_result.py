"""The results of `driftdoe window`, as result objects with the renderings of the statistics
results (driftdoe.stats): `to_dict()` (the CLI's JSON, the pipeline's window.json), `to_text()`,
`to_html()` (the report's section), `to_df()` and `plot(ax=None, ...)` returning the axes.

`WindowStudy` is the study of the given window (verdict shares with their intervals, the Sobol
indices, the surrogate's validation, and the shipped vans' drift times for the figures);
`OptimizeResult` the cheapest window for a target, when one was asked for.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from driftdoe.alignment import sides_phrase
from driftdoe.plotting import (VERDICT_COLOURS, axes, bin_tooltips, name_bins, pyplot,
                               verdict_bins)
from driftdoe.quality.window_road import describe_road_surrogate

CLASSES = ("good", "acceptable", "reject")
CI_LEVEL = 0.95
_T_SHOWN_S = 40.0  # the drift-time histogram's right end: longer times are drawn at it

CAPTIONS = {
    "distribution": "Predicted drift time per lane change of the produced vans, with the "
                    "verdict bands.",
    "sobol": "Sobol first-order and total indices of the lateral pull at the calibration's "
             "estimate, with their 95 % bootstrap intervals (over its posterior: the table).",
    "tradeoff": "Cost against share of good vans along the cheapest direction; the given and "
                "the recommended window.",
    "tolerances": "The given against the recommended tolerance of every parameter (the ratio "
                  "beside each pair).",
}


def describe_surrogate(s: dict) -> str:
    """One sentence on the surrogate and its validation against direct plant runs."""
    return (f"Surrogate: a {s['terms']}-term quadratic of the pull from {s['design_runs']} plant "
            f"runs; on {s['check_runs']} of the study's vans run directly on the plant: pull "
            f"RMSE {s['pull_rmse']:.2e} m/s^2 (R-sq {s['pull_r2']:.4f}), drift-time RMSE "
            f"{s['drift_time_rmse_s']:.3f} s (vans under {s['drift_time_rmse_below_s']:g} s), "
            f"the plant's verdict for {100 * s['verdict_agreement']:.1f} %.")


def tighten_phrase(tf: dict) -> str:
    """The ranking's answer with its probability: "rear camber, both wheels (P 0.75)"."""
    return f"{tf['answer']} (P {tf['answer_probability']:.2f} over the posterior)"


def _table_html(frame: pd.DataFrame, decimals: dict[str, int] | None = None) -> str:
    """An HTML table as the report prints them; `decimals` fixes a column's decimals."""
    from driftdoe.render.html import table_html

    formats = {c: (lambda v, d=d: f"{v:.{d}f}") for c, d in (decimals or {}).items()}
    return table_html(frame, formats=formats)


# --------------------------------------------------------------------------- the search

@dataclass
class OptimizeResult:
    """The cheapest scaling of the tolerances that meets a share of good vans (optimize.py).

    `scales` are t_i / T_i against the given window; `curve` the cost-share trade-off along
    the cheapest direction; `given` the given window's cost and its share on the same common
    random numbers. `share`/`ci` are a fresh Monte Carlo of the recommended window;
    `surrogate` the validation of the surrogate the search ran on."""

    target_good: float
    feasible: bool
    scales: dict[str, float]
    curve: list[dict]
    given: dict[str, float]
    weights: dict[str, float]
    min_scale: float
    max_scale: float
    cost: float | None = None
    cost_given: float | None = None
    good_crn: float | None = None
    cost_direction: float | None = None
    common_scale: dict | None = None
    recommended: dict[str, dict] | None = None
    crn_vans: int | None = None
    method: str = ""
    best_good: float | None = None     # infeasible: the best share the bounds allow
    reason: str = ""                   # infeasible: why
    share: dict[str, float] | None = None
    ci: dict[str, list[float]] | None = None
    surrogate: dict | None = None
    resolution_deg: float | None = None  # the recommended tolerances are whole steps of it
    per_side: bool = False             # left and right wheels set apart (else equal)
    cost_ratio: float | None = None    # cost / cost_given
    meets_target: bool | None = None   # the rounded window on the common random numbers
    exact: dict | None = None          # the unrounded optimum: scales, cost, good_crn, recommended
    objective: str = "expected time"   # "road": the road test's good share is the target
    reachable_good: float | None = None  # road: the good share of a zero-tolerance window
    unreachable: bool = False          # the road's scatter alone puts the target out of reach
    road_share: dict[str, float] | None = None  # the recommended window on the road test
    road_share_interval: dict[str, list[float]] | None = None

    def to_dict(self) -> dict:
        if not self.feasible:
            out = {"target_good": self.target_good, "feasible": False,
                   "best_good": self.best_good, "scales": self.scales, "curve": self.curve,
                   "given": self.given, "weights": self.weights, "min_scale": self.min_scale,
                   "max_scale": self.max_scale, "reason": self.reason}
        else:
            out = {"target_good": self.target_good, "feasible": True, "scales": self.scales,
                   "cost": self.cost, "cost_given": self.cost_given, "good_crn": self.good_crn,
                   "cost_direction": self.cost_direction, "common_scale": self.common_scale,
                   "given": self.given, "recommended": self.recommended, "curve": self.curve,
                   "weights": self.weights, "min_scale": self.min_scale,
                   "max_scale": self.max_scale, "crn_vans": self.crn_vans,
                   "method": self.method, "resolution_deg": self.resolution_deg,
                   "per_side": self.per_side, "cost_ratio": self.cost_ratio,
                   "meets_target": self.meets_target, "exact": self.exact}
        out.update(share=self.share, ci=self.ci, surrogate=self.surrogate,
                   objective=self.objective, reachable_good=self.reachable_good,
                   unreachable=self.unreachable, road_share=self.road_share,
                   road_share_interval=self.road_share_interval)
        return out

    def to_df(self) -> pd.DataFrame:
        """The recommended window beside the given one, one row per parameter (empty when the
        target is out of reach)."""
        cols = ["given_tolerance", "tolerance", "low", "high", "scale"]
        rows = {n: {c: x[c] for c in cols} for n, x in (self.recommended or {}).items()}
        return pd.DataFrame.from_dict(rows, orient="index", columns=cols).rename_axis(
            "parameter")

    def curve_df(self) -> pd.DataFrame:
        """The trade-off curve: alpha, cost, share good, and each parameter's scale."""
        return pd.DataFrame([{"alpha": c["alpha"], "cost": c["cost"], "good": c["good"],
                              **{f"scale_{n}": v for n, v in c["scales"].items()}}
                             for c in self.curve])

    def _decimals(self) -> int:
        return max(0, -math.floor(math.log10(self.resolution_deg) + 1e-9)) if \
            self.resolution_deg else 3

    def _grid_phrase(self) -> str:
        return (f"on a {self.resolution_deg:g} deg grid, "
                f"{sides_phrase(self.per_side, self.recommended or {})}")

    def _good_phrase(self) -> str:
        if self.road_share is not None:
            lo, hi = self.road_share_interval["good"]
            return (f"{100 * self.road_share['good']:.2f} % good on the road test (interval "
                    f"{100 * lo:.2f} - {100 * hi:.2f} %; by expected time "
                    f"{100 * self.share['good']:.2f} %)")
        return (f"{100 * self.share['good']:.2f} % good (95 % CI "
                f"{100 * self.ci['good'][0]:.2f} - {100 * self.ci['good'][1]:.2f} %)")

    def _headline(self) -> str:
        miss = "" if self.meets_target else " (the grid misses the target: no whole step is " \
                                            "narrow enough)"
        return (f"Cheapest window for {100 * self.target_good:.1f} % good"
                + (" on the road test" if self.objective == "road" else "")
                + f" ({self._grid_phrase()}): cost {self.cost:.2f}, {self.cost_ratio:.1f}x the "
                f"given window ({self.cost_given:.2f}); {self._good_phrase()}{miss}")

    def to_text(self) -> str:
        if not self.feasible:
            return f"Target {self.target_good:.3f} good is out of reach: {self.reason}\n"
        d = self._decimals()
        lines = [self._headline(),
                 f"  {'parameter':<10} {'given +-':>9} {'recommended +-':>15} {'window':>20}"]
        for n, x in self.recommended.items():
            lines.append(f"  {n:<10} {x['given_tolerance']:9.3f} {x['tolerance']:15.{d}f} "
                         f"   [{x['low']:.{d + 1}f}, {x['high']:.{d + 1}f}]")
        lines.append(f"Unrounded optimum: cost {self.exact['cost']:.2f} "
                     f"({self.exact['cost'] / self.cost_given:.2f}x); narrowing every "
                     f"tolerance alike: {self.common_scale['cost'] / self.cost_given:.1f}x")
        return "\n".join(lines) + "\n"

    def to_html(self) -> str:
        if not self.feasible:
            return (f"<p>A share of {100 * self.target_good:.1f} % good vans is out of reach: "
                    f"{html.escape(self.reason)}.</p>")
        lead = (f"<p>Cheapest window for {100 * self.target_good:.1f} % good vans "
                f"({html.escape(self._grid_phrase())}): cost {self.cost:.1f}, "
                f"<strong>{self.cost_ratio:.1f}x</strong> the given window's "
                f"{self.cost_given:.1f} (narrowing every tolerance alike: "
                f"{self.common_scale['cost'] / self.cost_given:.1f}x; the unrounded optimum "
                f"{self.exact['cost'] / self.cost_given:.2f}x); a fresh Monte Carlo of it gives "
                f"{html.escape(self._good_phrase())}"
                + ("" if self.meets_target else "; on this grid it misses the target") + ".</p>")
        d = self._decimals()
        rec = pd.DataFrame([{"parameter": n, "given +-": x["given_tolerance"],
                             "recommended +-": x["tolerance"], "low": x["low"],
                             "high": x["high"]} for n, x in self.recommended.items()])
        return lead + _table_html(rec, decimals={"given +-": 3, "recommended +-": d,
                                                 "low": d + 1, "high": d + 1})

    def plot(self, ax=None):
        """Cost against share of good vans along the cheapest direction, with the given and
        the recommended window and the target; returns the axes. The artists carry gids
        ('tradeoff-*') for `tooltips`."""
        new = ax is None
        ax = axes(ax, (6, 3.6))
        ax.plot([c["cost"] for c in self.curve], [c["good"] for c in self.curve], "-o", ms=3,
                color="#4c78a8", label="cheapest direction", gid="tradeoff-curve")
        ax.plot([self.given["cost"]], [self.given["good"]], "s", color="#e45756",
                label="given window", gid="tradeoff-given")
        if self.feasible:
            ax.plot([self.exact["cost"]], [self.exact["good_crn"]], "o", mfc="none",
                    color="#188038", label="unrounded optimum", gid="tradeoff-exact")
            ax.plot([self.cost], [self.good_crn], "o", color="#188038",
                    label=f"recommended ({self.resolution_deg:g} deg grid)",
                    gid="tradeoff-recommended")
        ax.axhline(self.target_good, color="#8c8c8c", lw=0.8, ls="--", label="target",
                   gid="tradeoff-target")
        ax.set_xscale("log")
        ax.set_xlabel("cost (reciprocal tolerance, given window = sum of weights)")
        ax.set_ylabel("share of good vans")
        ax.legend(frameon=False, fontsize=8)
        if new:
            ax.figure.tight_layout()
        return ax

    def tooltips(self) -> dict[str, str | list[str]]:
        """Hover texts of `plot`'s points and lines (for driftdoe.render.html.figure_svg)."""
        given = self.cost_given if self.feasible else self.given["cost"]
        tips: dict[str, str | list[str]] = {
            "tradeoff-curve": [f"alpha {c['alpha']:.3g}: cost {c['cost']:.2f} "
                               f"({c['cost'] / given:.2f}x), {100 * c['good']:.1f} % good"
                               for c in self.curve],
            "tradeoff-given": [f"given window: cost {self.given['cost']:.2f}, "
                               f"{100 * self.given['good']:.1f} % good"],
            "tradeoff-target": f"target: {100 * self.target_good:.1f} % good"}
        if self.feasible:
            tips["tradeoff-exact"] = [f"unrounded optimum: cost {self.exact['cost']:.2f} "
                                      f"({self.exact['cost'] / given:.2f}x), "
                                      f"{100 * self.exact['good_crn']:.1f} % good"]
            tips["tradeoff-recommended"] = [f"recommended: cost {self.cost:.2f} "
                                            f"({self.cost_ratio:.1f}x), "
                                            f"{100 * self.good_crn:.1f} % good"]
        return tips

    def plot_tolerances(self, ax=None):
        """The given against the recommended tolerance (+- deg) of every parameter, as pairs
        of bars; returns the axes. Each bar's gid is 'tolerance-given-<name>' or
        'tolerance-recommended-<name>' (`tolerance_tooltips`)."""
        if not self.feasible:
            raise ValueError("no recommended window: the target is out of reach")
        names = list(self.recommended)[::-1]  # the first parameter at the top
        new = ax is None
        ax = axes(ax, (5, 0.32 * len(names) + 1.3))
        y = np.arange(len(names))
        for offset, key, colour, label in ((0.2, "given_tolerance", "#bab0ac", "given"),
                                           (-0.2, "tolerance", "#188038", "recommended")):
            bars = ax.barh(y + offset, [self.recommended[n][key] for n in names], 0.4,
                           color=colour, label=label)
            for bar, n in zip(bars, names):
                bar.set_gid(f"tolerance-{label}-{n}")
        for yy, n in zip(y, names):
            x = self.recommended[n]
            ax.annotate(_ratio(x),
                        (max(x["tolerance"], x["given_tolerance"]), yy), xytext=(3, -3),
                        textcoords="offset points", fontsize=7, va="center")
        ax.set_yticks(y, names, fontsize=8)
        ax.set_xlabel(f"tolerance +- [deg] (recommended on a {self.resolution_deg:g} deg grid)"
                      if self.resolution_deg else "tolerance +- [deg]", fontsize=8)
        ax.set_xlim(0, 1.25 * max(max(x["tolerance"], x["given_tolerance"])
                                  for x in self.recommended.values()))
        ax.set_title("Given and recommended tolerances", fontsize=9)
        ax.legend(frameon=False, fontsize=8, loc="lower right")
        if new:
            ax.figure.tight_layout()
        return ax

    def tolerance_tooltips(self) -> dict[str, str]:
        """Hover texts of `plot_tolerances`' bars."""
        d = self._decimals()
        tips = {}
        for n, x in self.recommended.items():
            tips[f"tolerance-given-{n}"] = f"{n}: given +-{x['given_tolerance']:.3f} deg"
            tips[f"tolerance-recommended-{n}"] = (
                f"{n}: recommended +-{x['tolerance']:.{d}f} deg, window "
                f"[{x['low']:.{d + 1}f}, {x['high']:.{d + 1}f}] "
                f"({_ratio(x)} the given)")
        return tips


def _ratio(x: dict) -> str:
    """A recommended tolerance as a ratio of the given one ('0.50x')."""
    g = x["given_tolerance"]
    return f"{x['tolerance'] / g:.2f}x" if g > 0 else "*"


# --------------------------------------------------------------------------- the study

@dataclass
class WindowStudy:
    """The study of one window on the calibrated plant (window.py's module docstring)."""

    window: Any                        # the windowspec.Window scored
    n: int
    seed: int
    method: str                        # "surrogate" or "direct plant runs"
    plant: str                         # where the plant ran
    plant_runs: int                    # every plant run of the command (search included)
    share: dict[str, float]            # verdict -> share of shipped vans
    ci: dict[str, list[float]]         # 95 % Wilson interval
    rerun_interval: dict[str, list[float]]
    reset_share: float
    drift_left_share: float
    sobol: dict
    surrogate: dict | None
    verdicts: dict[str, float]         # verdict -> its band's lower end, s
    drift_times_s: np.ndarray = field(repr=False, default_factory=lambda: np.empty(0))
    optimize: OptimizeResult | None = None
    ci_level: float = CI_LEVEL
    road: dict | None = None           # the road test's shares and the ranking (window_road.py)
    # the ranking with the empirical rear axle coupling at its physical value (issue 17)
    physical_ranking: dict | None = None
    notes: list[str] = field(default_factory=list)  # for the reader (the CLI's stderr too)
    fitted_terms: dict = field(default_factory=dict)  # the calibration's flags by parameter
    calibration: str = ""                             # the PARAMS.toml the plant ran with

    def fitted_sentence(self) -> str:
        """The fitted terms every share and ranking here rests on, one line ('' when none)."""
        from driftdoe.calibration.params import fitted_terms_sentence
        from driftdoe.calibration.run import relative_to_repo

        src = relative_to_repo(Path(self.calibration)) if self.calibration else ""
        return fitted_terms_sentence(self.fitted_terms, src)

    @property
    def label(self) -> str:
        """The window as a reader knows it: its title, or its file."""
        from driftdoe.calibration.run import relative_to_repo

        return self.window.title or relative_to_repo(Path(self.window.path))

    @property
    def drift_time_summary(self) -> dict[str, float]:
        t = self.drift_times_s
        return {"median": float(np.median(t)), "p05": float(np.percentile(t, 5)),
                "p95": float(np.percentile(t, 95))}

    def to_dict(self) -> dict:
        out = {"window": self.window.to_dict(), "n": self.n, "seed": self.seed,
               "method": self.method, "plant": self.plant, "plant_runs": self.plant_runs,
               "share": self.share, "ci": self.ci, "ci_level": self.ci_level,
               "rerun_interval": self.rerun_interval, "reset_share": self.reset_share,
               "drift_time_s": self.drift_time_summary,
               "drift_left_share": self.drift_left_share, "sobol": self.sobol,
               "surrogate": self.surrogate, "verdicts": self.verdicts,
               "notes": list(self.notes), "fitted_terms": dict(self.fitted_terms)}
        if self.road is not None:
            r = self.road
            out.update(road_share=r["road_share"], road_share_interval=r["road_share_interval"],
                       road_share_level=r["road_share_level"],
                       tighten_first=r["tighten_first"],
                       road={k: r[k] for k in ("road_share_mc_se", "road_share_parameter_sd",
                                               "posterior_draws", "noise_model",
                                               "parameter_uncertainty", "surrogate")})
        if self.physical_ranking is not None:
            out["ranking_physical_coupling"] = self.physical_ranking
        if self.optimize is not None:
            out["optimize"] = self.optimize.to_dict()
        return out

    def physical_sentence(self) -> str:
        """The ranking with the coupling at its physical value, beside the calibrated one: how
        much of the rear camber's weight the empirical coupling carries, and whether the answer
        to "which first" survives without it."""
        p = self.physical_ranking
        order = sorted(p["ST"], key=p["ST"].get, reverse=True)[:3]
        rear = [n for n in p["ST"] if n.startswith("camber_r")]
        fitted = sum(self.sobol["ST"].get(n, 0.0) for n in rear) if self.sobol else math.nan
        without = sum(p["ST"][n] for n in rear)
        answer = self._calibrated_first()
        same = ("the same answer as the calibrated plant's" if p["tighten_first"] in answer
                else f"where the calibrated plant says {' and '.join(answer)}")
        return (f"The rear camber's weight rests on an empirical coupling: "
                f"{p['parameter']} {p['calibrated']:.3g} {p['unit']} calibrated, "
                f"{p['physical']:.3g} from the leaf geometry. With it at its physical value the "
                f"rear cambers' total Sobol indices fall from {fitted:.2f} to {without:.2f} and "
                f"the tolerance to tighten first is {p['tighten_first']}, {same} (total Sobol "
                "indices " + ", ".join(f"{n} {p['ST'][n]:.2f}" for n in order) + ").")

    def _calibrated_first(self) -> list[str]:
        """The tolerance(s) the calibrated study names first: the road ranking's answer over
        the posterior where there is one, else the largest total index at the estimate."""
        if self.road is not None and self.road.get("tighten_first"):
            return list(self.road["tighten_first"]["parameters"])
        return [max(self.sobol["ST"], key=self.sobol["ST"].get)] if self.sobol else []

    def to_df(self) -> pd.DataFrame:
        """The verdict shares with their 95 % and rerun intervals, one row per verdict."""
        return pd.DataFrame([{"verdict": c, "share": self.share[c], "ci_low": self.ci[c][0],
                              "ci_high": self.ci[c][1], "rerun_low": self.rerun_interval[c][0],
                              "rerun_high": self.rerun_interval[c][1]}
                             for c in CLASSES]).set_index("verdict")

    def sobol_df(self) -> pd.DataFrame:
        """The Sobol indices with their 95 % half-widths, the largest total index first."""
        sob = self.sobol
        names = sorted(sob["ST"], key=sob["ST"].get, reverse=True)
        return pd.DataFrame([{"parameter": n, "S1": sob["S1"][n], "S1_conf": sob["S1_conf"][n],
                              "ST": sob["ST"][n], "ST_conf": sob["ST_conf"][n]} for n in names],
                            columns=["parameter", "S1", "S1_conf", "ST", "ST_conf"]
                            ).set_index("parameter")

    def _road_lines(self) -> list[str]:
        r = self.road
        lines = [f"On the road test ({r['noise_model']} scatter"
                 + (", the calibration's posterior" if r["parameter_uncertainty"] else
                    ", fleet parameters at the estimate")
                 + f"; {100 * r['road_share_level']:.0f} % interval):"]
        for c in CLASSES:
            lo, hi = r["road_share_interval"][c]
            lines.append(f"  {c:<10} {100 * r['road_share'][c]:6.2f} %   "
                         f"{100 * lo:6.2f} - {100 * hi:6.2f} %")
        lines.append("Expected road time in each band (no scatter, the estimate):")
        return lines

    def to_text(self) -> str:
        w = self.window
        lines = [f"Window {w.title or '(untitled)'}: {self.n} vans, seed {self.seed}, "
                 f"{self.method} ({self.plant_runs} plant runs)"]
        if self.road is not None:
            lines += self._road_lines()
        for c in CLASSES:
            lo, hi = self.ci[c]
            lines.append(f"  {c:<10} {100 * self.share[c]:6.2f} %   95 % CI {100 * lo:6.2f} - "
                         f"{100 * hi:6.2f} %")
        lines.append(f"  reset at the alignment station: {100 * self.reset_share:.2f} % of "
                     "production")
        if self.surrogate:
            lines.append(describe_surrogate(self.surrogate))
        road_sur = (self.road or {}).get("surrogate") or {}
        if "terms" in road_sur:
            lines.append(describe_road_surrogate(road_sur))
        elif road_sur:
            lines.append(f"Parameter uncertainty: {road_sur['kind']}.")
        tf = (self.road or {}).get("tighten_first")
        if tf:
            lines.append(f"Tighten first: {tighten_phrase(tf)}; P(first) over the posterior: "
                         + ", ".join(f"{n} {p:.2f}" for n, p in sorted(
                             tf["probability"].items(), key=lambda kv: -kv[1]) if p > 0))
        sob = self.sobol
        if sob["ST"]:
            lines.append("Sobol indices of the pull (95 % CI), largest total first:")
            for n in sorted(sob["ST"], key=sob["ST"].get, reverse=True):
                lines.append(f"  {n:<10} S1 {sob['S1'][n]:6.3f} +- {sob['S1_conf'][n]:.3f}   "
                             f"ST {sob['ST'][n]:6.3f} +- {sob['ST_conf'][n]:.3f}")
            lines.append(f"Tighten first: {sob['tighten_first']}" if tf is None else
                         f"Largest total index at the estimate: {sob['tighten_first']}")
        if self.physical_ranking is not None:
            lines.append(self.physical_sentence())
        lines += [f"Note: {n}" for n in self.notes]
        if self.fitted_sentence():
            lines.append(self.fitted_sentence())
        text = "\n".join(lines) + "\n"
        if self.optimize is not None:
            text += "\n" + self.optimize.to_text()
        return text

    def _road_html(self) -> str:
        r, sh, ci = self.road, self.share, self.ci
        lo, hi = r["road_share_interval"]["reject"]
        tf = r.get("tighten_first")
        tighten = (f" Tighten first: <strong>{html.escape(tighten_phrase(tf))}</strong>."
                   if tf else "")
        lead = (f"<p>{self.n:,} vans produced inside {html.escape(self.label)}, on the road "
                f"test ({html.escape(r['noise_model'])} scatter, the calibration's posterior): "
                f"<strong>{100 * r['road_share']['reject']:.1f} % reject</strong> "
                f"({100 * r['road_share_level']:.0f} % interval {100 * lo:.1f}-{100 * hi:.1f} "
                f"%), {100 * r['road_share']['acceptable']:.1f} % acceptable, "
                f"{100 * r['road_share']['good']:.1f} % good. By expected road time (no "
                f"scatter, the calibration's estimate): {100 * sh['reject']:.2f} % reject (95 % "
                f"CI {100 * ci['reject'][0]:.2f}-{100 * ci['reject'][1]:.2f} %).{tighten}</p>")
        rows = [{"verdict": c, "road test %": 100 * r["road_share"][c],
                 "interval low": 100 * r["road_share_interval"][c][0],
                 "interval high": 100 * r["road_share_interval"][c][1],
                 "expected time %": 100 * sh[c]} for c in CLASSES]
        out = lead + _table_html(pd.DataFrame(rows))
        if tf:
            out += _table_html(pd.DataFrame(
                [{"parameter": n, "P(tighten first)": p, "total index (median)":
                  tf["ST_median"][n], "5 %": tf["ST_interval"][n][0],
                  "95 %": tf["ST_interval"][n][1]}
                 for n, p in sorted(tf["probability"].items(), key=lambda kv: -kv[1])]),
                decimals={"P(tighten first)": 3})
        sur = r.get("surrogate") or {}
        if "terms" in sur:
            out += f"<p>{html.escape(describe_road_surrogate(sur))}</p>"
        elif sur:
            out += f"<p>Parameter uncertainty: {html.escape(sur['kind'])}.</p>"
        return out

    def to_html(self) -> str:
        notes = "".join(f"<p>Note: {html.escape(n)}</p>" for n in self.notes)
        if self.fitted_sentence():
            notes += f"<p>{html.escape(self.fitted_sentence())}</p>"
        return self._body_html() + notes

    def _body_html(self) -> str:
        sh, ci, sob = self.share, self.ci, self.sobol
        physical = (f"<p>{html.escape(self.physical_sentence())}</p>"
                    if self.physical_ranking is not None else "")
        if self.road is not None:
            parts = [self._road_html(), physical]
            if self.surrogate:
                parts.append(f"<p>{html.escape(describe_surrogate(self.surrogate))}</p>")
            if self.optimize is not None:
                parts.append(self.optimize.to_html())
            return "".join(parts)
        parts = [f"<p>{self.n:,} vans produced inside {html.escape(self.label)} on the "
                 f"calibrated plant ({html.escape(self.method)}, seed {self.seed}): "
                 f"<strong>{100 * sh['reject']:.2f} % reject</strong> (95 % CI "
                 f"{100 * ci['reject'][0]:.2f}-{100 * ci['reject'][1]:.2f} %), "
                 f"{100 * sh['acceptable']:.1f} % acceptable, {100 * sh['good']:.1f} % good. "
                 f"Tighten first: <strong>{html.escape(str(sob['tighten_first']))}</strong> "
                 f"(largest total Sobol index of the lateral pull).</p>"]
        parts.append(physical)
        if self.surrogate:
            parts.append(f"<p>{html.escape(describe_surrogate(self.surrogate))}</p>")
        parts.append(_table_html(pd.DataFrame(
            [{"verdict": c, "share %": 100 * sh[c], "95 % CI low": 100 * ci[c][0],
              "95 % CI high": 100 * ci[c][1]} for c in CLASSES])))
        if sob["ST"]:
            parts.append(_table_html(self.sobol_df().reset_index().rename(
                columns={"S1_conf": "S1 95 % +-", "ST_conf": "ST 95 % +-"})[
                ["parameter", "S1", "S1 95 % +-", "ST", "ST 95 % +-"]]))
        if self.optimize is not None:
            parts.append(self.optimize.to_html())
        return "".join(parts)

    def figure_kinds(self) -> list[str]:
        """The figures this study has: the distribution, the Sobol bars (two or more varying
        parameters) and the trade-off curve (with a search)."""
        opt = self.optimize
        return (["distribution"] + (["sobol"] if self.sobol["ST"] else [])
                + (["tradeoff"] if opt is not None else [])
                + (["tolerances"] if opt is not None and opt.feasible else []))

    def plot(self, ax=None, kind: str = "distribution"):
        """kind "distribution" (drift times with the verdict bands and shares), "sobol" (the
        indices with their intervals) or "tradeoff" (the search's curve); returns the axes."""
        if kind == "distribution":
            return self._plot_distribution(ax)
        if kind == "sobol":
            return self._plot_sobol(ax)
        if kind in ("tradeoff", "tolerances"):
            if self.optimize is None:
                raise ValueError(f"kind {kind!r}: this study ran no optimisation")
            return (self.optimize.plot(ax) if kind == "tradeoff"
                    else self.optimize.plot_tolerances(ax))
        raise ValueError(f"kind {kind!r}: expected one of distribution, sobol, tradeoff, "
                         "tolerances")

    def tooltips(self, kind: str, ax=None) -> dict:
        """Hover texts of the artists of `plot(kind=...)` (figure_svg's `tooltips`); the
        distribution's are read off `ax`, the axes that plot drew."""
        if kind == "tradeoff":
            return self.optimize.tooltips()
        if kind == "tolerances":
            return self.optimize.tolerance_tooltips()
        if kind == "distribution":
            return bin_tooltips(ax, self._bands(), what="vans") if ax is not None else {}
        if kind == "sobol":
            sob = self.sobol
            return {f"sobol-{order}-{n}": f"{n}: {order} order {sob[k][n]:.3f} "
                                          f"(95 % +-{sob[k + '_conf'][n]:.3f})"
                    for n in sob["ST"] for order, k in (("first", "S1"), ("total", "ST"))}
        return {}

    def _bands(self) -> pd.DataFrame:
        """The verdict bands (min_s, max_s per verdict) from the study's lower ends."""
        order = sorted(self.verdicts, key=self.verdicts.get)
        lows = [float(self.verdicts[n]) for n in order]
        return pd.DataFrame({"min_s": lows, "max_s": lows[1:] + [math.inf]},
                            index=pd.Index(order, name="verdict"))

    def _plot_distribution(self, ax):
        new = ax is None
        ax = axes(ax, (7, 3.2))
        v = self.verdicts
        for lo, hi, name in ((0, v["acceptable"], "reject"),
                             (v["acceptable"], v["good"], "acceptable"),
                             (v["good"], _T_SHOWN_S, "good")):
            ax.axvspan(lo, hi, color=VERDICT_COLOURS[name], alpha=0.09, zorder=0,
                       label=f"{name} {100 * self.share[name]:.1f} %")
        edges = sorted({0.0, v["acceptable"], v["good"]})
        _, _, bars = ax.hist(np.minimum(self.drift_times_s, _T_SHOWN_S),
                             bins=verdict_bins([0.0, _T_SHOWN_S], edges, width=0.5),
                             color="#4c78a8", zorder=2)
        name_bins(bars)
        ax.set_xlabel(f"drift time per lane change at 80 km/h [s] ({_T_SHOWN_S:g} s and more "
                      f"at {_T_SHOWN_S:g})")
        ax.set_ylabel("vans")
        ax.legend(frameon=False, fontsize=8)
        if new:
            ax.figure.tight_layout()
        return ax

    def _plot_sobol(self, ax):
        sob = self.sobol
        names = sorted(sob["ST"], key=sob["ST"].get)
        new = ax is None
        ax = axes(ax, (6, 0.35 * len(names) + 1.2))
        y = np.arange(len(names))
        for offset, k, colour, order in ((-0.2, "S1", "#9ecae1", "first"),
                                         (0.2, "ST", "#08519c", "total")):
            bars = ax.barh(y + offset, [sob[k][n] for n in names], 0.4,
                           xerr=[sob[k + "_conf"][n] for n in names], color=colour,
                           label=f"{order} order" if order == "first" else order)
            for bar, n in zip(bars, names):
                bar.set_gid(f"sobol-{order}-{n}")
        ax.set_yticks(y, names)
        ax.set_xlabel("Sobol index of the lateral pull")
        ax.legend(frameon=False, fontsize=8, loc="lower right")
        if new:
            ax.figure.tight_layout()
        return ax

    def figure(self):
        """Every figure of the study in one matplotlib figure, one subfigure each, stacked."""
        kinds = self.figure_kinds()
        heights = {"distribution": 3.2, "sobol": 0.35 * len(self.sobol["ST"]) + 1.2,
                   "tradeoff": 3.6, "tolerances": 0.32 * len(self.optimize.recommended or {})
                   + 1.3 if self.optimize is not None else 0.0}
        hs = [heights[k] for k in kinds]
        fig = pyplot().figure(figsize=(7, math.fsum(hs)), layout="constrained")
        subs = fig.subfigures(len(kinds), 1, height_ratios=hs, squeeze=False)[:, 0]
        for sub, kind in zip(subs, kinds):
            self.plot(ax=sub.subplots(), kind=kind)
        return fig
