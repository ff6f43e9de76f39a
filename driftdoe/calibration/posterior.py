"""The calibration's posterior: the fleet parameters and the road's scatter, as a sample.

A plant run of the 65 vans costs about a second, so the likelihood is not evaluated through the
plant. The least-squares calibration (driftdoe.calibration.fit) ends at x0 with every van's pull
a_i(x0) and its Jacobian D_i = d a_i / d x; over the parameters' uncertainty the pulls are close
to linear, a_i(x) = a_i(x0) + D_i (x - x0) (checked against the plant at posterior draws:
`linearisation_check`). On that cheap likelihood:

- the likelihood of every printed time is the measurement model's interval probability
  (driftdoe.metrics.roadnoise), every van independent given the parameters;
- the priors are uniform on the calibration's search bounds (DEFAULT_ESTIMATED in
  driftdoe.calibration.fit), which hold each parameter's physical range (reasoned in
  fmus/README.md) and reach beyond it, so that an empirical term the road test needs (the rear
  axle coupling, the centring) is estimated, and flagged, rather than cut at the range; uniform
  in log on the scatter's range (scale-free: no size of the road's scatter preferred);
- the Laplace approximation (mode and inverse Hessian in x, log s) starts emcee's affine-
  invariant ensemble sampler (Foreman-Mackey et al. 2013), whose chains are checked with
  ArviZ's rank-normalised split R-hat and bulk ESS (Vehtari et al. 2021);
- the leave-one-out log score of a noise model is PSIS-LOO (Vehtari, Gelman, Gabry 2017) on the
  sample, exact refits (`exact_loo_refits`) for the vans whose Pareto k exceeds 0.7.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import logsumexp

from driftdoe.metrics.roadnoise import NoiseModel

PARETO_K_MAX = 0.7  # above it PSIS is unreliable for that van: refit without it


@dataclass(frozen=True)
class Linearised:
    """Pulls of some vans as linear functions of the fleet parameters about x0."""

    names: list[str]
    x0: np.ndarray  # (p,)
    pull0: np.ndarray  # (n,)
    dpull: np.ndarray  # (n, p)

    def pulls(self, x) -> np.ndarray:
        """Pulls at parameter rows x (..., p) -> (..., n)."""
        return self.pull0 + (np.asarray(x, float) - self.x0) @ self.dpull.T

    def take(self, index) -> "Linearised":
        return Linearised(self.names, self.x0, self.pull0[index], self.dpull[index])


@dataclass(frozen=True)
class Prior:
    """Uniform on [low, high] for each fleet parameter, log-uniform on the noise scale."""

    low: np.ndarray
    high: np.ndarray
    scale_low: float
    scale_high: float
    sources: dict = field(default_factory=dict)  # name -> where the range comes from

    def contains(self, theta: np.ndarray) -> np.ndarray:
        """theta rows (x..., log s): inside the prior's support."""
        x, ls = theta[..., :-1], theta[..., -1]
        return (np.all((x >= self.low) & (x <= self.high), axis=-1)
                & (ls >= np.log(self.scale_low)) & (ls <= np.log(self.scale_high)))


def van_log_lik(theta: np.ndarray, lin: Linearised, model: NoiseModel,
                k: np.ndarray) -> np.ndarray:
    """log P(printed k_i | theta) for every van: theta rows (..., p + 1) as (x..., log s)."""
    theta = np.atleast_2d(theta)
    return model.log_prob(k, lin.pulls(theta[:, :-1]), np.exp(theta[:, -1:]))


def log_posterior(theta, lin: Linearised, model: NoiseModel, k: np.ndarray,
                  prior: Prior) -> np.ndarray:
    """Unnormalised log posterior of theta rows (a flat prior in x and log s on the support)."""
    theta = np.atleast_2d(np.asarray(theta, float))
    out = np.full(len(theta), -np.inf)
    ok = prior.contains(theta)
    if ok.any():
        out[ok] = van_log_lik(theta[ok], lin, model, k).sum(axis=-1)
    return out


def _start(lin: Linearised, model: NoiseModel, k: np.ndarray, prior: Prior) -> np.ndarray:
    """x0 (inside the prior) and the scale that fits best there (a 1-d grid)."""
    x = np.clip(lin.x0, prior.low, prior.high)
    grid = np.linspace(np.log(prior.scale_low), np.log(prior.scale_high), 60)
    theta = np.column_stack([np.tile(x, (len(grid), 1)), grid])
    return theta[np.argmax(log_posterior(theta, lin, model, k, prior))]


def mode(lin: Linearised, model: NoiseModel, k: np.ndarray, prior: Prior) -> np.ndarray:
    """The posterior mode (x..., log s) within the prior's bounds (L-BFGS-B)."""
    bounds = list(zip(prior.low, prior.high)) + [(np.log(prior.scale_low),
                                                  np.log(prior.scale_high))]
    from scipy.optimize import minimize  # here: not wanted by check and window

    res = minimize(lambda th: -log_posterior(th, lin, model, k, prior)[0],
                   _start(lin, model, k, prior), method="L-BFGS-B", bounds=bounds)
    return res.x


def hessian(f, x: np.ndarray, step: np.ndarray) -> np.ndarray:
    """Central-difference Hessian of a scalar f at x."""
    p = len(x)
    H = np.empty((p, p))
    for i in range(p):
        for j in range(i, p):
            ei, ej = np.eye(p)[i] * step[i], np.eye(p)[j] * step[j]
            H[i, j] = H[j, i] = (f(x + ei + ej) - f(x + ei - ej) - f(x - ei + ej)
                                 + f(x - ei - ej)) / (4 * step[i] * step[j])
    return H


def laplace(lin: Linearised, model: NoiseModel, k: np.ndarray, prior: Prior
            ) -> tuple[np.ndarray, np.ndarray]:
    """Mode and covariance (inverse Hessian of -log posterior) in (x..., log s); the
    likelihood's own curvature, also at a mode on a bound (where the prior truncates it)."""
    m = mode(lin, model, k, prior)

    def nll(th):
        return -van_log_lik(th, lin, model, k).sum()

    step = np.append(1e-3 * (prior.high - prior.low), 1e-3)
    return m, np.linalg.pinv(hessian(nll, m, step))


@dataclass
class Posterior:
    """A sample of (fleet parameters, noise scale) and what it came from."""

    names: list[str]  # the fleet parameters, then the noise scale's name
    model: NoiseModel
    x0: np.ndarray  # the linearisation point (the least-squares estimate)
    draws: np.ndarray  # (D, p + 1): x..., scale (natural units)
    log_lik: np.ndarray  # (D, n_train): each draw's log P(printed k) of each training van
    laplace_mean: np.ndarray  # (p + 1,): x..., scale
    laplace_sd: np.ndarray
    diagnostics: dict = field(default_factory=dict)  # r_hat, ess_bulk per name; acceptance

    @property
    def mean(self) -> np.ndarray:
        return self.draws.mean(axis=0)

    @property
    def cov(self) -> np.ndarray:
        return np.cov(self.draws, rowvar=False)

    @property
    def sd(self) -> np.ndarray:
        return self.draws.std(axis=0, ddof=1)

    def quantiles(self, q=(0.05, 0.5, 0.95)) -> np.ndarray:
        return np.quantile(self.draws, q, axis=0)

    def elpd_loo(self) -> tuple[float, np.ndarray, np.ndarray]:
        """PSIS-LOO: total expected log predictive density, per van elpd and Pareto k."""
        return psis_loo(self.log_lik)[:3]


def psis_loo(log_lik: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """ArviZ's Pareto-smoothed importance sampling LOO of a (draws, vans) log-likelihood:
    total elpd, per-van elpd, Pareto k, and the (vans, draws) normalised log weights."""
    import arviz as az

    lw, k = az.psislw(-log_lik.T, reff=1.0)
    lw = np.asarray(lw)
    per = logsumexp(lw + log_lik.T, axis=1)
    return float(per.sum()), per, np.asarray(k), lw


def exact_loo_refits(p: Posterior, lin: Linearised, k: np.ndarray, prior: Prior,
                     pareto_k: np.ndarray, *, seed: int = 1) -> dict[int, float]:
    """Van index -> its exact leave-one-out log predictive density, for every van whose Pareto
    k exceeds PARETO_K_MAX (where PSIS is unreliable): the posterior resampled on the same
    linearised pulls without that van, log mean_d P(printed k_i | theta_d)."""
    k = np.asarray(k, float)
    out = {}
    for i in np.flatnonzero(np.asarray(pareto_k) > PARETO_K_MAX):
        keep = np.delete(np.arange(len(k)), i)
        q = sample(lin.take(keep), p.model, k[keep], prior, names=p.names, seed=seed + int(i),
                   **FOLD_STEPS)
        theta = np.column_stack([q.draws[:, :-1], np.log(q.draws[:, -1])])
        ll = van_log_lik(theta, lin.take([i]), p.model, k[[i]])[:, 0]
        out[int(i)] = float(logsumexp(ll) - np.log(len(ll)))
    return out


def elpd_loo_per_van(p: Posterior, lin: Linearised, k: np.ndarray, prior: Prior, *,
                     seed: int = 1) -> tuple[np.ndarray, dict[int, float]]:
    """Per-van leave-one-out elpd of a posterior, PSIS where it is reliable and the exact refit
    (`exact_loo_refits`) where its Pareto k exceeds PARETO_K_MAX; and those refits."""
    _, each, pareto_k = p.elpd_loo()
    refits = exact_loo_refits(p, lin, k, prior, pareto_k, seed=seed)
    each = each.copy()
    each[list(refits)] = list(refits.values())
    return each, refits


def sample(lin: Linearised, model: NoiseModel, k: np.ndarray, prior: Prior, *,
           names: list[str], walkers: int = 16, steps: int = 4500, burn: int = 1500,
           thin: int = 60, seed: int = 1) -> Posterior:
    """emcee on the linearised likelihood, started from the Laplace approximation."""
    import emcee

    k = np.asarray(k, float)
    centre, cov = laplace(lin, model, k, prior)
    rng = np.random.default_rng(seed)
    start = rng.multivariate_normal(centre, cov * 0.25, size=4 * walkers)
    start = start[prior.contains(start)]
    if len(start) < walkers:  # a mode on a bound: scatter inward instead
        start = np.vstack([start, centre + 1e-4 * rng.standard_normal((walkers, len(centre)))])
        start = np.clip(start, np.append(prior.low, np.log(prior.scale_low)),
                        np.append(prior.high, np.log(prior.scale_high)))
    # differential-evolution moves: autocorrelation times a third of the stretch move's here
    moves = [(emcee.moves.DEMove(), 0.8), (emcee.moves.DESnookerMove(), 0.2)]
    sampler = emcee.EnsembleSampler(walkers, len(centre), log_posterior,
                                    args=(lin, model, k, prior), vectorize=True, moves=moves)
    sampler.random_state = np.random.RandomState(int(rng.integers(2 ** 31))).get_state()
    sampler.run_mcmc(start[:walkers], steps, progress=False)
    chain = sampler.get_chain(discard=burn, thin=thin)  # (steps, walkers, dim)
    theta = chain.reshape(-1, chain.shape[-1])
    draws = np.column_stack([theta[:, :-1], np.exp(theta[:, -1])])
    sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    return Posterior(names=list(names), model=model, x0=np.asarray(lin.x0, float), draws=draws,
                     log_lik=van_log_lik(theta, lin, model, k),
                     laplace_mean=np.append(centre[:-1], np.exp(centre[-1])),
                     laplace_sd=np.append(sd[:-1], np.exp(centre[-1]) * sd[-1]),
                     diagnostics={**_diagnostics(chain, names,
                                                 float(np.mean(sampler.acceptance_fraction))),
                                  "seed": int(seed)})


def _diagnostics(chain: np.ndarray, names: list[str], acceptance: float) -> dict:
    """R-hat and bulk ESS per parameter (walkers as chains, scale in natural units)."""
    import arviz as az

    c = chain.copy()
    c[..., -1] = np.exp(c[..., -1])
    data = az.convert_to_dataset({n: c[..., i].T for i, n in enumerate(names)})
    rhat, ess = az.rhat(data), az.ess(data, method="bulk")
    return {"r_hat": {n: float(rhat[n]) for n in names},
            "ess_bulk": {n: float(ess[n]) for n in names},
            "acceptance": acceptance, "draws": int(c.shape[0] * c.shape[1])}


# ---------------------------------------------------------------- the calibration's posterior
# Chosen by the road test (PSIS-LOO log score of every rival, benchmarks/bench_posterior.py;
# README, "How sure is it?"): a flat-topped scatter in seconds (the generalised normal of shape
# 4), ahead of the normal by 5.1 +- 1.6 nats with the road test's driver, both truncated (4.4 +-
# 1.4 in benchmarks/flat_shape.py's chains, where every shape from 4 to 8 does as well), the
# stopwatch truncating.
DEFAULT_NOISE = ("flat-topped seconds", "floor")
FOLD_STEPS = {"steps": 2000, "burn": 700, "thin": 26}  # per-fold posteriors of a validation
PRIOR_SOURCE = ("uniform on the search bounds of driftdoe.calibration.fit.DEFAULT_ESTIMATED, "
                "which hold the physical range (fmus/README.md, 'Calibrated parameters: "
                "physical ranges') and let the road test speak beyond it, as the estimate's "
                "flag says")


def noise_model(a_floor: float, family_reading=DEFAULT_NOISE) -> NoiseModel:
    return NoiseModel(family_reading[0], family_reading[1], a_floor)


def calibration_prior(cal, model: NoiseModel) -> Prior:
    """Uniform priors on a Calibration's bounds (its road pull left out: the noise model's
    scale replaces it), log-uniform on the scale's range."""
    from driftdoe.calibration.fit import DEFAULT_ESTIMATED

    why = {e.name: e.why for e in DEFAULT_ESTIMATED}
    names, bounds = cal.names[:-1], np.array(cal.bounds[:-1], float)
    lo, hi = model.scale_bounds
    sources = {n: f"{PRIOR_SOURCE}: {why.get(n, '')}".rstrip(": ") for n in names}
    sources[scale_name(model)] = (f"log-uniform on [{lo:g}, {hi:g}] {model.scale_unit} "
                                  "(scale-free; driftdoe.metrics.roadnoise.FAMILIES)")
    return Prior(bounds[:, 0], bounds[:, 1], lo, hi, sources)


def scale_name(model: NoiseModel) -> str:
    return {"random pull": "road_random_pull_sd", "normal seconds": "road_scatter_sd_s",
            "log-normal seconds": "road_scatter_log_sd",
            "student seconds": "road_scatter_scale_s",
            "flat-topped seconds": "road_scatter_flat_scale_s"}[model.family]


def linearised(cal) -> Linearised:
    """A Calibration's pulls and pull Jacobian at its estimate, every van."""
    return Linearised(list(cal.names[:-1]), np.asarray(cal.x[:-1], float),
                      np.asarray(cal.fit.pull, float), np.asarray(cal.fit.dpull, float))


def calibration_posterior(cal, t_measured, *, model: NoiseModel | None = None, seed: int = 1,
                          **sampler) -> Posterior:
    """The posterior of a Calibration's fleet parameters and the noise scale, given the
    printed times of its training vans."""
    model = model or noise_model(cal.x[-1])
    idx = cal.fit.train_index
    lin = linearised(cal).take(idx)
    return sample(lin, model, np.asarray(t_measured, float)[idx],
                  calibration_prior(cal, model), names=list(cal.names[:-1]) + [scale_name(model)],
                  seed=seed, **sampler)


def linear_posterior(X: np.ndarray, b: np.ndarray, sd: np.ndarray, t_measured, train_index,
                     model: NoiseModel, *, names: list[str], seed: int = 1,
                     **sampler) -> Posterior:
    """The posterior of a model whose pull is linear, X b (the constant-pull baseline), flat on
    b +- 20 of its least-squares sds."""
    idx = np.asarray(train_index)
    lin = Linearised(list(names), np.asarray(b, float), X[idx] @ b, X[idx])
    lo, hi = model.scale_bounds
    prior = Prior(b - 20 * sd, b + 20 * sd, lo, hi)
    return sample(lin, model, np.asarray(t_measured, float)[idx], prior,
                  names=list(names) + [scale_name(model)], seed=seed, **sampler)


def linearisation_check(fleet, cal, posterior: Posterior, t_measured, *, draws: int = 6,
                        seed: int = 1) -> dict:
    """The plant at `draws` posterior draws against the linearised pulls: the largest
    difference of a van's road time (s) and of the training log-likelihood (nats)."""
    from driftdoe.metrics.road import signed_pull

    rng = np.random.default_rng(seed)
    pick = rng.choice(len(posterior.draws), size=draws, replace=False)
    lin, m = linearised(cal), posterior.model
    idx = cal.fit.train_index
    k = np.asarray(t_measured, float)[idx]
    dt, dll = [], []
    for d in posterior.draws[pick]:
        exact = signed_pull(fleet.predict({**cal.fixed, **dict(zip(lin.names, d[:-1]))}))
        approx = lin.pulls(d[:-1])
        dt.append(np.max(np.abs(m.location(exact) - m.location(approx))))
        dll.append(abs(m.log_prob(k, exact[idx], d[-1]).sum()
                       - m.log_prob(k, approx[idx], d[-1]).sum()))
    return {"draws": int(draws), "max_road_time_difference_s": float(max(dt)),
            "max_log_likelihood_difference": float(max(dll))}


# ---------------------------------------------------------------- stored with the calibration
STORED_DRAWS = 400


def to_table(p: Posterior, prior: Prior, check: dict | None = None) -> dict:
    """The [posterior] table of a PARAMS.toml: the noise model, the linearisation point, the
    summaries and diagnostics, the priors' sources, and STORED_DRAWS draws."""
    keep = np.linspace(0, len(p.draws) - 1, min(STORED_DRAWS, len(p.draws))).astype(int)
    d = p.diagnostics
    table = {"noise_model": p.model.name, "a_floor": float(p.model.a_floor),
             "method": "emcee (DE moves) on the likelihood of the printed times through the "
                       "calibration's linearised pulls; uniform priors on the search bounds",
             "names": list(p.names), "x0": [float(v) for v in p.x0],
             "mean": [float(v) for v in p.mean], "sd": [float(v) for v in p.sd],
             "q05": [float(v) for v in p.quantiles()[0]],
             "q95": [float(v) for v in p.quantiles()[2]],
             "laplace_mean": [float(v) for v in p.laplace_mean],
             "laplace_sd": [float(v) for v in p.laplace_sd],
             "r_hat": [d["r_hat"][n] for n in p.names],
             "ess_bulk": [d["ess_bulk"][n] for n in p.names],
             "acceptance": d["acceptance"], "sampled_draws": d["draws"],
             **({"seed": d["seed"]} if "seed" in d else {}),
             "priors": [f"{n}: {prior.sources.get(n, '')}" for n in p.names]}
    if check:
        table.update({f"linearisation_{k}": v for k, v in check.items()})
    table["draws"] = [[float(v) for v in row] for row in p.draws[keep]]
    return table


def from_params(params) -> Posterior:
    """The Posterior stored in a ParamSet's [posterior] (draws only: no log-likelihood)."""
    from driftdoe.metrics.roadnoise import model_named

    t = params.posterior
    if not t:
        raise ValueError(f"{params.source or 'params'}: no [posterior] table (recalibrate "
                         "with `driftdoe calibrate`)")
    draws = np.asarray(t["draws"], float)
    return Posterior(names=list(t["names"]), model=model_named(t["noise_model"], t["a_floor"]),
                     x0=np.asarray(t["x0"], float), draws=draws,
                     log_lik=np.empty((len(draws), 0)),
                     laplace_mean=np.asarray(t.get("laplace_mean", []), float),
                     laplace_sd=np.asarray(t.get("laplace_sd", []), float),
                     diagnostics={"r_hat": dict(zip(t["names"], t.get("r_hat", []))),
                                  "ess_bulk": dict(zip(t["names"], t.get("ess_bulk", [])))})


def plant_linearisation(fleet, p: Posterior, fixed: dict | None = None, *,
                        only: tuple[str, ...] | None = None, base: np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Pulls of a Fleet's vans at the posterior's linearisation point and their Jacobian by
    forward differences (1 + p plant runs per van): what `predictive.predictive` takes, for
    vans the calibration never saw (check, window). With `only` (parameter names) and `base`
    (a Jacobian of the same shape), only those columns are differenced and the others are
    `base`'s (1 + len(only) runs): the toe fix's confirmation, whose other columns do not move
    with the change (driftdoe.quality.toe_fix.TOE_DEPENDENT)."""
    from driftdoe.metrics.road import signed_pull

    names = p.names[:-1]
    at = {**(fixed or {}), **dict(zip(names, map(float, p.x0)))}
    pull = signed_pull(fleet.predict(at))
    if only is None:
        D = np.empty((len(pull), len(names)))
    else:
        D = np.array(base, float, copy=True)
        if D.shape != (len(pull), len(names)):
            raise ValueError(f"base Jacobian of shape {D.shape}: expected "
                             f"{(len(pull), len(names))}")
    for j, name in enumerate(names):
        if only is not None and name not in only:
            continue
        h = 1e-3 * (1.0 + abs(p.x0[j]))
        D[:, j] = (signed_pull(fleet.predict({**at, name: at[name] + h})) - pull) / h
    return pull, D
