"""Leave-one-out by exact refits: each van's calibration and posterior without it, 65 of each,
the van scored from its own fold (as `driftdoe validate --cv kfold:65` scores it), for the
product's six fleet parameters, the five before the front trail asymmetry, and the six under a
rival noise model; each against the linear regression on F1..F5 on the same vans.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/exact_loo.py [--models six,five,student]

Why: `validate --cv loo` scores the plant by PSIS-LOO on the all-van posterior, refitting exactly
only the vans of Pareto k above 0.7. Under the flat-topped scatter two vans (19 and 48) that PSIS
scores moderately cost 12-15 nats when truly held out, which moves the log score by 0.4 a van;
these refits are the check. The folds' posteriors are `posterior.FOLD_STEPS` chains re-linearised
at their mean until the linearisation check holds (benchmarks/load_offset.py, `true_loo`).

Models (README, "How sure is it?", "The same held out by exact refits"):
- `six`: the product (DEFAULT_ESTIMATED, the default noise model);
- `five`: DEFAULT_ESTIMATED without front_trail_asymmetry (its value 0);
- `student`: the six under Student t_4 in seconds, rounded (the best rival by PSIS on the six).

Writes benchmarks/exact_loo_results.json (about 8 minutes a model on the 2 cores).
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

STUDENT = ("student seconds", "round")


def _with_noise(family_reading):
    """posterior.noise_model with `family_reading` as its default, for the refits' posteriors."""
    from driftdoe.calibration import posterior as post

    original = post.noise_model

    def noise_model(a_floor, family_reading=family_reading):
        return original(a_floor, family_reading)

    post.noise_model = noise_model
    return original


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default="six,five,student")
    ap.add_argument("--json", default=str(HERE / "exact_loo_results.json"))
    args = ap.parse_args()
    import drift_reading
    import load_offset
    from driftdoe.alignment import vehicle_parameters
    from driftdoe.calibration import posterior as post
    from driftdoe.calibration.fit import DEFAULT_ESTIMATED
    from driftdoe.calibration.fleet import Fleet
    from driftdoe.sim.session import PlantChoice
    from loo_diagnosis import _linear_loo, roadtest_arrays

    road, t, F, y = roadtest_arrays()
    reg = _linear_loo(F, t, y)
    reg_per = {"pooled": reg.pop("_pooled")}
    five = tuple(e for e in DEFAULT_ESTIMATED if e.name != "front_trail_asymmetry")
    models = {"six": (DEFAULT_ESTIMATED, None), "five": (five, None),
              "student": (DEFAULT_ESTIMATED, STUDENT)}
    out = {"linear_regression": {"scores": reg["scores"], "coverage": reg["coverage"]},
           "models": {}}
    per = {}
    with PlantChoice().session() as session:
        fleet = Fleet(session, vehicle_parameters(road, "mirrored"))
        for name in args.models.split(","):
            estimated, noise = models[name]
            original = _with_noise(noise) if noise else None
            try:
                tl = load_offset.true_loo(fleet, t, y, estimated, None)
            finally:
                if original is not None:
                    post.noise_model = original
            pooled = tl.pop("_pooled")
            per[name] = {"pooled": pooled}
            log_score = -np.asarray(pooled.log_prob, float)
            worst = np.argsort(log_score)[::-1][:4]
            tl["noise_model"] = " ".join(noise) if noise else " ".join(post.DEFAULT_NOISE)
            tl["worst_vans"] = [{"vehicle": int(i + 1), "printed_s": float(t[i]),
                                 "log_score": float(log_score[i]),
                                 "median_s": float(pooled.median[i])} for i in worst]
            tl["log_score_per_van"] = log_score.tolist()
            tl["versus_linear_regression"] = drift_reading.compare(per[name], reg_per, y)
            if name != "six" and "six" in per:
                tl["versus_six"] = drift_reading.compare(per[name], per["six"], y)
            out["models"][name] = tl
            print(f"{name}: RPS {tl['scores']['rps']:.3f}, log score "
                  f"{tl['scores']['log_score']:.3f}, coverage "
                  + "/".join(f"{100 * v:.0f}" for v in tl["coverage"].values())
                  + f" ({tl['seconds']:.0f} s)", flush=True)
    out["load_average_1_5_15_min"] = os.getloadavg()
    out["recorded"] = time.strftime("%Y-%m-%d")
    Path(args.json).write_text(json.dumps(out, indent=2, default=float))


if __name__ == "__main__":
    main()
