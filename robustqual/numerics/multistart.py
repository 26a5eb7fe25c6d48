"""Global-then-local constrained minimization of batched functions.

Model-agnostic: the function evaluates many points in one call (for us, one batched
simulation), so both stages are organized around batches:

1. **global stage**: a scrambled Sobol' design (``scipy.stats.qmc``) over the bounds,
   evaluated in one call, ranked by a penalty merit;
2. **local stage**: SLSQP from the best distinct points, with forward-difference
   gradients computed in one call of the ``d`` shifted points per iterate (a line-search
   point costs one point).

The problem is posed on the unit cube (variables scaled by their bounds).

Garbage is never called converged: bounds must be finite, and a local run that ends at a
non-finite design or objective (failed evaluations) is *failed*; the result's ``status``
is ``converged``, ``infeasible`` or ``failed`` and its message says which and why.
"""
from __future__ import annotations

import contextlib
import contextvars
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

__all__ = ["LocalRun", "OptimizeResult", "multistart_minimize", "STATUSES", "search_progress"]

#: The progress callback of the searches run inside :func:`search_progress`.
_PROGRESS = contextvars.ContextVar("multistart_progress", default=None)


@contextlib.contextmanager
def search_progress(callback):
    """Within the block, every batched evaluation of any :func:`multistart_minimize` calls
    ``callback(points, best)``: the points evaluated so far and the lowest finite objective
    among them (NaN before the first)."""
    token = _PROGRESS.set(callback)
    try:
        yield
    finally:
        _PROGRESS.reset(token)

#: How a minimization ended: a feasible finite optimum, no feasible point, or no finite one.
STATUSES = ("converged", "stopped", "infeasible", "failed")


@dataclass
class LocalRun:
    """One SLSQP run: start, end, and how it ended."""

    x0: np.ndarray
    x: np.ndarray
    objective: float
    eq: np.ndarray
    ineq: np.ndarray
    success: bool
    message: str
    nit: int
    violation: float


@dataclass
class OptimizeResult:
    """Best point found, with convergence and constraint residuals.

    Attributes
    ----------
    x : ndarray
        Best point (in the caller's units).
    objective : float
        Objective there.
    eq, ineq : ndarray
        Constraint values there (``eq == 0`` and ``ineq >= 0`` are feasible).
    feasible : bool
        Whether every constraint holds within the tolerances.
    violation : float
        Largest constraint violation (0 when feasible).
    message : str
        Plain summary, saying so when no feasible point was found.
    runs : list of LocalRun
        Every local run, best first.
    n_calls, n_points : int
        Batched calls and points evaluated.
    evaluated : tuple of ndarray
        ``(X, f, feasible)``: every point evaluated (global stage, iterates, line-search
        and finite-difference points; (n_points, d), caller's units), its objective and
        whether it met the constraints within the tolerances.
    status : str
        One of :data:`STATUSES`: ``converged`` (feasible, finite, and its local run
        converged), ``stopped`` (feasible and finite, but its local run stopped at a limit
        before it converged: the message names it), ``infeasible`` (finite, constraints
        violated), ``failed`` (the best end is not a finite design with a finite objective:
        its evaluations failed).
    """

    x: np.ndarray
    objective: float
    eq: np.ndarray
    ineq: np.ndarray
    feasible: bool
    violation: float
    message: str
    runs: list = field(default_factory=list)
    n_calls: int = 0
    n_points: int = 0
    status: str = "converged"
    evaluated: tuple = ()


def _feasible(eq, ineq, eq_tol, ineq_tol):
    """Whether every equality is within ``eq_tol`` and every inequality >= ``-ineq_tol``
    (per row of 2-D arrays; a NaN constraint is not met)."""
    return np.all(np.abs(eq) <= eq_tol, axis=-1) & np.all(ineq >= -ineq_tol, axis=-1)


def _violation(eq, ineq):
    v = np.zeros(eq.shape[0] if eq.ndim > 1 else 1)
    if eq.size:
        v = np.maximum(v, np.max(np.abs(eq), axis=-1))
    if ineq.size:
        v = np.maximum(v, np.max(np.maximum(-ineq, 0.0), axis=-1))
    return v


class _Scaled:
    """The caller's batched function on the unit cube, counting calls and points and
    keeping every point's objective and constraint violation."""

    def __init__(self, fun, lo, hi):
        self.fun, self.lo, self.hi = fun, lo, hi
        self.n_calls = 0
        self.n_points = 0
        self.seen = []                  # (X, f, eq, ineq) of each call
        self.best = np.nan
        self.progress = _PROGRESS.get()

    def __call__(self, U):
        self.n_calls += 1
        self.n_points += U.shape[0]
        X = self.lo + np.clip(U, 0.0, 1.0) * (self.hi - self.lo)
        f, eq, ineq = self.fun(X)
        f = np.asarray(f, float)
        eq = np.asarray(eq, float).reshape(U.shape[0], -1)
        ineq = np.asarray(ineq, float).reshape(U.shape[0], -1)
        self.seen.append((X, f, eq, ineq))
        if self.progress is not None:
            ok = f[np.isfinite(f)]
            if ok.size:
                self.best = float(np.fmin(self.best, ok.min()))
            self.progress(self.n_points, self.best)
        return f, eq, ineq

    def evaluated(self, eq_tol, ineq_tol):
        """``(X, f, feasible)`` of every point evaluated so far."""
        if not self.seen:
            return np.zeros((0, self.lo.size)), np.zeros(0), np.zeros(0, bool)
        X, f, eq, ineq = (np.concatenate(a) for a in zip(*self.seen, strict=True))
        return X, f, np.isfinite(f) & _feasible(eq, ineq, eq_tol, ineq_tol)


def _global_stage(evaluate, d, n_global, n_starts, seed, penalty, min_distance):
    """Sobol' points ranked by a penalty merit; the best distinct ones start SLSQP."""
    m = int(2 ** np.ceil(np.log2(max(n_global, 2))))
    U0 = qmc.Sobol(d, scramble=True, seed=seed).random(m)
    f0, e0, i0 = evaluate(U0)
    merit = f0 + penalty * (np.sum(e0**2, axis=1) + np.sum(np.minimum(i0, 0.0) ** 2, axis=1))
    merit = np.where(np.isfinite(merit), merit, np.inf)
    order = np.argsort(merit, kind="stable")
    starts_idx = []
    for j in order:
        if not np.isfinite(merit[j]):
            break
        if all(np.linalg.norm(U0[j] - U0[k]) >= min_distance for k in starts_idx):
            starts_idx.append(j)
        if len(starts_idx) == n_starts:
            break
    if not starts_idx:
        raise ValueError("every point of the global stage failed to evaluate")
    return [U0[j] for j in starts_idx], e0.shape[1], i0.shape[1]


class _ForwardDifferences:
    """Values at a point (one call of that point) and, when asked, its forward-difference
    Jacobians (one call of the ``d`` shifted points), each cached.

    SLSQP asks for the values at every line-search point but for the Jacobians only at
    the iterates, so the shifted points are evaluated only where they are needed.  The
    Jacobians are those of one call of all ``d + 1`` points whenever ``fun`` evaluates
    each point independently of the others in its batch.
    """

    def __init__(self, evaluate, fd_step):
        self.evaluate, self.fd_step = evaluate, fd_step
        self.values_at, self.jacobians_at = {}, {}

    def _raw(self, u):
        """The cache key of ``u`` and the point first evaluated under it, with its values.

        Points that round alike share an entry, and the Jacobian is taken at the point
        first evaluated, so that it is the one a single call of all ``d + 1`` points at
        that point gives.
        """
        key = np.round(u, 14).tobytes()
        if key not in self.values_at:
            f, eq, ineq = self.evaluate(u[None])
            self.values_at[key] = (np.array(u, float), f[0], eq[0], ineq[0])
        return key, self.values_at[key]

    def values(self, u):
        """``(f, eq, ineq)`` at ``u`` as the solver sees them: a failed objective reads as
        1e3, so that SLSQP steps away from it (see :meth:`true_values` for the real one)."""
        f, eq, ineq = self.true_values(u)
        return (1e3 if not np.isfinite(f) else f), eq, ineq

    def true_values(self, u):
        """``(f, eq, ineq)`` at ``u`` as evaluated (a failed point keeps its NaN)."""
        _, f, eq, ineq = self._raw(u)[1]
        return f, eq, ineq

    def jacobians(self, u):
        """Forward-difference Jacobians ``(df, deq, dineq)`` at ``u``."""
        key, (u0, f0, e0, i0) = self._raw(u)
        if key not in self.jacobians_at:
            step = np.where(u0 + self.fd_step <= 1.0, self.fd_step, -self.fd_step)
            f, eq, ineq = self.evaluate(u0 + np.diag(step))
            self.jacobians_at[key] = ((f - f0) / step, ((eq - e0) / step[:, None]).T,
                                      ((ineq - i0) / step[:, None]).T)
        return self.jacobians_at[key]


def _local_runs(at, first, n_eq, n_in, lo, hi, maxiter, ftol, tols):
    """SLSQP from every start; returns the :class:`LocalRun` list (unsorted).  ``tols``:
    ``(eq_tol, ineq_tol)`` of feasibility."""
    d = lo.size
    cons = []
    if n_eq:
        cons.append({"type": "eq", "fun": lambda u: at.values(u)[1],
                     "jac": lambda u: at.jacobians(u)[1]})
    if n_in:
        cons.append({"type": "ineq", "fun": lambda u: at.values(u)[2],
                     "jac": lambda u: at.jacobians(u)[2]})
    runs = []
    for u_start in first:
        sol = minimize(lambda u: at.values(u)[0], u_start, jac=lambda u: at.jacobians(u)[0],
                       method="SLSQP", bounds=[(0.0, 1.0)] * d, constraints=cons,
                       options={"maxiter": maxiter, "ftol": ftol})
        u = np.clip(sol.x, 0.0, 1.0)
        if np.all(np.isfinite(u)):
            f, eq, ineq = at.true_values(u)     # the run keeps a failure as a failure
        else:
            f, eq, ineq = np.nan, np.full(n_eq, np.nan), np.full(n_in, np.nan)
        message = str(sol.message)
        start = at.true_values(u_start)        # cached: SLSQP evaluated it first
        if _start_is_better(start, (f, eq, ineq), tols):
            u, (f, eq, ineq) = u_start, start
            message += " (its end was worse than its start: the start is kept)"
        runs.append(LocalRun(lo + u_start * (hi - lo), lo + u * (hi - lo), float(f), eq, ineq,
                             bool(sol.success), message, int(sol.nit),
                             float(_violation(eq[None], ineq[None])[0])))
    return runs


def _start_is_better(start, end, tols) -> bool:
    """Whether a local run's start ``(f, eq, ineq)`` is feasible and better than its end
    (SLSQP returns its last iterate, which a stalled line search can leave worse than
    where it began): a run never ends worse than it started."""
    def ok(v):
        f, eq, ineq = v
        return bool(np.isfinite(f) and np.all(np.isfinite(eq)) and np.all(np.isfinite(ineq))
                    and _feasible(eq, ineq, *tols))
    return ok(start) and (not ok(end) or start[0] < end[0])


def _finite(r) -> bool:
    return bool(np.isfinite(r.objective) and np.all(np.isfinite(r.x))
                and np.all(np.isfinite(r.eq)) and np.all(np.isfinite(r.ineq)))


def _best(runs, eq_tol, ineq_tol, calls):
    """Sort the runs (feasible first, then finite by violation, then failed) into the
    result, whose status says which kind the best one is."""
    def feasible(r):
        return _finite(r) and bool(_feasible(r.eq, r.ineq, eq_tol, ineq_tol))

    runs.sort(key=lambda r: (not feasible(r), not _finite(r),
                             r.objective if feasible(r) else
                             r.violation if _finite(r) else 0.0))
    best = runs[0]
    ok = feasible(best)
    if ok and best.success:
        status = "converged"
        msg = f"converged: {sum(r.success for r in runs)}/{len(runs)} local runs succeeded"
    elif ok:
        status = "stopped"
        msg = (f"stopped: the best design meets the constraints, but its local run did not "
               f"converge (SLSQP: {best.message}, after {best.nit} iterations; "
               f"{sum(r.success for r in runs)}/{len(runs)} local runs converged): raise the "
               "iteration limit (maxiter) or the tolerance (ftol)")
    elif _finite(best):
        status = "infeasible"
        msg = (f"no feasible point found within the bounds: smallest constraint violation "
               f"{best.violation:.3g} (eq {np.round(best.eq, 6).tolist()}, "
               f"ineq {np.round(best.ineq, 6).tolist()})")
    else:
        status = "failed"
        msg = (f"failed: none of the {len(runs)} local runs ended at a finite design with a "
               "finite objective (the evaluations there failed); check the bounds and the "
               "inputs")
    return OptimizeResult(best.x, best.objective, best.eq, best.ineq, ok,
                          0.0 if ok else best.violation if _finite(best) else np.inf, msg,
                          runs, calls.n_calls, calls.n_points, status,
                          calls.evaluated(eq_tol, ineq_tol))


def multistart_minimize(fun, bounds, *, n_global: int = 256, n_starts: int = 4,
                        seed: int = 0, eq_tol: float = 1e-4, ineq_tol: float = 1e-6,
                        fd_step: float = 1e-5, maxiter: int = 100, penalty: float = 100.0,
                        min_distance: float = 0.1, starts=None,
                        ftol: float = 1e-10) -> OptimizeResult:
    """Minimize ``f(x)`` subject to ``eq(x) = 0`` and ``ineq(x) >= 0`` within bounds.

    Parameters
    ----------
    fun : callable
        ``fun(X) -> (f, eq, ineq)`` for ``X`` of shape (k, d): arrays of shapes (k,),
        (k, m_eq) and (k, m_in). Non-finite values mark failed points.
    bounds : array_like, shape (d, 2)
        Lower and upper bounds; each lower below its upper.
    n_global : int
        Points of the global Sobol' stage (rounded up to a power of two).
    n_starts : int
        Local runs, from the best distinct global points.
    seed : int
        Seed of the Sobol' scrambling.
    eq_tol, ineq_tol : float
        Tolerances for calling a point feasible.
    fd_step : float
        Forward-difference step on the unit cube.
    maxiter : int
        SLSQP iteration limit per run.
    penalty : float
        Weight of squared violations in the global stage's merit.
    min_distance : float
        Minimum distance between starts on the unit cube.
    starts : array_like, shape (m, d), optional
        Extra local starts in the caller's units (e.g. a known good design), run in
        addition to the ``n_starts`` from the global stage.
    ftol : float
        SLSQP's stopping tolerance on the objective (its change between iterates).  The
        default suits a deterministic objective; a Monte Carlo estimate needs no more
        than a fraction of its standard error.

    Returns
    -------
    OptimizeResult
    """
    bounds = np.asarray(bounds, dtype=float)
    lo, hi = bounds[:, 0], bounds[:, 1]
    if not np.all(np.isfinite(bounds)):
        i = int(np.argmax(~np.all(np.isfinite(bounds), axis=1)))
        raise ValueError(f"bounds of variable {i}: [{lo[i]:g}, {hi[i]:g}]: expected finite "
                         "numbers")
    if np.any(~(hi > lo)):
        i = int(np.argmax(~(hi > lo)))
        raise ValueError(f"bounds of variable {i}: lower {lo[i]:g} must be below upper {hi[i]:g}")
    evaluate = _Scaled(fun, lo, hi)
    first, n_eq, n_in = _global_stage(evaluate, lo.size, n_global, n_starts, seed, penalty,
                                      min_distance)
    if starts is not None:
        first += [np.clip((np.asarray(x, float) - lo) / (hi - lo), 0.0, 1.0)
                  for x in np.atleast_2d(starts)]
    runs = _local_runs(_ForwardDifferences(evaluate, fd_step), first, n_eq, n_in, lo, hi,
                       maxiter, ftol, (eq_tol, ineq_tol))
    return _best(runs, eq_tol, ineq_tol, evaluate)
