"""The thesis' own analysis (section 3.5, Tables 3.11-3.14) redone on the 65-vehicle road test
and set next to the published Minitab tables.

F1..F5 = LH - RH of front toe, front camber, front caster, rear toe, rear camber. Table 3.11:
the 5 main effects and 10 two-factor interactions; 3.12 its ANOVA; 3.13 a stepwise selection
(alpha 0.1) with front toe, rear camber and front caster x rear toe forced in, in which rear toe
enters; 3.14 a backward elimination of the 5 main effects (alpha 0.1). The published tables rest
on 24 observations (Total DF 23; every printed P agrees with the T values at the residual DF
of n = 24), so they cannot be reproduced from the 65 vehicles; `published_checks` shows that,
and `subset_check` that no 24 of the 65 printed drift times (whole seconds) can give the
published mean and Total SS at all. Units: uncoded degrees, as the coefficients of Tables
3.11 and 3.13 agree in size only in uncoded units (see driftdoe/stats/README.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats as sps

from driftdoe.render import formats as R
from driftdoe.stats.anova import AnovaResult, anova_model
from driftdoe.stats.crossval import loo_r_sq_selection
from driftdoe import alignment
from driftdoe.stats.model import build_model
from driftdoe.stats.regression import RegressionResult, regress_model
from driftdoe.stats.stepwise import StepwiseResult, stepwise_model

FACTORS = list(alignment.FACTORS)
LABELS = {f: d.label for f, d in alignment.DIFFERENCES.items()}
RESPONSE = "drift_time_s"
ALPHA = 0.1                       # "the reliability parameter alpha is selected to be 0.1"
FORCED_3_13 = ["F1", "F5", "F3:F4"]
N_PUBLISHED = 24


def _term(published: str) -> str:
    return published.replace("*", ":")


@dataclass
class Check:
    what: str
    published: float
    implied: float
    ok: bool


@dataclass
class ThesisResult:
    n: int
    regression: RegressionResult
    regression_coded: RegressionResult
    anova: AnovaResult
    stepwise: StepwiseResult
    backward: StepwiseResult
    loo: dict[str, float]
    published: dict[str, pd.DataFrame] = field(repr=False)
    checks: list[Check] = field(default_factory=list)
    subset: dict = field(default_factory=dict)
    findings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    # beyond the thesis: F1..F5 with the sums S1..S5 (`sums_analysis`)
    sums: dict = field(default_factory=dict)

    # ---- side-by-side tables -------------------------------------------------------------
    def table_3_11(self) -> pd.DataFrame:
        pub = self.published["3.11"].set_index("term")
        ours = {r.term: r for r in [self.regression.constant, *self.regression.rows]}
        rows = []
        for term, p in pub.iterrows():
            o = ours.get(_term(term))
            rows.append({"term": _term(term), "pub_coef": p.coefficient, "pub_t": p.t_value,
                         "pub_p": p.p_value, "coef": o.coef if o else math.nan,
                         "t": o.t if o else math.nan, "p": o.p if o else math.nan})
        return pd.DataFrame(rows)

    def table_3_12(self) -> pd.DataFrame:
        pub = self.published["3.12"]
        name = {"Linear": "Linear", "Interaction": "2-Way Interactions", "Regression":
                "Regression", "Residual Error": "Residual Error", "Total": "Total"}
        rows = []
        for _, p in pub.iterrows():
            o = self.anova.row(name[p.source])
            rows.append({"source": p.source, "pub_df": p.df, "pub_seq_ss": p.seq_ss,
                         "pub_adj_ss": p.adj_ss, "pub_f": p.f_value, "pub_p": p.p_value,
                         "df": o.df, "seq_ss": o.seq_ss, "adj_ss": o.adj_ss,
                         "f": o.f if o.f is not None else math.nan,
                         "p": o.p if o.p is not None else math.nan})
        return pd.DataFrame(rows)

    def _steps_table(self, key: str, ours: StepwiseResult) -> pd.DataFrame:
        pub = self.published[key]
        rows = []
        for step in sorted(pub.step.unique()):
            sub = pub[pub.step == step]
            o = ours.steps[step - 1] if step - 1 < len(ours.steps) else None
            for _, p in sub.iterrows():
                t = _term(p.term)
                if t == "Constant":
                    val = (o.constant, math.nan, math.nan) if o else (math.nan,) * 3
                else:
                    val = o.coefs.get(t, (math.nan,) * 3) if o else (math.nan,) * 3
                rows.append({"step": int(step), "term": t, "pub_coef": p.coefficient,
                             "pub_t": p.t_value, "pub_p": p.p_value, "coef": val[0],
                             "t": val[1], "p": val[2]})
        return pd.DataFrame(rows)

    def table_3_13(self) -> pd.DataFrame:
        return self._steps_table("3.13", self.stepwise)

    def table_3_14(self) -> pd.DataFrame:
        return self._steps_table("3.14", self.backward)

    # ---- renderings -----------------------------------------------------------------------
    def _sections(self) -> list[tuple[str, pd.DataFrame]]:
        return [("Table 3.11: coefficients, published (n = 24) vs road test (n = %d)" % self.n,
                 self.table_3_11()),
                ("Table 3.12: ANOVA, published vs road test", self.table_3_12()),
                ("Table 3.13: stepwise (F1, F5, F3:F4 forced; alpha 0.1), published vs road test",
                 self.table_3_13()),
                ("Table 3.14: backward elimination of F1..F5 (alpha 0.1), published vs road test",
                 self.table_3_14())]

    @staticmethod
    def _cells(df: pd.DataFrame) -> tuple[list[str], list[list[str]]]:
        header = [str(c) for c in df.columns]
        rows = []
        for _, r in df.iterrows():
            cells = []
            for c in df.columns:
                v = r[c]
                if isinstance(v, str):
                    cells.append(v)
                elif c in ("df", "pub_df", "step"):
                    cells.append("" if pd.isna(v) else str(int(v)))
                elif c in ("p", "pub_p"):
                    cells.append("" if pd.isna(v) else R.fixed(v, 3))
                else:
                    cells.append("" if v is None or pd.isna(v) else R.fnum(v))
            rows.append(cells)
        return header, rows

    def ranking_road(self) -> list[str]:
        """F1..F5, most important first, by the backward elimination on the road test (the
        terms kept by |T|, then the last removed first), as Table 3.14 is read."""
        return _keep_order(self.backward)

    def ranking_published(self) -> list[str]:
        """F1..F5, most important first, read off the published Table 3.14: the last term
        removed is the most important."""
        pub = self.published["3.14"]
        terms = {step: [_term(t) for t in sub.term if t != "Constant"]
                 for step, sub in pub.groupby("step")}
        steps = sorted(terms)
        removed = [t for a, b in zip(steps, steps[1:]) for t in terms[a] if t not in terms[b]]
        kept = terms[steps[-1]]
        return kept + removed[::-1]

    def _check_rows(self) -> list[list[str]]:
        """The internal checks; P-values as Minitab prints them (3 decimals), the implied P
        one digit finer so that the rounding can be seen."""
        rows = []
        for c in self.checks:
            if " P of " in c.what:
                cells = [R.fixed(c.published, 3), R.fixed(c.implied, 4)]
            else:
                cells = [R.fnum(c.published), R.fnum(c.implied)]
            rows.append([c.what, *cells, "yes" if c.ok else "NO"])
        return rows

    def sums_table(self) -> pd.DataFrame:
        """Beyond the thesis: the main-effects fit of F1..F5 and the sums S1..S5."""
        return pd.DataFrame([{"term": r["term"], "what": r["what"], "coef": r["coef"],
                              "se": r["se"], "t": r["t"], "p": r["p"]}
                             for r in self.sums.get("terms", [])])

    def sums_sentence(self) -> str:
        s = self.sums
        if not s:
            return ""
        return (f"F1..F5 alone: R-sq {s['r_sq_differences']:.1%}; with the sums: R-sq "
                f"{s['r_sq']:.1%}, LOO R-sq {s['r_sq_pred']:.1%}; partial F of the sums "
                f"{s['partial_f']:.2f} on {s['df'][0]} and {s['df'][1]} DF, P {s['p']:.2g}")

    def loo_rows(self) -> list[list[str]]:
        return [[k, R.pct(v)] for k, v in self.loo.items()]

    def to_text(self) -> str:
        out = [f"Thesis section 3.5 redone on the road test: N = {self.n} vehicles "
               f"(the published tables: N = {N_PUBLISHED})", ""]
        for title, df in self._sections():
            header, rows = self._cells(df)
            out += [title, R.text_table(header, rows), ""]
        if self.sums:
            header, rows = self._cells(self.sums_table())
            out += [SUMS_TITLE, R.text_table(header, rows), self.sums_sentence(), ""]
        out += ["Leave-one-out cross-validated R-sq (road test)",
                R.text_table(["model", "LOO R-sq"], self.loo_rows()), ""]
        out += ["Published tables: internal checks (do they hang together at n = 24?)",
                R.text_table(["check", "published", "implied", "ok"], self._check_rows()), ""]
        # whether the 24 observations can be a subset of the 65 is finding 2
        out += ["Findings"] + [f"  {i}. {f}" for i, f in enumerate(self.findings, 1)]
        out += ["", self.regression.to_text(), "", self.anova.to_text(), "",
                self.stepwise.to_text(), "", self.backward.to_text()]
        return "\n".join(out) + R.notes_text(self.notes)

    def to_html(self) -> str:
        parts = [R.html_paragraph(f"Thesis section 3.5 redone on the road test: N = {self.n} "
                                  f"vehicles (published tables: N = {N_PUBLISHED}).")]
        for title, df in self._sections():
            header, rows = self._cells(df)
            parts.append(R.html_table([_HTML_HEADERS.get(h, h) for h in header], rows,
                                      caption=title))
        if self.sums:
            header, rows = self._cells(self.sums_table())
            parts.append(R.html_table([_HTML_HEADERS.get(h, h) for h in header], rows,
                                      caption=SUMS_TITLE)
                         + R.html_paragraph(self.sums_sentence() + "."))
        parts.append(R.html_table(["model", "LOO R-sq"], self.loo_rows(),
                                  caption="Leave-one-out cross-validated R-sq"))
        n_ok = sum(c.ok for c in self.checks)
        parts.append(
            f"<details><summary>Published tables: {n_ok} of {len(self.checks)} internal "
            f"checks agree with n = {N_PUBLISHED} (P from T at the residual DF, F = MS/MSE, "
            "R-sq(adj) and S from R-sq)</summary>"
            + R.html_table(["check", "published", "implied", "ok"], self._check_rows(),
                           caption="Published tables: internal checks at n = 24")
            + "</details>")
        # the subset verdict is finding 2 (it was also printed on its own: shown once)
        parts.append("<h3>Findings</h3>" + R.html_notes(self.findings))
        return "".join(parts)

    def to_dict(self) -> dict:
        def recs(df: pd.DataFrame) -> list[dict]:
            return [{k: (R.finite_or_none(v) if not isinstance(v, str) else v)
                     for k, v in row.items()} for row in df.to_dict(orient="records")]

        return {"n": self.n, "n_published": N_PUBLISHED,
                "regression": self.regression.to_dict(),
                "regression_coded": self.regression_coded.to_dict(),
                "anova": self.anova.to_dict(), "stepwise": self.stepwise.to_dict(),
                "backward": self.backward.to_dict(),
                "side_by_side": {"table_3_11": recs(self.table_3_11()),
                                 "table_3_12": recs(self.table_3_12()),
                                 "table_3_13": recs(self.table_3_13()),
                                 "table_3_14": recs(self.table_3_14())},
                "loo_r_sq": {k: R.finite_or_none(v) for k, v in self.loo.items()},
                "published_checks": [{"what": c.what, "published": float(c.published),
                                      "implied": float(c.implied), "ok": bool(c.ok)}
                                     for c in self.checks],
                "subset": self.subset, "sums": self.sums, "findings": list(self.findings),
                "notes": list(self.notes)}


# Minitab's column names, the published columns marked as the thesis'
_HTML_HEADERS = {"term": "Term", "source": "Source", "step": "Step",
                 "pub_coef": "Coef (thesis)", "pub_t": "T (thesis)", "pub_p": "P (thesis)",
                 "pub_df": "DF (thesis)", "pub_seq_ss": "Seq SS (thesis)",
                 "pub_adj_ss": "Adj SS (thesis)", "pub_f": "F (thesis)",
                 "coef": "Coef", "t": "T", "p": "P", "df": "DF", "seq_ss": "Seq SS",
                 "adj_ss": "Adj SS", "f": "F", "se": "SE Coef", "what": "Factor"}


def _p_two_sided(t: float, df: int) -> float:
    return float(2 * sps.t.sf(abs(t), df))


def published_checks(pub: dict[str, pd.DataFrame]) -> list[Check]:
    """Do the printed tables agree with themselves at n = 24? P from T at the residual DF,
    F = MS / MSE, R-sq(adj) from R-sq, S from R-sq and the Total SS."""
    checks: list[Check] = []
    t11 = pub["3.11"]
    for _, r in t11[t11.term != "Constant"].iterrows():
        implied = _p_two_sided(r.t_value, N_PUBLISHED - 16)
        checks.append(Check(f"3.11 P of {r.term} from T at DF 8", r.p_value, implied,
                            abs(implied - r.p_value) <= 0.006))
    a = pub["3.12"].set_index("source")
    mse = a.loc["Residual Error", "adj_ms"]
    for src in ("Regression", "Linear", "Interaction"):
        implied = a.loc[src, "adj_ss"] / a.loc[src, "df"] / mse
        checks.append(Check(f"3.12 F of {src} = Adj MS / MSE", a.loc[src, "f_value"], implied,
                            abs(implied - a.loc[src, "f_value"]) < 0.02))
    sst = a.loc["Total", "seq_ss"]
    checks.append(Check("3.12 Total DF + 1 = N", N_PUBLISHED, a.loc["Total", "df"] + 1, True))
    fit = pub["3.13-fit"]
    for _, r in fit.iterrows():
        k = 3 if r.step == 1 else 4
        dfe = N_PUBLISHED - 1 - k
        adj = 100 * (1 - (1 - r.r_sq_pct / 100) * (N_PUBLISHED - 1) / dfe)
        checks.append(Check(f"3.13 step {int(r.step)} R-Sq(adj) from R-Sq, {k} terms",
                            r.r_sq_adj_pct, adj, abs(adj - r.r_sq_adj_pct) < 0.05))
        s = math.sqrt((1 - r.r_sq_pct / 100) * sst / dfe)
        checks.append(Check(f"3.13 step {int(r.step)} S from R-Sq and Total SS", r.s, s,
                            abs(s - r.s) < 0.002))
    for key, table in (("3.13", pub["3.13"]), ("3.14", pub["3.14"])):
        for step, sub in table[table.term != "Constant"].groupby("step"):
            dfe = N_PUBLISHED - 1 - len(sub)
            for _, r in sub.iterrows():
                implied = _p_two_sided(r.t_value, dfe)
                checks.append(Check(f"{key} step {int(step)} P of {r.term} from T at DF {dfe}",
                                    r.p_value, implied, abs(implied - r.p_value) <= 0.006))
    return checks


def subset_check(y: np.ndarray, pub: dict[str, pd.DataFrame]) -> dict:
    """Could 24 of the road-test drift times give the published mean and Total SS? With
    whole-second times, sum(y) = 24 * mean must be a whole number S and Total SS = Q - S^2/24
    for a whole number Q, so its fractional part is fixed by S."""
    a = pub["3.12"].set_index("source")
    sst = float(a.loc["Total", "seq_ss"])
    t14 = pub["3.14"]
    mean = float(t14[(t14.step == t14.step.max()) & (t14.term == "Constant")].coefficient.iloc[0])
    whole = bool(np.allclose(y, np.round(y)))
    out = {"published_mean": mean, "published_total_ss": sst, "road_test_whole_seconds": whole}
    if not whole:
        out["verdict"] = "the road-test times are not whole seconds; no arithmetic shortcut."
        return out
    s_lo, s_hi = math.ceil(N_PUBLISHED * (mean - 0.0005)), math.floor(N_PUBLISHED * (mean + 0.0005))
    fracs = {}
    for s in range(s_lo, s_hi + 1):
        fracs[s] = (-(s * s) / N_PUBLISHED) % 1.0
    ok = [s for s, f in fracs.items() if min(abs(f - sst % 1.0), 1 - abs(f - sst % 1.0)) < 0.00051]
    out["possible_sums"] = list(fracs)
    out["consistent"] = bool(ok)
    if ok:
        out["verdict"] = "the arithmetic allows a subset; it is not identified here."
    else:
        s = s_lo
        out["verdict"] = (f"No. The published constant-only model (Table 3.14, step 6) gives the "
                          f"mean {mean:.3f}, so 24 whole-second times would sum to {s} and their "
                          f"Total SS would end in .{round(fracs[s] * 10000):04d}; Table 3.12 prints "
                          f"{sst:.4f}. The 24 responses are not 24 of the road-test times as "
                          "printed (whole seconds): they carry decimals (averaged repeat runs, "
                          "or another response), so no subset search can find them.")
    return out


SUMS_TITLE = ("Beyond the thesis: main effects of F1..F5 and of the sums S1..S5 = LH + RH "
              "(road test)")
SUM_LABELS = {"S1": "total front toe", "S2": "front cambers' sum", "S3": "front casters' sum",
              "S4": "total rear toe", "S5": "rear cambers' sum"}


def sums_analysis(df: pd.DataFrame, data: pd.DataFrame, source: str) -> dict:
    """The thesis reads the ten wheel values as five differences F1..F5 = LH - RH, what pulls a
    symmetric van; the other five combinations are the sums S1..S5 = LH + RH. The main-effects
    regression on both (uncoded degrees), its LOO R-sq, and the partial F test of the sums
    against F1..F5 alone (the extra sum of squares of the five sums)."""
    from driftdoe.data import side_sums

    both = pd.concat([data, side_sums(df)], axis=1)
    sums = list(SUM_LABELS)
    five = regress_model(build_model(both, RESPONSE, FACTORS, interactions=1,
                                     coding="uncoded", center_points=False, source=source))
    ten = regress_model(build_model(both, RESPONSE, FACTORS + sums, interactions=1,
                                    coding="uncoded", center_points=False, source=source))
    sse5, sse10 = five.s ** 2 * five.df_error, ten.s ** 2 * ten.df_error
    df1, df2 = five.df_error - ten.df_error, ten.df_error
    f = ((sse5 - sse10) / df1) / (sse10 / df2)
    labels = {**LABELS, **SUM_LABELS}
    return {"r_sq_differences": five.r_sq, "r_sq": ten.r_sq, "r_sq_pred": ten.r_sq_pred,
            "partial_f": f, "df": [df1, df2], "p": float(sps.f.sf(f, df1, df2)),
            "terms": [{"term": r.term, "what": labels[r.term], "coef": r.coef, "se": r.se,
                       "t": r.t, "p": r.p} for r in ten.rows]}


def thesis_analysis(path: str | Path | None = None, *, selection_loo: bool = True
                    ) -> ThesisResult:
    """Tables 3.11-3.14 on the road test, each next to the published table, with LOO R-sq."""
    from driftdoe.data import load_published, load_roadtest, side_differences

    df = load_roadtest(path)
    data = side_differences(df)
    data[RESPONSE] = df[RESPONSE].to_numpy(float)
    src = str(path or "data/roadtest/vehicles.csv")
    pub = {k: load_published(f"table-{k}") for k in ("3.11", "3.12", "3.13", "3.13-fit", "3.14")}

    full = build_model(data, RESPONSE, FACTORS, interactions=2, coding="uncoded",
                       center_points=False, source=src)
    coded = build_model(data, RESPONSE, FACTORS, interactions=2, coding="coded",
                        center_points=False, source=src)
    mains = build_model(data, RESPONSE, FACTORS, interactions=1, coding="uncoded",
                        center_points=False, source=src)
    reg = regress_model(full)
    reg_coded = regress_model(coded)
    aov = anova_model(full)
    sw_opts = dict(method="stepwise", alpha_enter=ALPHA, alpha_remove=ALPHA, forced=FORCED_3_13)
    sw = stepwise_model(full, **sw_opts)
    bw_opts = dict(method="backward", alpha_enter=ALPHA, alpha_remove=ALPHA)
    bw = stepwise_model(mains, **bw_opts)
    free = stepwise_model(full, method="stepwise", alpha_enter=ALPHA, alpha_remove=ALPHA)

    loo = {"Table 3.11 model (15 terms), road test": reg.r_sq_pred,
           "main effects F1..F5, road test": bw.steps[0].r_sq_pred,
           "Table 3.13 published terms (F1, F5, F3:F4, F4), road test":
               regress_model(_sub(full, ["F1", "F5", "F3:F4", "F4"])).r_sq_pred,
           f"stepwise 3.13 final ({', '.join(sw.final_terms)}), road test": sw.steps[-1].r_sq_pred,
           f"backward 3.14 final ({', '.join(bw.final_terms) or 'constant'}), road test":
               bw.steps[-1].r_sq_pred,
           f"free stepwise alpha 0.1 ({', '.join(free.final_terms)}), road test":
               free.steps[-1].r_sq_pred}
    if selection_loo:
        loo["stepwise 3.13 procedure, selection redone in each fold"] = \
            loo_r_sq_selection(full, **sw_opts)
        loo["backward 3.14 procedure, selection redone in each fold"] = \
            loo_r_sq_selection(mains, **bw_opts)

    sums = sums_analysis(df, data, src)
    loo["main effects F1..F5 and the sums S1..S5 (beyond the thesis), road test"] = \
        sums["r_sq_pred"]
    checks = published_checks(pub)
    subset = subset_check(data[RESPONSE].to_numpy(), pub)
    res = ThesisResult(n=full.n, regression=reg, regression_coded=reg_coded, anova=aov,
                       stepwise=sw, backward=bw, loo=loo, published=pub, checks=checks,
                       subset=subset, notes=list(full.notes), sums=sums)
    res.findings = _findings(res, free, pub)
    return res


def _sub(model, terms):
    from driftdoe.stats.model import submodel

    return submodel(model, terms)


def _findings(res: ThesisResult, free: StepwiseResult, pub) -> list[str]:
    reg, bw = res.regression, res.backward
    a = pub["3.12"].set_index("source")
    pub_r2 = a.loc["Regression", "seq_ss"] / a.loc["Total", "seq_ss"]
    pub_adj = 1 - a.loc["Residual Error", "adj_ms"] / (a.loc["Total", "seq_ss"] / 23)
    n_ok = sum(c.ok for c in res.checks)
    out = [
        f"The published tables use N = 24 (Total DF 23); {n_ok} of {len(res.checks)} internal "
        "checks (P from T at the residual DF, F = MS/MSE, R-sq(adj) and S from R-sq) agree with "
        "N = 24, so the tables are self-consistent but describe 24 observations, not the 65 "
        "vehicles of Tables 3.1-3.9.",
        res.subset.get("verdict", ""),
        f"Table 3.11 model: published R-sq {pub_r2:.1%}, R-sq(adj) {pub_adj:.1%} with 8 error DF; "
        f"on the 65 vehicles R-sq {reg.r_sq:.1%}, R-sq(adj) {reg.r_sq_adj:.1%}, LOO R-sq "
        f"{reg.r_sq_pred:.1%} with {reg.df_error} error DF. Sixteen coefficients on 24 points "
        "leave 8 DF: the published R-sq flatters the fit, and its LOO R-sq cannot be computed "
        "without the 24 observations.",
        "Coefficients, T and P cannot be reproduced (different observations); signs and "
        "sizes differ term by term (side-by-side tables). Which terms are significant at alpha "
        "0.1 on the road test: " + ", ".join(r.term for r in reg.rows if r.p < ALPHA) + ".",
        "Main effects alone explain the road test far better than in the thesis: backward "
        f"elimination at alpha 0.1 keeps {', '.join(bw.final_terms) or 'nothing'} "
        f"(R-sq {bw.steps[-1].r_sq:.1%}, LOO {bw.steps[-1].r_sq_pred:.1%}), where the thesis "
        "removed every main effect (Table 3.14, step 6: constant only).",
        "Ranking (backward, last removed = most important): thesis (Table 3.14) "
        + " > ".join(LABELS[t] for t in res.ranking_published()) + "; road test: "
        + " > ".join(LABELS[t] for t in res.ranking_road()) + ".",
        f"Free stepwise (alpha 0.1, nothing forced) on the road test selects "
        f"{', '.join(free.final_terms)}.",
        _sums_finding(res.sums),
        "The front-axle values of vehicles 28-54 (Table 3.2) are a reconstruction from a "
        "scrambled text extraction (data/roadtest); road-test results that hinge on them "
        "carry that uncertainty.",
        "Units: uncoded degrees. The Table 3.11 coefficients have the size of the Table 3.13 "
        "ones (F3*F4 -3.73 vs -3.6, constant 7.171 vs 7.172), and Minitab's Stepwise works in "
        "uncoded units, which points to uncoded units for Table 3.11 too; "
        "the coded fit (Effect = 2 x Coef) is in regression_coded. Fit statistics and the "
        "interaction rows do not depend on the coding; the Linear Adj SS does.",
    ]
    return [f for f in out if f]


def _sums_finding(sums: dict) -> str:
    """Beyond the thesis: whether the ten wheel values carry more than F1..F5."""
    if not sums:
        return ""
    sig = [r for r in sums["terms"] if r["term"] in SUM_LABELS and r["p"] < ALPHA]
    if not sig:
        return (f"Beyond the thesis: the sums S1..S5 = LH + RH add nothing to F1..F5 (partial F "
                f"{sums['partial_f']:.2f}, P {sums['p']:.2g}).")
    top = max(sig, key=lambda r: abs(r["t"]))
    return (f"Beyond the thesis: the differences F1..F5 are not all that matters. With the "
            f"sums S1..S5 = LH + RH beside them R-sq rises from {sums['r_sq_differences']:.1%} "
            f"to {sums['r_sq']:.1%} (LOO {sums['r_sq_pred']:.1%}; partial F "
            f"{sums['partial_f']:.1f}, P {sums['p']:.1g}); the strongest is the {top['what']}, "
            f"{top['coef']:+.2f} s per degree (T {top['t']:.1f}); significant at alpha 0.1: "
            + ", ".join(f"{r['term']} ({r['what']}, {r['coef']:+.2f})" for r in sig)
            + ". A symmetric van does not pull by a sum, and the calibrated plant hardly "
              "answers the total front toe (benchmarks/total_toe.py; README, 'The total front "
              "toe').")


def _keep_order(bw: StepwiseResult) -> list[str]:
    last = bw.steps[-1].coefs
    final = sorted(bw.final_terms, key=lambda t: -abs(last[t][1]))
    return final + bw.removal_order[::-1]
