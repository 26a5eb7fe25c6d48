"""Earth-test problems of a campaign, and its deterministic optimum (the main job's design)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..campaign.sections import Campaign
from ..flighttest.run_costs import TRAJECTORY, current_rates
from ..flighttest.stage_work import optimizer_work
from ..runs.budget import Estimate
from ..runs.folders import FolderLock, claim_folder
from ..studies.earth_problem import EarthTestProblem, TestDesign, mars_target

__all__ = ["earth_problems", "optimizer_options", "DeterministicDesign",
           "deterministic_design", "optimize_estimate", "in_claimed_folder"]


def earth_problems(c: Campaign, models=None) -> dict:
    """One Earth-test problem per Earth load model, each against its Mars target.

    Parameters
    ----------
    c : Campaign
    models : sequence of str, optional
        Earth load models; default the campaign's ``[earth] load_models``.

    Returns
    -------
    dict
        ``{model: EarthTestProblem}``; models sharing a Mars load model share its target.
    """
    fpa = c.mars.flight_path_angle_deg
    ms = c.campaign.model_set
    bounds = c.earth.bounds.as_dict()
    tol = c.optimize.t_mach15_tolerance_pct / 100.0
    targets, out = {}, {}
    for model in models or c.earth.load_models:
        mm = c.mars.load_model or model
        if mm not in targets:
            targets[mm] = mars_target(fpa, mm, model_set=ms)
        out[model] = EarthTestProblem(targets[mm], model, bounds, {}, ms,
                                      mach0=c.earth.deploy_mach, t_tol=tol)
    return out


def optimize_estimate(c: Campaign, n_models: int, what="deterministic optimization",
                      n_runs: int = 1, options: dict | None = None) -> Estimate:
    """Memory and time of ``n_runs`` optimizations per model (:mod:`~robustqual.runs.budget`).

    A run: the global Sobol' stage in one batch, then SLSQP from each start with
    ``d + 1`` points per iterate (at most ``maxiter`` iterates, about 40 in practice).
    """
    o = options or optimizer_options(c)
    n_global = 1 << max(1, (o["n_global"] - 1).bit_length())
    per_run = n_global + (o["n_starts"] + 1) * min(o["maxiter"], 40) * 4
    return Estimate(what, f"[optimize] n_global = {o['n_global']}, n_starts = "
                    f"{o['n_starts']}, maxiter = {o['maxiter']}",
                    n_models * n_runs * per_run + 20 * n_models, n_global, TRAJECTORY,
                    work=optimizer_work(o["n_global"], o["n_starts"], n_models * n_runs,
                                        c.campaign.model_set),
                    rates=current_rates())


def optimizer_options(c: Campaign) -> dict:
    """Keyword arguments of the optimizer from ``[optimize]``."""
    o = c.optimize
    return dict(n_global=o.n_global, n_starts=o.n_starts, seed=o.seed, maxiter=o.maxiter)


@dataclass(frozen=True)
class DeterministicDesign:
    """The deterministic optimum of one load model and how the optimizer ended."""

    model: str
    design: TestDesign
    message: str


def deterministic_design(c: Campaign, model: str) -> DeterministicDesign:
    """The deterministic optimum of ``model`` (Section 3) as a test design.

    Raises
    ------
    ValueError
        If the optimizer finds no feasible point.
    """
    p = earth_problems(c, [model])[model]
    opt = p.optimize(**optimizer_options(c))
    if not opt.feasible:
        raise ValueError(f"deterministic optimization: {opt.message}")
    m_v, h0, g0 = p.full(opt.x)[0]
    return DeterministicDesign(model, TestDesign(float(m_v), float(h0), float(g0),
                                                 c.earth.deploy_mach), opt.message)


def in_claimed_folder(command: str, c: Campaign, out, estimate: Estimate, work, *,
                      force: bool = False, say=None):
    """``work(c, out)`` once the job's estimate passed and ``out`` is locked and claimed.

    The estimate is printed with ``say`` and checked (:mod:`~robustqual.runs.budget`);
    ``out`` must be missing or empty unless ``force``
    (:func:`~robustqual.runs.folders.claim_folder`).
    """
    say = say or (lambda m: None)
    say(estimate.line())
    estimate.check(c.file)
    out = Path(out)
    with FolderLock(out, command, say):
        claim_folder(out, command, force=force, say=say)
        return work(c, out)
