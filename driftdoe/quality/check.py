"""Check vans off the line: will this van drift, and which tie-rod turn fixes it?

Input: an alignment-machine table, one row per van, with the road test's columns
(data/roadtest/vehicles.csv: front_toe_lh ... rear_camber_rh; `vehicle` as the van's id if
present; drift_time_s and any other column ignored). For each van the calibrated plant
(a PARAMS.toml, by default data/calibration/roadtest.toml) with its stored posterior gives:

- P(reject), P(acceptable), P(good) of the road test's printed time under the posterior
  predictive (driftdoe.calibration.predictive: the posterior's draws of the fleet parameters
  through the van's linearised pull, times the road's scatter and the stopwatch's reading);
- the drift time as the predictive median with its central 90 % interval, and the direction;
- the verdict: the most probable class, a tie going to the worse class (bands from
  data/thesis/verdicts.toml or another verdicts file; thesis section 3.1);
- the values outside the Table 3.10 windows;
- for a van that is not good (with a target P(good): below it), the tie-rod toe fix that raises
  P(good) most or the smallest that reaches the target (driftdoe.quality.toe_fix), with its
  probabilities after.

A calibration without [posterior] (written before the measurement model) is checked as before
(`_point_check`: the least-squares prediction, its 90 % prediction interval from the residual
variance and the covariance carried by a finite-difference Jacobian, the verdict of the
predicted time, the smallest toe change that makes the van good) with a note asking for
`driftdoe calibrate`: the probabilities need the posterior.

`check_vehicles` returns a CheckResult (check_result.py): the CLI and the pipeline's
vehicle-check stage render the same object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from driftdoe import alignment
from driftdoe.calibration.fit import prediction_interval
from driftdoe.calibration.fleet import Fleet
from driftdoe.calibration.params import ParamSet, flags
from driftdoe.errors import InputError, where
from driftdoe.metrics.road import ROAD_NOISE, road_time, road_time_jacobian, signed_pull
from driftdoe.quality.check_result import CheckResult, VanCheck
from driftdoe.sim.session import PlantChoice

LEVEL = 0.90
_FIX_ITERATIONS = 4


def read_alignments(path: str | Path) -> pd.DataFrame:
    """The alignment columns (and `vehicle`) of a CSV or Parquet table, checked: every value a
    number inside the plant's range for that wheel, every vehicle id present and unique."""
    from driftdoe.fmu.variables import plant_variables
    from driftdoe.tables import read_table

    table = read_table(path, "alignment")
    missing = [c for c in alignment.COLUMNS if c not in table.columns]
    if missing:
        raise InputError(f"{path}: missing column {missing[0]} (the alignment columns are "
                         f"those of data/roadtest/vehicles.csv: {', '.join(alignment.COLUMNS)})")
    if "vehicle" in table.columns:
        blank = table["vehicle"].isna() | (table["vehicle"].astype(str).str.strip() == "")
        if blank.any():
            row = int(np.flatnonzero(blank.to_numpy())[0])
            raise InputError(f"{where(path, row=row + 1, column='vehicle')}: empty cell; every "
                             "van needs an id (or leave the column out to number them 1, 2, ...)")
    out = pd.DataFrame({"vehicle": table["vehicle"] if "vehicle" in table.columns
                        else np.arange(1, len(table) + 1)})
    variables = plant_variables()
    for column in alignment.COLUMNS:
        values = pd.to_numeric(table[column], errors="coerce").to_numpy(float)
        bad = ~np.isfinite(values)
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raw = table[column].iloc[row]
            what = "empty cell" if pd.isna(raw) else f"{str(raw)!r} is not a number (degrees)"
            raise InputError(f"{where(path, row=row + 1, column=column)}: {what}")
        var = variables.get(alignment.BY_COLUMN[column].name)
        if var is not None and var.min is not None and var.max is not None:
            outside = (values < var.min) | (values > var.max)
            if outside.any():
                row = int(np.flatnonzero(outside)[0])
                raise InputError(f"{where(path, row=row + 1, column=column)}: {values[row]:g} "
                                 f"deg is outside the plant's range [{var.min:g}, {var.max:g}]")
        out[column] = values
    ids = out["vehicle"]
    if ids.duplicated().any():
        first = ids[ids.duplicated()].iloc[0]
        first = first.item() if hasattr(first, "item") else first
        raise InputError(f"{where(path, column='vehicle')}: vehicle {first!r} appears more "
                         "than once")
    return out


def _windows() -> dict[str, tuple[float, float]]:
    """Table 3.10 window of each road-test column (low, high), degrees."""
    from driftdoe.data import load_tolerances

    tol = load_tolerances()
    out = {}
    for column in alignment.COLUMNS:
        row = alignment.BY_COLUMN[column].row  # front_toe_lh -> front_toe
        lo, hi = float(tol.loc[row, "low_deg"]), float(tol.loc[row, "high_deg"])
        out[column] = (min(lo, hi), max(lo, hi))
    return out


@dataclass(frozen=True)
class Calibrated:
    """What a prediction needs from a params file: values, estimate covariance, residual sd."""

    values: dict
    names: list[str]  # estimated, in covariance order (road_noise_pull last)
    cov: np.ndarray
    s: float
    dof: int
    a_noise: float
    rear_sides: str
    fitted: dict = field(default_factory=dict)  # the file's flags: the fitted terms it rests on

    @classmethod
    def from_params(cls, params: ParamSet) -> "Calibrated":
        prov = params.provenance
        if not params.estimated or "residual_sd_s" not in prov or not params.covariance:
            raise InputError(f"{params.source}: not a calibration (no [parameters], residual sd "
                             "or covariance); write one with `driftdoe calibrate`")
        order = list(params.covariance.get("order", []))
        if not order or order[-1] != ROAD_NOISE or set(order[:-1]) - set(params.values):
            raise InputError(f"{params.source}, key covariance.order: expected the estimated "
                             f"parameters, then {ROAD_NOISE} last")
        return cls(values=dict(params.values), names=order,
                   cov=np.array(params.covariance["matrix"], float),
                   s=float(prov["residual_sd_s"]), dof=int(prov.get("dof", 1)),
                   a_noise=float(params.road.get("value", 0.0)),
                   rear_sides=str(prov.get("rear_sides", "as-printed")),
                   fitted=flags(params))


def _predict(plant: Fleet, cal: Calibrated, jobs: list[dict]):
    """Predicted time, interval and direction of each job (a van's FMU values)."""
    base = plant.run([{**j, **cal.values} for j in jobs])
    pull = signed_pull(base)
    plant_names = [n for n in cal.names if n != ROAD_NOISE]  # the calibration puts a_n last
    dpull = np.empty((len(jobs), len(plant_names)))
    for k, name in enumerate(plant_names):
        h = 1e-3 * max(abs(cal.values[name]), 0.1)
        moved = plant.run([{**j, **cal.values, name: cal.values[name] + h} for j in jobs])
        dpull[:, k] = (signed_pull(moved) - pull) / h
    jac = road_time_jacobian(pull, dpull, cal.a_noise)
    t, lo, hi = prediction_interval(road_time(pull, cal.a_noise), jac, cal.cov, cal.s, cal.dof,
                                    LEVEL)
    return t, lo, hi, base.direction, pull


def _toe_fixes(plant: Fleet, cal: Calibrated, jobs: list[dict], pull: np.ndarray,
               good_s: float, window: tuple[float, float]) -> list[dict | None]:
    """Smallest toe-difference change d (+d/2 left, -d/2 right) that makes each van good."""
    lane_width_m = plant.session.settings.lane_width_m
    target = 2.0 * lane_width_m / good_s ** 2  # the pull magnitude at exactly good_s
    reach = math.sqrt(max(target ** 2 - cal.a_noise ** 2, 0.0)) * 0.97  # a little inside

    def adjusted(job, d):
        return {**job, "toe_fl": job["toe_fl"] + d / 2, "toe_fr": job["toe_fr"] - d / 2}

    probe = 0.02
    moved = signed_pull(plant.run([{**adjusted(j, probe), **cal.values} for j in jobs]))
    slope = (moved - pull) / probe
    d = np.where(np.abs(slope) > 1e-9, (np.sign(pull) * reach - pull) / slope, np.nan)
    a = pull.copy()
    for _ in range(_FIX_ITERATIONS):  # secant steps on the plant itself
        todo = np.flatnonzero(np.isfinite(d))
        if not len(todo):
            break
        got = signed_pull(plant.run([{**adjusted(jobs[i], d[i]), **cal.values}
                                     for i in todo]))
        done = np.abs(got) <= math.sqrt(max(target ** 2 - cal.a_noise ** 2, 0.0))
        for i, g, ok in zip(todo, got, done):
            if ok:
                a[i] = g
                continue
            s = (g - pull[i]) / d[i] if d[i] != 0 else np.nan
            d[i] = (np.sign(pull[i]) * reach - pull[i]) / s if abs(s) > 1e-9 else np.nan
        if done.all():
            break
    fixes: list[dict | None] = []
    lo, hi = window
    for i, job in enumerate(jobs):
        t_after = float(road_time(a[i], cal.a_noise))
        if not np.isfinite(d[i]) or t_after < good_s:
            fixes.append(None)
            continue
        new = adjusted(job, d[i])
        if not (lo <= new["toe_fl"] <= hi and lo <= new["toe_fr"] <= hi):
            fixes.append(None)  # the change would leave the front-toe window
            continue
        fixes.append({"front_toe_lh": round(new["toe_fl"], 3),
                      "front_toe_rh": round(new["toe_fr"], 3),
                      "change_deg": {"front_toe_lh": round(d[i] / 2, 3),
                                     "front_toe_rh": round(-d[i] / 2, 3)},
                      "drift_time_s": t_after})
    return fixes


def check_vehicles(table: pd.DataFrame, params: ParamSet, *, verdicts: pd.DataFrame | None = None,
                   plant: PlantChoice | None = None, source: str | Path = "",
                   target_good: float | None = None, rear_sides: str | None = None,
                   on_run=None) -> CheckResult:
    """Every van of `table` checked (see the module's docstring); `source` names the file the
    table came from in the result's renderings. `target_good`: the toe fix is the smallest
    that reaches this P(good) (None: the one that raises P(good) most). `rear_sides`: how the
    table's rear LH/RH columns map to the plant's wheels (None: as the calibration read its
    road test; another reading is allowed, with a note, since the fit assumed that one).
    `on_run(1)` is called after each plant run (the CLI's progress line)."""
    from driftdoe.data import load_verdicts

    if target_good is not None and not 0.0 < target_good < 1.0:
        raise InputError(f"--target-good {target_good:g}: a probability between 0 and 1")
    cal = Calibrated.from_params(params)
    notes: tuple[str, ...] = ()
    if rear_sides is not None and alignment.check_rear_sides(rear_sides) != cal.rear_sides:
        notes = (f"--rear-sides {rear_sides}: {params.source} was calibrated on its road test "
                 f"read {cal.rear_sides}; the fleet parameters assume that reading",)
        cal = replace(cal, rear_sides=rear_sides)
    bands = verdicts if verdicts is not None else load_verdicts()
    if not params.posterior:
        if target_good is not None:
            raise InputError(f"{params.source}: --target-good needs the calibration's "
                             "[posterior] (rerun `driftdoe calibrate`)")
        result = _point_check(table, params, cal, bands, plant, source, on_run)
    else:
        result = _probabilistic_check(table, params, cal, bands, plant, source, target_good,
                                      on_run)
    return replace(result, rear_sides=cal.rear_sides, notes=notes + tuple(result.notes),
                   fitted_terms=dict(cal.fitted))


def _van(row, windows, rear_sides: str, **found) -> VanCheck:
    """A VanCheck of one table row: its id, the values outside the window (by column, with
    the plant's wheel under the reading) and `found`."""
    values = row._asdict()
    wheel = alignment.plant_names(rear_sides)
    outside = tuple({"parameter": c, "column": c, "plant_parameter": wheel[c],
                     "value": values[c], "low": windows[c][0], "high": windows[c][1]}
                    for c in alignment.COLUMNS if not windows[c][0] <= values[c] <= windows[c][1])
    vid = values["vehicle"]
    return VanCheck(vehicle=vid.item() if hasattr(vid, "item") else vid, out_of_window=outside,
                    **found)


def _probabilistic_check(table, params, cal, bands, plant, source, target,
                         on_run=None) -> CheckResult:
    """The check on the stored posterior: class probabilities, predictive median and interval,
    the verdict as the most probable class (ties to the worse: `_most_probable`)."""
    from driftdoe.calibration import posterior as posterior_mod
    from driftdoe.calibration.predictive import predictive
    from driftdoe.quality import toe_fix

    post = posterior_mod.from_params(params)
    names, thresholds = tuple(bands.index), tuple(float(x) for x in bands["min_s"].iloc[1:])
    windows = _windows()
    jobs = alignment.vehicle_parameters(table, cal.rear_sides)
    fixed = dict(params.values)
    with (plant or PlantChoice()).session() as session:
        session.on_run = on_run
        fleet = Fleet(session, jobs)
        pull, dpull = posterior_mod.plant_linearisation(fleet, post, fixed)
        direction = fleet.predict({**fixed, **dict(zip(post.names[:-1],
                                                       map(float, post.x0)))}).direction
        pred = predictive(post, pull, dpull)
        probs = pred.class_probabilities(thresholds)
        verdict_of = _most_probable(probs, names)
        need = [i for i in range(len(jobs))
                if (probs[i, -1] < target if target is not None else verdict_of[i] != names[-1])]
        found = toe_fix.toe_fixes(session, post, fixed, [jobs[i] for i in need], pull[need],
                                  dpull[need], good_s=thresholds[-1],
                                  window=windows["front_toe_lh"], target=target)
    fixes = _render_fixes(post, [jobs[i] for i in need], found, names, thresholds, target)
    fixes = {i: f for i, f in zip(need, fixes) if f is not None}
    t, (lo, hi) = pred.median(), pred.interval(LEVEL)
    vans = [_van(row, windows, cal.rear_sides, drift_time_s=float(t[i]),
                 interval_s=(float(lo[i]), float(hi[i])),
                 direction=str(direction[i]), verdict=verdict_of[i], toe_fix=fixes.get(i),
                 probabilities=_named(probs[i], names))
            for i, row in enumerate(table.itertuples(index=False))]
    return CheckResult(vans=vans, level=LEVEL, source=str(source),
                       calibration=str(params.source or ""), bands=bands,
                       expected=_named(probs.mean(axis=0), names),
                       expected_interval=_replicated(pred, thresholds, names),
                       target_good=target, noise_model=post.model.name)


def _most_probable(probs: np.ndarray, names: tuple[str, ...]) -> list[str]:
    """The most probable class of each row; a tie goes to the worse class (the first: the
    classes run reject, acceptable, good), so that a van is never called better on a tie."""
    return [names[k] for k in np.argmax(probs, axis=1)]


def _named(p, names) -> dict[str, float]:
    return {k: float(v) for k, v in zip(names, p)}


REPLICATES = 4000


def _replicated(pred, thresholds, names, seed: int = 1) -> dict[str, list[float]]:
    """The central LEVEL interval of each class's share over replicated road tests of the
    same vans (a parameter draw, then each van's road run, per replicate)."""
    printed = pred.sample(np.random.default_rng(seed), REPLICATES)
    cls = np.searchsorted(np.asarray(thresholds), printed, side="right")
    shares = np.stack([(cls == k).mean(axis=1) for k in range(len(names))], axis=1)
    q = np.quantile(shares, [0.5 - LEVEL / 2, 0.5 + LEVEL / 2], axis=0)
    return {k: [float(q[0, j]), float(q[1, j])] for j, k in enumerate(names)}


def _render_fixes(post, jobs, found, names, thresholds, target) -> list[dict | None]:
    """The fixes as the JSON shows them: the toe settings and changes, the predictive median
    and class probabilities after (and whether the target is reached)."""
    from driftdoe.quality import toe_fix

    done = [f for f in found if f is not None]
    if not done:
        return [None] * len(found)
    pred = toe_fix.after(post, done)
    probs, t = pred.class_probabilities(thresholds), pred.median()
    out, k = [], 0
    for job, f in zip(jobs, found):
        if f is None:
            out.append(None)
            continue
        new = toe_fix.adjusted(job, f["d"])
        fix = {"front_toe_lh": round(new["toe_fl"], 3), "front_toe_rh": round(new["toe_fr"], 3),
               "change_deg": {"front_toe_lh": round(f["d"] / 2, 3),
                              "front_toe_rh": round(-f["d"] / 2, 3)},
               "drift_time_s": float(t[k]), "probabilities": _named(probs[k], names)}
        if target is not None:
            fix.update(target_good=target, reaches_target=bool(probs[k, -1] >= target))
        out.append(fix)
        k += 1
    return out


def _point_check(table, params, cal, bands, plant, source, on_run=None) -> CheckResult:
    """A calibration without [posterior] (written before issue 16): today's predicted time and
    interval, the verdict of the predicted time, no probabilities, and a note saying so."""
    from driftdoe.data import verdict

    good_s = float(bands.loc["good", "min_s"])
    windows = _windows()
    jobs = alignment.vehicle_parameters(table, cal.rear_sides)
    with (plant or PlantChoice()).session() as session:
        session.on_run = on_run
        plant = Fleet(session, jobs)
        t, lo, hi, direction, pull = _predict(plant, cal, jobs)
        verdict_of = [verdict(x, bands) for x in t]
        need = [i for i, v in enumerate(verdict_of) if v != "good"]
        fixes = dict(zip(need, _toe_fixes(plant, cal, [jobs[i] for i in need], pull[need],
                                          good_s, windows["front_toe_lh"]))) if need else {}
    vans = [_van(row, windows, cal.rear_sides, drift_time_s=float(t[i]),
                 interval_s=(float(lo[i]), float(hi[i])),
                 direction=str(direction[i]), verdict=verdict_of[i], toe_fix=fixes.get(i))
            for i, row in enumerate(table.itertuples(index=False))]
    note = (f"{params.source}: no [posterior] (a calibration from before the road's measurement "
            "model): verdicts of the predicted time, no probabilities; rerun `driftdoe "
            "calibrate` for them")
    return CheckResult(vans=vans, level=LEVEL, source=str(source),
                       calibration=str(params.source or ""), bands=bands, notes=(note,))
