"""What each side-to-side alignment difference does to drift, computed with the real FMU.

For each of the thesis' five factors (F1..F5 = LH - RH of front toe, front camber, front caster,
rear toe, rear camber) the vehicle is put at Table 3.10's nominal with that one difference set
to +window/2 and -window/2 (one side at its window's high end, the other at its low end), and
the drift time per lane change is reported with its direction. Also the corners of the
windows: every wheel at the low or high end of its window, a fixed random sample of them.
`base` holds fleet-wide values set on every run (a calibration's, see driftdoe.calibration).

The runs go through a driftdoe.sim.PlantSession run to the full horizon (EFFECTS_SETTINGS), so
that y at the horizon is there for every factor, crossing or not.

    python -m driftdoe.calibration.effects  # the Markdown tables of fmus/README.md, for the
                                            # FMU defaults and data/calibration/roadtest.toml
"""

from __future__ import annotations

import math

import numpy as np

from driftdoe import alignment
from driftdoe.sim.session import PlantSession
from driftdoe.sim.settings import SimSettings

EFFECTS_SETTINGS = SimSettings(stop_at_crossing=False)
FACTORS = {f"{f} {d.label}": (d.row, d.left, d.right) for f, d in alignment.DIFFERENCES.items()}


def _windows() -> dict[str, tuple[float, float, float]]:
    from driftdoe.data import load_tolerances

    tol = load_tolerances()
    return {row: (float(tol.loc[row, "nominal_deg"]), float(tol.loc[row, "low_deg"]),
                  float(tol.loc[row, "high_deg"])) for row in tol.index}


def _signed_time(record: dict) -> float:
    """Signed drift time per lane change (s, + left, - right); +-inf when not reached."""
    if record["censored"]:
        return math.copysign(math.inf, record["y_end_m"])
    t = float(record["drift_time_s"])
    return t if record["drift_direction"] == "left" else -t


def single_factor_effects(plant: PlantSession, base: dict | None = None) -> list[dict]:
    """One row per factor and sign: the LH - RH difference and the signed drift time."""
    win = _windows()
    jobs, labels = [], []
    for factor, (row, left, right) in FACTORS.items():
        _, low, high = win[row]
        lo, hi = min(low, high), max(low, high)
        for sign in (+1, -1):
            p = {left: hi if sign > 0 else lo, right: lo if sign > 0 else hi}
            jobs.append({**(base or {}), **p})
            labels.append((factor, p[left] - p[right]))
    rows = []
    for (factor, diff), rec in zip(labels, plant.run(jobs)):
        t = _signed_time(rec)
        rows.append({"factor": factor, "difference_deg": diff, "drift_time_s": abs(t),
                     "direction": "left" if t > 0 else "right",
                     "y_end_m": float(rec["y_end_m"])})
    return rows


def corner_drift_times(plant: PlantSession, n: int = 16, seed: int = 3,
                       base: dict | None = None) -> list[float]:
    """Signed drift times (+ left) at n random corners of the ten per-wheel windows."""
    win = _windows()
    rng = np.random.default_rng(seed)
    jobs = []
    for _ in range(n):
        p = {}
        for row, left, right in FACTORS.values():
            _, low, high = win[row]
            p[left] = (low, high)[rng.integers(2)]
            p[right] = (low, high)[rng.integers(2)]
        jobs.append({**(base or {}), **p})
    return [_signed_time(rec) for rec in plant.run(jobs)]


def print_tables(plant: PlantSession, base: dict | None, label: str) -> None:
    horizon = plant.settings.horizon_s
    print(f"\n{label}\n")
    print(f"| factor | LH - RH (deg) | drift time per lane (s) | direction | y at {horizon:g} s (m) |")
    print("| --- | --- | --- | --- | --- |")
    for r in single_factor_effects(plant, base=base):
        t = f"{r['drift_time_s']:.1f}" if np.isfinite(r["drift_time_s"]) else f"> {horizon:g}"
        print(f"| {r['factor']} | {r['difference_deg']:+.2f} | {t} | {r['direction']} "
              f"| {r['y_end_m']:+.1f} |")
    corners = np.array(corner_drift_times(plant, n=64, base=base))
    fin = np.abs(corners[np.isfinite(corners)])
    print(f"\ncorners: {len(corners)} sampled, {len(fin)} cross the lane in {horizon:g} s; "
          f"drift time min {fin.min():.1f} s, median {np.median(fin):.1f} s, "
          f"max {fin.max():.1f} s")


# What pulls every road-tested van alike, left out where a table shows the alignment alone: the
# fitted crown, the driver in the left seat (driftdoe.calibration.fit.ROADTEST_FIXED) and the
# fitted front trail asymmetry, which makes the nominal toe-in of every van pull left (on its own
# it is no side-to-side difference: it acts through the total front toe).
COMMON_PULL = ("road_crown", "cg_lateral_offset", "front_trail_asymmetry")


def main() -> None:
    from driftdoe.calibration import CALIBRATION_TOML, load_params

    with PlantSession(settings=EFFECTS_SETTINGS) as plant:
        print_tables(plant, None, "FMU defaults (no crown)")
        if CALIBRATION_TOML.exists():
            values = {k: v for k, v in load_params(CALIBRATION_TOML).values.items()
                      if k not in COMMON_PULL}  # the alignment alone
            print_tables(plant, values,
                         f"calibrated ({CALIBRATION_TOML.name}), no crown, no driver and "
                         "no trail asymmetry")


if __name__ == "__main__":
    main()
