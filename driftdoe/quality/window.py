"""Score a tolerance window: the share of produced vans in each verdict class, and which
tolerance to tighten first; find the cheapest window that meets a drift target.

The study (`driftdoe window WINDOW.toml`):

1. Production is drawn inside the window (windowspec.py: uniform, normal of a given Cpk, or a
   measured fleet's own spread; a van outside the window or a difference limit is reset, and
   the reset share is reported).
2. Each van's drift time per lane change is the calibrated plant's (the same prediction as
   `driftdoe check`): the plant's net lateral pull a turned into a road time
   t = sqrt(2 W / sqrt(a^2 + a_n^2)). By default the pull comes from a surrogate: a full
   quadratic response surface in the windowed parameters, fitted by least squares to a Latin
   hypercube design run on the plant over the window's box and validated on vans of the
   study's own production run directly on the plant (its pull and drift-time errors and its
   verdict agreement are reported). `direct=True` runs every van on the plant instead, on all
   cores or on a Dask cluster.
3. The verdict shares come with 95 % Wilson intervals (Monte Carlo sampling error) and 95 %
   rerun intervals (where the share of a rerun with another seed lands).
4. Sobol first-order and total indices of the signed pull to each tolerance, with their
   95 % bootstrap intervals (SALib, Saltelli/Jansen estimators): the parameter with the largest
   total index is the one to tighten first. They treat the parameters as independent, each
   spread over its own window as in the study (a fleet spread by its own mean and sd);
   difference limits do not enter.

The search (`--optimize --target-good G`, optimize.py) runs after the study, on its own
surrogate over the widest window it may recommend (the given window scaled to max_scale), so the
given window's shares do not depend on whether a search follows; the recommended window gets a
fresh Monte Carlo of its own.

Where things are: production.py draws the vans, this module runs the plant, the surrogate, the
statistics and the study, optimize.py searches, window_result.py holds the result objects
(WindowStudy, OptimizeResult) with their text, HTML, JSON, tables and figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np
import pandas as pd
from scipy.stats import norm, qmc

from driftdoe.metrics.road import road_time
from driftdoe.quality.optimize import load_cost, optimize_window  # noqa: F401  (load_cost: API)
from driftdoe.quality.production import (_Marginal, _varying, draw_production,  # noqa: F401
                                         marginals)
from driftdoe.quality.window_result import CI_LEVEL, CLASSES, WindowStudy
from driftdoe.quality.window_road import (DrawPulls, PullChange, fit_change, moments,
                                          quadratic_indices, road_shares, tighten_first,
                                          validate_change)
from driftdoe.quality.windowspec import Window

if TYPE_CHECKING:
    from driftdoe.sim.session import PlantSession

_CHECK_VANS = 200  # held-out direct plant runs that validate the surrogate
_DECIDED_S = 20.0  # the surrogate's drift-time RMSE counts the held-out vans below this time


# --------------------------------------------------------------------------- the plant

@dataclass(frozen=True)
class _Plant:
    """The calibrated plant's signed pull for alignment sets, on an open PlantSession (local
    worker processes or Dask) that score_window keeps open for the study's batches."""

    cal: object                # calibration.Calibrated: its fleet values go with every run
    session: PlantSession

    @property
    def description(self) -> str:
        return self.session.description

    @property
    def runs(self) -> int:
        return self.session.runs

    def pull(self, frame: pd.DataFrame) -> np.ndarray:
        jobs = [{**row, **self.cal.values} for row in frame.to_dict("records")]
        return self.session.road(jobs).pull

    def under(self, cal) -> _Plant:
        """The same open plant under another calibration's values."""
        return replace(self, cal=cal)

    def pull_at(self, frame: pd.DataFrame, x: np.ndarray, names: list[str]) -> np.ndarray:
        """The pull of each van (a row of frame) at its own fleet parameters (a row of x)."""
        jobs = [{**row, **self.cal.values, **dict(zip(names, map(float, xi)))}
                for row, xi in zip(frame.to_dict("records"), x)]
        return self.session.road(jobs).pull


class Quadratic:
    """Full quadratic response surface in standardised inputs, fitted by least squares."""

    def __init__(self, names: list[str], low: np.ndarray, high: np.ndarray):
        self.names, self.centre = names, (low + high) / 2.0
        self.half = np.where(high > low, (high - low) / 2.0, 1.0)
        d = len(names)
        self.pairs = [(i, j) for i in range(d) for j in range(i, d)]
        self.coef: np.ndarray | None = None

    @property
    def terms(self) -> int:
        return 1 + len(self.names) + len(self.pairs)

    def _basis(self, x: np.ndarray) -> np.ndarray:
        z = (x - self.centre) / self.half
        cols = [np.ones(len(z))] + [z[:, i] for i in range(z.shape[1])]
        cols += [z[:, i] * z[:, j] for i, j in self.pairs]
        return np.column_stack(cols)

    def fit(self, x: np.ndarray, y: np.ndarray) -> "Quadratic":
        self.coef, *_ = np.linalg.lstsq(self._basis(x), y, rcond=None)
        return self

    def __call__(self, x: np.ndarray) -> np.ndarray:
        out = np.empty(len(x))
        for s in range(0, len(x), 50_000):  # bounded memory for a million vans
            out[s:s + 50_000] = self._basis(x[s:s + 50_000]) @ self.coef
        return out

    def gradient(self, x0: np.ndarray) -> np.ndarray:
        """d y / d x at x0 (per degree)."""
        h = 1e-6 * self.half
        g = np.empty(len(self.names))
        for i in range(len(self.names)):
            e = np.zeros_like(x0)
            e[i] = h[i]
            g[i] = (self(np.array([x0 + e]))[0] - self(np.array([x0 - e]))[0]) / (2 * h[i])
        return g


# --------------------------------------------------------------------------- statistics

def wilson(k: int, n: int, level: float = CI_LEVEL) -> tuple[float, float]:
    """Wilson score interval of a binomial share k/n."""
    if n == 0:
        return (math.nan, math.nan)
    z = norm.ppf(0.5 + level / 2)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def _classify(t: np.ndarray, bands: pd.DataFrame) -> np.ndarray:
    """Verdict index per drift time: 0 good, 1 acceptable, 2 reject (bands as verdicts.toml)."""
    good, acc = float(bands.loc["good", "min_s"]), float(bands.loc["acceptable", "min_s"])
    return np.where(t >= good, 0, np.where(t >= acc, 1, 2))


def _shares(t: np.ndarray, bands: pd.DataFrame) -> tuple[dict, dict, dict]:
    """Share of each verdict, its 95 % Wilson interval, and the 95 % rerun interval: where
    the share of an independent run of the same size lands (the difference of two runs has
    sqrt(2) times one run's sampling error, so the rerun interval is the Wilson interval's
    half-widths times sqrt(2))."""
    cls = _classify(t, bands)
    n = len(t)
    counts = np.bincount(cls, minlength=3)
    share = {c: float(counts[i] / n) for i, c in enumerate(CLASSES)}
    ci = {c: list(wilson(int(counts[i]), n)) for i, c in enumerate(CLASSES)}
    rerun = {c: [max(0.0, share[c] - math.sqrt(2) * (share[c] - ci[c][0])),
                 min(1.0, share[c] + math.sqrt(2) * (ci[c][1] - share[c]))] for c in CLASSES}
    return share, ci, rerun


# --------------------------------------------------------------------------- the study

@dataclass
class Study:
    """What `score_window` needs besides the window: calibration, plant, seeds and sizes."""

    cal: object
    bands: pd.DataFrame
    seed: int
    n: int
    direct: bool = False
    sobol_n: int = 4096
    design_n: int | None = None
    workers: int | None = None
    executor: str = "local"
    scheduler: str | None = None
    fmu: str | None = None  # another FMU with our variable names (FMI 2.0 or 3.0)
    # the calibration with its empirical coupling at the physical value (params.
    # with_physical_values), for the ranking beside the calibrated one (issue 17)
    physical_cal: object | None = None
    posterior: object | None = None  # calibration.posterior.Posterior: the road shares
    parameter_uncertainty: bool = True  # False: the fleet parameters held at the estimate
    calibration: str = ""  # the PARAMS.toml `cal` came from (named where its flags are said)
    # progress (the CLI's line): on_run(1) after each plant run, on_step(phrase) as a step starts
    on_run: Callable[[int], object] | None = None
    on_step: Callable[[str], object] | None = None


def fixed_notes(window: Window) -> list[str]:
    """One note per parameter the window holds at one value (tolerance 0, or min = max): it is
    not varied, so it has no Sobol index, cannot be the one to tighten first, and a search
    leaves it where it is."""
    return [f"{name}: tolerance 0 (held at {w.low:g} deg): not varied, so it has no Sobol "
            "index, cannot be the tolerance to tighten first, and --optimize leaves it fixed"
            for name, w in window.parameters.items() if not w.high > w.low]


def fleet_notes(window: Window, rear_sides: str) -> list[str]:
    """One note per measured fleet file a window's spread reads ("fleet"): which parameters
    take their mean and sd from it, and how its rear columns were read (the calibration's
    reading), so a rear wheel's spread is traceable to the CSV column it came from."""
    from driftdoe.alignment import describe_reading, describe_value

    files: dict[str, list[str]] = {}
    for name, w in window.parameters.items():
        if w.spread == "fleet":
            files.setdefault(w.fleet, []).append(name)
    return [f"spread of {', '.join(describe_value(n, rear_sides) for n in names)} from the "
            f"measured fleet {Path(path).name}; {describe_reading(rear_sides)}"
            for path, names in files.items()]


def stored_posterior(params):
    """The calibration's stored posterior (its [posterior] table), or None when it has none:
    the study then gives the expected-time shares only."""
    from driftdoe.calibration import posterior

    return posterior.from_params(params) if params.posterior else None


def _check_ranges(window: Window) -> None:
    """Both ends of every window inside the FMU's min/max (calibration.params.check_values)."""
    from driftdoe.calibration.params import check_values

    for end in ("low", "high"):
        check_values({n: getattr(w, end) for n, w in window.parameters.items()},
                     source=window.path, prefix=lambda n: f"parameters.{n}")


def fit_surrogate(plant: _Plant, window: Window, box: Window, rng_seed: int,
                  check: pd.DataFrame, bands: pd.DataFrame, design_n: int | None = None,
                  check_pull: np.ndarray | None = None) -> tuple[Quadratic, dict]:
    """Quadratic pull surrogate over `box` (a Latin hypercube on the plant), validated on the
    `check` vans (direct plant runs; `check_pull` if they have been run already)."""
    names = _varying(window)
    lo = np.array([box.parameters[n].low for n in names])
    hi = np.array([box.parameters[n].high for n in names])
    model = Quadratic(names, lo, hi)
    n_design = design_n or max(3 * model.terms, 60)
    unit = qmc.LatinHypercube(d=len(names), seed=rng_seed).random(n_design)
    design = pd.DataFrame(qmc.scale(unit, lo, hi) if len(names) else unit, columns=names)
    fixed = {n: box.parameters[n].low for n in box.parameters if n not in names}
    for n_, v in fixed.items():
        design[n_] = v
    y = plant.pull(design)
    model.fit(design[names].to_numpy(), y)
    a_n = plant.cal.a_noise
    y_check = plant.pull(check) if check_pull is None else check_pull
    y_hat = model(check[names].to_numpy())
    t_check, t_hat = road_time(y_check, a_n), road_time(y_hat, a_n)
    agree = float(np.mean(_classify(t_check, bands) == _classify(t_hat, bands)))
    resid = y_hat - y_check
    # drift time error where verdicts are decided: a van near zero pull has an enormous time
    # that a tiny pull error moves by seconds, and no verdict depends on it
    decided = t_check < _DECIDED_S
    dt = (t_hat - t_check)[decided]
    return model, {
        "kind": "full quadratic in the windowed parameters (least squares)",
        "output": "signed lateral pull a (m/s^2, + left)",
        "terms": model.terms, "design_runs": n_design, "design": "Latin hypercube over the box",
        "check_runs": len(check),
        "pull_rmse": float(np.sqrt(np.mean(resid ** 2))),
        "pull_max_abs_error": float(np.max(np.abs(resid))),
        "pull_r2": float(1 - np.var(resid) / np.var(y_check)) if np.var(y_check) > 0 else 1.0,
        "drift_time_rmse_s": float(np.sqrt(np.mean(dt ** 2))) if len(dt) else 0.0,
        "drift_time_rmse_below_s": _DECIDED_S,
        "drift_time_median_relative_error": float(np.median(np.abs(t_hat / t_check - 1))),
        "verdict_agreement": agree}


def _sobol(model_or_plant, window: Window, margs: dict[str, _Marginal], n: int, seed: int,
           direct: bool) -> dict:
    from SALib.analyze import sobol as sobol_analyze
    from SALib.sample import sobol as sobol_sample

    names = _varying(window)
    if len(names) < 2:
        return {"S1": {}, "ST": {}, "S1_conf": {}, "ST_conf": {}, "tighten_first": names[0]
                if names else None, "n_base": 0}
    problem = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    n_base = 2 ** int(round(math.log2(max(n, 16))))
    unit = sobol_sample.sample(problem, n_base, calc_second_order=False, scramble=True,
                               seed=seed)
    unit = np.clip(unit, 1e-12, 1 - 1e-12)
    x = np.column_stack([margs[nm].ppf(unit[:, k]) for k, nm in enumerate(names)])
    if direct:
        frame = pd.DataFrame(x, columns=names)
        for nm, w in window.parameters.items():
            if nm not in names:
                frame[nm] = w.low
        y = model_or_plant.pull(frame)
    else:
        y = model_or_plant(x)
    res = sobol_analyze.analyze(problem, y, calc_second_order=False, num_resamples=200,
                                conf_level=CI_LEVEL, seed=seed)
    out = {key: {nm: float(v) for nm, v in zip(names, res[key])}
           for key in ("S1", "S1_conf", "ST", "ST_conf")}
    out["tighten_first"] = max(out["ST"], key=out["ST"].get)
    out["n_base"] = n_base
    out["evaluations"] = len(y)
    out["output"] = "signed lateral pull a (m/s^2)"
    out["assumes"] = ("independent parameters, each spread over its own window; difference "
                      "limits and a fleet's correlations do not enter")
    return out


def score_window(window: Window, study: Study, *, optimize: dict | None = None) -> WindowStudy:
    """The whole study of one window (see the module's docstring). With `optimize` (load_cost's
    dict plus target_good), the search follows on its own surrogate over the widest window it
    may recommend; the given window's shares, intervals and indices are those of the study
    without it (the same vans, the same surrogate)."""
    _check_ranges(window)
    box = _search_box(window, optimize)
    if box is not window:
        _check_ranges(box)
    rng = np.random.default_rng(study.seed)
    varying = _varying(window)
    step = study.on_step or (lambda phrase: None)
    step("drawing production")
    vans, reset = draw_production(window, study.n, rng, study.cal.rear_sides)
    margs = marginals(window, study.cal.rear_sides)
    from driftdoe.sim.session import PlantChoice

    choice = PlantChoice(executor=study.executor, workers=study.workers,
                         scheduler=study.scheduler, fmu=study.fmu)
    with choice.session() as session:
        session.on_run = study.on_run
        plant = _Plant(study.cal, session)
        check = vans.head(min(_CHECK_VANS, len(vans)))
        surrogate_info = model = None
        step("plant runs of the vans" if study.direct else "surrogate: plant runs")
        if study.direct:
            pull = plant.pull(vans)
            check_pull = pull[:len(check)]
        else:
            check_pull = plant.pull(check)  # once: both surrogates are validated on them
            model, surrogate_info = fit_surrogate(plant, window, window, study.seed + 1, check,
                                                  study.bands, study.design_n,
                                                  check_pull=check_pull)
            pull = model(vans[varying].to_numpy())
        t = road_time(pull, study.cal.a_noise)
        share, ci, rerun = _shares(t, study.bands)
        road = None
        if study.posterior is not None:
            step("road-test shares")
            road = _road_study(plant, window, window, study, vans, check, pull, model, margs)
        step("Sobol indices")
        sobol = _sobol(plant if study.direct else model, window, margs,
                       study.sobol_n if not study.direct else min(study.sobol_n, 256),
                       study.seed + 2, study.direct)
        searched = None
        if optimize is not None:
            step("search: cheapest window")
            if box is window and model is not None:
                search_model, search_info = model, surrogate_info
            else:
                search_model, search_info = fit_surrogate(
                    plant, window, box, study.seed + 1, check, study.bands, study.design_n,
                    check_pull=check_pull)
            search_road = None
            if road is not None:
                search_road = (road["model"] if box is window and model is not None else
                               _road_model(plant, search_model, box, study, check)[0])
            searched = optimize_window(window, search_model, margs, study, optimize,
                                       road=search_road)
            searched.surrogate = search_info
            step("search: the recommended window rescored")
            _rescore(searched, window, study, plant, search_model, search_road)
        physical = None
        if study.physical_cal is not None and not study.direct:
            step("ranking with the physical coupling")
            physical = _physical_ranking(plant, window, study, check, margs)
        return WindowStudy(
            window=window, n=study.n, seed=study.seed,
            method="direct plant runs" if study.direct else "surrogate",
            plant=plant.description, plant_runs=plant.runs, share=share, ci=ci,
            rerun_interval=rerun, reset_share=reset,
            drift_left_share=float(np.mean(pull > 0)), sobol=sobol, surrogate=surrogate_info,
            verdicts={c: float(study.bands.loc[c, "min_s"]) for c in CLASSES},
            drift_times_s=t, optimize=searched, road=_public(road),
            physical_ranking=physical,
            notes=fixed_notes(window) + fleet_notes(window, study.cal.rear_sides),
            fitted_terms=dict(study.cal.fitted),
            calibration=str(study.calibration or ""))


def physical_calibration(params):
    """The calibration with its empirical coupling at the physical value its file records, as a
    Calibrated for Study.physical_cal; None for a calibration that records none."""
    from driftdoe.calibration.params import with_physical_values
    from driftdoe.errors import InputError
    from driftdoe.quality.check import Calibrated

    try:
        return Calibrated.from_params(with_physical_values(params))
    except InputError:
        return None


def _physical_ranking(plant: _Plant, window: Window, study: Study, check: pd.DataFrame,
                      margs: dict) -> dict | None:
    """The Sobol ranking of the pull with the empirical rear axle coupling at its physical value:
    a surrogate of that plant (its own design, validated on the same check vans)."""
    from driftdoe.calibration.params import EMPIRICAL_COUPLING

    cal, phys = study.cal, study.physical_cal
    if len(_varying(window)) < 2 or EMPIRICAL_COUPLING not in phys.values:
        return None
    model, info = fit_surrogate(plant.under(phys), window, window, study.seed + 1, check,
                                study.bands, study.design_n)
    sob = _sobol(model, window, margs, study.sobol_n, study.seed + 2, False)
    return {"parameter": EMPIRICAL_COUPLING, "unit": "deg/deg",
            "calibrated": float(cal.values[EMPIRICAL_COUPLING]),
            "physical": float(phys.values[EMPIRICAL_COUPLING]),
            "tighten_first": sob["tighten_first"], "ST": sob["ST"], "S1": sob["S1"],
            "surrogate_pull_r2": info["pull_r2"]}


def _search_box(window: Window, optimize: dict | None) -> Window:
    """The box the optimiser's surrogate spans: the given window widened to max_scale (never
    narrower than the given window, whose share the search starts from)."""
    if optimize is None or optimize["max_scale"] <= 1.0:
        return window
    return window.scaled({n: max(optimize["max_scale"], 1.0) for n in window.parameters})


def _rescore(searched, window: Window, study: Study, plant: _Plant, model: Quadratic,
             road: "RoadModel | None" = None) -> None:
    """A fresh Monte Carlo (its own seed) of the recommended window: its shares and intervals,
    and the road's shares (on the search's road surrogate)."""
    best = window.scaled(searched.scales)
    vans, _ = draw_production(best, study.n, np.random.default_rng(study.seed + 3),
                              study.cal.rear_sides)
    if study.direct:
        t = road_time(plant.pull(vans), study.cal.a_noise)
    else:
        t = road_time(model(vans[model.names].to_numpy()), study.cal.a_noise)
    searched.share, searched.ci, _ = _shares(t, study.bands)
    if road is not None:
        r = road_shares(road.pulls(vans[model.names].to_numpy()), road.noise, study.bands)
        searched.road_share = r["road_share"]
        searched.road_share_interval = r["road_share_interval"]


# --------------------------------------------------------------------------- the road test

@dataclass
class RoadModel:
    """Every van's pull at every posterior draw from the window surrogate and its change with
    the fleet parameters (window_road.py); the road's noise model."""

    q: Quadratic
    change: PullChange | None  # None: the fleet parameters held at the estimate
    posterior: object
    noise: object

    def pulls(self, v: np.ndarray, draws: np.ndarray | None = None) -> DrawPulls:
        post = self.posterior if draws is None else _subset(self.posterior, draws)
        if self.change is None:
            return DrawPulls(self.q(v), np.zeros((len(v), 0)), np.zeros((0, len(post.draws))),
                             np.zeros(len(post.draws)), post.draws[:, -1].copy())
        return DrawPulls.surrogate(self.q, self.change, v, post)

    def per_draw_quadratic(self) -> tuple[np.ndarray, dict]:
        """Per draw the linear coefficients (D, d) in standardised inputs, and the quadratic
        part shared by every draw (the window surrogate's)."""
        d = len(self.q.names)
        b = np.tile(self.q.coef[1:d + 1], (len(self.posterior.draws), 1))
        if self.change is not None:
            b = b + self.change.per_draw(self.posterior.draws[:, :-1])[1]
        return b, dict(zip(self.q.pairs, self.q.coef[d + 1:]))


def _subset(post, index):
    from dataclasses import replace

    return replace(post, draws=post.draws[index])


def _held(post, held: bool):
    """The posterior, or with `held` its fleet parameters at the estimate in every draw (the
    road's scatter keeps its uncertainty)."""
    if not held:
        return post
    from dataclasses import replace

    draws = post.draws.copy()
    draws[:, :-1] = post.x0
    return replace(post, draws=draws)


def _road_model(plant: _Plant, q: Quadratic, box: Window, study: Study, check: pd.DataFrame
                ) -> tuple[RoadModel, dict | None]:
    """The window surrogate's road model over `box`: the change with the fleet parameters
    fitted and validated on the plant (window_road.fit_change, validate_change)."""
    post = _held(study.posterior, not study.parameter_uncertainty)
    noise = post.model
    if not study.parameter_uncertainty:
        return RoadModel(q, None, post, noise), None
    change, runs = fit_change(plant, q, box, post, study.seed + 5)
    info = validate_change(plant, q, change, check, post, noise, study.bands, study.seed + 6,
                           _DECIDED_S)
    info["design_runs"] = runs
    return RoadModel(q, change, post, noise), info


def _road_study(plant: _Plant, window: Window, box: Window, study: Study, vans: pd.DataFrame,
                check: pd.DataFrame, pull: np.ndarray, q: Quadratic | None,
                margs: dict) -> dict:
    """The road's shares of the given window's vans and the ranking over the posterior."""
    names = _varying(window)
    v = vans[names].to_numpy()
    if q is not None:
        road, info = _road_model(plant, q, box, study, check)
        shares = road_shares(road.pulls(v), road.noise, study.bands)
        b, a = road.per_draw_quadratic()
        centre, half = q.centre, q.half
    else:
        post = _held(study.posterior, not study.parameter_uncertainty)
        road, info = None, {"kind": "the plant's own linearisation: each van's pull and its "
                                    "Jacobian to the fleet parameters by forward differences "
                                    f"({1 + len(post.x0)} plant runs a van)"}
        if study.parameter_uncertainty:
            dpull = _plant_jacobian(plant, vans, post)
            pulls = DrawPulls.linearised(pull, dpull, post)
        else:
            info["kind"] = "direct plant runs at the calibration's estimate"
            pulls = DrawPulls.linearised(pull, np.zeros((len(pull), len(post.x0))), post)
        shares = road_shares(pulls, post.model, study.bands)
        b, a, centre, half = _fit_per_draw(window, names, v, pulls)
    ranking = _ranking(names, b, a, margs, centre, half, window)
    return {**shares, "surrogate": info, "tighten_first": ranking, "model": road,
            "parameter_uncertainty": bool(study.parameter_uncertainty)}


def _plant_jacobian(plant: _Plant, vans: pd.DataFrame, post) -> np.ndarray:
    """d pull / d x of every van by forward differences on the plant, steps as
    calibration.posterior.plant_linearisation."""
    names = post.names[:-1]
    base = plant.pull_at(vans, np.tile(post.x0, (len(vans), 1)), names)
    D = np.empty((len(vans), len(names)))
    for j in range(len(names)):
        h = 1e-3 * (1.0 + abs(post.x0[j]))
        x = np.tile(post.x0, (len(vans), 1))
        x[:, j] += h
        D[:, j] = (plant.pull_at(vans, x, names) - base) / h
    return D


def _fit_per_draw(window: Window, names: list[str], v: np.ndarray, pulls: DrawPulls):
    """A quadratic per posterior draw fitted by least squares to the direct runs' pulls (the
    ranking's variance shares of direct runs); None where the vans are too few."""
    lo = np.array([window.parameters[n].low for n in names])
    hi = np.array([window.parameters[n].high for n in names])
    q = Quadratic(names, lo, hi)
    if len(v) < 2 * q.terms:
        return None, None, q.centre, q.half
    coef, *_ = np.linalg.lstsq(q._basis(v), pulls.block(slice(None)), rcond=None)
    d = len(names)
    return coef[1:d + 1].T, {pr: coef[d + 1 + k] for k, pr in enumerate(q.pairs)}, \
        q.centre, q.half


def _ranking(names, b, a, margs, centre, half, window: Window) -> dict | None:
    """P(each tolerance is the one to tighten first) over the posterior, and the tie."""
    if b is None or len(names) < 2:
        return None
    mom = np.array([moments(margs[n], centre[k], half[k]) for k, n in enumerate(names)])
    a_draws = a if all(np.ndim(x) == 0 for x in a.values()) else None
    if a_draws is not None:
        s1, st = quadratic_indices(b, a, mom)
    else:  # a quadratic part per draw (direct runs): one draw at a time
        rows = [quadratic_indices(b[[k]], {pr: float(c[k]) for pr, c in a.items()}, mom)
                for k in range(len(b))]
        s1, st = (np.vstack([r[i] for r in rows]) for i in (0, 1))
    return tighten_first(names, s1, st, _rows(window, names))


def _rows(window: Window, names: list[str]) -> dict[str, tuple[str, str]]:
    """Table 3.10 row -> its left and right wheel's parameter, where both are windowed."""
    from driftdoe.alignment import DIFFERENCES as ROWS

    return {d.label: (d.left, d.right) for d in ROWS.values()
            if d.left in names and d.right in names}


def _public(road: dict | None) -> dict | None:
    """The road study as the result keeps it (no surrogate object, per-draw shares apart)."""
    if road is None:
        return None
    return {k: v for k, v in road.items() if k != "model"}
