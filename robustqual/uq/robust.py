"""Optimization under uncertainty with common random numbers (model-agnostic).

A robust problem evaluates, for a batch of designs, every response on one fixed sample
set of the uncertain inputs (common random numbers: the same design always gets the same
value), and turns the sample responses into a smooth objective and constraints.  The
responses are named by the caller (``names``, the first one is the *primary* response):

``max_p_all``
    maximize P(all responses within ±band);
``min_p_peak``
    minimize P(|primary| > band) subject to chance constraints P(|r| > band) <= p_max
    for the responses listed in ``chance``;
``mean_std``
    minimize mean + k std of an error measure (``responses(...)["load_error"]``), subject
    to E[primary] = 0 and |E[r]| <= band for the responses in ``mean_within`` (for an
    Earth test: what the deterministic problem asks of the single trajectory, so that
    with zero dispersion both coincide).

A probability counted from indicators is a step function of the design; the optimizer
sees ``mean(prod_j s(band - |r_j|))`` with ``s`` a logistic of width ``smoothing``
(``|r|`` itself smoothed as ``sqrt(r^2 + smoothing^2)``), and the plain counted estimate
is always reported at the answer.  The optimizer is the generic global-then-local one
(:func:`robustqual.numerics.multistart.multistart_minimize`).
"""
from __future__ import annotations

import numpy as np

from ..numerics.multistart import multistart_minimize

__all__ = ["FORMULATIONS", "ERROR_KEY", "ENSEMBLE_MODES", "smooth_within", "RobustProblem",
           "EnsembleRobustProblem", "objective_probability"]

FORMULATIONS = ("max_p_all", "min_p_peak", "mean_std")
#: Key of the error measure that ``mean_std`` minimizes.
ERROR_KEY = "load_error"


def smooth_within(r, band, width):
    """Smoothed indicator of ``|r| <= band`` (logistic of the margin, width ``width``)."""
    a = np.sqrt(np.asarray(r, float) ** 2 + width**2)
    z = np.clip((band - a) / width, -60, 60)
    return 1.0 / (1.0 + np.exp(-z))


class RobustProblem:
    """A robust design problem over a fixed (common) sample set.

    Parameters
    ----------
    responses : callable
        ``responses(designs (k, p)) -> dict`` of arrays (k, n) over the common samples,
        one per name of ``names`` and, for ``mean_std``, :data:`ERROR_KEY` (any
        nonnegative measure); NaN marks a failed sample (see ``failed``).
    bounds : sequence of (lo, hi)
    names : sequence of str
        The responses judged against the band; the first is the primary one.
    formulation : str
        One of :data:`FORMULATIONS`.
    band : float
        Half-width of the good band, in percent (responses are percent errors; the
        ``mean_std`` constraints are scaled by 1/100). [%]
    smoothing : float
        Width of the smoothed indicator. [%]
    k : float
        Weight of the standard deviation (``mean_std``).
    chance : dict
        ``{response: p_max}`` chance constraints (``min_p_peak``).
    mean_within : sequence of str
        Responses whose mean must lie within ±band (``mean_std``).
    failed : {"miss", "exclude"}
        A failed sample of a design counts as a miss of every response (``miss``), or the
        design's probabilities are over its samples that did not fail (``exclude``), as
        ``[uncertainty] failed_samples`` says for the run's own tables.
    """

    def __init__(self, responses, bounds, names, formulation="max_p_all", band=10.0,
                 smoothing=1.0, k=1.0, chance=None, mean_within=(), failed="miss"):
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation {formulation!r}: expected one of {FORMULATIONS}")
        if failed not in ("miss", "exclude"):
            raise ValueError(f"failed samples {failed!r}: expected 'miss' or 'exclude'")
        self.failed = failed
        self.names = tuple(names)
        unknown = [r for r in [*(chance or {}), *mean_within] if r not in self.names]
        if not self.names or unknown:
            raise ValueError(f"robust problem: responses {unknown or '(none)'} are not among "
                             f"the names {list(self.names)}")
        self.responses, self.bounds = responses, np.asarray(bounds, float)
        self.formulation, self.band, self.smoothing, self.k = formulation, band, smoothing, k
        self.chance = dict(chance or {})
        self.mean_within = tuple(mean_within)

    def _ok(self, R):
        """Which samples of each design did not fail (k, n)."""
        return np.all([np.isfinite(R[r]) for r in self.names], axis=0)

    def _mean(self, x, ok):
        """Each design's mean of ``x`` (k, n) over its samples: all of them (``x`` is zero
        where its response failed) or, with ``failed = "exclude"``, those that did not fail
        (NaN when every one failed)."""
        if self.failed == "miss":
            return np.mean(x, axis=1)
        n = np.sum(ok, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(n > 0, np.sum(np.where(ok, x, 0.0), axis=1) / n, np.nan)

    def _search_mean(self, x, ok):
        """:meth:`_mean` for the search: a design whose every sample failed is within with
        probability 0 (the worst), so the optimizer never meets a NaN."""
        return np.nan_to_num(self._mean(x, ok), nan=0.0)

    def counted(self, R) -> dict:
        """Counted (unsmoothed) probabilities per design from response arrays."""
        out = {}
        ok = self._ok(R)
        within = ok.copy()
        for r in self.names:
            w = np.abs(np.nan_to_num(R[r], nan=np.inf)) <= self.band
            out[f"p_out_{r}"] = 1.0 - self._mean(w & ok, ok)
            within &= w
        out["p_all_within"] = self._mean(within, ok)
        out["n_failed"] = np.sum(~ok, axis=1)
        return out

    def _terms(self, R):
        return {r: np.where(np.isfinite(R[r]), smooth_within(np.nan_to_num(R[r]), self.band,
                                                             self.smoothing), 0.0)
                for r in self.names}

    def _max_p_all(self, R):
        w, ok = self._terms(R), self._ok(R)
        prod = w[self.names[0]]
        for r in self.names[1:]:
            prod = prod * w[r]
        p = self._search_mean(prod, ok)
        return -p, np.zeros((len(p), 0)), np.zeros((len(p), 0))

    def _min_p_peak(self, R):
        w, ok = self._terms(R), self._ok(R)
        f = 1.0 - self._search_mean(w[self.names[0]], ok)
        ineq = np.column_stack([c - (1.0 - self._search_mean(w[r], ok))
                                for r, c in self.chance.items()]) if self.chance else \
            np.zeros((len(f), 0))
        return f, np.zeros((len(f), 0)), ineq

    def _mean_std(self, R):
        J = R[ERROR_KEY]
        bad = ~np.all(np.isfinite(J), axis=1)
        f = np.where(bad, np.nan, np.mean(J, axis=1) + self.k * np.std(J, axis=1))
        eq = np.mean(R[self.names[0]], axis=1)[:, None] / 100.0
        tol = self.band / 100.0
        cols = []
        for r in self.mean_within:
            m = np.mean(R[r], axis=1) / 100.0
            cols += [tol - m, tol + m]
        return f, eq, np.column_stack(cols) if cols else np.zeros((len(f), 0))

    def batch_fun(self, X):
        """``(f, eq, ineq)`` for the optimizer (smoothed)."""
        R = self.responses(X)
        return {"max_p_all": self._max_p_all, "min_p_peak": self._min_p_peak,
                "mean_std": self._mean_std}[self.formulation](R)

    def optimize(self, **kwargs):
        """Global-then-local optimization; returns the optimizer's result."""
        return multistart_minimize(self.batch_fun, self.bounds, **kwargs)


def objective_probability(formulation: str, f):
    """The probability a formulation's objective ``f`` stands for, or None (``mean_std``
    is not a probability): ``max_p_all`` minimizes ``-P(all within)``, ``min_p_peak``
    ``1 - P(peak load within)`` (see :class:`RobustProblem`)."""
    f = np.asarray(f, float)
    if formulation == "max_p_all":
        return -f
    if formulation == "min_p_peak":
        return 1.0 - f
    return None


#: How an ensemble of robust problems is judged: the worst member, or the weighted mean.
ENSEMBLE_MODES = ("worst", "mixture")


class EnsembleRobustProblem:
    """One design judged under several models at once (the same formulation for each).

    ``worst``: the largest of the members' objectives (their objectives are minimized, so
    for ``max_p_all`` this maximizes the smallest smoothed P(all within)), with every
    member's constraints; ``mixture``: the weighted mean of the objectives and of the
    constraints (for probabilities and means, those of the mixture of the models).

    Parameters
    ----------
    problems : sequence of RobustProblem
        One per model, on the same bounds; the first is the primary (its
        :meth:`responses` and :meth:`counted` are this problem's).
    mode : {"worst", "mixture"}
    weights : sequence of float, optional
        Non-negative, summing to 1 (``mixture``).
    """

    def __init__(self, problems, mode="worst", weights=None):
        if mode not in ENSEMBLE_MODES:
            raise ValueError(f"ensemble mode {mode!r}: expected one of {ENSEMBLE_MODES}")
        self.problems = list(problems)
        if not self.problems:
            raise ValueError("an ensemble robust problem needs at least one problem")
        if mode == "mixture":
            w = np.asarray(weights if weights is not None else [], float)
            if (w.shape != (len(self.problems),) or not np.all(np.isfinite(w))
                    or np.any(w < 0) or not abs(w.sum() - 1) <= 1e-9):
                raise ValueError(f"mixture weights {weights!r}: expected "
                                 f"{len(self.problems)} non-negative numbers summing to 1")
            self.weights = w
        self.mode = mode
        self.bounds = self.problems[0].bounds
        self.responses = self.problems[0].responses
        self.counted = self.problems[0].counted

    def objectives(self, X) -> np.ndarray:
        """Each member's (smoothed) objective at the designs ``X``: shape (k, members)."""
        return np.column_stack([p.batch_fun(X)[0] for p in self.problems])

    def batch_fun(self, X):
        """``(f, eq, ineq)`` for the optimizer (smoothed)."""
        parts = [p.batch_fun(X) for p in self.problems]
        F = np.column_stack([q[0] for q in parts])
        if self.mode == "worst":
            return (np.max(F, axis=1), np.hstack([q[1] for q in parts]),
                    np.hstack([q[2] for q in parts]))
        w = self.weights
        return (F @ w, sum(wk * q[1] for wk, q in zip(w, parts, strict=True)),
                sum(wk * q[2] for wk, q in zip(w, parts, strict=True)))

    def optimize(self, **kwargs):
        """Global-then-local optimization; returns the optimizer's result."""
        return multistart_minimize(self.batch_fun, self.bounds, **kwargs)
