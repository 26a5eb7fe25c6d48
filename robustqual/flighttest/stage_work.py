"""What each stage of the flight test's jobs will do, counted before it starts.

Each function returns a stage's :class:`~robustqual.runs.machine_rates.Work`: the engine's
integration steps and calls (from the trajectories the stage will fly) and its host units
(the work around the calls: statistics, fits, tables).  Neither depends on the machine;
:mod:`robustqual.runs.machine_rates` turns them into seconds with this machine's measured
rates.

Where a count cannot be known before the stage runs -- how many iterates SLSQP takes -- a
typical count stands in, and the stage's bound (every local run at its iteration limit)
stays what a job is refused by.  The typical counts and the host coefficients are
measurements of the shipped campaigns on the development machine, kept with their
provenance in ``robustqual/data/stage_costs.toml``; ``python tools/stage_costs.py`` measures
them again beside the planned figures, ``python tools/estimates.py`` judges the estimates
against the measured times.
"""
from __future__ import annotations

import tomllib
from functools import lru_cache
from importlib import resources

from ..runs.machine_rates import Work

__all__ = ["stage_costs", "engine_work", "optimizer_work", "calibration_work",
           "uncertainty_work", "backtest_work", "robust_work", "riskmap_work", "report_work"]


@lru_cache(maxsize=1)
def stage_costs() -> dict:
    """``robustqual/data/stage_costs.toml``: steps per trajectory, typical counts and host
    coefficients of each stage, with where they were measured."""
    text = resources.files("robustqual.data").joinpath("stage_costs.toml").read_text()
    return tomllib.loads(text)


def _host(stage: str, **features) -> float:
    """Host units of ``stage``: its coefficients times the features (``base`` is 1)."""
    coef = stage_costs()["host"][stage]
    return coef.get("base", 0.0) + sum(coef.get(k, 0.0) * v for k, v in features.items())


def _steps(kind: str, trajectories: float) -> float:
    return stage_costs()["steps_per_trajectory"][kind] * trajectories


def engine_work(compiled: bool, measured: bool) -> Work:
    """Loading (or, the first time, compiling: ``[compile] engine`` reference compiles) the
    engine, and measuring the machine's rates when they are not cached yet."""
    return Work(host=_host("engine", probe=0.0 if measured else 1.0),
                compiles=0.0 if compiled else stage_costs()["compile"]["engine"])


def _by_set(table: dict, model_set: str) -> float:
    return table.get(model_set, max(table.values()))


def optimizer_work(n_global: int, n_starts: int, runs: int = 1,
                   model_set: str = "literature") -> Work:
    """``runs`` deterministic optimizations: the global Sobol' points in one call, then
    SLSQP from ``n_starts`` starts (and the paper's design) at the model set's typical
    count of points and calls per start."""
    t = stage_costs()["typical"]
    starts = n_starts + 1
    points = (1 << max(1, (n_global - 1).bit_length())) + starts * _by_set(
        t["optimizer_points"], model_set)
    calls = 1 + starts * _by_set(t["optimizer_calls"], model_set)
    return Work(steps=runs * _steps("optimizer", points), calls=runs * calls,
                host=runs * _host("deterministic optimization", calls=calls))


def calibration_work(posteriors: int, stacking: bool) -> Work:
    """The constants' posteriors, one per (model set, load model), and the stacking weights'
    leave-one-flight-out fits when the ensemble is weighted by the flights."""
    t = stage_costs()["typical"]
    traj = posteriors * t["posterior_trajectories"] + stacking * t["stacking_trajectories"]
    calls = posteriors * t["posterior_calls"] + stacking * t["stacking_calls"]
    return Work(steps=_steps("calibration", traj), calls=calls,
                host=_host("constants' calibration", posteriors=posteriors,
                           stacking=float(stacking)))


def uncertainty_work(trajectories: int, calls: int, sobol_rows: int, models: int) -> Work:
    """The uncertainty run: its trajectories in ``calls`` batches, then the summary, whose
    polynomial-chaos fits use at most 4,000 rows (``sobol_rows``: the rows of the Sobol'
    indices, 0 without them)."""
    return Work(steps=_steps("earth", trajectories), calls=calls,
                host=_host("uncertainty run", pce=min(sobol_rows, 4000) / 4000,
                           models=models))


def backtest_work(n: int, targeting_model: bool, models: int = 2) -> Work:
    """The AV-4 backtest: ``n`` samples per load model and the variance shares' runs (one
    per role, ``max(256, n // 8)`` samples each); with ``targeting_model`` the targeting
    model is fitted again without AV-4."""
    t = stage_costs()["typical"]
    per_model = n + t["backtest_roles"] * max(256, n // 8)
    return Work(steps=_steps("backtest", models * per_model + 2), calls=models * 10,
                host=_host("AV-4 backtest", samples=n / 1e4,
                           targeting=float(targeting_model)))


def robust_work(rows_per_point: int, n_global: int, n_starts: int, check_trajectories: int,
                hard: bool) -> Work:
    """The robust search: each design point flies ``rows_per_point`` trajectories (the
    common samples, times the Mars twins and models); the global points, then SLSQP from
    ``n_starts + 1`` starts at a typical count of points (twice it for a worst-model
    objective, ``hard``), then the checks' fresh samples."""
    t = stage_costs()["typical"]
    per_start = t["robust_points"] * (2 if hard else 1)
    points = (1 << max(1, (n_global - 1).bit_length())) + (n_starts + 1) * per_start
    traj = rows_per_point * points + check_trajectories
    calls = 1 + (n_starts + 1) * per_start / 2 + 20
    return Work(steps=_steps("earth", traj), calls=calls,
                host=_host("robust optimization", trajectories=traj / 1e5, hard=float(hard)))


def riskmap_work(designs: int, n_samples: int, masses: int, optimizer: Work) -> Work:
    """The risk map: every grid design and mass flies the common samples; each mass is one
    deterministic optimization."""
    traj = (designs + masses + 2) * n_samples
    return optimizer + Work(steps=_steps("earth", traj), calls=designs + masses + 2,
                            host=_host("robust optimization", trajectories=traj / 1e5))


def report_work(pages: int) -> Work:
    """The report: each page drawn and written."""
    return Work(host=_host("report", pages=pages))


def typical_pages(has_backtest: bool, has_robust: bool, has_riskmap: bool) -> int:
    """Pages of a run's report (the default campaign's has 12, a risk map adds 2)."""
    return 8 + 2 * has_backtest + 2 * has_robust + 2 * has_riskmap


def ceil_div(a: int, b: int) -> int:
    """``ceil(a / b)`` for positive integers."""
    return -(-a // b) if b > 0 else 0


