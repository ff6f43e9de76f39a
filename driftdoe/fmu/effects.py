"""What each side-to-side alignment difference does to drift, computed with the real FMU.

For each of the thesis' five factors (F1..F5 = LH - RH of front toe, front camber, front caster,
rear toe, rear camber) the vehicle is put at Table 3.10's nominal with that one difference set
to +window/2 and -window/2 (one side at its window's high end, the other at its low end), and
the drift time per lane change is reported with its direction. Also the corners of the
windows: every wheel at the low or high end of its window, a fixed random sample of them.
`base` holds fleet-wide values set on every run (a calibration's, see driftdoe.calibration).

    python -m driftdoe.fmu.effects          # the Markdown tables of fmus/README.md, for the
                                            # FMU defaults and data/calibration/roadtest.toml
"""

from __future__ import annotations

import numpy as np

from driftdoe.fmu.probe import PlantBench, drift_time

# factor -> (tolerances.csv row, left variable, right variable)
FACTORS = {
    "F1 front toe": ("front_toe", "toe_fl", "toe_fr"),
    "F2 front camber": ("front_camber", "camber_fl", "camber_fr"),
    "F3 front caster": ("front_caster", "caster_fl", "caster_fr"),
    "F4 rear toe": ("rear_toe", "toe_rl", "toe_rr"),
    "F5 rear camber": ("rear_camber", "camber_rl", "camber_rr"),
}


def _windows() -> dict[str, tuple[float, float, float]]:
    from driftdoe.data import load_tolerances

    tol = load_tolerances()
    return {row: (float(tol.loc[row, "nominal_deg"]), float(tol.loc[row, "low_deg"]),
                  float(tol.loc[row, "high_deg"])) for row in tol.index}


def single_factor_effects(bench: PlantBench, horizon_s: float = 30.0,
                          base: dict | None = None) -> list[dict]:
    """One row per factor and sign: the LH - RH difference and the signed drift time."""
    win = _windows()
    rows = []
    for factor, (row, left, right) in FACTORS.items():
        nominal, low, high = win[row]
        lo, hi = min(low, high), max(low, high)
        for sign in (+1, -1):
            p = {left: hi if sign > 0 else lo, right: lo if sign > 0 else hi}
            res = bench.run({**(base or {}), **p}, stop_time=horizon_s)
            t = drift_time(res)
            rows.append({"factor": factor, "difference_deg": p[left] - p[right],
                         "drift_time_s": abs(t), "direction": _direction(t, res["y"][-1]),
                         "y_end_m": float(res["y"][-1])})
    return rows


def corner_drift_times(bench: PlantBench, n: int = 16, seed: int = 3,
                       horizon_s: float = 30.0, base: dict | None = None) -> list[float]:
    """Signed drift times (+ left) at n random corners of the ten per-wheel windows."""
    win = _windows()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        p = {}
        for row, left, right in FACTORS.values():
            _, low, high = win[row]
            p[left] = (low, high)[rng.integers(2)]
            p[right] = (low, high)[rng.integers(2)]
        out.append(drift_time(bench.run({**(base or {}), **p}, stop_time=horizon_s)))
    return out


def _direction(t: float, y_end: float) -> str:
    if not np.isfinite(t):
        return "left" if y_end > 0 else "right"
    return "left" if t > 0 else "right"


def print_tables(bench: PlantBench, base: dict | None, label: str) -> None:
    print(f"\n{label}\n")
    print("| factor | LH - RH (deg) | drift time per lane (s) | direction | y at 30 s (m) |")
    print("| --- | --- | --- | --- | --- |")
    for r in single_factor_effects(bench, base=base):
        t = f"{r['drift_time_s']:.1f}" if np.isfinite(r["drift_time_s"]) else "> 30"
        print(f"| {r['factor']} | {r['difference_deg']:+.2f} | {t} | {r['direction']} "
              f"| {r['y_end_m']:+.1f} |")
    corners = np.array(corner_drift_times(bench, n=64, base=base))
    fin = np.abs(corners[np.isfinite(corners)])
    print(f"\ncorners: {len(corners)} sampled, {len(fin)} cross the lane in 30 s; "
          f"drift time min {fin.min():.1f} s, median {np.median(fin):.1f} s, "
          f"max {fin.max():.1f} s")


def main() -> None:
    from driftdoe.calibration import CALIBRATION_TOML, load_params

    bench = PlantBench()
    try:
        print_tables(bench, None, "FMU defaults (no crown)")
        if CALIBRATION_TOML.exists():
            values = {k: v for k, v in load_params(CALIBRATION_TOML).values.items()
                      if k != "road_crown"}  # the alignment alone: no test-road crown
            print_tables(bench, values, f"calibrated ({CALIBRATION_TOML.name}), no crown")
    finally:
        bench.close()


if __name__ == "__main__":
    main()
