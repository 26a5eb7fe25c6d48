"""The resolved run specification of an uncertainty run: everything a worker needs.

A :class:`RunSpec` is built once (from a campaign, by
:func:`robustqual.campaign.resolve.resolve_run_spec`), never edited, and travels to the
workers as JSON (:meth:`RunSpec.to_dict` / :meth:`RunSpec.from_dict`); it rebuilds the
uncertain test and draws every sample from its seed.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

import numpy as np

from ..studies.earth_problem import TestDesign
from ..uq.distributions import Dispersion, InputSpace
from ..uq.rqmc import replicated_saltelli_design
from ..uq.sampling import replicated_design, sample_unit
from ..uq.sensitivity import saltelli_design, saltelli_step
from ..uq.sequential import SequentialState, start_sequential
from ..uq.shapley import EXACT_MAX_D, ShapleyDesign, shapley_design
from ..runs.budget import Estimate
from .run_costs import TRAJECTORY, current_rates, row_bytes
from .stage_work import uncertainty_work
from .dispersions import sensitivity_readings
from .model_ensemble import EnsembleTest
from .inputs import role_of
from .run_settings import SETTINGS_KEYS, RunSettings, sensitivity_mode, settings_problems
from .uncertain import UncertainTest

__all__ = ["RunSpec", "RunDesign", "INDEPENDENT_ROLES", "n_rows", "run_estimate"]

#: Sample roles whose rows sample the joint distribution of the inputs (exceedance uses
#: only these): the A and B rows of a Saltelli design, or every row of another design.
#: Rows of a QMC design are not independent draws: their intervals come from replicates.
INDEPENDENT_ROLES = ("A", "B", "sample")


def _derived_seed(seed: int, stream: int) -> int:
    """A seed of its own for a second stream of draws (Shapley rows), from the run's."""
    return int(np.random.SeedSequence([seed, stream]).generate_state(1)[0])


@dataclass(frozen=True, eq=False)
class RunDesign:
    """The rows of a run (or of one stage of a sequential run).

    Attributes
    ----------
    U : unit-cube rows (n, d); NaN for Shapley rows, which are drawn as normal scores
    X : physical rows (n, d)
    roles : ``A``, ``B``, ``AB1``... of a Saltelli design, ``sample``, or ``shapley``
    replicate : replicate of each row (-1: none)
    stage : stage of a sequential run (0 otherwise)
    """

    U: np.ndarray
    X: np.ndarray
    roles: np.ndarray
    replicate: np.ndarray
    stage: np.ndarray

    def __len__(self):
        return len(self.X)

    @classmethod
    def of(cls, U, X, roles, replicate=None, stage: int = 0) -> RunDesign:
        n = len(X)
        rep = np.full(n, -1, dtype=np.int64) if replicate is None else \
            np.asarray(replicate, dtype=np.int64)
        return cls(np.asarray(U, float), np.asarray(X, float), np.asarray(roles, dtype=object),
                   rep, np.full(n, stage, dtype=np.int64))

    @classmethod
    def concat(cls, parts) -> RunDesign:
        return cls(*(np.concatenate([getattr(p, f) for p in parts])
                     for f in ("U", "X", "roles", "replicate", "stage")))


@dataclass(frozen=True)
class RunSpec:
    """An uncertainty run, resolved: the design, the dispersions and the run settings.

    Attributes
    ----------
    name : campaign name
    model_set : named model set
    model : load model (Earth and Mars)
    fpa_mars_deg : gamma_Mars [deg]
    reference : ``fixed`` or ``paired`` Mars reference
    design : the test design under study
    dispersions : the uncertain inputs (Dispersion), in sampling order
    correlation : correlation matrix of the Gaussian copula (rows of floats), or None
    sigma_convention : how AV-4 differences were read (``1-sigma`` or ``3-sigma``)
    settings : sampling plan, integrator tolerance and analysis settings
    trigger : the deploy trigger (``mach_q`` or ``altitude``)
    atmosphere : the nominal Earth atmosphere
        (:func:`~robustqual.flighttest.uncertain.nominal_atmosphere`)
    roles : the role of each dispersion, in their order (``targeting``, ``atmosphere``,
        ``constant``, ``other``); empty: each input's default role
    calibration : summary of the constants' AV-4 posterior (JSON-ready), or None
    scale_factors : the dispersion-scale grid (multiples k of AV-4's observed differences
        as the targeting sigma, the campaign's own k among them, increasing); empty: no
        scale curve (:mod:`~robustqual.flighttest.scale_curve`)
    scale_prior : prior of the predictive answer over the grid (``log_uniform``, ``none``)
    discrepancy : ``{"correlation", "curve"}`` of ``[discrepancy]`` (the Earth-Mars
        correlation the run draws the peak load's discrepancy at, and the curve's
        correlations), or None
    ensemble : the ``[epistemic]`` members in order, each ``{"model_set", "load_model",
        "weight", "dispersions"}`` (``dispersions``: the member's inputs as in
        :meth:`to_dict`, None for the primary pair); empty: the primary pair alone
        (:mod:`~robustqual.flighttest.model_ensemble`)
    """

    name: str
    model_set: str
    model: str
    fpa_mars_deg: float
    reference: str
    design: TestDesign
    dispersions: tuple
    correlation: tuple | None
    sigma_convention: str
    settings: RunSettings
    trigger: str = "mach_q"
    atmosphere: str = "us1976"
    roles: tuple = ()
    calibration: dict | None = None
    scale_factors: tuple = ()
    scale_prior: str = "log_uniform"
    ensemble: tuple = ()
    discrepancy: dict | None = None

    def __post_init__(self):
        if not self.roles:
            object.__setattr__(self, "roles", tuple(role_of(d.name)
                                                    for d in self.dispersions))
        if len(self.roles) != len(self.dispersions):
            raise ValueError(f"RunSpec: {len(self.roles)} roles for "
                             f"{len(self.dispersions)} dispersions")

    def to_dict(self) -> dict:
        """A flat JSON-ready dict (the run folder's ``spec.json``)."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "settings"}
        out.update(asdict(self.settings))
        out["design"] = self.design.to_dict()
        out["dispersions"] = [{"name": d.name, "kind": d.kind, "params": dict(d.params),
                               "source": d.source, "role": r}
                              for d, r in zip(self.dispersions, self.roles, strict=True)]
        out["roles"] = list(self.roles)
        if not self.ensemble:
            out.pop("ensemble")          # a single-model run's spec.json as before
        else:
            out["ensemble"] = [dict(e) for e in self.ensemble]
        out["correlation"] = (None if self.correlation is None
                              else [list(r) for r in self.correlation])
        return out

    @classmethod
    def from_dict(cls, d: dict) -> RunSpec:
        """The inverse of :meth:`to_dict`.

        Raises
        ------
        ValueError
            A key is missing (a spec of an older robustqual) or malformed.
        """
        need = set(SETTINGS_KEYS) | {f.name for f in fields(cls)
                                 if f.name not in ("settings", "ensemble", "discrepancy")}
        if not isinstance(d, dict) or need - set(d):
            missing = sorted(need - set(d)) if isinstance(d, dict) else ["(not a table)"]
            raise ValueError(f"spec: missing {missing} (written by another robustqual "
                             "version?); start the run afresh")
        try:
            kw = {k: v for k, v in d.items() if k not in SETTINGS_KEYS}
            kw["settings"] = RunSettings(**{k: d[k] for k in SETTINGS_KEYS})
            kw["design"] = TestDesign.from_dict(d["design"])
            kw["dispersions"] = tuple(Dispersion(x["name"], x["kind"], dict(x["params"]),
                                                 x["source"]) for x in d["dispersions"])
            kw["correlation"] = (None if d["correlation"] is None
                                 else tuple(tuple(r) for r in d["correlation"]))
            kw["roles"] = tuple(d.get("roles", ()))
            kw["scale_factors"] = tuple(float(k) for k in d["scale_factors"])
            kw["ensemble"] = tuple(dict(e) for e in d.get("ensemble", ()))
            kw["discrepancy"] = d.get("discrepancy")
            return cls(**kw)
        except (KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"spec: malformed ({type(exc).__name__}: {exc})") from None

    @property
    def names(self) -> list[str]:
        """Names of the uncertain inputs, in sampling order."""
        return [d.name for d in self.dispersions]

    def space(self) -> InputSpace:
        """The input space of the dispersions (and their correlation)."""
        corr = None if self.correlation is None else np.asarray(self.correlation)
        return InputSpace(tuple(self.dispersions), corr)

    def test(self) -> UncertainTest:
        """The uncertain test this run evaluates."""
        return UncertainTest(self.design, self.space(), self.model, self.fpa_mars_deg,
                             self.reference, self.model_set, self.settings.rtol,
                             trigger=self.trigger, atmosphere=self.atmosphere)

    def member(self, i: int) -> RunSpec:
        """The run of ensemble member ``i`` alone (its model set, load model and
        dispersions; the same design, seed and settings)."""
        e = self.ensemble[i]
        if e["dispersions"] is None:
            return replace(self, ensemble=())
        disp = tuple(Dispersion(x["name"], x["kind"], dict(x["params"]), x["source"])
                     for x in e["dispersions"])
        return replace(self, model_set=e["model_set"], model=e["load_model"],
                       dispersions=disp, ensemble=())

    def run_test(self):
        """What the run's chunks evaluate: the test, with the ensemble's other members
        (:class:`~robustqual.flighttest.model_ensemble.EnsembleTest`) when there are any."""
        others = [(i, self.member(i).test()) for i, e in enumerate(self.ensemble)
                  if e["dispersions"] is not None]
        return EnsembleTest(self.test(), others) if others else self.test()

    @property
    def n_models(self) -> int:
        """Models the run evaluates per row (1 without an ensemble)."""
        return max(1, len(self.ensemble))

    def role(self, name: str) -> str:
        """The role of the dispersion ``name``."""
        return self.roles[self.names.index(name)]

    def correlated_pairs(self) -> list:
        """``(name, name, rho)`` of the correlated inputs."""
        return self.space().correlated_pairs()

    def check(self, where: str | None = None):
        """Refuse inconsistent settings before any work.

        ``where`` (the campaign file) starts the message.

        Raises
        ------
        ValueError
            Naming the ``[uncertainty]`` key and what is expected of it.
        """
        problems = settings_problems(self.settings, self.correlated_pairs())
        if problems:
            key, why = problems[0]
            raise ValueError(f"{where or f'campaign {self.name!r}'} [uncertainty] {key}: {why}")

    @property
    def sensitivity(self) -> str:
        """``sobol``, ``shapley`` or ``none`` (``auto`` resolved for these inputs)."""
        return sensitivity_mode(self.settings, self.correlated_pairs())

    def design_rows(self, space: InputSpace) -> RunDesign:
        """The rows of a fixed design, from the seed (not used by a sequential run).

        A Saltelli design has the roles ``A``, ``AB1``... (``BA1``... with second
        order), ``B`` per base point; other designs ``sample``.  A replicated design (a
        QMC method with ``replicates > 1``) carries the replicate of each row.
        """
        s, R = self.settings, self.settings.replicates
        if s.method == "saltelli":
            if R > 1:
                U, X, rep = replicated_saltelli_design(space, s.n, s.seed, R, s.second_order)
            else:
                (U, X), rep = saltelli_design(space, s.n, s.seed, s.second_order), None
            block = ["A"] + [f"AB{i + 1}" for i in range(space.d)]
            if s.second_order:
                block += [f"BA{i + 1}" for i in range(space.d)]
            return RunDesign.of(U, X, np.tile(block + ["B"], s.n), rep)
        if s.replicated:
            U, rep = replicated_design(s.method, s.n, space.d, s.seed, R)
        else:
            U, rep = sample_unit(s.method, s.n, space.d, s.seed), None
        return RunDesign.of(U, space.transform(U), np.full(len(U), "sample"), rep)

    def shapley_design(self, space: InputSpace) -> ShapleyDesign | None:
        """The Shapley-effect rows when the sensitivity answer is Shapley effects."""
        if self.sensitivity != "shapley":
            return None
        s = self.settings
        return shapley_design(space, s.shapley_n_outer, s.shapley_n_inner,
                              _derived_seed(s.seed, 0x5348))

    def shapley_rows(self, design: ShapleyDesign, stage: int = 0) -> RunDesign:
        """The rows of a Shapley design as run rows (no unit-cube germs: NaN)."""
        n = design.n_rows
        return RunDesign.of(np.full((n, design.d), np.nan), design.X, np.full(n, "shapley"),
                            None, stage)

    def sequential_start(self, d: int) -> SequentialState:
        """The first state of a sequential run (``target_halfwidth > 0``)."""
        s = self.settings
        m = s.n // s.replicates
        return start_sequential(s.method, d, s.seed, s.target_halfwidth,
                                rule=s.sequential_rule, conf=s.conf, replicate_size=m,
                                replicates=s.replicates,
                                max_looks=max(1, 1 + (s.max_samples // s.n).bit_length() - 1),
                                max_replicates=max(s.replicates, s.max_samples // m))

    def estimate(self, workers: int = 1) -> Estimate:
        """Memory and time of the run, before any sampling (:mod:`~.budget`)."""
        e = run_estimate(self.settings, len(self.dispersions), self.reference == "paired",
                         self.sensitivity, workers,
                         len(self.scale_factors) + len(sensitivity_readings(
                             self.sigma_convention, bool(self.scale_factors))),
                         self.n_models)
        return replace(e, scope=self.name)


def n_rows(s: RunSettings, d: int, sensitivity: str) -> int:
    """Rows a run of ``d`` inputs evaluates at most (sequential: its ``max_samples``)."""
    rows = s.max_samples if s.sequential else \
        s.n * saltelli_step(d, s.second_order) if s.method == "saltelli" else s.n
    if sensitivity == "shapley":
        cells = 2**d - 1 if d <= EXACT_MAX_D else d
        rows += s.shapley_n_outer * cells * s.shapley_n_inner
    return rows


def _scaled_rows(s: RunSettings, d: int, scales: int) -> tuple[int, float]:
    """Trajectories the scale curve adds, and its share of a chunk's rows: its ``scales``
    points but the campaign's own, whose responses are the plain rows'."""
    scales = max(scales - 1, 0)
    if not scales:
        return 0, 0.0
    share = 2 / saltelli_step(d, s.second_order) if s.method == "saltelli" else 1.0
    design = s.max_samples if s.sequential else \
        s.n * saltelli_step(d, s.second_order) if s.method == "saltelli" else s.n
    return int(scales * share * design), scales * share


def run_estimate(s: RunSettings, d: int, paired: bool, sensitivity: str,
                 workers: int = 1, scales: int = 0, models: int = 1) -> Estimate:
    """Memory and time of a run of ``d`` inputs, before any sampling (:mod:`~.budget`).

    ``sensitivity`` is the resolved mode (``sobol``, ``shapley``, ``none``); the main job
    asks before its optimizer, when only the number of inputs is known.  ``scales``: the
    points of the scale curve (the campaign's own included), each but the campaign's own
    evaluated on the probability rows of every chunk (the primary model's only);
    ``models``: the ensemble's members, each evaluated on every row.
    """
    extra, share = _scaled_rows(s, d, scales)
    rows = n_rows(s, d, sensitivity)
    per = 2 if paired else 1
    what = (f"[uncertainty] n = {s.n}" + (f", max_samples = {s.max_samples}"
                                          if s.sequential else "")
            + f" ({s.method}, {d} inputs" + (", paired reference" if paired else "")
            + (f", Shapley {s.shapley_n_outer} x {s.shapley_n_inner}"
               if sensitivity == "shapley" else "") + f"; chunk_size = {s.chunk_size}"
            + (f"; {models} models" if models > 1 else "") + ")")
    what += f" and [epistemic] scale_factors ({scales} scales)" if scales else ""
    batch = math.ceil(min(s.chunk_size, rows) * (models + share))
    flown = per * (models * rows + extra) + 201
    calls = per * math.ceil(rows / max(1, s.chunk_size)) * (models + (scales > 1)) + 20
    sobol_rows = 0 if sensitivity != "sobol" else (
        s.n * saltelli_step(d, s.second_order) if s.method == "saltelli" else rows)
    return Estimate("uncertainty run", what, flown, per * batch * max(1, workers), TRAJECTORY,
                    rows, row_bytes(d) + 24 * scales,
                    work=uncertainty_work(flown, calls, sobol_rows, models),
                    rates=current_rates())
