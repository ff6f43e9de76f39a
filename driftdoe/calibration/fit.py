"""Calibration of the plant's fleet-wide parameters against road-tested drift times.

What is estimated: the few parameters the road tests leave open and that are the same for every
van of the fleet (the test road's crown, the steering's centring stiffness, the rear axle steer
per degree of rear camber difference, the tyres' camber torque and pneumatic trail scales), and
the road's own random pull. Nothing per vehicle: each van's own alignment is its measured one.

The road's pull. The road model (driftdoe.metrics.road) reads each van's plant run as an
equivalent constant pull a and predicts the road-test time t_road = sqrt(2 W / sqrt(a^2 + a_n^2)),
a_n the road's RMS random pull, estimated here with the plant's parameters; t_road is finite
where a van's alignment pull crosses zero (the plant then says "infinitely long"; the road says
"about sqrt(2 W / a_n)"). Without a_n, fits on seconds generalised badly: a few held-out vans
were predicted at 40 s or censored. With a_n estimated, the objective is least squares
on seconds, the scale the verdicts (7 s, 10 s) and the thesis' R-sq live on; the printed times
are whole seconds, and their rounding (sd 0.29 s) is part of the residual.

Search: scipy.optimize.least_squares (trust-region reflective, within physical bounds), the
plant's Jacobian by forward differences (one plant run of every van per parameter), a_n's
column analytic. Multi-start by screening: the objective is evaluated at every start (the
crown's two signs are separate basins: the fleet drifting left or right) and the search runs
from the best. The starts do not depend on the data, so a cross-validation fold starts where the
full calibration did, and the plant runs at the starts are shared between folds through the
Fleet cache.

Uncertainty: the Jacobian covariance s^2 (J'J)^-1 at the optimum, s^2 = SSE / (n - p). The
predicted times are close to linear in these parameters over their uncertainty, the optimiser
has J already, and a bootstrap or MCMC would cost hundreds of calibrations of 65 plant runs
each; `driftdoe validate` shows the spread of each estimate over its folds beside it.
Prediction intervals add the residual variance s^2 (road noise and what the plant misses) to
the parameters' g' cov g, Student t with n - p degrees of freedom.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from driftdoe.calibration.fleet import Fleet
from driftdoe.metrics.road import (ROAD_NOISE, RoadRuns, road_time, road_time_jacobian,
                                   signed_pull)

OBJECTIVE = ("least squares of measured - predicted drift time (s per lane change); predicted "
             "= sqrt(2W / sqrt(a^2 + a_n^2)), a the plant's pull, a_n the road's RMS pull")
ROAD_NOISE_BOUNDS = (1e-4, 0.2)
ROAD_NOISE_START = 0.02
ROAD_NOISE_PHYSICAL = (0.0, 0.05)
ROAD_NOISE_SOURCE = ("a crown varying by up to 0.3 deg along the road (g sin 0.3 deg = 0.05 "
                     "m/s^2) with gusts and pressure differences inside it")


def prediction_interval(t, jac: np.ndarray, cov: np.ndarray, s: float, dof: int,
                        level: float = 0.90) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t and its `level` prediction interval: residual variance s^2 plus the parameters'
    g' cov g (g = the vehicle's row of jac), Student t with dof degrees of freedom."""
    from scipy.stats import t as student_t  # here: scipy.stats costs 0.5 s to import

    var = s ** 2 + np.einsum("ij,jk,ik->i", jac, cov, jac)
    half = student_t.ppf(0.5 + level / 2.0, max(dof, 1)) * np.sqrt(var)
    return t, np.maximum(t - half, 0.0), t + half


@dataclass(frozen=True)
class Estimated:
    """One fleet-wide parameter to estimate: search bounds, start and unit, and the range
    physics allows (with its source). A value outside that range, or at a search bound, is
    flagged in `calibrate`'s output and the calibration file; `outside` says what such a value
    means for the answers that rest on it."""

    name: str
    low: float
    high: float
    start: float
    unit: str
    why: str
    physical: tuple[float, float] = (-np.inf, np.inf)
    source: str = ""
    outside: str = ""
    physical_value: float | None = None  # the one value physics gives, where it gives one


# Search bounds are wide enough to let the road test speak; the physical ranges and their
# sources: fmus/README.md, "Calibrated parameters: physical ranges".
DEFAULT_ESTIMATED = (
    Estimated("road_crown", -2.0, 2.0, 0.0, "deg",
              "the fleet's common pull, carried as a test-road cross-slope",
              physical=(0.0, 0.0), physical_value=0.0,
              source="the thesis, section 3.1: the vans are driven 'in the test road that has "
                     "no camber angle'",
              outside="a pull every van shares, carried by a crown the test road does not "
                      "have: tyre conicity or ply steer common to the fitted tyres, a steering "
                      "or assist offset (each the same on every van, so confounded with a "
                      "crown); every drift time's level rests on it, and vans on another road "
                      "or tyre share it only if they share its cause"),
    Estimated("steering_centring_stiffness", 0.0, 20.0, 1.5, "N.m/rad",
              "how far a kingpin-moment imbalance turns the released steering",
              physical=(0.0, 0.3),
              source="hands off, a hydraulic rack's torsion bar is in series with a free "
                     "steering wheel and carries no torque, so no body-fixed spring acts "
                     "(physics audit, section 2); 0.3 N.m/rad allows for valve and seal preload",
              outside="an empirical centring beyond the plant's steering kinematics (the "
                      "kingpin lift and trails): the released steering's answer to a caster or "
                      "camber difference rests on it"),
    Estimated("rear_axle_steer_coupling", -3.0, 3.0, 0.0, "deg/deg",
              "leaf-spring axle steer per degree of half the rear camber difference",
              physical=(0.0, 0.10), physical_value=0.066,
              source="roll steer of the leaf axle from the thesis' Table 2.3: the axle (x "
                     "4410.5, z 400.0 mm) swings about the front eye (3716.5, 354.16): slope "
                     "45.8 / 694 = 0.066 deg/deg; the rear half to the shackle (4967.84, 457.23)"
                     ": 0.103",
              outside="an empirical coupling, many times the leaf geometry's roll steer: "
                      "the rear-camber answer (F5's pull) rests on it, not on a known mechanism "
                      "(fmus/README.md, 'Rear camber: what was tried')"),
    Estimated("tyre_camber_torque_scale", 0.0, 2.0, 1.0, "1",
              "camber aligning torque of the 195/65R15 against the PAC2002 source set",
              physical=(0.5, 1.2),
              source="the PAC2002 185/80R14 source set (scale 1: 4.9 N.m/deg at 4.85 kN); "
                     "another car-size Magic Formula set 2.6 N.m/deg (scale 0.53; physics "
                     "audit, table)",
              outside="the tyres' camber torque switched off in effect: the front camber pull "
                      "rests on camber thrust alone"),
    Estimated("tyre_trail_scale", 0.3, 1.5, 0.59, "1",
              "pneumatic trail (17-86 mm at 4.85 kN), the tyres' resistance to a steering turn",
              physical=(0.31, 0.79),
              source="pneumatic trail at zero slip 18-45 mm at 4.85 kN (57.3 mm per unit of "
                     "scale): a brush model's contact length / 6 gives 18-22 mm for a "
                     "195/65R15 at 2.5-2.8 bar, published PAC2002 car and van sets 33-45 mm",
              outside="a pneumatic trail outside what tyres of the size have"),
    Estimated("front_trail_asymmetry", -0.6, 0.6, 0.0, "1",
              "left-right split of the front tyres' pneumatic trails, (1 + a) left and (1 - a) "
              "right: what the toe forces' kingpin moments leave uncancelled",
              physical=(-0.03, 0.03), physical_value=0.0,
              source="mirror-symmetric tyres and suspension give 0 (the driver's load is the "
                     "plant's own, through the wheel loads); the aligning-moment scatter between "
                     "two tyres of one build, a few per cent, is random per van and averages out "
                     "over a fleet",
              outside="an empirical left-right asymmetry of the front tyres' aligning moments "
                      "about their steering axes: it carries the road test's answer to the total "
                      "front toe (about +7 s per degree of toe-in; README, 'The total front toe'), "
                      "which no mechanism of the plant gives at a plausible size (a front-left "
                      "wheel 1.8 kN heavier than the right would); every answer that moves the "
                      "total front toe rests on it, and vans with other tyres or steering share it "
                      "only if they share its cause"),
)
# How the road test loaded every van, as plant values set on each of its runs (a --params file
# may override them): a driver in the left seat of a left-hand-drive van (thesis, section 3.1:
# the vans are driven on the plant's test road, Kocaeli, Turkey). The plant's test mass (1650 kg)
# already counts the driver; here he sits where he sat. 75 kg is the driver of the EU's mass in
# running order (Regulation (EU) No 1230/2012); 0.37 m off the centreline is an estimate for a
# 1.8 m wide cab, not a measurement. fmus/README.md, "A driver in the left seat".
DRIVER_MASS_KG, DRIVER_SEAT_OFFSET_M, TEST_MASS_KG = 75.0, 0.37, 1650.0
ROADTEST_FIXED = {"cg_lateral_offset": DRIVER_MASS_KG * DRIVER_SEAT_OFFSET_M / TEST_MASS_KG}
ROADTEST_FIXED_SOURCE = ("cg_lateral_offset: a 75 kg driver (EU mass in running order) in the "
                         "left seat, 0.37 m off the centreline (estimated), of 1650 kg")


# The crown's sign decides which way the fleet drifts: a start on each side.
DEFAULT_STARTS = ({"road_crown": 0.5}, {"road_crown": -0.5})


@dataclass
class TimeFit:
    """A least-squares fit of a pull model (the plant, or a baseline) to drift times."""

    x: np.ndarray  # the model's parameters, then a_n last
    cov: np.ndarray
    s: float  # residual sd (s)
    dof: int
    pull: np.ndarray  # signed pull at x, every vehicle
    jac: np.ndarray  # d t_road / d x at x, every vehicle
    train_index: np.ndarray
    evaluations: int
    dpull: np.ndarray | None = None  # d pull / d x at x (no a_n column), every vehicle

    @property
    def a_noise(self) -> float:
        return float(self.x[-1])

    def predicted(self) -> np.ndarray:
        return road_time(self.pull, self.a_noise)

    def interval(self, level: float = 0.90) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Predicted drift time and its `level` prediction interval (s), every vehicle."""
        return prediction_interval(self.predicted(), self.jac, self.cov, self.s, self.dof,
                                   level)


def fit_times(pull: Callable[[np.ndarray], np.ndarray], starts: list[np.ndarray],
              lo: np.ndarray, hi: np.ndarray, scale: np.ndarray, t_measured: np.ndarray,
              train_index: np.ndarray, *,
              pull_jacobian: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None
              ) -> TimeFit:
    """Least squares of t_measured[train_index] - road_time(pull(x), a_n) over (x, a_n)."""
    idx = np.asarray(train_index)
    t_obs = np.asarray(t_measured, float)
    lo = np.append(lo, ROAD_NOISE_BOUNDS[0])
    hi = np.append(hi, ROAD_NOISE_BOUNDS[1])
    scale = np.append(scale, ROAD_NOISE_START)
    count = [0]
    memo: dict[bytes, np.ndarray] = {}

    def pull_at(x) -> np.ndarray:
        key = np.asarray(x, float).tobytes()
        if key not in memo:
            count[0] += 1
            memo[key] = np.asarray(pull(np.asarray(x, float)), float)
        return memo[key]

    def residuals(v):
        return t_obs[idx] - road_time(pull_at(v[:-1])[idx], v[-1])

    def dpull(x, a):
        if pull_jacobian is not None:
            return pull_jacobian(x, a)
        J = np.empty((len(a), len(x)))
        for j in range(len(x)):
            h = 1e-3 * scale[j]
            step = h if x[j] + h <= hi[j] else -h
            xj = x.copy()
            xj[j] += step
            J[:, j] = (pull_at(xj) - a) / step
        return J

    def jac_all(v):
        """d t_road / d v for every vehicle: chain rule through the pull, a_n analytic."""
        x, an = v[:-1], v[-1]
        a = pull_at(x)
        return road_time_jacobian(a, dpull(x, a), an)

    scored = []
    for x0 in starts:
        v0 = np.clip(np.append(x0, ROAD_NOISE_START), lo, hi)
        scored.append((float(np.sum(residuals(v0) ** 2)), v0))
    v0 = min(scored, key=lambda c: c[0])[1]
    from scipy.optimize import least_squares

    fit = least_squares(residuals, v0, jac=lambda v: -jac_all(v)[idx], bounds=(lo, hi),
                        x_scale=scale, xtol=1e-3, ftol=1e-3, gtol=1e-8)
    D = dpull(fit.x[:-1], pull_at(fit.x[:-1]))  # the pull Jacobian, kept for the posterior
    J = road_time_jacobian(pull_at(fit.x[:-1]), D, fit.x[-1])
    dof = max(len(idx) - len(fit.x), 1)
    s2 = float(np.sum(fit.fun ** 2) / dof)
    cov = s2 * np.linalg.pinv(J[idx].T @ J[idx])
    return TimeFit(x=fit.x, cov=cov, s=float(np.sqrt(s2)), dof=dof, pull=pull_at(fit.x[:-1]),
                   jac=J, train_index=idx, evaluations=count[0], dpull=D)


@dataclass
class Calibration:
    """The plant's estimate, its covariance and the fit on the training vehicles."""

    names: list[str]  # the plant's parameters, then road_noise_pull
    bounds: list[tuple[float, float]]
    fit: TimeFit
    prediction: RoadRuns  # the plant at the estimate, every vehicle of the fleet
    starts: list[dict]
    fixed: dict = field(default_factory=dict)
    estimated: tuple[Estimated, ...] = ()

    @property
    def x(self) -> np.ndarray:
        return self.fit.x

    @property
    def cov(self) -> np.ndarray:
        return self.fit.cov

    @property
    def values(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, self.fit.x)}

    @property
    def plant_values(self) -> dict[str, float | bool]:
        """What to set on the FMU: the fixed values and the estimated plant parameters."""
        return {**self.fixed, **{n: v for n, v in self.values.items() if n != ROAD_NOISE}}

    @property
    def sd(self) -> np.ndarray:
        return np.sqrt(np.clip(np.diag(self.fit.cov), 0.0, None))

    def at_bound(self) -> list[str]:
        return [n for n, v, (lo, hi) in zip(self.names, self.fit.x, self.bounds)
                if min(v - lo, hi - v) <= 1e-3 * (hi - lo)]

    def outside_physical(self) -> list[str]:
        ranges = {e.name: e.physical for e in self.estimated}
        ranges[ROAD_NOISE] = ROAD_NOISE_PHYSICAL
        return [n for n, v in self.values.items()
                if n in ranges and not ranges[n][0] <= v <= ranges[n][1]]

    def flags(self) -> dict[str, str]:
        """Per flagged parameter, one sentence: at a search bound, outside its physical range
        (and what that means for the answers resting on it)."""
        info = {e.name: e for e in self.estimated}
        bound, outside = set(self.at_bound()), set(self.outside_physical())
        out = {}
        for name, value in self.values.items():
            e = info.get(name)
            unit = (f" {e.unit}" if e.unit != "1" else "") if e else " m/s^2"
            words = []
            if name in bound:
                words.append(f"{name} = {value:.3g}{unit} is at its search bound")
            if name in outside:
                lo, hi = e.physical if e else ROAD_NOISE_PHYSICAL
                words.append(f"{name} = {value:.3g}{unit} is outside its physical range "
                             f"[{lo:g}, {hi:g}]" + (f": {e.outside}" if e and e.outside else ""))
            if words:
                out[name] = "; ".join(words)
        return out

    def interval(self, level: float = 0.90):
        return self.fit.interval(level)


def _x_scale(est: tuple[Estimated, ...]) -> np.ndarray:
    return np.array([max(0.1 * (e.high - e.low), 1e-3) for e in est])


def calibrate(plant: Fleet, t_measured: np.ndarray, *,
              train_index: np.ndarray | None = None,
              estimated: tuple[Estimated, ...] = DEFAULT_ESTIMATED,
              starts: tuple[dict, ...] = DEFAULT_STARTS,
              fixed: dict | None = None) -> Calibration:
    """Estimate `estimated` and the road's pull on the vehicles at `train_index` (default all).
    `fixed`: values set on every run, default the road test's own (ROADTEST_FIXED: its driver);
    a caller's dict replaces them whole."""
    fixed = dict(ROADTEST_FIXED if fixed is None else fixed)
    t_measured = np.asarray(t_measured, float)
    idx = np.arange(len(t_measured)) if train_index is None else np.asarray(train_index)
    names = [e.name for e in estimated]
    lo = np.array([e.low for e in estimated])
    hi = np.array([e.high for e in estimated])

    def values(x) -> dict:
        return {**fixed, **{n: float(v) for n, v in zip(names, x)}}

    x0s = [np.clip(np.array([s.get(e.name, e.start) for e in estimated], float), lo, hi)
           for s in starts]
    fit = fit_times(lambda x: signed_pull(plant.predict(values(x))), x0s, lo, hi,
                    _x_scale(estimated), t_measured, idx)
    return Calibration(names=names + [ROAD_NOISE],
                       bounds=list(zip(lo.tolist(), hi.tolist())) + [ROAD_NOISE_BOUNDS],
                       fit=fit, prediction=plant.predict(values(fit.x[:-1])),
                       starts=[dict(s) for s in starts], fixed=fixed, estimated=estimated)
