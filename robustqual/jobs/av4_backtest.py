"""``robustqual backtest``: a campaign's dispersion model against the AV-4 flight."""
from __future__ import annotations

from ..campaign import builder_names
from ..campaign.sections import Campaign
from ..flighttest.backtest import BacktestModel, require_av4_input, run_backtest
from ..flighttest.dispersions import AV4_INPUTS
from ..studies.calibration_posterior import av4_posterior
from ..uq import Dispersion

__all__ = ["backtest_model", "backtest_inputs", "backtest_campaign"]


def backtest_model(c: Campaign, n: int | None = None, seed: int | None = None) -> BacktestModel:
    """The campaign's dispersion model as the backtest needs it: the builder's inputs it
    uses and its own tables of AV-4 inputs (runs the AV-4 calibration posterior of both
    load models, once per process)."""
    names, own = backtest_inputs(c)
    post = av4_posterior(c.calibration, c.campaign.model_set)
    return BacktestModel(c.trigger.kind, c.uncertainty.sigma_convention, c.atmosphere, post,
                         c.campaign.model_set, c.backtest.n if n is None else n,
                         c.backtest.seed if seed is None else seed, c.uncertainty.rtol,
                         inputs=names, overrides=own)


def backtest_inputs(c: Campaign) -> tuple:
    """The AV-4 builder's inputs the campaign uses and its own dispersions of AV-4 inputs
    (checked before any work: a model with none of them has nothing to backtest)."""
    names = builder_names(c)
    own = tuple(Dispersion(d.name, d.distribution, dict(d.params), d.source)
                for d in c.dispersions if d.name in AV4_INPUTS)
    require_av4_input(names, own, str(c.file) if c.file else "")
    return names, own


def backtest_campaign(c: Campaign, n: int | None = None, seed: int | None = None) -> dict:
    """The AV-4 backtest of a campaign's dispersion model, both load models (JSON-ready);
    ``n`` and ``seed`` override its ``[backtest]`` table."""
    return run_backtest(backtest_model(c, n, seed))
