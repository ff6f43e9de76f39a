"""A probe of a fitted drift law: the plant's time bent by a power link, a model discrepancy in
the manner of Kennedy & O'Hagan (2001, J. R. Stat. Soc. B 63: 425-464), calibrated and scored
as the plant is.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/drift_link.py [--gamma 1.5 2 3]
        [--pivot 4 5 6 7 9] [--json OUT.json]

The question. README "How sure is it?" finds the road's times respond to the alignment more
evenly than the constant-pull law t = sqrt(2W / |a|) the plant drifts by (a free link of the
linear index fits best as |.|^-0.75 to log-linear), that no mechanism tried gives that law, and
that the plant loses to the linear regression on the verdicts' RPS. If the law is what the
plant lacks, a fitted law should close the gap. This probe fits one: the road model's time m of
a pull (driftdoe.metrics.road.road_time) becomes

    t = t_p (m / t_p)^gamma,

gamma = 1 the plant's law; gamma = 2 is the |a|^-1 link, gamma = 2p the |a|^-p link; the pivot
t_p is the time the link leaves alone. It is not physics: a term like it in the product would
be a fitted term, flagged as the crown is.

What changes, and what does not. As benchmarks/drift_reading.py (whose `score_reading` scores
every row here): the real plant through a real PlantSession and Fleet, the product's least-
squares calibration (driftdoe.calibration.fit.calibrate) refitted under each link, then the
posterior (on the linearised pulls, checked against the plant at 6 draws), its PSIS-LOO elpd
(exact refits where Pareto k > 0.7) and the pooled PSIS-LOO RPS, Brier, log score and coverage.
The link patches road_time and its Jacobian where driftdoe.calibration.fit, .metrics.road and
.metrics.roadnoise imported them; no product code changes. Each row is scored under two
measurement models: the product's default (flat-topped seconds, truncated) and the normal
scatter in seconds (truncated), since the flat-topped shape could be the law's misfit seen as
noise. The grid (gamma x pivot) is profiled by the least-squares objective; the best cell of
each gamma is scored. Choosing gamma and t_p on these 65 vans flatters the link's LOO scores a
little (two parameters chosen by the data they are scored on).

Writes benchmarks/drift_link_results.json (about 5 minutes).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

GAMMAS = (1.5, 2.0, 3.0)
PIVOTS = (4.0, 5.0, 6.0, 7.0, 9.0)
NOISES = (("flat-topped seconds", "floor"), ("normal seconds", "floor"))


@contextlib.contextmanager
def link(gamma: float | None, pivot_s: float):
    """Inside: the road model's time of a pull is t_p (m / t_p)^gamma (None: the product's)."""
    if gamma is None:
        yield
        return
    from drift_reading import road_time_as
    from driftdoe.metrics import road
    from driftdoe.metrics.drift import DEFAULT_LANE_WIDTH_M

    plant_time, plant_jacobian = road.road_time, road.road_time_jacobian

    def rt(pull, a_noise, lane_width_m=DEFAULT_LANE_WIDTH_M):
        return pivot_s * (plant_time(pull, a_noise, lane_width_m) / pivot_s) ** gamma

    def rj(pull, dpull, a_noise, lane_width_m=DEFAULT_LANE_WIDTH_M):  # chain rule through m
        m = plant_time(pull, a_noise, lane_width_m)
        return (gamma * rt(pull, a_noise, lane_width_m) / m)[:, None] * plant_jacobian(
            pull, dpull, a_noise, lane_width_m)

    with road_time_as(rt, rj):
        yield


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gamma", type=float, nargs="*", default=list(GAMMAS))
    ap.add_argument("--pivot", type=float, nargs="*", default=list(PIVOTS))
    ap.add_argument("--json", default=str(HERE / "drift_link_results.json"))
    args = ap.parse_args()
    import drift_reading
    from driftdoe.alignment import vehicle_parameters
    from driftdoe.calibration.fit import calibrate
    from driftdoe.calibration.fleet import Fleet
    from driftdoe.sim.session import PlantChoice
    from loo_diagnosis import _linear_loo, roadtest_arrays

    t_start = time.perf_counter()
    road, t, F, y = roadtest_arrays()
    vehicles = vehicle_parameters(road, "mirrored")
    n = len(t)

    profile, cals = [], {}
    with PlantChoice().session() as session:
        fleet = Fleet(session, vehicles)
        for gamma, pivot in [(None, 0.0)] + [(g, p) for g in args.gamma for p in args.pivot]:
            t0 = time.perf_counter()
            with link(gamma, pivot):
                cal = calibrate(fleet, t)
                sse = drift_reading.sse_of(None, cal, t)
            cals[(gamma, pivot)] = cal
            profile.append({"gamma": gamma or 1.0, "pivot_s": pivot if gamma else None,
                            "sse": sse, "residual_sd_s": float(cal.fit.s),
                            "parameters": cal.values, "flags": cal.flags(),
                            "seconds": time.perf_counter() - t0})
            print(f"calibrated gamma={gamma or 1:g} pivot={pivot:g}: s={cal.fit.s:.3f}",
                  flush=True)
    sse_plant = profile[0]["sse"]
    for r in profile:
        r["lr_vs_plant_law"] = n * float(np.log(r["sse"] / sse_plant))
    best = [(None, 0.0)] + [min(((g, p) for p in args.pivot),
                                key=lambda gp: next(r["sse"] for r in profile
                                                    if r["gamma"] == gp[0]
                                                    and r["pivot_s"] == gp[1]))
                            for g in args.gamma]

    lin = _linear_loo(F, t, y)
    lin_per = {"pooled": lin.pop("_pooled")}
    rows = []
    for noise in NOISES:
        drift_reading.NOISE = noise
        base = None
        for gamma, pivot in best:
            with link(gamma, pivot):
                row, extra = drift_reading.score_reading(None, cals[(gamma, pivot)], vehicles,
                                                         t, y)
            row.update({"reading": None, "noise_model": f"{noise[0]}, {noise[1]}",
                        "gamma": gamma or 1.0, "pivot_s": pivot if gamma else None})
            base = base or extra
            row["versus_plant_law"] = (None if gamma is None
                                       else drift_reading.compare(extra, base, y))
            row["versus_linear_regression"] = drift_reading.compare(extra, lin_per, y)
            rows.append(row)
            sc = row["pooled_psis_loo"]["scores"]
            print(f"scored {noise[0]} gamma={gamma or 1:g} pivot={pivot:g}: elpd "
                  f"{row['elpd_loo_refit_high_k']:.2f} rps {sc['rps']:.3f}", flush=True)

    out = {"hypothesis": "the road time is the plant's bent by a fitted power link, "
                         "t = t_p (m / t_p)^gamma (a model discrepancy, not physics)",
           "profile": profile, "scored": rows,
           "linear_regression_exact_loo": {"scores": lin["scores"], "coverage": lin["coverage"]},
           "seconds": time.perf_counter() - t_start,
           "load_average_1_5_15_min": os.getloadavg()}
    Path(args.json).write_text(json.dumps(out, indent=2, default=float))
    print(json.dumps([{k: r[k] for k in ("noise_model", "gamma", "pivot_s", "residual_sd_s",
                                         "elpd_loo_refit_high_k", "pareto_k_max")}
                      | r["pooled_psis_loo"]["scores"]
                      | {"cov50": r["pooled_psis_loo"]["coverage"]["0.5"],
                         "lin_max_dll": r["linearisation_check"]
                         ["max_log_likelihood_difference"]} for r in rows], indent=1))


if __name__ == "__main__":
    main()
