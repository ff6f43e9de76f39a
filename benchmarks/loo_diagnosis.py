"""Why the calibrated plant's leave-one-out probabilities score worse than the linear
regression's (issue 16's targets): the held-out predictive taken apart, the figures of README
"How sure is it?", "Why the target is missed".

    .venv/bin/python benchmarks/loo_diagnosis.py [--json OUT.json]

One calibration of the 65 vans and its posterior (as `driftdoe calibrate`), then, on the same
PSIS-LOO weights `driftdoe validate --cv loo` uses (no exact refits here: the one van above
k 0.7 moves the pooled scores by under 0.01):

1. spread: the plant's predictive as validate makes it, with the fleet parameters held at the
   estimate (no parameter uncertainty), in sample (no LOO weights), and with the posterior's
   scatter multiplied by 0.8-1.4 (a probe of the predictive's shape, not a model); and the
   same scores under every rival noise model of the seconds (noise_rivals);
2. residual shape: the plant's and the regression's in-sample residuals (excess kurtosis, the
   share within +-0.674 sd that a normal puts at 50 %, Shapiro-Wilk; the mean by verdict);
3. paired: per van RPS and log score, plant minus regression, mean +- paired standard error,
   and the RPS difference by the road test's verdict;
4. drift law: the in-sample fit of t = |b0 + b.F|^(-p) over p (p = 1/2 is the constant-pull
   law the plant and the constant-pull baseline share), the constant-pull law with a steering
   dead band (friction holding part of each pull), log t linear and t linear in F1..F5;
   the likelihood-ratio statistic n log(SSE / SSE_best) of each against the best.

Not a speed benchmark (hence not bench_*.py): one calibration and seven posteriors, a few
minutes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

FACTORS = ["F1", "F2", "F3", "F4", "F5"]
SCALE_PROBES = (0.8, 1.2, 1.4)
LINK_POWERS = (0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0)


def roadtest_arrays():
    """The road test as the probes use it: the table, the printed times, F1..F5 and the verdict
    class of each van."""
    from driftdoe.calibration.probvalidate import verdict_index
    from driftdoe.data import load_roadtest, side_differences

    road = load_roadtest()
    t = road["drift_time_s"].to_numpy(float)
    return road, t, side_differences(road)[FACTORS].to_numpy(float), verdict_index(t)


def _pooled_summary(pred, t, y) -> dict:
    from driftdoe.calibration.probvalidate import Pooled

    pooled = Pooled(len(t))
    pooled.fill(np.arange(len(t)), pred, t)
    s = pooled.summary(y)
    return {"scores": s["scores"], "coverage": s["coverage"],
            "pit_histogram": s["pit_histogram"], "_pooled": pooled}


def _loo_weights(p) -> tuple[np.ndarray, np.ndarray]:
    from driftdoe.calibration import posterior as post

    _, _, k, lw = post.psis_loo(p.log_lik)
    w = np.exp(lw - lw.max(axis=1, keepdims=True))
    return w / w.sum(axis=1, keepdims=True), k


def spread(p, cal, t, y) -> dict:
    """The plant's pooled LOO scores as validate makes them, and the probes of item 1."""
    from dataclasses import replace

    from driftdoe.calibration.predictive import predictive

    w, k = _loo_weights(p)
    pull, dpull = cal.fit.pull, cal.fit.dpull
    base = predictive(p, pull, dpull, weights=w)
    out = {"pareto_k_max": float(k.max()),
           "as_validate": _pooled_summary(base, t, y),
           "parameters_at_estimate": _pooled_summary(predictive(p, pull, None, weights=w), t, y),
           "in_sample": _pooled_summary(predictive(p, pull, dpull), t, y)}
    for c in SCALE_PROBES:
        out[f"scatter_x{c:g}"] = _pooled_summary(replace(base, scales=base.scales * c), t, y)
    return out


def noise_rivals(cal, t, y) -> dict:
    """The plant's pooled LOO scores under every rival noise model (its own posterior each)."""
    from driftdoe.calibration import posterior as post
    from driftdoe.calibration.predictive import predictive
    from driftdoe.metrics.roadnoise import candidates

    out = {}
    for model in candidates(cal.x[-1]):
        if model.family == "random pull":  # rejected by 22-27 nats (bench_posterior.py)
            continue
        p = post.calibration_posterior(cal, t, model=model)
        w, _ = _loo_weights(p)
        s = _pooled_summary(predictive(p, cal.fit.pull, cal.fit.dpull, weights=w), t, y)
        out[model.name] = {"scores": s["scores"], "coverage": s["coverage"]}
    return out


def _linear_loo(F, t, y) -> dict:
    from driftdoe.calibration.probvalidate import Pooled, _linear

    pooled = Pooled(len(t))
    for i in range(len(t)):
        tr, te = np.delete(np.arange(len(t)), i), np.array([i])
        pooled.fill(te, _linear(F, t, tr, te), t[te])
    return {"_pooled": pooled, **{k: v for k, v in pooled.summary(y).items()}}


def _shape(e: np.ndarray) -> dict:
    from scipy import stats

    z = (e - e.mean()) / e.std(ddof=1)
    return {"sd_s": float(e.std(ddof=1)), "excess_kurtosis": float(stats.kurtosis(z)),
            "skew": float(stats.skew(z)), "shapiro_p": float(stats.shapiro(z).pvalue),
            "share_within_0.674_sd": float(np.mean(np.abs(z) < 0.674))}


def residual_shape(cal, F, t, y) -> dict:
    """In-sample residuals (printed - fitted, s) of the least-squares plant and the regression:
    their shape, their mean by the road test's verdict, the shortest fitted time."""
    import statsmodels.api as sm

    from driftdoe.calibration.predictive import CLASSES
    from driftdoe.metrics.road import road_time

    fitted = {"plant": road_time(cal.fit.pull, cal.x[-1]),
              "linear regression": sm.OLS(t, sm.add_constant(F)).fit().fittedvalues}
    out = {}
    for name, f in fitted.items():
        e = t - np.asarray(f)
        out[name] = {**_shape(e), "shortest_fitted_s": float(np.min(f)),
                     "mean_residual_by_verdict_s": {c: float(e[y == j].mean())
                                                    for j, c in enumerate(CLASSES)}}
    return out


def _paired(d: np.ndarray) -> dict:
    return {"mean": float(d.mean()), "se": float(d.std(ddof=1) / np.sqrt(len(d)))}


def paired(plant, linear, y) -> dict:
    """Per van score differences, plant minus regression (positive: the plant is worse)."""
    from driftdoe.calibration.predictive import CLASSES
    from driftdoe.calibration.probscores import rps

    d_rps = rps(plant.probabilities, y) - rps(linear.probabilities, y)
    d_log = linear.log_prob - plant.log_prob
    by = {c: {"n": int(np.sum(y == j)), "sum": float(d_rps[y == j].sum()),
              "mean": float(d_rps[y == j].mean())} for j, c in enumerate(CLASSES)}
    return {"rps": _paired(d_rps), "log_score": _paired(d_log), "rps_by_verdict": by}


def _power_sse(X, t, p: float, start: np.ndarray) -> float:
    from scipy.optimize import least_squares

    fit = least_squares(lambda b: np.abs(X @ b) ** (-p) - t, start, xtol=1e-12, ftol=1e-12)
    return float(fit.fun @ fit.fun)


def _dead_band(X, t, start: np.ndarray) -> dict:
    """A steering that holds part of the pull (Coulomb friction in the column, a dead band f):
    t = (|b0 + b.F| - f)^-1/2, f profiled from 0 to 0.9 of the smallest van's pull. Where every
    van's index has one sign, |b0 + b.F| - f is the constant-pull index with another intercept,
    so no f can change the law; the row says whether that is so."""
    from scipy.optimize import least_squares

    base = least_squares(lambda b: np.abs(X @ b) ** (-0.5) - t, start, xtol=1e-12, ftol=1e-12)
    index = X @ base.x
    best = None
    for frac in np.linspace(0.0, 0.9, 10):
        f = frac * float(np.abs(index).min())

        def resid(b, f=f):
            return np.maximum(np.abs(X @ b) - f, 1e-9) ** (-0.5) - t
        b0 = base.x.copy()
        b0[0] += np.sign(index[0]) * f  # the same van times: the intercept carries f
        fit = least_squares(resid, b0, xtol=1e-12, ftol=1e-12)
        sse = float(fit.fun @ fit.fun)
        if best is None or sse < best[0]:
            best = (sse, frac)
    return {"link": "t = (|b0 + b.F| - f)^-0.5, a steering dead band f (profiled)",
            "sse": best[0], "f_over_smallest_pull": float(best[1]),
            "vans_pulled_one_way": int(max((index > 0).sum(), (index < 0).sum()))}


def drift_law(F, t) -> list[dict]:
    """In-sample SSE of each link of the linear index b0 + b.F to the drift time."""
    from scipy.optimize import least_squares

    from driftdoe.calibration.validate import _constant_pull_fit
    from driftdoe.metrics.drift import DEFAULT_LANE_WIDTH_M

    X = np.column_stack([np.ones(len(t)), F])
    pull = _constant_pull_fit(F, t, np.arange(len(t))).x[:-1]  # the baseline's own search
    rows = []
    for p in LINK_POWERS:  # started from OLS of t^(-1/p), and for p = 1/2 from the baseline
        starts = [np.linalg.lstsq(X, t ** (-1.0 / p), rcond=None)[0]]
        if p == 0.5:
            starts.append(pull / (2.0 * DEFAULT_LANE_WIDTH_M))
        rows.append({"link": f"t = |b0 + b.F|^-{p:g}",
                     "sse": min(_power_sse(X, t, p, s) for s in starts)})
    rows.append(_dead_band(X, t, pull / (2.0 * DEFAULT_LANE_WIDTH_M)))
    b = np.linalg.lstsq(X, np.log(t), rcond=None)[0]
    fit = least_squares(lambda c: np.exp(X @ c) - t, b, xtol=1e-12, ftol=1e-12)
    rows.append({"link": "log t = b0 + b.F", "sse": float(fit.fun @ fit.fun)})
    r = t - X @ np.linalg.lstsq(X, t, rcond=None)[0]
    rows.append({"link": "t = b0 + b.F", "sse": float(r @ r)})
    best, sst = min(r["sse"] for r in rows), float(np.sum((t - t.mean()) ** 2))
    for row in rows:
        row["r2"] = 1.0 - row["sse"] / sst
        row["lr_vs_best"] = len(t) * float(np.log(row["sse"] / best))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=str(HERE / "loo_diagnosis_results.json"))
    args = ap.parse_args()
    from driftdoe.alignment import vehicle_parameters
    from driftdoe.calibration import posterior as post
    from driftdoe.calibration.fit import calibrate
    from driftdoe.calibration.fleet import Fleet
    from driftdoe.sim.session import PlantChoice

    road, t, F, y = roadtest_arrays()
    with PlantChoice().session() as session:
        cal = calibrate(Fleet(session, vehicle_parameters(road, "mirrored")), t)
    p = post.calibration_posterior(cal, t)
    out = {"spread": spread(p, cal, t, y), "linear_regression": _linear_loo(F, t, y),
           "noise_rivals": noise_rivals(cal, t, y),
           "residual_shape": residual_shape(cal, F, t, y), "drift_law": drift_law(F, t)}
    out["paired"] = paired(out["spread"]["as_validate"]["_pooled"],
                           out["linear_regression"]["_pooled"], y)
    for block in [*out["spread"].values(), out["linear_regression"]]:
        if isinstance(block, dict):
            block.pop("_pooled", None)
    Path(args.json).write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
