"""The total front toe: what the road test says it does to the drift time, and what the plant
does with it.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/total_toe.py [--json OUT.json]

The thesis' statistics (and the plant's validation) read the alignment as five side-to-side
differences F1..F5 (LH - RH), the parameters a symmetric van pulls by. The ten wheel values also
carry five sums, S1..S5 (LH + RH: the total front toe, the front cambers' sum, ...), which pull
nothing on a symmetric van. This probe asks the 65 road-tested vans whether the sums matter,
and the calibrated plant whether it knows:

1. the road test alone: the linear regression of the printed time on F1..F5 against the one on
   the ten wheel values (F1..F5 and S1..S5), its partial F test, and each coefficient with its t;
2. the shipped plant (data/calibration/roadtest.toml, every value of the file, the road test's
   driver, mirrored rear reading; the road model's expected time): its residuals against the
   printed times regressed on S1..S5, and on S1 alone; and the same for the calibration of the
   five fleet parameters before `front_trail_asymmetry` ("the five": DEFAULT_ESTIMATED without
   it, the asymmetry 0), where the finding was made;
3. the plant's own answer to the total front toe: each van's expected time with both front toes
   raised by 0.05 deg (S1 + 0.1 deg), against the van as measured, in seconds per degree of S1,
   for the shipped calibration and for the five;
4. the same residual regression on S1 for the five with the CG's lateral offset estimated too
   (benchmarks/load_offset.py's term), whose left-heavy van couples the toe forces' kingpin
   moments to the total toe;
5. a centring that grows with the total toe: the five with `steering_centring_stiffness` per van
   max(0, K0 + k (S1 - 0.13 deg)), K0 and k estimated in its place (ToeCentringFleet);
6. a load asymmetry on the front axle alone (the toe forces are the front wheels'): the five
   with `front_axle_lateral_offset` (plant 1.2.0) estimated too, the driver's offset set as the
   product sets it;
7. the fleet's common pull carried by something other than a crown (the five with road_crown
   replaced by one fleet value of: a steering-wheel torque, a residual aligning torque on both
   front tyres, a residual (ply-steer) force on all four tyres, a side wind): does the plant's
   total-toe answer depend on what the common pull is?
8. the five with `front_trail_asymmetry` (plant 1.3.0) estimated: the product's calibration.

Writes benchmarks/total_toe_results.json (about a minute).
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

PAIRS = (("front_toe_lh", "front_toe_rh"), ("front_camber_lh", "front_camber_rh"),
         ("front_caster_lh", "front_caster_rh"), ("rear_toe_lh", "rear_toe_rh"),
         ("rear_camber_lh", "rear_camber_rh"))
TOE_STEP_DEG = 0.05  # on each front wheel: S1 + 0.1 deg


S1_REF_DEG = 0.13  # the fleet's mean total front toe
ASYMMETRY = "front_trail_asymmetry"
# item 7: a fleet value spread over the FMU variables it sets, with its search bound
CARRIERS = {"steering-wheel torque (N.m)": ({"driver_torque": 1.0}, 2.0),
            "residual aligning torque, both front tyres (N.m)":
                ({"residual_torque_fl": 1.0, "residual_torque_fr": 1.0}, 20.0),
            "residual force, all four tyres (N at 3.8 kN)":
                ({f"residual_force_{w}": 1.0 for w in ("fl", "fr", "rl", "rr")}, 300.0),
            "side wind (N)": ({"wind_force": 1.0}, 300.0)}


def five():
    """The five fleet parameters of the calibration before front_trail_asymmetry."""
    from driftdoe.calibration.fit import DEFAULT_ESTIMATED

    return tuple(e for e in DEFAULT_ESTIMATED if e.name != ASYMMETRY)


def carrier_fleet(session, vehicles, carrier: dict):
    """A Fleet whose runs spread the fleet value "common_pull" over the FMU variables of
    `carrier` (a Fleet of its own per carrier: a Fleet keeps its predictions by value)."""
    from driftdoe.calibration.fleet import Fleet

    class CarrierFleet(Fleet):
        def run(self, jobs):
            out = []
            for job in jobs:
                job = dict(job)
                v = job.pop("common_pull", None)
                if v is not None:
                    job.update({n: w * v for n, w in carrier.items()})
                out.append(job)
            return self.session.road(out)

    return CarrierFleet(session, vehicles)


def carriers(session, vehicles, t, S) -> dict:
    from driftdoe.calibration.fit import Estimated, calibrate

    out = {}
    for label, (spread, bound) in CARRIERS.items():
        fleet = carrier_fleet(session, vehicles, spread)
        estimated = tuple(e for e in five() if e.name != "road_crown") + (
            Estimated("common_pull", -bound, bound, 0.0, "", label),)
        cal = calibrate(fleet, t, estimated=estimated,
                        starts=({"common_pull": bound / 20}, {"common_pull": -bound / 20}))
        out[label] = {"parameters": cal.values, "residual_sd_s": float(cal.fit.s),
                      **residual_on_sums(t - cal.fit.predicted(), S)}
    return out


def toe_centring_fleet(session, vehicles, s1):
    """A Fleet whose runs take the centring of each van from the fleet parameters centring_K0
    and centring_per_toe and its total toe s1 (the estimated centring replaced)."""
    from driftdoe.calibration.fleet import Fleet

    class ToeCentringFleet(Fleet):
        def run(self, jobs):
            out = []
            for i, job in enumerate(jobs):
                job = dict(job)
                k0, k = job.pop("centring_K0", None), job.pop("centring_per_toe", None)
                if k0 is not None:
                    job["steering_centring_stiffness"] = max(
                        0.0, k0 + k * (s1[i % len(s1)] - S1_REF_DEG))
                out.append(job)
            return self.session.road(out)

    return ToeCentringFleet(session, vehicles)


def front_offset_estimated():
    from driftdoe.calibration.fit import Estimated

    return five() + (Estimated(
        "front_axle_lateral_offset", -0.3, 0.3, 0.0, "m",
        "the front axle's load centre left of the centreline beyond the driver's offset",
        physical=(0.0, 0.05), source="a powertrain, battery and pedal box on the left"),)


def toe_centring(session, vehicles, t, s1) -> dict:
    from driftdoe.calibration.fit import DEFAULT_STARTS, Estimated, calibrate

    centring = "steering_centring_stiffness"
    estimated = tuple(e for e in five() if e.name != centring) + (
        Estimated("centring_K0", 0.0, 20.0, 0.8, "N.m/rad", "centring at S1 = 0.13 deg"),
        Estimated("centring_per_toe", -50.0, 50.0, 0.0, "N.m/rad/deg",
                  "centring per degree of total front toe"))
    starts = tuple({("centring_K0" if k == centring else k): v for k, v in st.items()}
                   for st in DEFAULT_STARTS)
    cal = calibrate(toe_centring_fleet(session, vehicles, s1), t, estimated=estimated,
                    starts=starts)
    return cal


def _coefficients(fit) -> dict:
    return {n: {"coef": float(fit.params[n]), "se": float(fit.bse[n]), "t": float(fit.tvalues[n])}
            for n in fit.params.index}


def regressions(road, t) -> dict:
    """The road test alone: t on F1..F5, and on F1..F5 with S1..S5."""
    import pandas as pd
    import statsmodels.api as sm

    F = pd.DataFrame({f"F{i + 1}": road[a] - road[b] for i, (a, b) in enumerate(PAIRS)})
    S = pd.DataFrame({f"S{i + 1}": road[a] + road[b] for i, (a, b) in enumerate(PAIRS)})
    five = sm.OLS(t, sm.add_constant(F)).fit()
    ten = sm.OLS(t, sm.add_constant(pd.concat([F, S], axis=1))).fit()
    f, p, df = ten.compare_f_test(five)
    return {"F_only": {"r2": float(five.rsquared), "residual_sd_s": float(np.sqrt(five.scale))},
            "F_and_S": {"r2": float(ten.rsquared), "residual_sd_s": float(np.sqrt(ten.scale)),
                        "coefficients": _coefficients(ten)},
            "partial_F_test_of_S": {"F": float(f), "p": float(p), "df": float(df)},
            "S_spread_sd_deg": {c: float(S[c].std(ddof=1)) for c in S},
            "S1_mean_deg": float(S["S1"].mean())}, S


def residual_on_sums(e, S) -> dict:
    import statsmodels.api as sm

    all_s = sm.OLS(e, sm.add_constant(S)).fit()
    s1 = sm.OLS(e, sm.add_constant(S["S1"])).fit()
    return {"on_S1_to_S5": {"r2": float(all_s.rsquared), "coefficients": _coefficients(all_s)},
            "on_S1": {"slope_s_per_deg": float(s1.params["S1"]), "se": float(s1.bse["S1"]),
                      "t": float(s1.tvalues["S1"]), "r2": float(s1.rsquared),
                      "residual_sd_after_s": float(np.sqrt(s1.scale))}}


def own_answer(session, road, raised, values, a_n) -> dict:
    """Item 3: each van's expected time with S1 + 2 TOE_STEP_DEG against as measured."""
    from driftdoe.alignment import vehicle_parameters
    from driftdoe.calibration.fleet import Fleet
    from driftdoe.metrics.road import road_time, signed_pull

    def times(r):
        return road_time(signed_pull(Fleet(session, vehicle_parameters(r, "mirrored"))
                                     .predict(values)), a_n)

    base = times(road)
    per_deg = (times(raised) - base) / (2 * TOE_STEP_DEG)
    return base, {"median": float(np.median(per_deg)), "min": float(per_deg.min()),
                  "max": float(per_deg.max())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=str(HERE / "total_toe_results.json"))
    args = ap.parse_args()
    from driftdoe.alignment import vehicle_parameters
    from driftdoe.calibration import CALIBRATION_TOML, load_params
    from driftdoe.calibration.fit import calibrate
    from driftdoe.calibration.fleet import Fleet
    from driftdoe.sim.session import PlantChoice
    from load_offset import offset_estimated
    from loo_diagnosis import roadtest_arrays

    t_start = time.perf_counter()
    road, t, _, _ = roadtest_arrays()
    out, S = regressions(road, t)
    params = load_params(CALIBRATION_TOML)
    raised = road.copy()
    raised[["front_toe_lh", "front_toe_rh"]] += TOE_STEP_DEG
    with PlantChoice().session() as session:
        fleet = Fleet(session, vehicle_parameters(road, "mirrored"))
        plant, own = own_answer(session, road, raised, dict(params.values),
                                float(params.road.get("value", 0.0)))
        out["shipped_plant"] = {"residual_sd_s": float(np.std(t - plant, ddof=1)),
                                **residual_on_sums(t - plant, S), "own_s_per_deg_of_S1": own}
        base = calibrate(fleet, t, estimated=five())
        _, own5 = own_answer(session, road, raised, base.plant_values, float(base.fit.x[-1]))
        out["five"] = {"parameters": base.values, "residual_sd_s": float(base.fit.s),
                       **residual_on_sums(t - base.fit.predicted(), S),
                       "own_s_per_deg_of_S1": own5}
        cal = calibrate(fleet, t, estimated=five() + offset_estimated()[-1:], fixed={})
        out["offset_estimated"] = {"cg_lateral_offset_m": cal.values["cg_lateral_offset"],
                                   "residual_sd_s": float(cal.fit.s),
                                   **residual_on_sums(t - cal.fit.predicted(), S)}
        centred = toe_centring(session, vehicle_parameters(road, "mirrored"), t,
                               S["S1"].to_numpy())
        out["toe_centring"] = {"parameters": centred.values,
                               "residual_sd_s": float(centred.fit.s),
                               **residual_on_sums(t - centred.fit.predicted(), S)}
        front = calibrate(fleet, t, estimated=front_offset_estimated())
        out["front_axle_offset_estimated"] = {
            "front_axle_lateral_offset_m": front.values["front_axle_lateral_offset"],
            "parameters": front.values, "residual_sd_s": float(front.fit.s),
            **residual_on_sums(t - front.fit.predicted(), S)}
        out["common_pull_carriers"] = carriers(session, vehicle_parameters(road, "mirrored"),
                                               t, S)
        asym = calibrate(fleet, t)  # the product's: the five and the asymmetry
        out["trail_asymmetry_estimated"] = {
            "front_trail_asymmetry": asym.values[ASYMMETRY], "parameters": asym.values,
            "residual_sd_s": float(asym.fit.s), **residual_on_sums(t - asym.fit.predicted(), S)}
    out["seconds"] = time.perf_counter() - t_start
    out["load_average_1_5_15_min"] = os.getloadavg()
    Path(args.json).write_text(json.dumps(out, indent=2))
    r, sp, f5 = out["F_and_S"]["coefficients"]["S1"], out["shipped_plant"], out["five"]

    def left(key):
        row = out[key]
        return f"residual sd {row['residual_sd_s']:.3f} s, {row['on_S1']['slope_s_per_deg']:+.2f} s/deg left"

    print(f"road: S1 {r['coef']:+.2f} s/deg (t {r['t']:.1f}); partial F of S1..S5 "
          f"{out['partial_F_test_of_S']['F']:.1f} (p {out['partial_F_test_of_S']['p']:.1e})")
    print(f"shipped plant: residual on S1 {sp['on_S1']['slope_s_per_deg']:+.2f} s/deg "
          f"(t {sp['on_S1']['t']:.1f}), its own {sp['own_s_per_deg_of_S1']['median']:+.2f} s/deg")
    print(f"the five: residual on S1 {f5['on_S1']['slope_s_per_deg']:+.2f} s/deg "
          f"(t {f5['on_S1']['t']:.1f}, R-sq {f5['on_S1']['r2']:.2f}), its own "
          f"{f5['own_s_per_deg_of_S1']['median']:+.2f} s/deg")
    print(f"offset estimated ({cal.values['cg_lateral_offset']:.3f} m): {left('offset_estimated')}")
    print(f"toe centring (k {centred.values['centring_per_toe']:+.2f} N.m/rad/deg): "
          f"{left('toe_centring')}")
    print(f"front-axle offset ({front.values['front_axle_lateral_offset']:.3f} m): "
          f"{left('front_axle_offset_estimated')}")
    for label, row in out["common_pull_carriers"].items():
        print(f"common pull as {label} ({row['parameters']['common_pull']:+.3g}): residual sd "
              f"{row['residual_sd_s']:.3f} s, {row['on_S1']['slope_s_per_deg']:+.2f} s/deg left")
    print(f"trail asymmetry ({asym.values[ASYMMETRY]:.3f}): {left('trail_asymmetry_estimated')}")


if __name__ == "__main__":
    main()
