"""The robust stage: robust-optimal test conditions and the out-of-sample check.

:func:`run_robust` optimizes the test design under the run's dispersions
(:class:`~robustqual.flighttest.robust_problem.EarthRobustProblem`), then re-evaluates
the robust and the deterministic optimum on fresh samples
(:func:`robustqual.report.text.robust_text.format_robust` prints the comparison).

Nothing garbage is reported as converged: the result's ``status`` is ``converged`` only for
a feasible optimum at a finite design with a finite objective where the common samples
did not all fail; otherwise ``infeasible`` or ``failed``, with a message saying why.  The
ranking of the inputs uses polynomial-chaos total indices for independent inputs and
Shapley effects for correlated ones (Sobol' indices of correlated inputs would mislead),
and a degenerate response gets a note instead.  The JSON holds no NaN or Infinity.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..numerics.multistart import search_progress
from ..studies.responses import DESIGN_VARIABLES, RESPONSES
from ..uq.degenerate import degenerate_note
from ..uq.exceedance import exceedance_table
from ..uq.near_optimal import near_optimal
from ..uq.robust import objective_probability
from ..uq.sampling import sample_unit
from ..uq.sensitivity import pce_indices
from ..uq.shapley import shapley_analyze, shapley_design
from ..runs.budget import Estimate
from .run_costs import TRAJECTORY, current_rates, row_bytes
from .stage_work import robust_work
from ..runs.folders import FolderLock, claim_folder
from ..runs.integrity import write_json_atomic
from ..runs.inventory import check_campaign, commit_stage, ensure_manifest, stage_campaign
from .model_ensemble import effective_objective
from .robust_envelope import models_table, optimize_envelope
from .robust_problem import earth_robust_problem, minimize_robust
from .spec import RunSpec

__all__ = ["RobustSettings", "run_robust", "robust_estimate", "resolved_settings"]


@dataclass(frozen=True)
class RobustSettings:
    """How the robust optimum is sought (a campaign's ``[robust]`` table).

    Attributes
    ----------
    formulation : ``max_p_all``, ``min_p_peak`` or ``mean_std``
    n_samples : common random samples of the uncertain inputs
    sampling : how they are drawn (``sobol``, ``lhs``, ``montecarlo``)
    smoothing_pct : width of the smoothed indicator [%]
    k : weight of the standard deviation (``mean_std``)
    p_max_dt_mach15 : chance constraint on P(|dt_M1.5| > band) (``min_p_peak``)
    n_check : fresh samples of the out-of-sample check
    n_global, n_starts : global-stage designs and local runs of the optimizer
    seed : seed of the common samples and the global stage
    model_objective : ``headline`` (the headline's: ``mixture`` for a weighted ensemble,
        else ``first_model``), ``first_model`` (the run's pair), ``worst_model`` (the
        smallest smoothed objective over the ``[epistemic]`` members) or ``mixture``
        (their weighted mean)
    ftol : SLSQP's stopping tolerance on the smoothed objective (a probability: 1e-6 is
        a thousandth of its standard error on 2,000 samples)
    """

    formulation: str
    n_samples: int
    sampling: str
    smoothing_pct: float
    k: float
    p_max_dt_mach15: float
    n_check: int
    n_global: int
    n_starts: int
    seed: int
    model_objective: str = "headline"
    ftol: float = 1e-6


def _evaluate(test, design, X):
    n = X.shape[0]
    return test.evaluate(X, designs=np.repeat(np.asarray(design, float)[None], n, axis=0))


def _ranked(kind: str, index, **extra) -> dict:
    """A ranking entry: the indices of the inputs, largest first."""
    return {"kind": kind, "index": index.round(4).to_dict(),
            "order": list(index.sort_values(ascending=False).index), **extra}


def _rank_each(df, notes, rank) -> dict:
    """``rank(response, y)`` for each response that is not degenerate (a note otherwise)."""
    out = {}
    for r in RESPONSES:
        y = df[r].to_numpy()
        why = degenerate_note(y, name=r)
        if why:
            notes.append(why)
            continue
        entry = rank(r, y)
        if entry is not None:
            out[r] = entry
    return out


def _pce_ranking(test, U, df, seed, spec, notes) -> dict:
    def rank(r, y):
        try:
            pce, info = pce_indices(test.space, U, y, min(spec.settings.pce_max_degree, 4),
                                    seed)
        except ValueError as exc:
            notes.append(f"{r}: PCE not fitted ({exc})")
            return None
        return _ranked("pce_total", pce.ST, pce_holdout_rel_error=info["holdout_rel_error"])
    return _rank_each(df, notes, rank)


def _shapley_ranking(test, design, n, seed, notes) -> dict:
    """Shapley effects at one design (correlated inputs), on n / 20 outer samples."""
    sh = shapley_design(test.space, max(10, min(200, n // 20)), 3, seed)

    def rank(r, y):
        frame, info = shapley_analyze(sh, y)
        notes.extend(f"{r}: {x}".replace("increase n_outer", "increase [robust] n_check "
                                         "(the ranking's outer samples are n_check / 20)")
                     for x in info["notes"])
        return _ranked("shapley", frame.Sh, n_outer=sh.n_outer) if frame.Sh.notna().all() \
            else None
    return _rank_each(_evaluate(test, design, sh.X), notes, rank)


def _check(test, design, n, seed, spec: RunSpec):
    """Fresh-sample exceedance table and the ranking of the inputs at one design."""
    U = sample_unit("montecarlo", n, test.space.d, seed)
    df = _evaluate(test, design, test.space.transform(U))
    exc = exceedance_table({r: df[r].to_numpy() for r in RESPONSES}, spec.settings.band_pct,
                           spec.settings.conf, failed=spec.settings.failed_samples)
    notes = []
    if test.space.correlated_pairs():
        ranking = _shapley_ranking(test, design, n, seed, notes)
    else:
        ranking = _pce_ranking(test, U, df, seed, spec, notes)
    return exc, ranking, notes


def _optimize(spec: RunSpec, rb: RobustSettings, bounds: dict):
    """The robust optimum from the common samples; the deterministic one is a start."""
    test, prob = earth_robust_problem(spec, rb, bounds)
    det = spec.design.variables
    return test, prob, minimize_robust(prob, rb, det[None], bounds), det


def resolved_settings(spec, settings: RobustSettings) -> RobustSettings:
    """The ``[robust]`` settings as the stage runs them: ``model_objective = "headline"``
    resolved for the run's ensemble (:func:`~.model_ensemble.effective_objective`; of
    ``spec`` only its ``ensemble`` is read)."""
    return replace(settings, model_objective=effective_objective(spec,
                                                                 settings.model_objective))


def robust_estimate(spec: RunSpec, rb: RobustSettings) -> Estimate:
    """Memory and time of the robust stage, before it starts (:mod:`~.budget`)."""
    weighted = sum(1 for e in spec.ensemble if (e.get("weight") or 0) > 0) or 1
    return robust_stage_estimate(rb, len(spec.dispersions), spec.reference == "paired",
                                 spec.n_models, weighted, bool(spec.correlated_pairs()),
                                 spec.name)


def robust_stage_estimate(rb: RobustSettings, d: int, paired: bool, models: int,
                          weighted: int, correlated: bool, name: str) -> Estimate:
    """:func:`robust_estimate` from what it reads of the run: ``d`` inputs, a paired Mars
    reference, ``models`` models of which ``weighted`` have a positive weight, correlated
    inputs; ``rb`` resolved (:func:`resolved_settings`)."""
    per = 2 if paired else 1
    opt_per = per * {"first_model": 1, "mixture": weighted}.get(rb.model_objective,
                                                               2 * models)
    n_global = 1 << max(1, (rb.n_global - 1).bit_length())
    local = (rb.n_starts + 1) * 60 * (len(DESIGN_VARIABLES) + 1)   # ~60 SLSQP iterates
    checks = 2 * rb.n_check * (1 + (31 * 3 // 20 if correlated else 0))
    singles = models if rb.model_objective == "worst_model" else 0
    checks += (models - 1) * (2 + singles) * rb.n_check     # every design under every model
    what = (f"[robust] n_samples = {rb.n_samples}, n_global = {rb.n_global}, n_starts = "
            f"{rb.n_starts}, n_check = {rb.n_check}"
            + (f", model_objective = {rb.model_objective} over {models} models"
               if models > 1 else ""))
    work = robust_work(opt_per * rb.n_samples, rb.n_global, rb.n_starts, per * checks,
                       rb.model_objective == "worst_model")
    return Estimate("robust optimization", what,
                    opt_per * rb.n_samples * (n_global + local) + per * checks,
                    opt_per * rb.n_samples * n_global, TRAJECTORY, rb.n_samples + rb.n_check,
                    row_bytes(d), work=work, rates=current_rates(), scope=name)


def _status(opt, in_sample, n) -> tuple[str, str]:
    """The robust result's status and message (garbage is never called converged)."""
    finite = bool(np.all(np.isfinite(opt.x)) and np.isfinite(opt.objective))
    if not finite or opt.status == "failed":
        return "failed", (opt.message.removeprefix("failed: ") if opt.status == "failed"
                          else "the optimum is not a finite design with a finite objective")
    if in_sample["robust"].get("n_failed", 0) >= n:
        return "failed", (f"every one of the {n} common samples fails at the optimum (no "
                          "trajectory to judge it by); check the bounds and the dispersions")
    if opt.status == "stopped":
        return "stopped", opt.message
    return ("converged" if opt.feasible else "infeasible"), opt.message


def _in_sample(prob, designs) -> dict:
    return {name: {k: float(v[0]) for k, v in prob.counted(prob.responses(d[None])).items()}
            for name, d in designs.items() if np.all(np.isfinite(d))}


def _comparison(test, designs, rb, spec):
    rows, rankings, notes = [], {}, []
    for name, d in designs.items():
        if not np.all(np.isfinite(d)):
            notes.append(f"{name} design is not finite: no out-of-sample check")
            continue
        exc, ranking, why = _check(test, d, rb.n_check, rb.seed + 1000, spec)
        exc.insert(0, "design", name)
        rows.append(exc)
        rankings[name] = ranking
        notes += [f"{name}: {w}" for w in why]
    table = pd.concat(rows, ignore_index=True) if rows else pd.DataFrame(
        columns=["design", "response", "event", "p", "wilson_lo", "wilson_hi"])
    return table, rankings, notes


def run_robust(spec: RunSpec, settings: RobustSettings, bounds: dict, out, *,
               force: bool = False, claim: bool = True, say=None,
               where: str | None = None, campaign_sha256: str | None = None) -> dict:
    """Robust optimization, then both optima re-evaluated on fresh samples.

    Parameters
    ----------
    spec : RunSpec
        The uncertainty run (dispersions, design = the deterministic optimum).
    settings : RobustSettings
    bounds : dict
        ``{design variable: (lo, hi)}``.
    out : Path
        Folder of ``robust_optimum.json``, ``robust_optimum.csv`` and
        ``robust_comparison.csv``.
    force : bool
        Write into a non-empty ``out``.
    claim : bool
        Check ``out`` first (False: the caller, the main job, owns it already).
    say : callable, optional
        ``say(text)`` for the estimate.
    where : str, optional
        The campaign file, for messages.
    campaign_sha256 : str, optional
        The campaign's hash: the stage's files join the folder's inventory under it (a
        folder of another campaign's run is refused first,
        :func:`~robustqual.runs.inventory.check_campaign`); None: the folder's run's.

    Returns
    -------
    dict
        The result; its ``status`` is ``converged``, ``infeasible`` or ``failed``.
    """
    say = say or (lambda m: None)
    rb = resolved_settings(spec, settings)
    est = robust_estimate(spec, rb)
    say(est.line())
    est.check(where)
    out = Path(out)
    with FolderLock(out, "robust", say):
        if claim:
            claim_folder(out, "robust", force=force, say=say)
        check_campaign(out, campaign_sha256, "robust", where or spec.name)
        sha = stage_campaign(out, campaign_sha256)
        with search_progress(_reporter(say, rb)):
            result, files = _robust(spec, rb, bounds)
        ensure_manifest(out, sha, where)
        commit_stage(out, "robust", sha, files)
        return result


#: Seconds between the robust search's progress lines. [s]
PROGRESS_EVERY_S = 5.0


def _reporter(say, rb):
    """A :func:`search_progress` callback saying, at most every :data:`PROGRESS_EVERY_S`,
    how many designs the search has tried and the best probability so far."""
    t0 = time.perf_counter()
    last = [t0]

    def report(points: int, best: float):
        now = time.perf_counter()
        if now - last[0] < PROGRESS_EVERY_S:
            return
        last[0] = now
        p = objective_probability(rb.formulation, best) if np.isfinite(best) else None
        what = (f"best smoothed P so far {float(p):.3f}" if p is not None else
                f"best objective so far {best:.4g}")
        say(f"  robust search: {points:,} designs tried on {rb.n_samples:,} samples, {what} "
            f"({now - t0:.0f} s)")
    return report


def _robust(spec, rb, bounds):
    """The robust optimum and its check; returns the result and the writers of its files."""
    t0 = time.perf_counter()
    singles = None
    if rb.model_objective == "first_model":
        test, prob, opt, det = _optimize(spec, rb, bounds)
    else:
        test, prob, opt, det, singles = optimize_envelope(spec, rb, bounds)
    designs = {"robust": np.asarray(opt.x, float), "deterministic": det}
    in_sample = _in_sample(prob, designs)
    status, message = _status(opt, in_sample, rb.n_samples)
    comparison, rankings, notes = _comparison(test, designs, rb, spec)
    V = DESIGN_VARIABLES
    result = {
        "status": status, "message": message, "formulation": rb.formulation,
        "reference": spec.reference, "sigma_convention": spec.sigma_convention,
        "n_common_samples": rb.n_samples, "smoothing_pct": rb.smoothing_pct,
        "n_check": rb.n_check, "robust_design": dict(zip(V, map(float, opt.x), strict=True)),
        "deterministic_design": dict(zip(V, map(float, det), strict=True)),
        "design_change": dict(zip(V, map(float, opt.x - det), strict=True)),
        "objective_smoothed": float(opt.objective), "feasible": status == "converged",
        "optimizer_status": opt.status, "batched_calls": opt.n_calls,
        "designs_evaluated": opt.n_points, "in_sample_counted": in_sample,
        "out_of_sample": comparison.to_dict(orient="records"),
        "ranking": rankings, "notes": notes, "dispersions": spec.to_dict()["dispersions"],
        "conf": spec.settings.conf, "model_objective": rb.model_objective,
        "epistemic": models_table(spec, rb, designs, singles, prob, comparison),
        "near_optimal": near_optimal(opt.evaluated, rb.formulation, rb.n_samples, V),
    }
    result.update(design_under_models(spec, result["epistemic"], comparison))
    result["time_s"] = time.perf_counter() - t0
    rows = pd.DataFrame([{"design": k, **dict(zip(V, v, strict=True))}
                         for k, v in designs.items()])
    files = {"robust_optimum.json": lambda p: write_json_atomic(p, result),
             "robust_optimum.csv": lambda p: rows.to_csv(p, index=False),
             "robust_comparison.csv": lambda p: comparison.to_csv(p, index=False)}
    return result, files


def design_under_models(spec, table, comparison) -> dict:
    """The robust design's P(all within) under every model (``p_by_model``), the worst
    model's (``worst_model_p``), and under the headline's mixture (``p_predictive``, with
    the weighted bounds of the members' intervals, conservative); the same of the
    deterministic design under ``deterministic_under_models``, on the same fresh samples."""
    out = _under_models(spec, table, comparison, "robust")
    out["deterministic_under_models"] = _under_models(spec, table, comparison,
                                                      "deterministic")
    return out


def _under_models(spec, table, comparison, design: str) -> dict:
    """``design``'s P(all within) per model, the worst, and the mixture (see
    :func:`design_under_models`)."""
    if table:
        rows = [r for r in table["out_of_sample"] if r["design"] == design]
        by = {r["model"]: r for r in rows}
        weights = dict(zip(table["models"], table["weights"], strict=True))
    else:
        a = comparison[(comparison.design == design) & (comparison.response == "all")]
        label = f"{spec.model_set}/{spec.model}"
        by = {label: {"p_all_within": float(a.p.iloc[0]), "lo": float(a.wilson_lo.iloc[0]),
                      "hi": float(a.wilson_hi.iloc[0])}} if len(a) else {}
        weights = {label: 1.0}
    p = {m: r["p_all_within"] for m, r in by.items()}
    if not p:
        return {"p_by_model": {}, "worst_model_p": None, "p_predictive": None}
    w = {m: (1.0 / len(p) if weights.get(m) is None else weights[m]) for m in p}
    if not any(weights.get(m) is not None for m in p):
        pred = None                        # no weights: the envelope, no mixture
    else:
        pred = {k: float(sum(w[m] * by[m][k] for m in p)) for k in ("p_all_within", "lo", "hi")}
    return {"p_by_model": p, "worst_model_p": float(min(p.values())), "p_predictive": pred}
