"""A probe of a steering that sticks: the plant's LuGre friction switched on for the road test,
the calibration refitted at each level, as a physical kink in the drift law.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/steering_stick.py [--stiction 0.05 0.15 0.3]
        [--json OUT.json]

The question. README "How sure is it?" finds the road's times more elastic to the alignment
than the plant's constant-pull law, and rules out a dead band on the pull (with all 65 vans
pulling one way it is an intercept shift). A stiction on the steering is not that: a van whose
kingpin moment at release is below it keeps its steering at zero and drifts by the stick-fixed
pull alone (toe and thrust, no caster), a van above it steers until the moment falls to the
Coulomb level; the law then has a kink between the two groups, which could stretch the
spread of the times as the road does. The plant has the friction (fmus/README.md, item 4,
default off because the road's excitation dithers the rack); this probe asks the road test.

What it does: the product's least-squares calibration (driftdoe.calibration.fit.calibrate,
its estimated parameters, bounds and starts) of the 65 vans on the real plant, with the road
test's driver (ROADTEST_FIXED) and, at each level, `steering_stiction` = S,
`steering_friction` = 0.8 S (N.m at the steering wheel) and the 2.5 ms internal step the
friction needs (fmus/README.md, "Integration step"). Reported: the residual sd against the
printed times and the estimates, beside the calibration without friction.

Writes benchmarks/steering_stick_results.json (about 2 minutes).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

STICTION = (0.05, 0.15, 0.3)  # N.m at the steering wheel; alignment moments are 0.1-0.5
FRICTION_SHARE = 0.8  # Coulomb level / stiction
FRICTION_STEP_S = 0.0025


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stiction", type=float, nargs="*", default=list(STICTION))
    ap.add_argument("--json", default=str(HERE / "steering_stick_results.json"))
    args = ap.parse_args()
    from driftdoe.alignment import vehicle_parameters
    from driftdoe.calibration.fit import ROADTEST_FIXED, calibrate
    from driftdoe.calibration.fleet import Fleet
    from driftdoe.data import load_roadtest
    from driftdoe.sim.session import PlantChoice

    t_start = time.perf_counter()
    road = load_roadtest()
    t = road["drift_time_s"].to_numpy(float)
    rows = []
    with PlantChoice().session() as session:
        fleet = Fleet(session, vehicle_parameters(road, "mirrored"))
        for s in [0.0, *args.stiction]:
            fixed = dict(ROADTEST_FIXED)
            if s > 0:
                fixed.update({"steering_stiction": s, "steering_friction": FRICTION_SHARE * s,
                              "solver_step": FRICTION_STEP_S})
            t0 = time.perf_counter()
            cal = calibrate(fleet, t, fixed=fixed)
            rows.append({"steering_stiction_Nm": s, "steering_friction_Nm": FRICTION_SHARE * s,
                         "residual_sd_s": float(cal.fit.s), "parameters": cal.values,
                         "flags": sorted(cal.flags()), "seconds": time.perf_counter() - t0})
            print(f"stiction {s:g} N.m: residual sd {cal.fit.s:.3f} s", flush=True)
    out = {"rows": rows, "seconds": time.perf_counter() - t_start,
           "load_average_1_5_15_min": os.getloadavg()}
    Path(args.json).write_text(json.dumps(out, indent=2, default=float))


if __name__ == "__main__":
    main()
