"""The road test's measurement model: what the stopwatch records for a van, given its pull.

driftdoe.metrics.road turns a plant run into a van's signed pull a. The road test does not record
the time of that pull: every run meets its own crown, wind and tyre state, and the time is
printed in whole seconds. A NoiseModel says how: it is a distribution of the true road time T
given a and one scale, and a reading of the stopwatch (`round`: the nearest second, T in
[k - 0.5, k + 0.5) prints k; `floor`: the seconds elapsed, T in [k, k + 1) prints k). The
probability of a printed k is the interval likelihood P(lo_k <= T < hi_k), in closed form.

The rivals (README, "How sure is it?", says which the road test chooses and why):

- `random pull`: a pull eps ~ N(0, s^2) per run is added to the van's, T = sqrt(2W / |a + eps|).
  Its scatter in seconds grows as t^3 (a long drift is a small pull, easily pushed); the road
  model's expected time sqrt(2W / sqrt(a^2 + a_n^2)) is the time of its RMS pull with a_n = s.
- `normal seconds`: T ~ N(m, s^2) around the road model's time m (a_n of the least-squares fit
  only keeps a zero-pull van finite): the scatter the least-squares calibration assumes.
- `log-normal seconds`: log T ~ N(log m, s^2), a scatter proportional to the time.
- `student seconds`: T ~ m + s t_4, the normal one with heavy tails (a few outlying runs).
- `flat-topped seconds`: T ~ m + s G, G the generalised normal of shape FLAT_SHAPE = 4 (density
  proportional to exp(-|g|^4), excess kurtosis -0.81): a scatter flatter than the normal, with
  light tails. The least-squares plant's residuals are that shape (excess kurtosis -0.98, 35 %
  of them within +-0.674 sd where a normal puts 50 %; benchmarks/loo_diagnosis.py), which is
  why it is a rival; the shape is fixed in advance from those in-sample residuals, not fitted
  (the free generalised normal's shape there is 5), so its leave-one-out score is a little
  flattering to it. Its scale s is the generalised normal's (sd = 0.58 s).

Every function broadcasts: pulls (..., n) against scales (..., 1), so one call scores every van
under every posterior draw.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from driftdoe.metrics.drift import DEFAULT_LANE_WIDTH_M
from driftdoe.metrics.road import road_time

READINGS = ("round", "floor")
STUDENT_DOF = 4.0
FLAT_SHAPE = 4.0
_FLAT_A = 1.0 / FLAT_SHAPE
_TINY = 1e-300


def _between(cdf_lo, cdf_hi, sf_lo, sf_hi) -> np.ndarray:
    """P(lo <= X < hi) from a CDF and a survival function without cancellation in the upper
    tail (where both CDFs are near 1, the survival functions are not)."""
    upper = cdf_lo > 0.5
    return np.where(upper, sf_lo - sf_hi, cdf_hi - cdf_lo)


def _normal_between(z_lo, z_hi) -> np.ndarray:
    return _between(special.ndtr(z_lo), special.ndtr(z_hi), special.ndtr(-z_lo),
                    special.ndtr(-z_hi))


def _flat_table(dz: float, zmax: float) -> np.ndarray:
    """The cubic Hermite interpolant of log P(G >= z) (G the generalised normal of shape
    FLAT_SHAPE) on z = 0, dz, ...: per grid interval the coefficients (c3, c2, c1, c0) of
    c0 + c1 t + c2 t^2 + c3 t^3, t in [0, 1) across it, from log Q and its derivative per grid
    step (-f/Q dz) at both ends, for `_flat_far`'s Horner evaluation."""
    z = np.arange(0.0, zmax + 2.5 * dz, dz)
    log_q = np.log(0.5 * special.gammaincc(_FLAT_A, z ** FLAT_SHAPE))
    log_f = np.log(FLAT_SHAPE / (2.0 * special.gamma(_FLAT_A))) - z ** FLAT_SHAPE
    dlog_q = -np.exp(log_f - log_q) * dz
    q0, q1, d0, d1 = log_q[:-1], log_q[1:], dlog_q[:-1], dlog_q[1:]
    return np.stack([2.0 * (q0 - q1) + d0 + d1, 3.0 * (q1 - q0) - 2.0 * d0 - d1, d0, q0])


_FLAT_DZ, _FLAT_ZMAX = 1.0 / 512, 5.0  # beyond 5, Q < 1e-272: scipy's gamma on those few
_FLAT_C3, _FLAT_C2, _FLAT_C1, _FLAT_C0 = _flat_table(_FLAT_DZ, _FLAT_ZMAX)


def _flat_far(x) -> np.ndarray:
    """P(G >= x) for x >= 0 (G the generalised normal of shape FLAT_SHAPE): its log interpolated
    by cubic Hermite on a 1/512 grid (relative error under 1e-11, tests/test_roadnoise.py),
    evaluated in Horner form in place: as fast as the normal's ndtr where scipy's incomplete
    gamma is 25 times slower; the posterior, the toe fix's grid and the window's shares evaluate
    it tens of millions of times."""
    x = np.asarray(x, float)
    if x.ndim == 0:  # the in-place Horner steps need an array
        return _flat_far(x.reshape(1))[0]
    u = np.minimum(x, _FLAT_ZMAX) * (1.0 / _FLAT_DZ)
    bad = np.isnan(u)
    any_bad = bool(bad.any())
    if any_bad:
        u = np.where(bad, 0.0, u)
    i = u.astype(np.intp)
    t = u - i
    y = _FLAT_C3.take(i)
    for c in (_FLAT_C2, _FLAT_C1, _FLAT_C0):
        y *= t
        y += c.take(i)
    out = np.exp(y, out=y)
    big = x > _FLAT_ZMAX
    if big.any():
        out = np.where(big, 0.5 * special.gammaincc(_FLAT_A, np.where(big, x, 0.0) ** FLAT_SHAPE),
                       out)
    return np.where(bad, np.nan, out) if any_bad else out


def _flat_tails(z) -> tuple[np.ndarray, np.ndarray]:
    """(P(G < z), P(G >= z)) of the generalised normal of shape FLAT_SHAPE, each from its own
    tail's survival function (no cancellation near 0 or 1)."""
    z = np.asarray(z, float)
    far = _flat_far(np.abs(z))  # beyond |z| on one side
    near = 1.0 - far
    return np.where(z < 0, far, near), np.where(z > 0, far, near)


@dataclass(frozen=True)
class NoiseModel:
    """A distribution of the road time T given a van's pull and a scale, and a reading."""

    family: str  # "random pull", "normal seconds", "log-normal seconds", "student seconds",
    # "flat-topped seconds"
    reading: str = "round"
    a_floor: float = 0.0  # a_n of the seconds models' location (0 for the random pull)
    lane_width_m: float = DEFAULT_LANE_WIDTH_M

    def __post_init__(self) -> None:
        if self.family not in FAMILIES:
            raise ValueError(f"noise family {self.family!r}: expected one of {sorted(FAMILIES)}")
        if self.reading not in READINGS:
            raise ValueError(f"reading {self.reading!r}: expected one of {READINGS}")

    @property
    def name(self) -> str:
        return f"{self.family}, {'rounded' if self.reading == 'round' else 'truncated'}"

    @property
    def scale_unit(self) -> str:
        return FAMILIES[self.family][0]

    @property
    def scale_bounds(self) -> tuple[float, float]:
        return FAMILIES[self.family][1]

    # ---------------------------------------------------------------- the true time T
    def location(self, pull) -> np.ndarray:
        """The seconds models' centre: the road model's time of the pull."""
        return road_time(pull, self.a_floor, self.lane_width_m)

    def cdf(self, t_s, pull, scale) -> np.ndarray:
        """P(T < t_s)."""
        return self._tails(t_s, pull, scale)[0]

    def _below(self, t_s, pull, scale, location=None) -> np.ndarray:
        """P(T < t) alone, as `_tails` gives it (the same floats), with the seconds models'
        centre `location` (the road time of `pull`) passed in where a caller evaluates many t
        on the same pulls (a quantile's bisection)."""
        if self.family == "random pull":
            return self._tails(t_s, pull, scale)[0]
        t, s = np.asarray(t_s, float), np.asarray(scale, float)
        m = self.location(np.asarray(pull, float)) if location is None else location
        if self.family == "normal seconds":
            return special.ndtr((t - m) / s)
        if self.family == "log-normal seconds":
            with np.errstate(divide="ignore"):
                return special.ndtr((np.log(np.maximum(t, 0.0)) - np.log(m)) / s)
        if self.family == "flat-topped seconds":
            return _flat_tails((t - m) / s)[0]
        return special.stdtr(STUDENT_DOF, (t - m) / s)

    def _tails(self, t_s, pull, scale) -> tuple[np.ndarray, np.ndarray]:
        """(P(T < t), P(T >= t)), each accurate in its own tail."""
        t = np.asarray(t_s, float)
        a, s = np.asarray(pull, float), np.asarray(scale, float)
        if self.family == "random pull":
            # T < t  <=>  |a + eps| > c = 2W / t^2
            with np.errstate(divide="ignore"):
                c = np.where(t > 0, 2.0 * self.lane_width_m / np.maximum(t, 0.0) ** 2, np.inf)
            below = special.ndtr((-c - a) / s) + special.ndtr((a - c) / s)
            return below, _normal_between((-c - a) / s, (c - a) / s)
        m = self.location(a)
        if self.family == "normal seconds":
            z = (t - m) / s
            return special.ndtr(z), special.ndtr(-z)
        if self.family == "log-normal seconds":
            with np.errstate(divide="ignore"):
                z = (np.log(np.maximum(t, 0.0)) - np.log(m)) / s
            return special.ndtr(z), special.ndtr(-z)
        z = (t - m) / s
        if self.family == "flat-topped seconds":
            return _flat_tails(z)
        return special.stdtr(STUDENT_DOF, z), special.stdtr(STUDENT_DOF, -z)

    def prob_between(self, lo_s, hi_s, pull, scale) -> np.ndarray:
        """P(lo_s <= T < hi_s), closed form."""
        c_lo, s_lo = self._tails(lo_s, pull, scale)
        c_hi, s_hi = self._tails(hi_s, pull, scale)
        return np.clip(_between(c_lo, c_hi, s_lo, s_hi), 0.0, 1.0)

    def sample_time(self, pull, scale, rng: np.random.Generator) -> np.ndarray:
        """Random true road times, one per element of broadcast(pull, scale)."""
        a, s = np.broadcast_arrays(np.asarray(pull, float), np.asarray(scale, float))
        z = rng.standard_normal(a.shape)
        if self.family == "random pull":
            with np.errstate(divide="ignore"):
                return np.sqrt(2.0 * self.lane_width_m / np.abs(a + s * z))
        m = self.location(a)
        if self.family == "normal seconds":
            return m + s * z
        if self.family == "log-normal seconds":
            return m * np.exp(s * z)
        if self.family == "flat-topped seconds":  # |G|^4 ~ Gamma(1/4), a random sign
            g = rng.gamma(_FLAT_A, 1.0, a.shape) ** _FLAT_A
            return m + s * np.where(z < 0, -g, g)
        return m + s * rng.standard_t(STUDENT_DOF, a.shape)

    # ---------------------------------------------------------------- the printed seconds
    def edges(self, k) -> tuple[np.ndarray, np.ndarray]:
        """The true times [lo, hi) that print as k."""
        k = np.asarray(k, float)
        return (k - 0.5, k + 0.5) if self.reading == "round" else (k, k + 1.0)

    def edge(self, threshold_s: float) -> float:
        """The true time at which the printed time reaches a whole-second threshold."""
        return threshold_s - 0.5 if self.reading == "round" else threshold_s

    def read(self, t_s) -> np.ndarray:
        """The stopwatch's whole seconds of true times."""
        t = np.asarray(t_s, float)
        return np.floor(t + 0.5) if self.reading == "round" else np.floor(t)

    def log_prob(self, k, pull, scale) -> np.ndarray:
        """log P(the road test prints k seconds)."""
        lo, hi = self.edges(k)
        return np.log(np.maximum(self.prob_between(lo, hi, pull, scale), _TINY))

    def class_probabilities(self, pull, scale, thresholds_s=(7.0, 10.0)) -> np.ndarray:
        """P(each verdict class) of the printed time, classes along a new last axis: printed
        below the first threshold, ..., at or above the last (the bands of verdicts.toml)."""
        edges = [self.edge(x) for x in thresholds_s]
        below = [self._tails(e, pull, scale)[0] for e in edges]
        above = self._tails(edges[-1], pull, scale)[1]
        parts = [below[0]] + [np.clip(b - a, 0.0, 1.0) for a, b in zip(below, below[1:])]
        return np.stack(parts + [above], axis=-1)


# family -> (unit of the scale, the scale's search and prior range)
FAMILIES = {
    "random pull": ("m/s2", (1e-3, 0.3)),
    "normal seconds": ("s", (0.05, 10.0)),
    "log-normal seconds": ("1", (0.005, 2.0)),
    "student seconds": ("s", (0.05, 10.0)),
    "flat-topped seconds": ("s", (0.05, 15.0)),
}


def candidates(a_floor: float, lane_width_m: float = DEFAULT_LANE_WIDTH_M) -> list[NoiseModel]:
    """Every rival: each family with each reading of the stopwatch."""
    return [NoiseModel(f, r, 0.0 if f == "random pull" else a_floor, lane_width_m)
            for f in FAMILIES for r in READINGS]


def model_named(name: str, a_floor: float = 0.0,
                lane_width_m: float = DEFAULT_LANE_WIDTH_M) -> NoiseModel:
    """The NoiseModel whose `name` is `name` (as stored in a PARAMS.toml's [posterior])."""
    for m in candidates(a_floor, lane_width_m):
        if m.name == name:
            return m
    raise ValueError(f"noise model {name!r}: expected one of "
                     f"{[m.name for m in candidates(a_floor)]}")
