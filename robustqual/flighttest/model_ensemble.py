"""The model ensemble of a campaign (``[epistemic]``): every model on the same samples.

A campaign can name several load models and model sets; each (model set, load model)
pair is a *member*.  The primary pair (``[campaign] model_set``, ``[uncertainty]
load_model``) is the run's own test: its responses are the run's main columns, and the
Sobol' indices and the headline P are computed for it.  Every other member is evaluated
in the same chunk, on the same rows (common random numbers), against its own Mars
reference (the same load model and model set flown on Mars) and with its own spread of
the model constants: an input whose dispersion differs for a member (the load-model
constant's AV-4 posterior, C_x for the inflation curve and k0 for the apparent-mass
model; alpha's for another model set) is the member's own transform of the row's
unit-cube germ, so that a member's columns are those of a run with it as the primary
(rows without germs, the Shapley rows, take the same quantile,
``x_m = F_m^-1(F_p(x))``).  Its responses are the columns ``m<i>__<name>``
of the chunk (``i``: the member's place in the ensemble), so an interrupted run loses
none of them and a resumed run reads them back bit for bit.

From those columns :func:`ensemble_summary` gives P(all within the band) and each
exceedance per member, with the interval of the run's design; the *envelope* (the
smallest and the largest P, and which member gives each); and, when the campaign gives
weights, the *mixture* sum_k w_k P_k.  The envelope is not a probability interval: it is
how far the answer moves between models that the data do not tell apart.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from ..studies.responses import RESPONSES
from ..uq.exceedance import exceedance_table
from ..uq.rqmc import replicate_estimates, student_t_interval

__all__ = ["MODEL_OBJECTIVES", "effective_objective", "MEMBER_COLUMNS", "pair_label",
           "member_prefix", "EnsembleTest", "with_germs", "failing_members", "ensemble_summary"]

#: ``[robust] model_objective``: the headline's (the weighted mixture when the ensemble has
#: weights, else the primary model), the primary model only, the worst member, or the
#: mixture.
MODEL_OBJECTIVES = ("headline", "first_model", "worst_model", "mixture")


def effective_objective(spec, objective: str) -> str:
    """``headline`` resolved: ``mixture`` for a weighted ensemble, else ``first_model``."""
    weighted = bool(spec.ensemble) and all(e.get("weight") is not None for e in spec.ensemble)
    return objective_for(objective, weighted)


def objective_for(objective: str, weighted_ensemble: bool) -> str:
    """``headline`` resolved for an ensemble that is weighted (``mixture``) or not (or no
    ensemble: ``first_model``); any other objective as it is."""
    if objective != "headline":
        return objective
    return "mixture" if weighted_ensemble else "first_model"
#: Columns each non-primary member adds to a chunk (after its prefix).
MEMBER_COLUMNS = RESPONSES + ("earth_status", "mars_status")


def pair_label(model_set: str, load_model: str) -> str:
    """``model_set/load_model``: how a member is named in summaries and reports."""
    return f"{model_set}/{load_model}"


def member_prefix(i: int) -> str:
    """Column prefix of ensemble member ``i`` in a run's chunks and samples table."""
    return f"m{i}__"


def _differing(primary, member) -> list:
    """``(column, primary dispersion, member dispersion)`` where the two differ."""
    if [d.name for d in primary] != [d.name for d in member]:
        raise ValueError(f"ensemble member inputs {[d.name for d in member]} are not the run's "
                         f"{[d.name for d in primary]}")
    return [(j, p, m) for j, (p, m) in enumerate(zip(primary, member, strict=True))
            if (p.kind, p.params) != (m.kind, m.params)]


class EnsembleTest:
    """The run's test and its ensemble members, evaluated on the same rows.

    Parameters
    ----------
    primary : UncertainTest
        The primary pair's test (its responses are the main columns).
    members : sequence of (int, UncertainTest)
        The other members with their place ``i`` in the ensemble (column prefix
        :func:`member_prefix`).  Every attribute other than :meth:`evaluate` is the
        primary's.
    """

    def __init__(self, primary, members):
        self.primary = primary
        self.members = [(i, t, _differing(primary.space.dispersions, t.space.dispersions))
                        for i, t in members]

    def __getattr__(self, name):
        if name == "primary":
            raise AttributeError(name)
        return getattr(self.primary, name)

    @staticmethod
    def member_rows(X, differing, space=None, U=None) -> np.ndarray:
        """The rows as a member sees them: the same quantile of its own distributions.

        With the rows' unit-cube germs ``U`` (and the member's ``space``) a row is the
        member's own transform of its germ, as in a run with the member as primary; a
        row without germs (NaN: Shapley rows) maps ``x_m = F_m^-1(F_p(x))``.
        """
        X = np.array(np.atleast_2d(X), dtype=float)
        for j, p, m in differing:
            X[:, j] = m.ppf(p.cdf(X[:, j]))
        if U is not None and differing:
            good = np.all(np.isfinite(U), axis=1)
            if good.any():
                X[good] = space.transform(U[good])
        return X

    def evaluate(self, X, designs=None, reference_load=None) -> pd.DataFrame:
        """The primary's frame (:meth:`UncertainTest.evaluate`) with each member's
        :data:`MEMBER_COLUMNS` after it.

        ``X`` is (n, d) rows, or (n, 2 d) rows and their unit-cube germs side by side
        (:func:`with_germs`, what the run's chunks pass).
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        d = self.primary.space.d
        X, U = (X[:, :d], X[:, d:]) if X.shape[1] == 2 * d else (X, None)
        df = self.primary.evaluate(X, designs, reference_load)
        cols = {}
        for i, test, differing in self.members:
            m = test.evaluate(self.member_rows(X, differing, test.space, U), designs,
                              reference_load)
            cols.update({member_prefix(i) + c: m[c].to_numpy() for c in MEMBER_COLUMNS})
        return pd.concat([df, pd.DataFrame(cols, index=df.index)], axis=1)


def failing_members(test, df) -> list:
    """``model_set/load_model`` of the ensemble members whose responses in the first row
    of ``df`` (the nominal test) are not finite (none for a single-model test)."""
    out = []
    for i, t, _ in getattr(test, "members", ()):
        y = [df[member_prefix(i) + k].iloc[0] for k in RESPONSES]
        if not np.all(np.isfinite(y)):
            out.append(f"{pair_label(t.model_set, t.model)} (Earth status "
                       f"{df[member_prefix(i) + 'earth_status'].iloc[0]})")
    return out


def with_germs(spec, rows) -> np.ndarray:
    """What a run's chunks evaluate: the rows ``X``, and with an ensemble their germs ``U``
    beside them (so that each member transforms the same germs with its own inputs)."""
    return np.hstack([rows.X, rows.U]) if spec.ensemble else rows.X


def _member_row(samples, use, rep, band, conf, prefix, failed) -> dict:
    """P(all within) with its interval and each |d| > band exceedance of one member."""
    resp = {k: samples[prefix + k].to_numpy()[use] for k in RESPONSES}
    exc = exceedance_table(resp, band, conf, replicate=rep, failed=failed)
    rows = {(r["response"], r["event"]): r for r in exc.to_dict(orient="records")}
    a = rows[("all", f"all within ±{band:g}%")]
    return {"p_all_within": a["p"], "lo": a["lo"], "hi": a["hi"], "interval": a["interval"],
            "n": int(a["n_total"]), "n_failed": int(a["n_failed"]),
            "p_exceed": {k: rows[(k, f"|d| > {band:g}%")]["p"] for k in RESPONSES}}


def _hits(samples, use, band, prefix, failed) -> np.ndarray:
    """1/0 indicator of all within the band; a failed sample is 0 (a miss) or NaN."""
    Y = np.column_stack([samples[prefix + k].to_numpy()[use] for k in RESPONSES])
    good = np.all(np.isfinite(Y), axis=1)
    with np.errstate(invalid="ignore"):
        return np.where(good, np.all(np.abs(Y) <= band, axis=1),
                        0.0 if failed == "miss" else np.nan)


def _mixture(models, hits, rep, conf) -> dict:
    """sum_k w_k P_k, and its interval from the weighted indicator on the common rows:
    Student t across the replicates' mixture estimates, or a normal interval."""
    w = np.array([m["weight"] for m in models])
    p = float(np.dot(w, [m["p_all_within"] for m in models]))
    if rep is not None:
        est = sum(wk * replicate_estimates(h, rep)[0] for wk, h in zip(w, hits, strict=True))
        _, lo, hi, _ = student_t_interval(est, conf)
        kind = "rqmc-student-t"
    else:
        z = np.dot(w, np.vstack(hits))
        z = z[np.isfinite(z)]
        half = stats.norm.ppf(0.5 + conf / 2) * z.std(ddof=1) / np.sqrt(z.size) \
            if z.size > 1 else np.nan
        lo, hi, kind = p - half, p + half, "normal-weighted-indicator"
    return {"p_all_within": p, "lo": float(max(lo, 0.0)) if np.isfinite(lo) else None,
            "hi": float(min(hi, 1.0)) if np.isfinite(hi) else None, "interval": kind}


def _envelope(models) -> dict | None:
    p = np.array([m["p_all_within"] for m in models], float)
    if not np.isfinite(p).any():
        return None
    q = np.where(np.isfinite(p), p, np.nan)
    lo, hi = int(np.nanargmin(q)), int(np.nanargmax(q))
    label = [pair_label(m["model_set"], m["load_model"]) for m in models]
    return {"min": float(p[lo]), "max": float(p[hi]), "argmin": label[lo],
            "argmax": label[hi]}


def ensemble_members(spec) -> list:
    """``(i, model_set, load_model, weight, prefix)`` of every member, in ensemble order
    (prefix ``""`` for the primary; a run without ``[epistemic]`` has only the primary)."""
    if not spec.ensemble:
        return [(0, spec.model_set, spec.model, None, "")]
    out = []
    for i, e in enumerate(spec.ensemble):
        primary = (e["model_set"], e["load_model"]) == (spec.model_set, spec.model)
        out.append((i, e["model_set"], e["load_model"], e.get("weight"),
                    "" if primary else member_prefix(i)))
    return out


def ensemble_summary(spec, samples, use, replicate) -> dict:
    """``models``, ``envelope`` and ``mixture`` of a finished run (JSON-ready).

    Parameters
    ----------
    spec : RunSpec
    samples : DataFrame
        The run's samples table, with the members' columns.
    use : ndarray of bool
        The rows that sample the inputs' distribution (as for the main exceedance table).
    replicate : ndarray of int or None
        Replicate ids of those rows when the main table uses replicate intervals.
    """
    band, conf = spec.settings.band_pct, spec.settings.conf
    failed = spec.settings.failed_samples
    models, hits = [], []
    for _, ms, lm, w, prefix in ensemble_members(spec):
        models.append({"model_set": ms, "load_model": lm,
                       **_member_row(samples, use, replicate, band, conf, prefix, failed),
                       "weight": w})
        hits.append(_hits(samples, use, band, prefix, failed))
    weighted = all(m["weight"] is not None for m in models) and spec.ensemble
    return {"models": models, "envelope": _envelope(models),
            "mixture": _mixture(models, hits, replicate, conf) if weighted else None}
