"""A probe of a rival reading of the road test's printed time: the seconds per lane change as a
RATE scaled from the offset after a fixed time T, against the crossing time the road model reads.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/drift_reading.py [--T 5 8 10 15 20]
        [--profile 4 5 6 8 10 12 15 20 25] [--true-loo T] [--json OUT.json]

The hypothesis. The thesis reports drift as a rate: "Typically, drift is measured in lane
change/seconds" (section 1.1.1), "drift time ... less than 7 seconds per lane change at 80 kph"
(section 3.1; its ADAMS runs are "driven at 80 kph for 10 seconds", chapter 3's opening). An
industrial drift test on a fixed straight often measures the lateral offset y(T) after a fixed
time (or distance) T hands-off and prints the seconds per lane change by linear scaling,
t = T W / |y(T)|. For a near-constant pull that is t = 2W / (|a| T): the |.|^-1 link, where the
road model (driftdoe.metrics.road) reads the crossing time of the pull, t = sqrt(2W / |a|), the
|.|^-1/2 link; README "How sure is it?", "Why the target is missed" and
benchmarks/loo_diagnosis.py find the road's times respond "more evenly" to the alignment than
the square root does. (Section 3.1 also says the van is "left free ... until the vehicle has a
drift of one lane", which is the crossing reading: the text supports both.)

What changes, and what does not. The plant runs are the real plant's, through a real
PlantSession and Fleet; the fleet parameters estimated, their bounds and starts, the least-
squares objective on the printed times (driftdoe.calibration.fit.calibrate / fit_times), the
posterior (normal seconds, truncated: NOISE below, the default when it ran; on the linearised pulls) and the
PSIS-LOO scores (as benchmarks/loo_diagnosis.py's "as_validate") are the product's own. The rate
reading changes only how a plant run becomes a predicted time:

- the plant runs to the horizon T without stopping at the crossing (SimSettings(horizon_s=T,
  stop_at_crossing=False), the road model's 0.1 s communication step and 10 ms internal step),
  and a run is read as its mean pull over T, a = 2 y(T) / T^2 (signed, + left): RateRuns below,
  behind a session wrapper the Fleet calls as it calls PlantSession.road;
- the predicted time of a pull on a road of RMS random pull a_n is the rate of the RMS offset,
  t = T W / sqrt(y^2 + y_n^2) = 2W / (T sqrt(a^2 + a_n^2)) (the road model's construction, with
  the |.|^-1 link): `rate_time` and `rate_time_jacobian` stand in for road.road_time and
  road.road_time_jacobian inside `reading(T)`, which patches the names that
  driftdoe.calibration.fit and driftdoe.metrics.roadnoise (NoiseModel.location) imported.
  No product code is changed; outside `reading(T)` everything is the product's.

For each reading (the crossing one; the rate one at each --T and at the best T of the profile):
the calibration of all 65 vans, the residual sd and in-sample R-sq, the posterior, its PSIS-LOO
elpd with its Pareto k (and the elpd with the vans of k > 0.7 refitted exactly on the linearised
pulls, posterior.exact_loo_refits), and the pooled PSIS-LOO RPS, Brier, log score and 50/80/90/95
% coverage as loo_diagnosis computes them; paired differences (per van) to the crossing reading
and to the linear regression on F1..F5 (its exact LOO, as loo_diagnosis). The profile: the
calibration's least-squares objective (SSE) over T on a grid, refined by a parabola in log T;
n log(SSE / SSE_best) is its likelihood-ratio statistic against the crossing reading's SSE.

--true-loo T: 65 calibrations under the rate reading at T, each without one van, and that van's
predictive from its own posterior (FOLD_STEPS), as `driftdoe validate --cv loo` does for the
plant (about 10 minutes). Writes benchmarks/drift_reading_results.json.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from unittest import mock

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

DEFAULT_T = (5.0, 8.0, 10.0, 15.0, 20.0)
PROFILE_T = (4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0)
STEP_S = 0.1  # the road model's communication step (road.ROADTEST_STEP_S); T on its grid
NOISE = ("normal seconds", "floor")  # the measurement model this probe ran under (the default then)


# ------------------------------------------------------------------ the rival reading
def rate_time(pull, a_noise: float, lane_width_m: float, T: float) -> np.ndarray:
    """Printed seconds per lane change read as the rate over T of the RMS offset:
    2W / (T sqrt(a^2 + a_n^2))."""
    return 2.0 * lane_width_m / (T * np.sqrt(np.asarray(pull, float) ** 2 + a_noise ** 2))


def rate_time_jacobian(pull, dpull, a_noise: float, lane_width_m: float, T: float):
    """d rate_time / d (x, a_n): t = (2W / T) q^(-1/2), q = a^2 + a_n^2."""
    a = np.asarray(pull, float)
    q = a ** 2 + a_noise ** 2
    dt_dq = -0.5 * rate_time(a, a_noise, lane_width_m, T) / q
    return np.column_stack([(dt_dq * 2 * a)[:, None] * dpull, dt_dq * 2 * a_noise])


@contextlib.contextmanager
def reading(T: float | None):
    """Inside: the road model's time is the rate reading at T (None: the product's, unchanged)."""
    if T is None:
        yield
        return
    from driftdoe.metrics.drift import DEFAULT_LANE_WIDTH_M

    def rt(pull, a_noise, lane_width_m=DEFAULT_LANE_WIDTH_M):
        return rate_time(pull, a_noise, lane_width_m, T)

    def rj(pull, dpull, a_noise, lane_width_m=DEFAULT_LANE_WIDTH_M):
        return rate_time_jacobian(pull, dpull, a_noise, lane_width_m, T)

    with road_time_as(rt, rj):
        yield


@contextlib.contextmanager
def road_time_as(rt, rj):
    """Inside: the road model's time of a pull is rt(pull, a_noise, lane_width_m) and its
    Jacobian rj(pull, dpull, a_noise, lane_width_m), where driftdoe.calibration.fit,
    .metrics.road and .metrics.roadnoise (NoiseModel.location) imported them."""
    from driftdoe.calibration import fit
    from driftdoe.metrics import road, roadnoise

    with mock.patch.object(fit, "road_time", rt), \
            mock.patch.object(fit, "road_time_jacobian", rj), \
            mock.patch.object(roadnoise, "road_time", rt), \
            mock.patch.object(road, "road_time", rt), \
            mock.patch.object(road, "road_time_jacobian", rj):
        yield


@dataclass(frozen=True)
class RateRuns:
    """Runs read as their mean pull over T, a = 2 y(T) / T^2 (+ left); signed_pull reads .pull."""

    y_T: np.ndarray
    T: float
    crossed_before_T: np.ndarray  # |y| reached the lane width before T (not used by the reading)

    @property
    def pull(self) -> np.ndarray:
        return 2.0 * self.y_T / self.T ** 2


class RateSession:
    """An open PlantSession run to the horizon T without stopping; `road` as Fleet calls it."""

    def __init__(self, session) -> None:
        self.session = session
        self.T = float(session.settings.horizon_s)
        if session.settings.stop_at_crossing:
            raise ValueError("the rate reading needs stop_at_crossing=False")

    @property
    def runs(self) -> int:
        return self.session.runs

    @property
    def description(self) -> str:
        return self.session.description

    def road(self, jobs) -> RateRuns:
        recs = self.session.run(self.session.road_jobs(jobs))
        bad = [r for r in recs if r.get("status") != "ok"]
        if bad:
            raise RuntimeError(f"plant run failed: {bad[0].get('error')}")
        return RateRuns(y_T=np.array([float(r["y_end_m"]) for r in recs]), T=self.T,
                        crossed_before_T=np.array([not r["censored"] for r in recs]))


@contextlib.contextmanager
def fleet_for(T: float | None, vehicles):
    """A Fleet of the vans on the real plant: the road model's session (crossing reading) or a
    session run to T without stopping, read by RateSession."""
    from driftdoe.calibration.fleet import Fleet
    from driftdoe.metrics.road import ROADTEST_STEP_S
    from driftdoe.sim.session import PlantChoice
    from driftdoe.sim.settings import SimSettings

    if T is None:
        with PlantChoice().session() as session:
            yield Fleet(session, vehicles)
        return
    settings = SimSettings(step_s=ROADTEST_STEP_S, horizon_s=float(T), stop_at_crossing=False)
    with PlantChoice().session(settings) as session:
        yield Fleet(RateSession(session), vehicles)


# ------------------------------------------------------------------ one reading, scored
def _per_van_elpd_with_refits(p, cal, t) -> tuple[np.ndarray, dict]:
    from driftdoe.calibration import posterior as post

    return post.elpd_loo_per_van(p, post.linearised(cal), t,
                                 post.calibration_prior(cal, p.model))


def calibrate_reading(T, vehicles, t):
    """(Calibration, seconds, plant runs) under the reading at T (None: crossing)."""
    from driftdoe.calibration.fit import calibrate

    t0 = time.perf_counter()
    with reading(T), fleet_for(T, vehicles) as fleet:
        cal = calibrate(fleet, t)
        runs = fleet.runs
    return cal, time.perf_counter() - t0, runs


def sse_of(T, cal, t) -> float:
    """The least-squares objective at the calibration, under its reading."""
    with reading(T):
        r = t[cal.fit.train_index] - cal.fit.predicted()[cal.fit.train_index]
    return float(r @ r)


def score_reading(T, cal, vehicles, t, y) -> dict:
    """Everything of one reading from its calibration (the reading's patch active)."""
    from driftdoe.calibration import posterior as post
    from driftdoe.calibration.predictive import predictive
    from loo_diagnosis import _loo_weights, _pooled_summary

    t0 = time.perf_counter()
    with reading(T):
        fitted = cal.fit.predicted()
        e = t - fitted
        sse, sst = float(e @ e), float(np.sum((t - t.mean()) ** 2))
        p = post.calibration_posterior(cal, t, model=post.noise_model(cal.x[-1], NOISE))
        t_post = time.perf_counter() - t0
        elpd_psis, each_psis, k = p.elpd_loo()
        each, refits = _per_van_elpd_with_refits(p, cal, t)
        w, _ = _loo_weights(p)
        s = _pooled_summary(predictive(p, cal.fit.pull, cal.fit.dpull, weights=w), t, y)
        with fleet_for(T, vehicles) as fleet:
            check = post.linearisation_check(fleet, cal, p, t)
    row = {"reading": "crossing" if T is None else f"rate, T = {T:g} s",
           "T_s": T, "parameters": cal.values, "parameter_sd": dict(zip(cal.names,
                                                                       cal.sd.tolist())),
           "flags": cal.flags(), "residual_sd_s": float(cal.fit.s), "sse": sse,
           "r2_in_sample": 1.0 - sse / sst, "shortest_fitted_s": float(fitted.min()),
           "longest_fitted_s": float(fitted.max()),
           "posterior": {"names": p.names, "mean": p.mean.tolist(), "sd": p.sd.tolist(),
                         "r_hat_max": max(p.diagnostics["r_hat"].values()),
                         "seconds": t_post},
           "linearisation_check": check,
           "elpd_loo_psis": elpd_psis, "elpd_loo_refit_high_k": float(each.sum()),
           "pareto_k_max": float(k.max()), "pareto_k_above_0.7": int(np.sum(k > 0.7)),
           "refits": {str(i): v for i, v in refits.items()},
           "pooled_psis_loo": {"scores": s["scores"], "coverage": s["coverage"],
                               "pit_histogram": s["pit_histogram"]},
           "mean_residual_by_verdict_s": {c: float(e[y == j].mean()) for j, c in
                                          enumerate(("reject", "acceptable", "good"))}}
    if T is not None:
        y_T = cal.prediction.y_T
        row["plant_at_estimate"] = {"abs_y_T_m_min": float(np.abs(y_T).min()),
                                    "abs_y_T_m_max": float(np.abs(y_T).max()),
                                    "crossed_lane_before_T": int(cal.prediction
                                                                 .crossed_before_T.sum())}
    row["seconds"] = time.perf_counter() - t0
    return row, {"elpd": each_psis, "elpd_refit": each, "pooled": s["_pooled"]}


def _paired(a: np.ndarray, b: np.ndarray) -> dict:
    d = np.asarray(a, float) - np.asarray(b, float)
    return {"mean": float(d.mean()), "se": float(d.std(ddof=1) / np.sqrt(len(d))),
            "sum": float(d.sum()), "sum_se": float(np.sqrt(len(d) * np.var(d, ddof=1)))}


def compare(per: dict, base: dict, y) -> dict:
    """Paired per-van differences, this reading minus `base` (elpd: positive = better here;
    RPS, Brier, log score: positive = worse here)."""
    from driftdoe.calibration.probscores import brier, rps

    a, b = per["pooled"], base["pooled"]
    out = {"rps": _paired(rps(a.probabilities, y), rps(b.probabilities, y)),
           "brier": _paired(brier(a.probabilities, y), brier(b.probabilities, y)),
           "log_score": _paired(-a.log_prob, -b.log_prob)}
    if "elpd" in per and "elpd" in base:
        out["elpd_psis"] = _paired(per["elpd"], base["elpd"])
        out["elpd_refit_high_k"] = _paired(per["elpd_refit"], base["elpd_refit"])
    return out


# ------------------------------------------------------------------ true leave-one-out
def true_loo(T, vehicles, t, y) -> dict:
    """65 calibrations under the reading at T, each without one van; the van's predictive from
    its fold's posterior (FOLD_STEPS), as validate does for the plant."""
    from driftdoe.calibration import posterior as post
    from driftdoe.calibration.fit import calibrate
    from driftdoe.calibration.predictive import predictive
    from driftdoe.calibration.probvalidate import Pooled

    t0 = time.perf_counter()
    pooled = Pooled(len(t))
    params = []
    with reading(T), fleet_for(T, vehicles) as fleet:
        for i in range(len(t)):
            tr, te = np.delete(np.arange(len(t)), i), np.array([i])
            cal = calibrate(fleet, t, train_index=tr)
            p = post.calibration_posterior(cal, t, model=post.noise_model(cal.x[-1], NOISE),
                                          seed=1 + i, **post.FOLD_STEPS)
            pooled.fill(te, predictive(p, cal.fit.pull[te], cal.fit.dpull[te]), t[te])
            params.append(cal.x.tolist())
    s = pooled.summary(y)
    return {"T_s": T, "seconds": time.perf_counter() - t0, "scores": s["scores"],
            "coverage": s["coverage"], "pit_histogram": s["pit_histogram"],
            "parameters_over_folds": {"min": np.min(params, 0).tolist(),
                                      "max": np.max(params, 0).tolist()},
            "_pooled": pooled}


# ------------------------------------------------------------------ main
def _refine(Ts: list[float], sse: list[float]) -> float:
    """The minimum of a parabola in log T through the grid's best point and its neighbours,
    on the 0.1 s grid (the grid's best if at its end)."""
    j = int(np.argmin(sse))
    if j == 0 or j == len(Ts) - 1:
        return Ts[j]
    x, f = np.log(Ts[j - 1:j + 2]), np.asarray(sse[j - 1:j + 2])
    c = np.polyfit(x, f, 2)
    best = float(np.exp(-c[1] / (2 * c[0]))) if c[0] > 0 else Ts[j]
    return round(round(min(max(best, Ts[j - 1]), Ts[j + 1]) / STEP_S) * STEP_S, 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--T", type=float, nargs="*", default=list(DEFAULT_T))
    ap.add_argument("--profile", type=float, nargs="*", default=list(PROFILE_T))
    ap.add_argument("--true-loo", type=float, default=None, metavar="T",
                    help="also the true leave-one-out of the rate reading at T (~10 min)")
    ap.add_argument("--json", default=str(HERE / "drift_reading_results.json"))
    args = ap.parse_args()
    from driftdoe.alignment import vehicle_parameters
    from loo_diagnosis import _linear_loo, roadtest_arrays

    t_start = time.perf_counter()
    road, t, F, y = roadtest_arrays()
    vehicles = vehicle_parameters(road, "mirrored")
    n = len(t)

    cals = {}
    profile = []

    def cal_at(T):
        if T not in cals:
            cal, sec, runs = calibrate_reading(T, vehicles, t)
            cals[T] = cal
            profile.append({"T_s": T, "sse": sse_of(T, cal, t), "residual_sd_s": cal.fit.s,
                            "parameters": cal.values, "calibration_seconds": sec,
                            "plant_fleet_runs": runs})
            print(f"calibrated {'crossing' if T is None else f'rate T={T:g}'}: "
                  f"s={cal.fit.s:.3f} in {sec:.1f} s", flush=True)
        return cals[T]

    for T in [None, *sorted(set(args.profile) | set(args.T))]:
        cal_at(T)
    grid = sorted(T for T in cals if T is not None)
    best_T = _refine(grid, [sse_of(T, cals[T], t) for T in grid])
    cal_at(best_T)
    sse_cross = sse_of(None, cals[None], t)
    for r in profile:
        r["lr_vs_crossing"] = n * float(np.log(r["sse"] / sse_cross))

    rows, per = [], {}
    for T in [None, *sorted(set(args.T) | {best_T})]:
        row, extra = score_reading(T, cals[T], vehicles, t, y)
        row["best_by_profile"] = T == best_T
        rows.append(row)
        per[T] = extra
        sc = row["pooled_psis_loo"]["scores"]
        print(f"scored {row['reading']}: elpd {row['elpd_loo_psis']:.2f} rps {sc['rps']:.3f}",
              flush=True)
    lin = _linear_loo(F, t, y)
    lin_per = {"pooled": lin.pop("_pooled")}
    for row, T in zip(rows, [None, *sorted(set(args.T) | {best_T})]):
        row["versus_crossing"] = None if T is None else compare(per[T], per[None], y)
        row["versus_linear_regression"] = compare(per[T], lin_per, y)

    out = {"hypothesis": "printed seconds per lane change = T W / |y(T)| (rate over a fixed "
                         "T) rather than the crossing time of the pull",
           "noise_model": "normal seconds, truncated (NOISE)",
           "lane_width_m": 3.5, "profile": sorted(profile, key=lambda r: (r["T_s"] is not None,
                                                                       r["T_s"] or 0)),
           "best_T_s": best_T, "readings": rows,
           "linear_regression_exact_loo": {"scores": lin["scores"], "coverage": lin["coverage"],
                                           "pit_histogram": lin["pit_histogram"]}}
    if args.true_loo is not None:
        with reading(args.true_loo):
            tl = true_loo(args.true_loo, vehicles, t, y)
        tl_per = {"pooled": tl.pop("_pooled")}
        tl["versus_linear_regression"] = compare(tl_per, lin_per, y)
        tl["versus_crossing_psis"] = compare(tl_per, per[None], y)
        out["true_loo"] = tl
    out["seconds"] = time.perf_counter() - t_start
    out["load_average_1_5_15_min"] = os.getloadavg()
    Path(args.json).write_text(json.dumps(out, indent=2, default=float))
    print(json.dumps([{k: r[k] for k in ("reading", "residual_sd_s", "r2_in_sample",
                                         "elpd_loo_psis", "pareto_k_max")}
                      | r["pooled_psis_loo"]["scores"] for r in rows], indent=1))


if __name__ == "__main__":
    main()
