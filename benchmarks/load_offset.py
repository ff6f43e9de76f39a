"""A probe of a fitted lateral load asymmetry: the centre of gravity's lateral offset estimated
from the road test as a sixth fleet parameter, and the plant scored as `validate` scores it.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/load_offset.py [--json OUT.json]

The question. The road test's driver sits left of the centreline (0.0168 m of offset: 75 kg
0.37 m left of 1650 kg; README "A driver in the left seat"), and `benchmarks/driver_load.py`'s
profile found the least-squares fit improving with more offset, to 0.12 m. That is a fitted term
(it would take 150-200 kg.m of load nothing records), so the product sets the driver's offset
and estimates nothing more. This probe asks what estimating it would do to the two targets of
issue 16 the plant misses (LOO RPS below the linear regression's, 50 % coverage within 6
points), so that the choice can be made on the figures.

What it does, on the real plant (a real PlantSession and Fleet, the product's calibration and
posterior functions):

1. the product's calibration (five fleet parameters, the driver's offset set), and the same with
   `cg_lateral_offset` estimated too (search bounds +-0.3 m; physical range 0-0.03 m: the driver
   and a left-hand-drive van's left-side parts, battery, column and pedal box), both read
   mirrored; and the offset estimated under the as-printed rear reading (least squares only:
   does the data's choice of reading survive?);
2. the posterior (emcee on the linearised pulls, the default flat-topped scatter, the product's
   priors; the offset uniform on its search bounds). The least-squares point and the flat-
   topped posterior lie far apart on the crown-offset ridge, so the pulls are linearised again
   at the posterior mean (1 + p plant runs per van) and the posterior resampled, up to three
   times, until the linearisation check (the plant at 6 posterior draws against the linearised
   log-likelihood) is within 2.5 nats;
3. its PSIS-LOO pooled scores (RPS, Brier, log score, 50/80/90/95 % coverage), as `validate
   --cv loo` computes the plant's, with the vans of Pareto k above 0.7 refitted exactly
   (posterior.exact_loo_refits) for the elpd; per-van paired differences to the product's plant
   and to the linear regression on F1..F5 (its exact LOO).

Choosing to estimate the offset was prompted by these 65 vans (driver_load.py's profile), which
LOO does not account for. --true-loo adds, per mirrored model, the 65 calibrations without one
van, each with its own re-linearised posterior, and the van scored from its fold (as
`driftdoe validate` scores k-fold), against the same regression. Writes
benchmarks/load_offset_results.json (1 minute; with --true-loo about 30).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

OFFSET = "cg_lateral_offset"
CHECK_NATS = 2.5
RELINEARISE_MAX = 3


def offset_estimated():
    from driftdoe.calibration.fit import DEFAULT_ESTIMATED, Estimated

    return DEFAULT_ESTIMATED + (Estimated(
        OFFSET, -0.3, 0.3, 0.0168, "m", "the centre of gravity's lateral offset (+ left)",
        physical=(0.0, 0.03),
        source="the road test's driver (0.0168 m) and a left-hand-drive van's left-side parts"),)


def linearise_at(fleet, names, x, fixed):
    """The fleet's pulls at x and their Jacobian (posterior.plant_linearisation's forward
    differences, about x), as a Linearised."""
    from types import SimpleNamespace

    from driftdoe.calibration.posterior import Linearised, plant_linearisation

    x = np.asarray(x, float)
    pull, D = plant_linearisation(fleet, SimpleNamespace(names=[*names, "scale"], x0=x), fixed)
    return Linearised(list(names), x, pull, D)


def linearisation_gap(fleet, lin, p, fixed, t, idx, draws: int = 6) -> float:
    """The largest |log-likelihood of the plant - of the linearised pulls| of the vans `idx`
    (lin covers every van of the fleet) at `draws` posterior draws."""
    from driftdoe.metrics.road import signed_pull

    pick = np.random.default_rng(1).choice(len(p.draws), size=draws, replace=False)
    gaps = []
    for d in p.draws[pick]:
        exact = signed_pull(fleet.predict({**fixed, **dict(zip(lin.names, d[:-1]))}))[idx]
        gaps.append(abs(p.model.log_prob(t[idx], exact, d[-1]).sum()
                        - p.model.log_prob(t[idx], lin.take(idx).pulls(d[:-1]), d[-1]).sum()))
    return float(max(gaps))


def posterior_of(cal, fleet, t, *, train=None, seed: int = 1, **sampler):
    """The posterior of a calibration (on its training vans `train`, default all), re-
    linearised at its mean until the check holds; the Linearised returned covers every van."""
    from driftdoe.calibration import posterior as post

    idx = np.arange(len(t)) if train is None else np.asarray(train)
    model = post.noise_model(cal.x[-1])
    prior = post.calibration_prior(cal, model)
    names = list(cal.names[:-1])
    lin, steps = post.linearised(cal), []
    for i in range(RELINEARISE_MAX + 1):
        p = post.sample(lin.take(idx), model, t[idx], prior,
                        names=names + [post.scale_name(model)], seed=seed, **sampler)
        gap = linearisation_gap(fleet, lin, p, cal.fixed, t, idx)
        steps.append({"linearised_at": dict(zip(names, lin.x0.tolist())),
                      "check_max_log_likelihood_difference": gap})
        if gap <= CHECK_NATS or i == RELINEARISE_MAX:
            return p, lin, prior, steps
        lin = linearise_at(fleet, names, p.mean[:-1], cal.fixed)


def scored(p, lin, prior, t, y) -> tuple[dict, dict]:
    from driftdoe.calibration import posterior as post
    from driftdoe.calibration.predictive import predictive
    from loo_diagnosis import _loo_weights, _pooled_summary

    each, refits = post.elpd_loo_per_van(p, lin, t, prior)
    w, k = _loo_weights(p)
    s = _pooled_summary(predictive(p, lin.pull0, lin.dpull, weights=w), t, y)
    row = {"posterior": {"names": p.names, "mean": p.mean.tolist(), "sd": p.sd.tolist(),
                         "q05": p.quantiles()[0].tolist(), "q95": p.quantiles()[2].tolist(),
                         "r_hat_max": max(p.diagnostics["r_hat"].values())},
           "elpd_loo_psis": float(p.elpd_loo()[0]), "elpd_loo_refit_high_k": float(each.sum()),
           "pareto_k_max": float(k.max()), "refits": {str(i): v for i, v in refits.items()},
           "pooled_psis_loo": {"scores": s["scores"], "coverage": s["coverage"],
                               "pit_histogram": s["pit_histogram"]}}
    return row, {"pooled": s["_pooled"], "elpd": p.elpd_loo()[1], "elpd_refit": each}


def true_loo(fleet, t, y, estimated, fixed) -> dict:
    """65 calibrations, each without one van, each with its own posterior (FOLD_STEPS),
    re-linearised as above; the van's predictive from its fold, as `validate` does for k-fold."""
    from driftdoe.calibration import posterior as post
    from driftdoe.calibration.fit import calibrate
    from driftdoe.calibration.predictive import predictive
    from driftdoe.calibration.probvalidate import Pooled

    t0 = time.perf_counter()
    pooled, params, gaps = Pooled(len(t)), [], []
    for i in range(len(t)):
        tr, te = np.delete(np.arange(len(t)), i), np.array([i])
        cal = calibrate(fleet, t, train_index=tr, estimated=estimated, fixed=fixed)
        p, lin, _, steps = posterior_of(cal, fleet, t, train=tr, seed=1 + i, **post.FOLD_STEPS)
        pooled.fill(te, predictive(p, lin.pull0[te], lin.dpull[te]), t[te])
        params.append(p.mean.tolist())
        gaps.append(steps[-1]["check_max_log_likelihood_difference"])
    s = pooled.summary(y)
    return {"seconds": time.perf_counter() - t0, "scores": s["scores"],
            "coverage": s["coverage"], "pit_histogram": s["pit_histogram"],
            "posterior_mean_over_folds": {"min": np.min(params, 0).tolist(),
                                          "max": np.max(params, 0).tolist()},
            "linearisation_check_max_over_folds": float(max(gaps)), "_pooled": pooled}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=str(HERE / "load_offset_results.json"))
    ap.add_argument("--true-loo", action="store_true",
                    help="also 65 refits per model, each van from its own fold (~30 min)")
    args = ap.parse_args()
    import drift_reading
    from driftdoe.alignment import vehicle_parameters
    from driftdoe.calibration.fit import DEFAULT_ESTIMATED, calibrate
    from driftdoe.calibration.fleet import Fleet
    from driftdoe.sim.session import PlantChoice
    from loo_diagnosis import _linear_loo, roadtest_arrays

    t_start = time.perf_counter()
    road, t, F, y = roadtest_arrays()
    lin_reg = _linear_loo(F, t, y)
    reg = {"pooled": lin_reg.pop("_pooled")}
    rows, per = [], {}
    with PlantChoice().session() as session:
        for name, reading, estimated, fixed in [
                ("the product's plant (the driver's offset set)", "mirrored",
                 DEFAULT_ESTIMATED, None),
                ("the offset estimated", "mirrored", offset_estimated(), {}),
                ("the offset estimated, rear as printed", "as-printed", offset_estimated(), {})]:
            fleet = Fleet(session, vehicle_parameters(road, reading))
            t0 = time.perf_counter()
            cal = calibrate(fleet, t, estimated=estimated, fixed=fixed)
            e = t - cal.fit.predicted()
            row = {"model": name, "rear_sides": reading, "residual_sd_s": float(cal.fit.s),
                   "r2_in_sample": 1.0 - float(e @ e) / float(np.sum((t - t.mean()) ** 2)),
                   "parameters": cal.values, "flags": cal.flags()}
            if reading == "mirrored":
                p, lin, prior, steps = posterior_of(cal, fleet, t)
                more, per[name] = scored(p, lin, prior, t, y)
                row.update(more, linearisation=steps)
                row["versus_linear_regression"] = drift_reading.compare(per[name], reg, y)
                if len(per) > 1:
                    row["versus_product"] = drift_reading.compare(
                        per[name], next(iter(per.values())), y)
                if args.true_loo:
                    tl = true_loo(fleet, t, y, estimated, fixed)
                    tl_per = {"pooled": tl.pop("_pooled")}
                    tl["versus_linear_regression"] = drift_reading.compare(tl_per, reg, y)
                    if "true_loo" in per:
                        tl["versus_product"] = drift_reading.compare(tl_per, per["true_loo"], y)
                    else:
                        per["true_loo"] = tl_per
                    row["true_loo"] = tl
                    print(f"  true LOO: RPS {tl['scores']['rps']:.3f} in {tl['seconds']:.0f} s",
                          flush=True)
            row["seconds"] = time.perf_counter() - t0
            rows.append(row)
            sc = row.get("pooled_psis_loo", {}).get("scores", {})
            print(f"{name}: residual sd {cal.fit.s:.3f} s"
                  + (f", RPS {sc['rps']:.3f}, elpd {row['elpd_loo_refit_high_k']:.1f}"
                     if sc else ""), flush=True)
    out = {"rows": rows,
           "linear_regression_exact_loo": {"scores": lin_reg["scores"],
                                           "coverage": lin_reg["coverage"]},
           "seconds": time.perf_counter() - t_start,
           "load_average_1_5_15_min": os.getloadavg()}
    Path(args.json).write_text(json.dumps(out, indent=2, default=float))


if __name__ == "__main__":
    main()
