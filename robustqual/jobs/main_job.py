"""The main job: deterministic optimum -> uncertainty run -> robust optimum -> report.

:func:`run_main_job` chains the stages a campaign file asks for (``robustqual run``; a
notebook can call it too).  Each stage takes typed objects and returns new ones:

1. :func:`~robustqual.campaign.resolve.check_uncertainty` -- every error of the
   uncertainty tables, the estimate of the run's memory and time, and the run folder
   (locked, and refused when it is not empty unless ``resume`` or ``force``), all before
   any long work;
2. with ``[optimize]`` and no ``[design]``: the deterministic optimum
   (:func:`~robustqual.jobs.problems.deterministic_design`) becomes the design, in a new
   :class:`~robustqual.campaign.Campaign`;
3. :func:`uncertainty_spec` -- the AV-4 calibration posterior of the constants (when the
   AV-4 builder sizes them) and the resolved :class:`~robustqual.flighttest.spec.RunSpec`;
4. :func:`~robustqual.flighttest.runner.run_campaign` -- samples, Sobol indices,
   exceedance probabilities;
5. :func:`backtest_stage` -- the campaign's dispersion model against AV-4, into
   ``backtest.json`` (when the AV-4 builder makes the dispersions);
6. with ``[robust]``: :func:`~robustqual.flighttest.robust_stage.run_robust`;
7. :func:`decision_stage` -- GO or NO-GO at the recommended design, ``decision.json``;
8. with ``[riskmap]``: :func:`~robustqual.jobs.riskmap.run_riskmap` (marking both optima);
9. on request: the PDF report.

Every stage after the run commits its files as one set into the run folder's inventory
(:func:`robustqual.runs.inventory.commit_stage`), under the campaign's hash; a stage of
another campaign is refused in a folder that holds a run.

Before the first simulation, :func:`engine_ready` compiles the engine when numba's cache
is empty (a fresh clone), and says so, so that the first run does not look frozen.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from ..campaign.resolve import (check_uncertainty, correlation_sources, model_sets_of,
                                needs_av4_calibration, resolve_run_spec)
from ..campaign.sections import Campaign
from ..flighttest.run_costs import (TRAJECTORY, current_rates, ensure_compile_rate,
                                    ensure_rates)
from ..flighttest.stage_work import (backtest_work, calibration_work, engine_work,
                                     report_work, typical_pages)
from ..runs.budget import Estimate
from ..runs.executors import WORKER_TIMEOUT_S
from ..runs.folders import FolderLock, claim_folder
from ..runs.integrity import write_json_atomic
from ..runs.inventory import check_campaign, commit_stage
from ..flighttest.model_ensemble import objective_for
from ..flighttest.robust_stage import (resolved_settings, robust_estimate,
                                          robust_stage_estimate, run_robust)
from ..flighttest.decision import decide
from ..flighttest.dispersions import sensitivity_readings
from ..flighttest.runner import run_campaign
from ..flighttest.scale_curve import scale_grid
from ..flighttest.spec import RunSpec, n_rows, run_estimate
from ..report.text.backtest_text import format_backtest
from ..report.text.riskmap_text import format_riskmap
from ..report.text.robust_text import format_robust
from ..report.text.summary_text import format_summary
from ..evidence.flights_posterior import flights_posterior
from ..studies.calibration_posterior import av4_posterior
from .av4_backtest import backtest_campaign
from .problems import deterministic_design, optimize_estimate
from .stage_clock import StageClock
from .riskmap import RISKMAP_OUTPUTS, riskmap_estimate, run_riskmap
from ..report import write_report

__all__ = ["STAGES", "RunFailed", "RunInterrupted", "MainJobResult", "default_out", "engine_ready",
           "uncertainty_spec", "backtest_stage", "decision_stage", "design_stage",
           "preflight", "run_main_job",
           "run_robust_job", "run_riskmap_job"]


class RunFailed(RuntimeError):
    """The run finished, but gave no usable answer (every sample failed)."""


class RunInterrupted(KeyboardInterrupt):
    """The uncertainty run was interrupted; its finished chunks are kept in ``out``."""

    def __init__(self, out: Path):
        super().__init__(str(out))
        self.out = out


@dataclass(frozen=True)
class MainJobResult:
    """What the main job produced: the campaign as run, its spec, and each stage's output.

    Attributes
    ----------
    campaign : the campaign with the design under study
    spec : the uncertainty run's specification
    summary : the run's summary (``summary.json``)
    robust : the robust stage's result (``robust_optimum.json``), or None
    report : path of ``report.pdf``, or None
    riskmap : the risk map's summary (``riskmap.json``), or None
    """

    campaign: Campaign
    spec: RunSpec
    summary: dict
    robust: dict | None
    report: Path | None
    riskmap: dict | None = None


#: The main job's stages, in the order they run (each estimated before the job starts).
STAGES = ("engine", "deterministic optimization", "constants' calibration", "uncertainty run",
          "AV-4 backtest", "robust optimization", "risk map", "report")


def default_out(c: Campaign) -> Path:
    """The default output folder of a campaign, ``out/<campaign name>``."""
    return Path("out") / c.name


def _quiet(message: str):
    pass


def engine_ready(say=_quiet) -> None:
    """Make the compiled engine ready; on a first run (an empty numba cache) it compiles,
    and ``say`` tells so first, with the engine stage's estimate ("compiling the engine
    (first run only, ~15 s)"); then this machine's rates for the estimates are measured,
    once (:func:`ensure_rates`)."""
    from ..sim.warmup import is_compiled, warm_up

    expected = None if is_compiled() else engine_estimate().seconds
    warm_up(say, expected)
    ensure_rates(say)


def constants_posterior(c: Campaign, model_set: str):
    """What calibrates the constants of a model set in a campaign: the flights (every
    admitted record, :func:`~robustqual.evidence.flights_posterior.flights_posterior`) or
    AV-4 alone (:func:`~robustqual.studies.calibration_posterior.av4_posterior`), as
    ``[calibration] evidence`` says."""
    if c.calibration.evidence == "flights":
        models = tuple(dict.fromkeys([c.uncertainty.load_model,
                                      *c.epistemic.load_models]))
        return flights_posterior(model_set, models)
    return av4_posterior(c.calibration, model_set)


def uncertainty_spec(c: Campaign) -> RunSpec:
    """The constants' posterior (when needed) and the resolved run specification."""
    check_uncertainty(c)
    if not needs_av4_calibration(c):
        return resolve_run_spec(c, None, {})
    posterior = constants_posterior(c, c.campaign.model_set)
    others = {ms: constants_posterior(c, ms) for ms in model_sets_of(c)[1:]}
    return resolve_run_spec(c, posterior, others)


def backtest_stage(c: Campaign, out: Path, say=_quiet) -> dict | None:
    """The AV-4 backtest of the campaign's dispersion model into ``out/backtest.json``
    (only when the AV-4 builder makes the dispersions)."""
    if c.uncertainty.dispersions != "av4":
        return None
    b = backtest_campaign(c)
    commit_stage(out, "backtest", c.sha256,
                 {"backtest.json": lambda p: write_json_atomic(p, b)})
    say("\n" + format_backtest(b))
    return b


def decision_stage(c: Campaign, s: dict, robust: dict | None, out: Path,
                   stage_times: dict | None = None) -> dict:
    """The decision (:mod:`robustqual.flighttest.decision`) into ``decision.json``; returns
    the summary with its ``decision`` entry (``summary.json`` itself stays the run's).

    ``stage_times`` ``{stage: seconds}`` of the job so far go with it (the report's
    provenance page shows them)."""
    d = decide(s, robust, c.decision)
    if stage_times:
        d = {**d, "stage_times_s": {k: round(v, 3) for k, v in stage_times.items()}}
    commit_stage(out, "decision", c.sha256,
                 {"decision.json": lambda p: write_json_atomic(p, d)})
    return {**s, "decision": d}


def design_stage(c: Campaign, say=_quiet) -> Campaign:
    """With ``[optimize]`` and no ``[design]``, the deterministic optimum becomes the design
    under study (a new campaign); otherwise ``c`` itself."""
    if c.has("design") or not c.has("optimize"):
        return c
    model = c.uncertainty.load_model
    say(f"deterministic optimization ({model}) ...")
    d = deterministic_design(c, model)
    t = d.design
    say(f"  optimum: {t.vehicle_mass_kg:.1f} kg, {t.altitude_m:.0f} m, "
        f"{t.flight_path_angle_deg:.2f} deg ({d.message})")
    return c.with_design(t)


def _estimates(c: Campaign, names, executor, workers) -> list:
    """The estimates of every stage, checked before the first one starts."""
    u = c.uncertainty
    sources = correlation_sources(c)
    mode = ("shapley" if sources else "sobol") if u.sensitivity == "auto" else u.sensitivity
    scales = len(scale_grid(c.epistemic.scale_factors))
    scales += len(sensitivity_readings(u.sigma_convention, bool(scales)))
    models = len(c.epistemic.pairs(c.campaign.model_set, u.load_model))
    run = run_estimate(u.settings, len(names), c.mars.reference == "paired", mode,
                       1 if executor == "serial" else workers, scales, models)
    if mode == "shapley" and u.sensitivity == "auto":
        extra = n_rows(u.settings, len(names), "shapley") - n_rows(u.settings, len(names),
                                                                     "none")
        run = replace(run, why=f"of which {extra:,} rows are Shapley effects, switched on by "
                      f"the correlated inputs ({'; '.join(sources)}); [uncertainty] "
                      "sensitivity = 'none' turns them off")
    out = [engine_estimate(), run]
    if not c.has("design") and c.has("optimize"):
        out.insert(1, optimize_estimate(c, 1))
    if needs_av4_calibration(c):
        out.append(calibration_estimate(c))
    if c.uncertainty.dispersions == "av4":
        out.append(backtest_estimate(c))
    if c.has("robust"):
        out.append(robust_preflight_estimate(c, names))
    if c.has("riskmap"):
        out.append(riskmap_estimate(c))
    return sorted((replace(e, scope=c.name) for e in out), key=lambda e: STAGES.index(e.what))


def robust_preflight_estimate(c: Campaign, names) -> Estimate:
    """The robust stage's estimate before the job starts: its inputs, the Mars reference,
    the models and whether the flights or ``[epistemic] weights`` weight them, the
    correlations -- all from the campaign; the stage prints its own, from the resolved
    specification, when it starts."""
    e = c.epistemic
    pairs = e.pairs(c.campaign.model_set, c.uncertainty.load_model)
    weighted = len(pairs) > 1 and (bool(e.weights) or e.weighting == "flights")
    rb = replace(c.robust, model_objective=objective_for(c.robust.model_objective, weighted))
    est = robust_stage_estimate(rb, len(names), c.mars.reference == "paired", len(pairs),
                                len(pairs) if weighted else 1, bool(correlation_sources(c)),
                                c.name)
    if len(pairs) > 1 and not e.weights and e.weighting == "flights":
        est = replace(est, why="every model counted: the flights' weights are known only "
                      "after the calibration (a model of weight 0 is not flown then)")
    return est


def engine_estimate() -> Estimate:
    """Loading the compiled engine, or compiling it on a first run (numba's cache empty:
    the compile rate is measured first, :func:`ensure_compile_rate`), and measuring this
    machine's rates when they are not cached yet."""
    from ..sim.warmup import is_compiled

    compiled = is_compiled()
    rates = current_rates() if compiled else ensure_compile_rate()
    return Estimate("engine", "numba's cache is warm" if compiled else
                    "numba's cache is empty: compiled first",
                    0, 0, TRAJECTORY, work=engine_work(compiled, rates.measured),
                    rates=rates)


def calibration_estimate(c: Campaign) -> Estimate:
    """The constants' calibration: one posterior per (model set, load model), on the
    flights or on AV-4 (every nuisance draw at every node), and the stacking weights'
    leave-one-flight-out fits when the ensemble is weighted by the flights."""
    k, e = c.calibration, c.epistemic
    models = len(dict.fromkeys([c.uncertainty.load_model, *e.load_models]))
    if k.evidence == "av4":
        models = len(set(c.earth.load_models) | set(e.load_models)
                     | {c.uncertainty.load_model})
    posteriors = models * len(model_sets_of(c))
    pairs = e.pairs(c.campaign.model_set, c.uncertainty.load_model)
    stacking = len(pairs) > 1 and not e.weights and e.weighting == "flights"
    n = k.n_nuisance * k.n_nodes * posteriors if k.evidence == "av4" else \
        posteriors * 25088 + stacking * 81536
    return Estimate("constants' calibration", f"[calibration] evidence = {k.evidence}, "
                    f"{posteriors} posterior{'s' * (posteriors > 1)}"
                    + (", stacking weights" if stacking else ""), n,
                    k.n_nuisance * k.n_nodes, TRAJECTORY,
                    work=calibration_work(posteriors, stacking), rates=current_rates())


def backtest_estimate(c: Campaign) -> Estimate:
    """The AV-4 backtest: its samples under each paper load model, and the variance
    shares' runs (one per role)."""
    n = c.backtest.n
    return Estimate("AV-4 backtest", f"[backtest] n = {n}", n * 2 * 5, n, TRAJECTORY,
                    work=backtest_work(n, c.uncertainty.sigma_convention == "targeting_model"),
                    rates=current_rates())


def report_estimate(c: Campaign) -> Estimate:
    """The report's pages, each drawn and written."""
    pages = typical_pages(c.uncertainty.dispersions == "av4", c.has("robust"),
                          c.has("riskmap"))
    return Estimate("report", f"{pages} pages", 0, 0, TRAJECTORY, work=report_work(pages),
                    rates=current_rates())


def preflight(c: Campaign, executor: str = "serial", workers: int = 2, say=_quiet,
              every: bool = False, report: bool = False) -> list:
    """The campaign's checks that need no simulation, and every stage's estimate, each
    checked against its bound; returns the estimates.

    ``every`` prints the uncertainty run's, the robust stage's and the engine's estimates
    too (the run and the robust stage print their own when they start, the engine says
    when it compiles); ``report`` adds the report's.

    Raises
    ------
    ConfigError, ValueError
        A table or key the campaign cannot run with, or a stage too large to run.
    """
    names = check_uncertainty(c)
    ests = _estimates(c, names, executor, workers)
    if report:
        ests.append(replace(report_estimate(c), scope=c.name))
    for est in ests:
        _say_estimates([est], say, every)
        est.check(c.file)
    return ests


def _say_estimates(ests, say, every: bool = False) -> None:
    """Each estimate's line, but those the stage prints itself unless ``every``."""
    for est in ests:
        if every or est.what not in _PRINTED_BY_THE_STAGE:
            say(est.line())


#: Stages whose estimate the stage prints itself (the engine says when it compiles).
_PRINTED_BY_THE_STAGE = ("uncertainty run", "engine", "robust optimization")


def run_main_job(c: Campaign, out: Path | None = None, *, executor: str = "serial",
                 scheduler: str | None = None, workers: int = 2, resume: bool = False,
                 progress: bool = True, report: bool = False, force: bool = False,
                 worker_timeout: float = WORKER_TIMEOUT_S, say=_quiet) -> MainJobResult:
    """Run every stage the campaign asks for into ``out``.

    Parameters
    ----------
    c : Campaign
    out : Path, optional
        Run folder; default ``out/<campaign name>``.
    executor, scheduler, workers, resume, progress, force, worker_timeout
        Of :func:`~robustqual.flighttest.runner.run_campaign`.
    report : bool
        Also write ``report.pdf``.
    say : callable
        ``say(text)`` for each stage's lines and tables (``print`` on the command line).

    Raises
    ------
    RunInterrupted
        On Ctrl-C during the uncertainty run (finished chunks are kept).
    RunFailed
        Every sample failed (the run folder and its report say so).
    """
    out = Path(out) if out else default_out(c)
    clock = StageClock(say)
    say = clock.say                       # every line notes the time: the heartbeat's clock
    ests = preflight(c, executor, workers)           # every check first, quietly, then
    clock.expect(ests)
    with FolderLock(out, "run", say):
        claim_folder(out, "run", force=force, resume=resume, can_resume=True, say=say)
        _say_estimates(ests, say)                     # the folder's; then the estimates
        with clock.stage("engine", quiet_start=True):
            engine_ready(say)
        if not clock.estimates["engine"].rates.measured:   # now they are: estimate again
            clock.expect([e for e in _estimates(c, check_uncertainty(c), executor, workers)
                          if e.what != "engine"])
        if report:
            clock.expect([replace(report_estimate(c), scope=c.name)])
        if not c.has("design") and c.has("optimize"):
            with clock.stage("deterministic optimization", quiet_start=True):
                c = design_stage(c, say)
        if needs_av4_calibration(c):
            with clock.stage("constants' calibration"):
                spec = uncertainty_spec(c)
        else:
            spec = uncertainty_spec(c)
        if c.has("robust"):              # the estimate the robust stage prints itself
            clock.expect([robust_estimate(spec, resolved_settings(spec, c.robust))])
        try:
            with clock.stage("uncertainty run", heartbeat=not progress):
                s = run_campaign(spec, out, executor, scheduler, workers, resume,
                                 progress=progress, force=force, campaign_file=c.file,
                                 campaign_text=c.text, campaign_record=c.to_dict(),
                                 say=say, worker_timeout=worker_timeout)
        except KeyboardInterrupt:
            raise RunInterrupted(out) from None
        return _after_run(c, spec, s, out, report, progress, say, clock)


def _after_run(c, spec, s, out, report, progress, say, clock) -> MainJobResult:
    """The stages after the uncertainty run: backtest, robust optimum, the decision, risk
    map, report; the summary is printed once the decision is known (its first line)."""
    if c.uncertainty.dispersions == "av4":
        with clock.stage("AV-4 backtest"):
            backtest_stage(c, out, say)
    robust = None
    if c.has("robust") and not s.get("all_failed"):
        with clock.stage("robust optimization"):
            robust = run_robust(spec, c.robust, c.earth.bounds.as_dict(), out, claim=False,
                                say=say, where=c.file, campaign_sha256=c.sha256)
            say(format_robust(robust))
    if not s.get("all_failed"):
        s = decision_stage(c, s, robust, out, dict(clock.times))
    say("\n" + format_summary(s))
    rmap = None
    if c.has("riskmap") and not s.get("all_failed"):
        with clock.stage("risk map"):
            rmap = run_riskmap(c, spec, out, progress=progress, say=say)
            say(format_riskmap(rmap))
    pdf = None
    if report:
        with clock.stage("report"):
            pdf = write_report(out, progress=say)
        say(f"report: {pdf}")
    say(f"run folder: {out}/")
    learned = clock.learn()
    if learned:
        say(learned)
    say(clock.line())
    if s.get("all_failed"):
        raise RunFailed(f"every sample of the run in {out} failed (Earth statuses "
                        f"{s['earth_status']}); its summary and report say so: check "
                        "[design] and the dispersions of " + str(c.file))
    return MainJobResult(c, spec, s, robust, pdf, rmap)


def run_robust_job(c: Campaign, out: Path | None = None, *, force: bool = False,
                   say=_quiet) -> dict:
    """``robustqual robust``: the robust stage alone, at the campaign's ``[design]``."""
    check_uncertainty(c)
    out = Path(out) if out else default_out(c)
    with FolderLock(out, "robust", say):
        check_campaign(out, c.sha256, "robust", c.file or c.name)
        claim_folder(out, "robust", force=force, say=say)
        engine_ready(say)
        spec = uncertainty_spec(c)
        return run_robust(spec, c.robust, c.earth.bounds.as_dict(), out, claim=False,
                          say=say, where=c.file, campaign_sha256=c.sha256)


def _riskmap_room(c: Campaign, out: Path, force: bool):
    """A risk map goes into a new folder or beside the same campaign's run, never over an
    earlier risk map unless ``force``, never beside another campaign's run."""
    check_campaign(out, c.sha256, "riskmap", c.file or c.name)
    there = [f for f in RISKMAP_OUTPUTS if (out / f).exists()]
    if there and not force:
        raise ValueError(f"output folder {out} already holds a risk map ({', '.join(there)}); "
                         "--force replaces it, or choose another --out")


def run_riskmap_job(c: Campaign, out: Path | None = None, *, progress: bool = True,
                    force: bool = False, say=_quiet) -> dict:
    """``robustqual riskmap``: the risk map of ``[riskmap]`` under the campaign's
    dispersions, around the design under study (the deterministic optimum with
    ``[optimize]`` and no ``[design]``); marks the robust optimum of ``out``, if any."""
    check_uncertainty(c)
    out = Path(out) if out else default_out(c)
    est = riskmap_estimate(c)
    say(est.line())
    est.check(c.file)
    with FolderLock(out, "riskmap", say):
        _riskmap_room(c, out, force)
        engine_ready(say)
        c = design_stage(c, say)
        return run_riskmap(c, uncertainty_spec(c), out, progress=progress, say=say)
