"""Shapley effects: variance shares of dependent inputs, on the inputs themselves.

Owen (2014) defines the Shapley effect of input ``i`` as its Shapley value in the game
whose value of a set ``J`` of inputs is the explained variance; Song, Nelson and Staum
(2016) show that the cost ``c(J) = E[Var(Y | X_{-J})]`` gives the same values and can be
estimated without bias by nested sampling:

    Sh_i = sum over J not containing i of  |J|! (d - |J| - 1)! / d!  [c(J + i) - c(J)],

with ``c(empty) = 0`` and ``c(all) = Var(Y)``.  The effects add up to ``Var(Y)``; divided
by it they are shares in [0, 1] whatever the dependence (Owen and Prieur, 2017; Iooss and
Prieur, 2019).  For independent inputs ``Sh_i = sum over u containing i of V_u / |u|``
(each interaction split equally).

Design.  For each outer sample ``k = 1 .. n_outer`` a base point ``X^(k)`` is drawn from
the joint distribution; for a set ``J`` the other inputs are held at ``X^(k)_{-J}`` and
``n_inner`` points of ``X_J`` are drawn from the conditional law given them.  Under the
Gaussian copula of :class:`~robustqual.uq.distributions.InputSpace` that conditional is
exact in the normal scores: ``Z_J | Z_{-J} = z`` is Gaussian with mean
``R_{J,-J} R_{-J,-J}^-1 z`` and covariance the Schur complement
``R_JJ - R_{J,-J} R_{-J,-J}^-1 R_{-J,J}``, mapped back through each marginal's quantile
function.  ``method="exact"`` visits every non-empty set ``J`` (``2^d - 1`` of them, used
for ``d <= 6``); ``method="permutations"`` draws one random ordering of the inputs per
outer sample and visits its ``d`` leading sets (Song et al.'s random-permutation
algorithm).

Intervals.  Both designs give, per outer sample, a vector ``phi_k`` of per-input
increments and ``v_k``, an unbiased estimate of ``Var(Y)``, independent over ``k``.  The
share ``S_i = mean(phi_i) / mean(v)`` gets a central-limit (delta-method) interval:
half-width ``z sd(psi_i) / sqrt(n_outer)`` with ``psi_ik = (phi_ik - S_i v_k) / mean(v)``.

Inputs without spread.  A zero-spread input is a constant: conditioning on it tells
nothing, and its effect is 0.  Its copula score, though, is correlated with the others',
and conditioning on that score would treat it as information about them (for
``X1 + X2 + X3`` with ``X2`` constant and correlated with both, 0.41 / 0.14 / 0.46 instead
of 0.5 / 0 / 0.5).  Such inputs are left out of the copula before any conditioning: the
design visits the sets of the other inputs only (the marginal copula of a sub-vector is the
Gaussian copula of the sub-matrix), and the constant inputs hold their value in every row.

Entry points: :func:`shapley_design` (the rows to evaluate, for one batched simulation),
:func:`shapley_analyze` (indices from the outputs, one response at a time), and
:func:`shapley_effects` (both, for a vectorized callable).
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from math import factorial

import numpy as np
import pandas as pd
from scipy import stats

from .contract import level, vector
from .degenerate import MAX_NAN_SHARE, complete_blocks_note, degenerate_note
from .distributions import InputSpace

__all__ = ["EXACT_MAX_D", "ShapleyDesign", "shapley_design", "shapley_analyze",
           "shapley_effects", "shapley_weights"]

#: Up to this many inputs, "auto" visits every subset.
EXACT_MAX_D = 6


@dataclass(frozen=True, eq=False)
class ShapleyDesign:
    """The rows of a Shapley-effect estimate, and how to read their outputs.

    Attributes
    ----------
    names : tuple of str
        Input names.
    method : {"exact", "permutations"}
    n_outer, n_inner : int
        Outer samples and inner (conditional) draws per visited set.
    seed : int
    subsets : tuple of tuple of int
        ``"exact"``: the visited sets, in the order of the cells, as positions in
        ``active``.
    perms : ndarray or None
        ``"permutations"``: the ordering of each outer sample, shape (n_outer,
        len(active)), as positions in ``active``.
    X : ndarray, shape (n_outer * n_cells * n_inner, d)
        Inputs to evaluate, outer sample after outer sample, cell after cell.
    Z : ndarray, same shape
        Their copula normal scores (0 for an input without spread).
    active : tuple of int
        The inputs with spread, whose sets the design visits; the others are constants
        with a Shapley effect of 0.
    """

    names: tuple
    method: str
    n_outer: int
    n_inner: int
    seed: int
    subsets: tuple
    perms: np.ndarray | None
    X: np.ndarray
    Z: np.ndarray
    active: tuple

    @property
    def d(self) -> int:
        return len(self.names)

    @property
    def n_cells(self) -> int:
        return len(self.subsets) if self.method == "exact" else len(self.active)

    @property
    def n_rows(self) -> int:
        return self.n_outer * self.n_cells * self.n_inner

    def rows_per_outer(self) -> int:
        return self.n_cells * self.n_inner


def shapley_weights(d: int) -> tuple[tuple, np.ndarray]:
    """Every non-empty subset of ``d`` inputs and the Shapley coefficient matrix.

    Returns
    -------
    subsets : tuple of tuple of int
        Sorted by size then lexicographically; the last is the full set.
    W : ndarray, shape (d, 2^d - 1)
        ``Sh_i = sum_J W[i, J] c(J)`` for costs ``c`` of the subsets, ``c(empty) = 0``:
        ``+|J - i|! (d - |J|)! / d!`` for ``i`` in ``J``, ``-|J|! (d - |J| - 1)! / d!``
        otherwise.
    """
    subsets = tuple(s for k in range(1, d + 1) for s in combinations(range(d), k))
    W = np.zeros((d, len(subsets)))
    for c, J in enumerate(subsets):
        s = len(J)
        for i in range(d):
            if i in J:
                W[i, c] = factorial(s - 1) * factorial(d - s) / factorial(d)
            else:
                W[i, c] = -factorial(s) * factorial(d - s - 1) / factorial(d)
    return subsets, W


def _conditional_scores(R, z_base, J, eps):
    """Normal scores with ``Z_J`` drawn given ``Z_{-J}`` = ``z_base`` (Schur complement).

    ``z_base`` (n, d); ``eps`` (n, m, |J|) standard normals; returns (n, m, d).
    """
    d = R.shape[0]
    J = list(J)
    rest = [i for i in range(d) if i not in J]
    n, m = eps.shape[:2]
    out = np.repeat(z_base[:, None, :], m, axis=1)
    if not rest:
        out[:, :, J] = eps @ np.linalg.cholesky(R).T
        return out
    A = np.linalg.solve(R[np.ix_(rest, rest)], R[np.ix_(rest, J)]).T      # |J| x |rest|
    cov = R[np.ix_(J, J)] - A @ R[np.ix_(rest, J)]
    mean = z_base[:, rest] @ A.T                                          # n x |J|
    out[:, :, J] = mean[:, None, :] + eps @ np.linalg.cholesky(cov).T
    return out


def _permutation_scores(R, z_base, perms, n_inner, rng):
    """Scores for the leading sets of each outer sample's ordering: (n, d, m, d).

    For ordering ``pi``, cell ``j`` redraws ``pi[0..j]`` given the others.  With the
    Cholesky factor ``L`` of ``R`` in the order ``reversed(pi)`` the held inputs come first,
    so the conditional draw keeps their whitened scores and renews the trailing ones.
    """
    n, d = z_base.shape
    rev = perms[:, ::-1]
    Rp = R[rev[:, :, None], rev[:, None, :]]                              # n x d x d
    L = np.linalg.cholesky(Rp)
    zp = np.take_along_axis(z_base, rev, axis=1)
    w = np.linalg.solve(L, zp[:, :, None])[:, :, 0]                       # whitened, n x d
    out = np.empty((n, d, n_inner, d))
    inv = np.argsort(rev, axis=1)
    for j in range(d):                      # cell j: the last j + 1 of reversed order renewed
        ww = np.repeat(w[:, None, :], n_inner, axis=1)
        ww[:, :, d - j - 1:] = rng.standard_normal((n, n_inner, j + 1))
        zz = ww @ np.transpose(L, (0, 2, 1))                              # n x m x d (rev)
        out[:, j] = np.take_along_axis(zz, inv[:, None, :], axis=2)
    return out


def shapley_design(space: InputSpace, n_outer: int = 1000, n_inner: int = 3, seed: int = 0,
                   method: str = "auto") -> ShapleyDesign:
    """The rows to evaluate for Shapley effects of ``space``'s inputs.

    Parameters
    ----------
    space : InputSpace
        Inputs, independent or dependent through the Gaussian copula; inputs without
        spread are left out of the copula (their effect is 0).
    n_outer : int
        Outer samples (the interval shrinks as ``1 / sqrt(n_outer)``), at least 10.
    n_inner : int
        Conditional draws per visited set, at least 2 (Song et al. recommend 3).
    seed : int
        The design is a deterministic function of ``(space, n_outer, n_inner, seed,
        method)``: a runner may regenerate it after a restart.
    method : {"auto", "exact", "permutations"}
        ``"auto"``: exact for at most 6 inputs with spread (:data:`EXACT_MAX_D`),
        permutations above.

    Returns
    -------
    ShapleyDesign
        ``n_outer (2^k - 1) n_inner`` rows (exact) or ``n_outer k n_inner``
        (permutations) in ``design.X``, for the ``k`` inputs with spread.

    Raises
    ------
    ValueError
        An unknown method, too small a design, or no input with spread.
    """
    if method not in ("auto", "exact", "permutations"):
        raise ValueError(f"method = {method!r}: expected 'auto', 'exact' or 'permutations'")
    if n_outer < 10 or n_inner < 2:
        raise ValueError(f"need n_outer >= 10 and n_inner >= 2, got n_outer={n_outer}, "
                         f"n_inner={n_inner}")
    active = tuple(i for i, dp in enumerate(space.dispersions) if not dp.degenerate)
    if not active:
        raise ValueError(f"shapley_design: no input of {space.names} has spread: there is no "
                         "variance to share")
    k = len(active)
    if method == "auto":
        method = "exact" if k <= EXACT_MAX_D else "permutations"
    R = space.copula[np.ix_(active, active)]
    rng = np.random.default_rng(seed)
    z_base = rng.standard_normal((n_outer, k)) @ np.linalg.cholesky(R).T
    perms, subsets = None, ()
    if method == "exact":
        subsets = shapley_weights(k)[0]
        cells = [_conditional_scores(R, z_base, J, rng.standard_normal((n_outer, n_inner,
                                                                         len(J))))
                 for J in subsets]
        Za = np.stack(cells, axis=1)                                      # n x cells x m x k
    else:
        perms = np.argsort(rng.random((n_outer, k)), axis=1)
        Za = _permutation_scores(R, z_base, perms, n_inner, rng)
    Z = np.zeros((Za.size // k, space.d))
    Z[:, active] = Za.reshape(-1, k)
    return ShapleyDesign(tuple(space.names), method, n_outer, n_inner, seed, subsets, perms,
                         space.from_normal_scores(Z), Z, active)


def _increments(design: ShapleyDesign, V, keep=None):
    """Per-outer increments ``phi`` (n_outer, d) and variance estimates ``v`` (n_outer,);
    the increments of the inputs without spread are 0.  ``keep``: the outer samples ``V``
    holds (all by default)."""
    n, k = V.shape[0], len(design.active)
    if design.method == "exact":
        _, W = shapley_weights(k)
        inc = V @ W.T
    else:
        steps = np.diff(np.column_stack([np.zeros(n), V]), axis=1)        # by position
        inc = np.empty((n, k))
        perms = design.perms if keep is None else design.perms[keep]
        np.put_along_axis(inc, perms, steps, axis=1)
    phi = np.zeros((n, design.d))
    phi[:, list(design.active)] = inc
    return phi, V[:, -1]


def shapley_analyze(design: ShapleyDesign, Y, conf: float = 0.95,
                    max_nan_share: float = MAX_NAN_SHARE):
    """Shapley effects of one response from its outputs on ``design.X``.

    Parameters
    ----------
    design : ShapleyDesign
    Y : array_like, shape (design.n_rows,)
        Outputs, in the row order of ``design.X``; NaN marks a failed sample.
    conf : float
        Level of the central-limit intervals.
    max_nan_share : float
        See :func:`~robustqual.uq.degenerate.degenerate_note`.

    Returns
    -------
    frame : DataFrame
        Index: input names; ``Sh`` (share of the variance), ``Sh_conf`` (half-width at
        ``conf``, central limit over the outer samples), ``Sh_var`` (effect in the
        output's unit squared).  An outer sample with a failed row is left out (each
        outer sample's increments use its whole block) and a note counts it; NaN when the
        output is degenerate or more than ``max_nan_share`` of the outer samples are left
        out.
    info : dict
        ``var_y`` and its half-width ``var_y_conf``, ``method``, ``n_outer``,
        ``n_outer_used`` (the outer samples the estimate is on), ``n_inner``, ``n_rows``,
        ``interval`` ("clt-delta-method"), ``notes``.
    """
    Y = vector(Y, "Y", "shapley_analyze")
    conf = level(conf, "shapley_analyze")
    if Y.size != design.n_rows:
        raise ValueError(f"shapley_analyze: Y has {Y.size} values, the design has "
                         f"{design.n_rows} rows ({design.n_outer} outer x {design.n_cells} "
                         f"sets x {design.n_inner} inner); Y comes from another design")
    info = {"method": design.method, "n_outer": design.n_outer, "n_inner": design.n_inner,
            "n_rows": design.n_rows, "interval": "clt-delta-method", "var_y": np.nan,
            "var_y_conf": np.nan, "n_outer_used": 0, "notes": []}
    nan = np.full(design.d, np.nan)
    empty = pd.DataFrame({"Sh": nan, "Sh_conf": nan, "Sh_var": nan}, index=list(design.names))
    why = degenerate_note(Y, max_nan_share=max_nan_share)
    if why:
        info["notes"].append(why)
        return empty, info
    blocks = Y.reshape(design.n_outer, design.n_cells, design.n_inner)
    keep = np.all(np.isfinite(blocks), axis=(1, 2))
    n = int(keep.sum())
    if n < design.n_outer:
        ok, note = complete_blocks_note(int((~np.isfinite(Y)).sum()), n, design.n_outer,
                                        "outer samples", "Shapley effects", max_nan_share)
        info["notes"].append(note)
        if not ok:
            return empty, info
    V = blocks[keep].var(axis=2, ddof=1)
    phi, v = _increments(design, V, keep)
    z = stats.norm.ppf(0.5 + conf / 2)
    vbar = v.mean()
    share = phi.mean(axis=0) / vbar
    psi = (phi - share * v[:, None]) / vbar
    half = z * psi.std(axis=0, ddof=1) / np.sqrt(n)
    info.update(var_y=float(vbar), var_y_conf=float(z * v.std(ddof=1) / np.sqrt(n)),
                n_outer_used=n)
    if np.max(half) > 0.1:
        info["notes"].append("some Shapley half-widths exceed 0.1: increase n_outer")
    fixed = [design.names[i] for i in range(design.d) if i not in design.active]
    if fixed:
        info["notes"].append(f"{', '.join(fixed)}: no spread, Shapley effect 0 (left out of "
                             "the copula before conditioning)")
    frame = pd.DataFrame({"Sh": share, "Sh_conf": half, "Sh_var": phi.mean(axis=0)},
                         index=list(design.names))
    return frame, info


def shapley_effects(fun, space: InputSpace, n_outer: int = 1000, n_inner: int = 3,
                    seed: int = 0, method: str = "auto", conf: float = 0.95):
    """Shapley effects of a vectorized callable ``fun(X) -> Y (n,)``.

    Returns
    -------
    frame, info
        As :func:`shapley_analyze`; ``info["design"]`` is the :class:`ShapleyDesign`.
    """
    design = shapley_design(space, n_outer, n_inner, seed, method)
    frame, info = shapley_analyze(design, np.asarray(fun(design.X), float), conf)
    info["design"] = design
    return frame, info
