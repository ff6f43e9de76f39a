"""Out-of-sample validation of the calibrated plant against the road tests, with baselines.

Every fold calibrates on its training vehicles only (driftdoe.calibration.fit, the whole search
from the same data-free starts) and predicts its held-out vehicles; the predictions of all folds
are pooled and scored. The baselines are fitted on the same folds: a linear regression of drift
time on F1..F5 (the thesis' factors, main effects), the constant-pull fit t = 1/sqrt|b0 + b.F|
(the drift time of a van under a constant lateral pull linear in the differences), and the
uncalibrated plant (the FMU's own defaults). The thesis' ADAMS figure (R-sq 0.45, Figure 3.20)
is quoted, in sample as published.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from driftdoe.calibration.fit import Calibration, calibrate, fit_times
from driftdoe.calibration.fleet import Fleet
from driftdoe.errors import InputError
from driftdoe.metrics.road import pull_of_time

THESIS_R2 = 0.45  # Figure 3.20: ADAMS against road test, trend line, in sample
FACTORS = ["F1", "F2", "F3", "F4", "F5"]
LEVEL = 0.90


def parse_ids(text: str, known: list[int], what: str) -> list[int]:
    """'1-10,12,15' -> [1..10, 12, 15]; unknown or repeated ids are input errors."""
    ids: list[int] = []
    for part in [p.strip() for p in str(text).split(",") if p.strip()]:
        try:
            if "-" in part[1:]:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
                if lo > hi:
                    raise ValueError
                ids += list(range(lo, hi + 1))
            else:
                ids.append(int(part))
        except ValueError:
            raise InputError(f"{what} {text!r}: {part!r} is not a vehicle id or range "
                             "(e.g. 1-20,25)") from None
    if not ids:
        raise InputError(f"{what}: no vehicle ids given")
    seen: set[int] = set()
    for i in ids:
        if i in seen:
            raise InputError(f"{what}: vehicle {i} is given more than once")
        seen.add(i)
    unknown = [i for i in ids if i not in set(known)]
    if unknown:
        raise InputError(f"{what}: vehicle {unknown[0]} is not in the road test "
                         f"(ids {min(known)}-{max(known)})")
    return ids


def make_folds(ids: list[int], *, cv: str | None = None, train: list[int] | None = None,
               test: list[int] | None = None, seed: int = 1
               ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Folds as (train positions, test positions) into `ids`."""
    pos = {v: i for i, v in enumerate(ids)}
    if train is not None or test is not None:
        if cv:
            raise InputError("--cv cannot be combined with --train/--test")
        train = train if train is not None else [i for i in ids if i not in set(test)]
        test = test if test is not None else [i for i in ids if i not in set(train)]
        both = sorted(set(train) & set(test))
        if both:
            raise InputError(f"--train and --test overlap: vehicle {both[0]} is in both")
        if len(train) < 8:
            raise InputError(f"--train: {len(train)} vehicles are too few to calibrate on "
                             "(8 or more)")
        if not test:
            raise InputError("--test: no vehicles left to test on")
        return [(np.array([pos[i] for i in train]), np.array([pos[i] for i in test]))]
    cv = cv or "kfold:3"
    n = len(ids)
    if cv == "loo":
        return [(np.delete(np.arange(n), k), np.array([k])) for k in range(n)]
    if cv.startswith("kfold:"):
        try:
            k = int(cv.split(":", 1)[1])
        except ValueError:
            k = 0
        if not 2 <= k <= n:
            raise InputError(f"--cv {cv}: K must be a whole number from 2 to {n}")
        order = np.random.default_rng(seed).permutation(n)
        parts = np.array_split(order, k)
        return [(np.sort(np.concatenate([p for j, p in enumerate(parts) if j != i])),
                 np.sort(parts[i])) for i in range(k)]
    raise InputError(f"--cv {cv!r}: expected loo or kfold:K")


def scores(measured: np.ndarray, predicted: np.ndarray, lo: np.ndarray | None = None,
           hi: np.ndarray | None = None) -> dict:
    """R-sq (1 - SSE/SST about the measured mean), the thesis' trend-line R-sq (squared
    correlation), RMSE, bias (predicted - measured) and Spearman's rho, in seconds."""
    from scipy.stats import spearmanr  # here: scipy.stats costs 0.5 s to import

    m, p = np.asarray(measured, float), np.asarray(predicted, float)
    ok = np.isfinite(p)
    e = p[ok] - m[ok]
    sst = float(np.sum((m[ok] - m[ok].mean()) ** 2))
    out = {"n": int(ok.sum()), "r2": 1.0 - float(np.sum(e ** 2)) / sst if sst > 0 else np.nan,
           "r2_trend": float(np.corrcoef(m[ok], p[ok])[0, 1] ** 2) if ok.sum() > 2 else np.nan,
           "rmse_s": float(np.sqrt(np.mean(e ** 2))), "bias_s": float(np.mean(e)),
           "spearman_rho": float(spearmanr(m[ok], p[ok]).statistic) if ok.sum() > 2 else np.nan}
    if lo is not None and hi is not None:
        out["coverage_90"] = float(np.mean((m >= lo) & (m <= hi)))
    return out


# ------------------------------------------------------------------ baselines on the same folds
def _linear(F: np.ndarray, t: np.ndarray, tr: np.ndarray, te: np.ndarray):
    import statsmodels.api as sm

    X = sm.add_constant(F, has_constant="add")
    fit = sm.OLS(t[tr], X[tr]).fit()
    pr = fit.get_prediction(X[te]).summary_frame(alpha=1 - LEVEL)
    return pr["mean"].to_numpy(), pr["obs_ci_lower"].to_numpy(), pr["obs_ci_upper"].to_numpy()


def _constant_pull_fit(F: np.ndarray, t: np.ndarray, tr: np.ndarray):
    """Pull b0 + b.F (drift time 1/sqrt|.| of a constant pull linear in the differences),
    fitted like the plant (same road pull, same objective); started from OLS of 2W/t^2 on F."""
    X = np.column_stack([np.ones(len(F)), F])
    b0, *_ = np.linalg.lstsq(X[tr], pull_of_time(t[tr]), rcond=None)
    inf = np.full(len(b0), np.inf)
    return fit_times(lambda b: X @ b, [b0], -inf, inf, np.abs(b0) + 1e-3, t, tr,
                     pull_jacobian=lambda b, a: X)


def _constant_pull(F: np.ndarray, t: np.ndarray, tr: np.ndarray, te: np.ndarray):
    p, lo, hi = _constant_pull_fit(F, t, tr).interval(LEVEL)
    return p[te], lo[te], hi[te]


@dataclass
class Validation:
    """Pooled held-out predictions of every fold, their scores and the baselines'."""

    vehicles: np.ndarray
    measured: np.ndarray
    predicted: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    censored: np.ndarray
    direction: np.ndarray
    fold: np.ndarray
    plant_time_s: np.ndarray  # the plant's own (noise-free) drift time at the fold's estimate
    scheme: str
    folds: int
    baselines: dict[str, dict]
    calibrations: list[Calibration] = field(default_factory=list)
    rear_sides: str = "as-printed"
    seed: int | None = None
    plant_runs: int = 0
    pooled: dict = field(default_factory=dict)  # model -> probvalidate.Pooled (held out)
    prob_notes: dict = field(default_factory=dict)  # how the LOO predictions were made

    @property
    def observed_class(self) -> np.ndarray:
        from driftdoe.calibration.probvalidate import verdict_index

        return verdict_index(self.measured)

    def probabilistic_summary(self) -> dict:
        """Per model: proper scores, coverage, PIT histogram (driftdoe.calibration.probscores);
        the plant's also its reliability diagram's bins, every other model's its score minus
        the plant's on the same vans with the paired standard error (`versus_plant`:
        positive, the plant scores better)."""
        from driftdoe.calibration.probscores import reliability, versus
        from driftdoe.calibration.probvalidate import PLANT

        y = self.observed_class
        out = {name: p.summary(y) for name, p in self.pooled.items()}
        if PLANT in self.pooled:
            plant = self.pooled[PLANT]
            out[PLANT]["reliability"] = reliability(plant.probabilities, y)
            for name, p in self.pooled.items():
                if name != PLANT:
                    out[name]["versus_plant"] = versus(p.per_van(y), plant.per_van(y))
        return out

    @property
    def score(self) -> dict:
        return scores(self.measured, self.predicted, self.lower, self.upper)

    def per_vehicle(self) -> pd.DataFrame:
        from driftdoe.data import verdict

        return pd.DataFrame({
            "vehicle": self.vehicles, "fold": self.fold, "measured_s": self.measured,
            "predicted_s": self.predicted, "lower_90_s": self.lower, "upper_90_s": self.upper,
            "plant_time_s": self.plant_time_s,
            "direction": self.direction, "censored": self.censored,
            "measured_verdict": [verdict(t) for t in self.measured],
            "predicted_verdict": [verdict(t) for t in self.predicted],
            **self._probability_columns()})

    def _probability_columns(self) -> dict:
        from driftdoe.calibration.predictive import CLASSES
        from driftdoe.calibration.probvalidate import PLANT

        p = self.pooled.get(PLANT)
        if p is None:
            return {}
        cols = {f"p_{c}": p.probabilities[:, j] for j, c in enumerate(CLASSES)}
        cols["most_probable_verdict"] = [CLASSES[j] for j in np.argmax(p.probabilities, 1)]
        cols["median_road_s"] = p.median
        for lv, (lo, hi) in p.intervals.items():
            cols[f"road_lower_{lv:g}_s"], cols[f"road_upper_{lv:g}_s"] = lo, hi
        cols["log_score"] = -p.log_prob
        return cols

    def confusion(self) -> pd.DataFrame:
        df = self.per_vehicle()
        classes = ["reject", "acceptable", "good"]
        tab = pd.crosstab(pd.Categorical(df["measured_verdict"], classes),
                          pd.Categorical(df["predicted_verdict"], classes), dropna=False)
        tab.index.name, tab.columns.name = "measured", "predicted"
        return tab

    def parameter_spread(self) -> pd.DataFrame:
        """Each fold's estimate: how stable the calibration is across folds."""
        rows = [{"fold": i + 1, **c.values} for i, c in enumerate(self.calibrations)]
        return pd.DataFrame(rows)

    def to_dict(self) -> dict:
        s = self.score
        key = "test_r2" if self.scheme == "split" else "cv_r2"
        out = {key: s["r2"], "r2_trend": s["r2_trend"], "rmse_s": s["rmse_s"],
               "bias_s": s["bias_s"], "spearman_rho": s["spearman_rho"],
               "coverage_90": s["coverage_90"], "n_test": s["n"], "scheme": self.scheme,
               "folds": self.folds, "rear_sides": self.rear_sides, "seed": self.seed,
               "plant_runs": self.plant_runs, "baselines": self.baselines,
               "confusion": {m: {p: int(v) for p, v in row.items()}
                             for m, row in self.confusion().iterrows()},
               "vehicles": self.per_vehicle().to_dict(orient="records")}
        if self.calibrations:
            out["params"] = self.parameter_summary().to_dict(orient="index")
            out["fitted_terms"] = {k: {"folds": v, "of": len(self.calibrations)}
                                   for k, v in self.fitted_terms().items()}
        if self.pooled:
            self._add_probabilistic(out)
        return out

    def _add_probabilistic(self, out: dict) -> None:
        """The proper scores beside the old keys (additive): the plant's at the top level and
        inside every baseline its own; probabilities per held-out van."""
        from driftdoe.calibration.predictive import CLASSES
        from driftdoe.calibration.probvalidate import PLANT

        summary = self.probabilistic_summary()
        plant = summary.pop(PLANT)
        out.update({"scores": plant["scores"], "coverage": plant["coverage"],
                    "pit_histogram": plant["pit_histogram"],
                    "reliability": plant["reliability"],
                    "noise_model": self.prob_notes.get("noise_model"),
                    "probabilistic_method": {k: v for k, v in self.prob_notes.items()
                                             if k != "noise_model"}})
        for name, s in summary.items():
            out["baselines"].setdefault(name, {}).update(s)
        probs = self.pooled[PLANT].probabilities
        for rec, p in zip(out["vehicles"], probs):
            rec["probabilities"] = {c: float(x) for c, x in zip(CLASSES, p)}

    def fitted_terms(self) -> dict[str, int]:
        """Per flagged parameter (outside its physical range or at a search bound, as
        `calibrate` flags it), the number of folds whose calibration flags it: the held-out
        skill is that of a plant resting on them."""
        counts: dict[str, int] = {}
        for c in self.calibrations:
            for name in c.flags():
                counts[name] = counts.get(name, 0) + 1
        return counts

    def fitted_sentence(self) -> str:
        """The fitted terms, one line ('' when no fold flags one)."""
        counts = self.fitted_terms()
        if not counts:
            return ""
        n = len(self.calibrations)
        return ("The held-out skill rests on fitted terms (outside their physical range or at "
                "a search bound; folds flagging each): "
                + ", ".join(f"{k} {v} of {n}" for k, v in counts.items()) + ".")

    def parameter_summary(self) -> pd.DataFrame:
        """Per parameter: mean estimate over the folds, its sd over the folds, and the mean of
        the folds' own Jacobian sd."""
        spread = self.parameter_spread().drop(columns="fold")
        jac = np.mean([c.sd for c in self.calibrations], axis=0)
        over = spread.std(ddof=1) if len(spread) > 1 else spread.mean() * 0.0
        return pd.DataFrame({"mean": spread.mean(), "sd_over_folds": over,
                             "sd_jacobian": pd.Series(jac, index=spread.columns)})

    def to_text(self) -> str:
        return _to_text(self)

    def to_html(self) -> str:
        return _to_html(self)

    def proper_score_table(self) -> pd.DataFrame:
        """Per model (same folds): RPS, Brier, log score, coverage at 50/80/90/95 %, and the
        RPS minus the plant's with its paired standard error."""
        rows = []
        for name, s in self.probabilistic_summary().items():
            cov = s.get("coverage") or {}
            vs = s.get("versus_plant", {}).get("rps", {})
            rows.append({"model": name, **s["scores"],
                         **{f"coverage {float(k):.0%}": v for k, v in cov.items()},
                         "RPS - plant's": vs.get("difference"), "its se": vs.get("se")})
        return pd.DataFrame(rows).set_index("model")

    def baseline_table(self) -> pd.DataFrame:
        s = self.score
        rows = [{"model": "calibrated plant", **s}]
        rows += [{"model": k, **v} for k, v in self.baselines.items()]
        return pd.DataFrame(rows).set_index("model")


def _parallel_folds(plant: Fleet, folds: list) -> int:
    """How many folds calibrate at once: enough to keep every plant worker busy while the other
    folds' optimisers think (each fold's batches are one run per van), few enough to keep the
    threads' memory small."""
    return max(1, min(len(folds), 2 * plant.session.workers, 16))


def validate(road: pd.DataFrame, plant: Fleet, folds: list[tuple[np.ndarray, np.ndarray]],
             *, scheme: str, rear_sides: str, fixed: dict | None = None,
             seed: int | None = None, progress=None, probabilistic: bool = True,
             **calibrate_kw) -> Validation:
    """Calibrate on each fold's training vehicles, predict its test vehicles, pool, score.

    The folds run in parallel threads on the one plant session (each fold's result is the same
    as alone: a calibration depends only on its data and its starts). `probabilistic=False`
    leaves out the predictive distributions and their scores (the posteriors' cost)."""
    from concurrent.futures import ThreadPoolExecutor, as_completed

    from driftdoe.data import side_differences

    t = road["drift_time_s"].to_numpy(float)
    F = side_differences(road)[FACTORS].to_numpy(float)
    n = len(t)
    pred = np.full(n, np.nan)
    lo, hi = pred.copy(), pred.copy()
    cens = np.zeros(n, bool)
    plant_t = np.full(n, np.nan)
    dirs = np.array([""] * n, dtype=object)
    fold_of = np.zeros(n, int)
    base = {k: (np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan))
            for k in ("linear regression on F1..F5", "constant pull 1/sqrt|b0 + b.F|")}
    loo = probabilistic and len(folds) > 10 and all(len(te) == 1 for _, te in folds)  # PSIS
    jobs = [tr for tr, _ in folds] + ([np.arange(n)] if loo else [])
    cals: list[Calibration | None] = [None] * len(jobs)
    pool = ThreadPoolExecutor(_parallel_folds(plant, folds), thread_name_prefix="fold")
    try:
        running = {pool.submit(calibrate, plant, t, train_index=tr, fixed=fixed,
                               **calibrate_kw): k for k, tr in enumerate(jobs)}
        for done, future in enumerate(as_completed(running), start=1):
            cals[running[future]] = future.result()
            if progress:
                progress(min(done, len(folds)), len(folds))
    finally:  # on an error or Ctrl-C the folds still running end with the plant session
        pool.shutdown(wait=False, cancel_futures=True)
    full_cal = cals.pop() if loo else None
    const_fits = []
    for k, ((tr, te), cal) in enumerate(zip(folds, cals)):
        p, l, h = cal.interval(LEVEL)
        pred[te], lo[te], hi[te] = p[te], l[te], h[te]
        cens[te] = cal.prediction.censored[te]
        plant_t[te] = cal.prediction.drift_time_s[te]
        dirs[te] = cal.prediction.direction[te]
        fold_of[te] = k + 1
        bp, bl, bh = _linear(F, t, tr, te)
        base["linear regression on F1..F5"][0][te] = bp
        base["linear regression on F1..F5"][1][te], base["linear regression on F1..F5"][2][te] \
            = bl, bh
        cf = _constant_pull_fit(F, t, tr)
        const_fits.append(cf)
        bp, bl, bh = cf.interval(LEVEL)
        name = "constant pull 1/sqrt|b0 + b.F|"
        base[name][0][te], base[name][1][te], base[name][2][te] = bp[te], bl[te], bh[te]
    tested = fold_of > 0
    unc = plant.predict(dict(fixed or {})).drift_time_s  # the plant alone: no road pull
    baselines = {name: scores(t[tested], v[0][tested], v[1][tested], v[2][tested])
                 for name, v in base.items()}
    baselines["uncalibrated plant (FMU defaults)"] = scores(t[tested], unc[tested])
    baselines["thesis ADAMS model (Figure 3.20, in sample)"] = {
        "n": n, "r2_trend": THESIS_R2}
    pooled, notes = {}, {}
    if probabilistic:
        pooled, notes = _probabilistic(t, F, folds, cals, const_fits, full_cal, seed or 1)
        pooled = {name: p.take(np.flatnonzero(tested)) for name, p in pooled.items()}
    return Validation(vehicles=road["vehicle"].to_numpy()[tested], measured=t[tested],
                      predicted=pred[tested], lower=lo[tested], upper=hi[tested],
                      censored=cens[tested], direction=dirs[tested].astype(str),
                      fold=fold_of[tested], plant_time_s=plant_t[tested], scheme=scheme,
                      folds=len(folds), baselines=baselines, calibrations=cals,
                      rear_sides=rear_sides, seed=seed, plant_runs=plant.runs,
                      pooled=pooled, prob_notes=notes)


def _probabilistic(t, F, folds, cals, const_fits, full_cal, seed: int):
    """Every model's held-out predictive distributions (driftdoe.calibration.probvalidate)."""
    from driftdoe.calibration import posterior
    from driftdoe.calibration.probvalidate import probabilistic

    full_const = _constant_pull_fit(F, t, np.arange(len(t))) if full_cal is not None else None
    pooled, notes = probabilistic(t, F, folds, cals, const_fits, full_cal=full_cal,
                                  full_const=full_const, seed=seed)
    model = posterior.noise_model(0.0)
    notes["noise_model"] = model.name
    return pooled, notes


def _fmt(x) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "-"
    return f"{x:.3f}" if isinstance(x, float) else str(x)


def _describe(v: Validation) -> str:
    what = ("one split" if v.scheme == "split" else
            f"{v.folds}-fold cross-validation" + (" (leave one out)" if v.folds == len(v.measured)
                                                  and v.folds > 3 else ""))
    return (f"{what}, {len(v.measured)} vehicles predicted by a calibration that did not see "
            f"them; rear tables read {v.rear_sides}; {v.plant_runs} plant runs")


def _to_text(self: Validation) -> str:
    s = self.score
    key = "test R-sq" if self.scheme == "split" else "cross-validated R-sq"
    lines = [f"Validation of the calibrated plant: {_describe(self)}", "",
             f"{key}: {s['r2']:.3f}   trend-line R-sq: {s['r2_trend']:.3f}   "
             f"RMSE: {s['rmse_s']:.2f} s   bias: {s['bias_s']:+.2f} s   "
             f"Spearman rho: {s['spearman_rho']:.3f}   90 % coverage: {s['coverage_90']:.3f}",
             "", "Same folds (R-sq = 1 - SSE/SST on held-out seconds; trend = squared "
             "correlation, as the thesis' Figure 3.20):"]
    tab = self.baseline_table()
    cols = ["r2", "r2_trend", "rmse_s", "bias_s", "spearman_rho", "coverage_90"]
    width = max(len(i) for i in tab.index) + 2
    lines.append("".ljust(width) + "".join(_HEADERS[c].rjust(15) for c in cols))
    for name, row in tab.iterrows():
        lines.append(name.ljust(width) + "".join(_fmt(row.get(c)).rjust(15) for c in cols))
    if self.pooled:
        lines += ["", f"Probabilistic predictions (noise model: "
                      f"{self.prob_notes.get('noise_model')}; scores lower is better: RPS over "
                      "the three verdicts, Brier, log score of the printed time in nats; "
                      "coverage of central intervals, non-randomised PIT):",
                  self.proper_score_table().to_string(float_format=lambda x: f"{x:.3f}",
                                                      na_rep="-")]
    lines += ["", "Verdicts (rows measured, columns predicted):", self.confusion().to_string()]
    per = self.per_vehicle()[["vehicle", "fold", "measured_s", "predicted_s", "lower_90_s",
                              "upper_90_s", "direction", "predicted_verdict"]]
    lines += ["", "Per vehicle (held out):",
              per.to_string(index=False, float_format=lambda x: f"{x:.2f}")]
    if self.calibrations:
        lines += ["", "Estimates (mean over the folds; sd over the folds; the fits' own "
                      "Jacobian sd):"]
        for n, row in self.parameter_summary().iterrows():
            lines.append(f"  {n}: {row['mean']:.4g}   {row['sd_over_folds']:.2g}   "
                         f"{row['sd_jacobian']:.2g}")
        if self.fitted_sentence():
            lines.append(self.fitted_sentence())
    return "\n".join(lines) + "\n"


_HEADERS = {"r2": "R-sq", "r2_trend": "trend R-sq", "rmse_s": "RMSE (s)", "bias_s": "bias (s)",
            "spearman_rho": "Spearman rho", "coverage_90": "90 % coverage"}


def _to_html(self: Validation) -> str:
    import html

    from driftdoe.render.html import details, table_html

    tab = self.baseline_table()[["r2", "r2_trend", "rmse_s", "bias_s", "spearman_rho",
                                 "coverage_90"]].rename(columns=_HEADERS)
    confusion = self.confusion()
    confusion.index = [f"measured {k}" for k in confusion.index]
    confusion.columns = [f"predicted {k}" for k in confusion.columns]
    per = _per_vehicle_shown(self.per_vehicle())
    parts = [f"<p>{html.escape(_describe(self))}.</p>",
             table_html(tab, index=True)]
    if self.pooled:
        parts += [f"<h4>Probabilistic predictions, same folds (noise model: "
                  f"{html.escape(str(self.prob_notes.get('noise_model')))})</h4>"
                  "<p>Lower is better: ranked probability score over the three ordered "
                  "verdicts, Brier score, log score of the printed time (nats); coverage = "
                  "share of held-out vans inside the central interval (non-randomised PIT "
                  "of whole seconds).</p>",
                  table_html(self.proper_score_table(), index=True)]
    parts += ["<h4>Verdict classes (rows: road test, columns: held-out prediction)</h4>",
              table_html(confusion.rename_axis("").reset_index())]
    if self.calibrations:
        summary = self.parameter_summary()
        summary.columns = ["mean over folds", "sd over folds", "Jacobian sd (mean)"]
        parts += ["<h4>Estimates over the folds</h4>",
                  table_html(summary.rename_axis("parameter"), index=True)]
        if self.fitted_sentence():
            parts.append(f"<p>{html.escape(self.fitted_sentence())}</p>")
    parts.append(details(f"Per vehicle, held out ({len(per)} vehicles): prediction, 90 % "
                         "interval, fold, verdicts, probabilities", table_html(per)))
    return "".join(parts)


# the per-vehicle table's headers as the report prints them (words that wrap, units in
# brackets); the data names stay those of `per_vehicle` and predictions.csv
_PER_VEHICLE_HEADERS = {
    "measured_s": "road test (s)", "predicted_s": "held out (s)", "lower_90_s": "90 % low (s)",
    "upper_90_s": "90 % high (s)", "plant_time_s": "plant (s)",
    "measured_verdict": "road verdict", "predicted_verdict": "held-out verdict",
    "p_reject": "P(reject)", "p_acceptable": "P(acceptable)", "p_good": "P(good)",
    "most_probable_verdict": "most probable", "median_road_s": "road median (s)",
    "road_lower_0.9_s": "road 90 % low (s)", "road_upper_0.9_s": "road 90 % high (s)"}


def _per_vehicle_shown(per: pd.DataFrame) -> pd.DataFrame:
    """The per-vehicle table as the report shows it: the road's 90 % interval only (the 50,
    80 and 95 % ones and the log score stay in the table `per_vehicle` gives, and in the
    pipeline's predictions.csv), headers in words, so that it fits the page."""
    other = [c for c in per.columns
             if (c.startswith("road_lower_") or c.startswith("road_upper_"))
             and not c.endswith("_0.9_s")]
    shown = per.drop(columns=[*other, *(["log_score"] if "log_score" in per else [])])
    return shown.rename(columns=_PER_VEHICLE_HEADERS)
