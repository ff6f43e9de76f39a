"""The tie-rod toe fix of `driftdoe check`, chosen on the road test's probabilities.

The one setting adjusted after production is front toe at the tie rods (thesis chapter 4): a
change d of the toe difference split over both sides (+d/2 left, -d/2 right, so the total toe
stays), both wheels inside the front-toe window afterwards. What the change buys is P(good): the
posterior predictive probability that the road test prints a good time (the stored posterior of
the fleet parameters and the road's scatter, driftdoe.calibration.predictive).

A van's pull is close to linear in d, and in the fleet parameters x about the posterior's x0, but
how far d moves it depends on x (a stiffer steering centring passes less of a toe imbalance to
the wheel). So the search works on the plant in three steps:

1. a probe at d = PROBE_DEG (one plant run per van) gives each van's slope; the posterior's
   draws of the pull are shifted by it over a grid of d inside the toe window;
2. the best d of that model (below) is confirmed on the plant by a linearisation at the adjusted
   van, which is what the reported P(good) after rests on: its pull, and the Jacobian columns
   of the parameters that set how far the released steering answers a toe imbalance
   (TOE_DEPENDENT, 1 + 2 runs); the other columns are the unfixed van's;
3. the confirmed linearisation and the van's own (at d = 0) bound a bilinear model in (x, d)
   exact at both ends; its best d, if it differs by more than SAME_DEG, is confirmed too, and
   the better of the confirmed changes is kept.

"Best": the d that raises P(good) most; with a target P(good), the smallest |d| that reaches it
(the one of largest P(good) when none does, reported as not reaching it). A change confirmed to
raise P(good) by less than MIN_GAIN is no fix (None): a fix never lowers P(good).
"""

from __future__ import annotations

import numpy as np

from driftdoe.calibration.fleet import Fleet
from driftdoe.calibration.posterior import Posterior, plant_linearisation
from driftdoe.calibration.predictive import linear_pulls, predictive
from driftdoe.metrics.road import signed_pull

PROBE_DEG = 0.02       # the toe-difference probe of step 1 (degrees)
GRID_POINTS = 57       # d values per van over its window (<= 0.005 deg apart on Table 3.10's)
SAME_DEG = 0.004       # step 3 confirms its own d only if it moved further than this
MIN_GAIN = 0.01        # the smallest rise of P(good) reported as a fix
_CHUNK = 32            # vans per block of the grid's (grid, draws, vans) arrays

# The fleet parameters whose Jacobian column moves with the toe difference: the released
# steering's restoring moment (the centring and the trails) sets how far the wheel turns in
# answer to a toe imbalance, so their columns change with d (median 23 % and 10 % over the
# 203 fixes of benchmarks/bench_check.py's 500 vans, 95th percentile 69 % and 27 %). The other
# columns answer what d leaves alone (the crown, the rear camber's coupling, the front camber,
# the total toe's asymmetry): they move by under 1.3 % (95th percentile), and taken from the
# unfixed van they move P(good) after by at most 0.0016 and the median time by 6 ms
# (tests/test_check_probabilities.py checks it against a full linearisation). A confirmation
# differences these alone: 3 runs a van instead of 7.
TOE_DEPENDENT = ("steering_centring_stiffness", "tyre_trail_scale")


def adjusted(job: dict, d: float) -> dict:
    """A van's FMU values with the toe difference moved by d (+d/2 left, -d/2 right)."""
    return {**job, "toe_fl": job["toe_fl"] + d / 2, "toe_fr": job["toe_fr"] - d / 2}


def toe_range(job: dict, window: tuple[float, float]) -> tuple[float, float]:
    """The changes d that keep both front wheels inside the window (empty: low > high)."""
    lo, hi = window
    return (max(2 * (lo - job["toe_fl"]), 2 * (job["toe_fr"] - hi)),
            min(2 * (hi - job["toe_fl"]), 2 * (job["toe_fr"] - lo)))


def _p_good(post: Posterior, pulls: np.ndarray, good_s: float) -> np.ndarray:
    """P(printed >= good_s) averaged over the draws: pulls (..., D, n) -> (..., n)."""
    model = post.model
    above = model._tails(model.edge(good_s), pulls, post.draws[:, -1][:, None])[1]
    return above.mean(axis=-2)


def _model_curve(post, pa, pb, da, db, grid, good_s) -> np.ndarray:
    """P(good) over grid (G, n) of the pulls' draws interpolated linearly in d between pa at
    da and pb at db (each (D, n))."""
    out = np.empty(grid.shape)
    for s in range(0, grid.shape[1], _CHUNK):
        c = slice(s, s + _CHUNK)
        w = (grid[:, c] - da[c]) / (db[c] - da[c])  # (G, n)
        pulls = pa[None, :, c] + w[:, None, :] * (pb - pa)[None, :, c]
        out[:, c] = _p_good(post, pulls, good_s)
    return out


def _choose(grid: np.ndarray, curve: np.ndarray, target: float | None) -> np.ndarray:
    """Per van (column) the grid's d by the module's rule."""
    cols = np.arange(grid.shape[1])
    order = np.argsort(np.abs(grid), axis=0, kind="stable")  # smallest |d| first
    g, c = grid[order, cols], curve[order, cols]
    best = np.argmax(c, axis=0)  # the first maximum: the smallest |d| among equals
    if target is not None:
        reach = c >= target
        best = np.where(reach.any(axis=0), np.argmax(reach, axis=0), best)
    return g[best, cols]


def _confirm(session, post, fixed, jobs, d, dpull) -> tuple[np.ndarray, np.ndarray]:
    """Pulls and Jacobian of the vans adjusted by d, on the plant: the TOE_DEPENDENT columns
    differenced at the adjusted vans, the others the unfixed vans' (`dpull`)."""
    return plant_linearisation(Fleet(session, [adjusted(j, x) for j, x in zip(jobs, d)]),
                               post, fixed, only=TOE_DEPENDENT, base=dpull)


def _better(pa, pb, da, db, target):
    """Per van: take b over a? (the larger P(good); with a target, reaching it at smaller |d|)."""
    if target is None:
        return pb > pa
    ra, rb = pa >= target, pb >= target
    return np.where(ra & rb, np.abs(db) < np.abs(da), np.where(ra | rb, rb, pb > pa))


def toe_fixes(session, post: Posterior, fixed: dict, jobs: list[dict], pull: np.ndarray,
              dpull: np.ndarray, *, good_s: float, window: tuple[float, float],
              target: float | None = None) -> list[dict | None]:
    """The fix of each van (see the module's docstring): None, or {"d", "pull", "dpull"} of the
    confirmed change (the caller renders it)."""
    n = len(jobs)
    ranges = np.array([toe_range(j, window) for j in jobs]).reshape(n, 2)
    ok = ranges[:, 0] < ranges[:, 1]
    out: list[dict | None] = [None] * n
    idx = np.flatnonzero(ok)
    if not len(idx):
        return out
    jobs_i = [jobs[i] for i in idx]
    at = {**fixed, **dict(zip(post.names[:-1], map(float, post.x0)))}
    probe = Fleet(session, [adjusted(j, PROBE_DEG) for j in jobs_i]).predict(at)
    p0 = linear_pulls(post, pull[idx], dpull[idx])
    p_probe = linear_pulls(post, signed_pull(probe), dpull[idx])
    grid = np.linspace(ranges[idx, 0], ranges[idx, 1], GRID_POINTS)  # (G, n)
    zero = np.zeros(len(idx))
    before = _p_good(post, p0, good_s)

    def round_d(d):  # the change as reported: each side to a thousandth of a degree
        return 2 * np.round(d / 2, 3)

    d1 = round_d(_choose(grid, _model_curve(post, p0, p_probe, zero, zero + PROBE_DEG, grid,
                                            good_s), target))
    lin1 = _confirm(session, post, fixed, jobs_i, d1, dpull[idx])
    p1 = linear_pulls(post, *lin1)
    got1 = _p_good(post, p1, good_s)
    safe = np.where(np.abs(d1) > 1e-9, d1, PROBE_DEG)  # d1 = 0: no second model to draw
    d2 = round_d(_choose(grid, _model_curve(post, p0, p1, zero, safe, grid, good_s), target))
    again = np.flatnonzero((np.abs(d2 - d1) > SAME_DEG) & (np.abs(d1) > 1e-9))
    d_best, lin_best, got = d1.copy(), (lin1[0].copy(), lin1[1].copy()), got1.copy()
    if len(again):
        lin2 = _confirm(session, post, fixed, [jobs_i[k] for k in again], d2[again],
                        dpull[idx][again])
        got2 = _p_good(post, linear_pulls(post, *lin2), good_s)
        take = _better(got1[again], got2, d1[again], d2[again], target)
        for k, t, g, a, D in zip(again, take, got2, *lin2):
            if t:
                d_best[k], got[k] = d2[k], g
                lin_best[0][k], lin_best[1][k] = a, D
    for k, i in enumerate(idx):
        if got[k] - before[k] >= MIN_GAIN and abs(d_best[k]) > 1e-9:
            out[i] = {"d": float(d_best[k]), "pull": lin_best[0][k], "dpull": lin_best[1][k]}
    return out


def after(post: Posterior, fixes: list[dict]):
    """The predictive distribution of the fixed vans after their fixes."""
    return predictive(post, np.array([f["pull"] for f in fixes]),
                      np.array([f["dpull"] for f in fixes]))
