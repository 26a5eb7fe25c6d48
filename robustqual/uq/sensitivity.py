"""Sobol sensitivity indices by two independent estimators.

* **Saltelli**: a Saltelli/Sobol' design of ``N (d + 2)`` points (``N (2d + 2)``
  with second order, ``SALib.sample.sobol``), first, total and optionally second-order
  indices (:mod:`robustqual.uq.sobol_estimators`: the estimators and bootstrap
  resamples of ``SALib.analyze.sobol``, vectorized, the same numbers).  The half-widths
  are the bootstrap's, or, on a design of independent replicates
  (:func:`~robustqual.uq.rqmc.replicated_saltelli_design`), Student t across the
  replicates' estimates, which fit a Sobol' design.
* **Polynomial chaos** (:mod:`robustqual.uq.pce`): a least-squares expansion in the
  orthonormal Legendre polynomials of the unit-cube germs, its degree chosen by hold-out
  error (every degree from one QR factorization), indices from its coefficients, with
  the hold-out relative error reported.  :mod:`robustqual.uq.chaos` is the independent
  path through chaospy, on the inputs themselves with each one's own orthogonal basis.

:func:`compare_indices` puts both side by side and flags differences larger than the
Saltelli interval plus the expansion's error.  Both work on any vectorized callable.

Both assume independent inputs and refuse a correlated :class:`InputSpace`
(:func:`check_independent`; use :mod:`robustqual.uq.shapley`), both return a note and no
indices for a degenerate output (:mod:`robustqual.uq.degenerate`), and both check their
arguments first (:mod:`robustqual.uq.contract`): a Saltelli ``Y`` with the design it
comes from (``N`` or ``U``), PCE germs of the space's shape inside the unit cube.
"""
from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from SALib.sample import sobol as sobol_sample

from .contract import level, replicate_ids, unit_cube, vector
from .degenerate import MAX_NAN_SHARE, complete_blocks_note, degenerate_note
from .distributions import InputSpace
from .pce import legendre_basis, prefix_fits, sobol_from_coefficients, total_degree_indices
from .sobol_estimators import replicate_halfwidths, sobol_bootstrap

__all__ = ["saltelli_design", "saltelli_analyze", "saltelli_indices", "pce_indices",
           "compare_indices", "check_independent", "saltelli_step", "SMALL_N"]

#: Below this base sample size the indices are flagged as possibly unstable.
SMALL_N = 1024
_COLUMNS = ("S1", "S1_conf", "ST", "ST_conf")


def _problem(space: InputSpace):
    return {"num_vars": space.d, "names": space.names, "bounds": [[0.0, 1.0]] * space.d}


def saltelli_step(d: int, second_order: bool = False) -> int:
    """Rows per base point of a Saltelli design: ``d + 2``, or ``2 d + 2`` with S2."""
    return 2 * d + 2 if second_order else d + 2


def check_independent(space: InputSpace, engine: str) -> None:
    """Refuse a space whose inputs are correlated, for an engine of independent inputs.

    Sobol' indices of a Gaussian copula computed on the unit-cube germs are those of the
    independent germs, labelled with the inputs' names: they change with the order of
    the inputs and credit an input with the effect of its correlated partner (SALib
    issue #193).  Shapley effects are the indices defined for dependent inputs.

    Raises
    ------
    ValueError
        Naming the correlated pairs and pointing to Shapley effects.
    """
    pairs = space.correlated_pairs()
    if pairs:
        listed = ", ".join(f"{a!r} and {b!r} (rho = {r:g})" for a, b, r in pairs)
        raise ValueError(f"{engine}: the inputs are correlated: {listed}. Sobol' indices "
                         "assume independent inputs (on a Gaussian copula they would be "
                         "those of the independent germs, not of the inputs); use Shapley "
                         "effects, robustqual.uq.shapley.shapley_effects, for dependent "
                         "inputs")


def saltelli_design(space: InputSpace, N: int, seed, second_order: bool = False):
    """The Saltelli design on the unit cube and mapped to the inputs.

    Parameters
    ----------
    space : InputSpace
        Independent inputs (a correlated space is refused, see :func:`check_independent`).
    N : int
        Base sample size, a power of two.
    seed : int or numpy.random.Generator
    second_order : bool

    Returns
    -------
    U, X : ndarray
        Unit-cube and physical samples, ``N (d + 2)`` (or ``N (2d + 2)``) rows.
    """
    check_independent(space, "saltelli_design")
    if N < 2 or N & (N - 1):
        raise ValueError(f"Saltelli base sample size N must be a power of two >= 2, got {N}")
    U = sobol_sample.sample(_problem(space), N, calc_second_order=second_order,
                            scramble=True, seed=seed)
    return U, space.transform(U)


def _check_saltelli_rows(space, Y, second_order, N, U) -> int:
    """The base sample size of ``Y``, or a ValueError when Y is not from this design."""
    d, step = space.d, saltelli_step(space.d, second_order)
    what = (f"a Saltelli design of d = {d} inputs {space.names} with "
            f"second_order={second_order} has N x {step} rows")
    if N is None and U is None:
        raise ValueError("saltelli_analyze: pass N (the base sample size) or U (the design's "
                         "unit-cube rows): the length of Y alone cannot tell its design "
                         "from another one of the same size")
    if Y.size == 0 or Y.size % step:
        raise ValueError(f"saltelli_analyze: Y has {Y.size} values; {what}: Y comes from "
                         "another design")
    n_base = Y.size // step
    if N is not None and n_base != N:
        raise ValueError(f"saltelli_analyze: Y has {Y.size} values, expected N x {step} = "
                         f"{N * step} for N = {N}; {what}: Y comes from another design "
                         "(other inputs, N or second_order)")
    if U is not None:
        U = np.asarray(U, float)
        if U.shape != (Y.size, d):
            raise ValueError(f"saltelli_analyze: U has shape {U.shape}, expected "
                             f"({Y.size}, {d}); {what}")
        U = unit_cube(U, "saltelli_analyze", d, Y.size)
        blk = U.reshape(n_base, step, d)
        A, B = blk[:, 0], blk[:, -1]
        for j in range(d):
            want = A.copy()
            want[:, j] = B[:, j]
            if not np.array_equal(blk[:, 1 + j], want):
                raise ValueError(f"saltelli_analyze: U is not a Saltelli design of d = {d} "
                                 f"inputs (rows AB{j + 1} are not A with column {j + 1} "
                                 "from B)")
    return n_base


def _check_replicates(replicate, n_rows, step) -> np.ndarray:
    """Replicate ids of a Saltelli design's rows: one per base point, R >= 2, each
    replicate with at least two base points; else a ValueError."""
    rep = replicate_ids(replicate, "saltelli_analyze", n_rows)
    blocks = rep.reshape(-1, step)
    if np.any(blocks != blocks[:, :1]):
        raise ValueError("saltelli_analyze: the rows of a base point (A, AB_i, [BA_i,] B) "
                         "have different replicate ids; expected one replicate per base point")
    ids, sizes = np.unique(blocks[:, 0], return_counts=True)
    if ids.size < 2 or sizes.min() < 2:
        raise ValueError(f"saltelli_analyze: {ids.size} replicate(s), the smallest with "
                         f"{sizes.min()} base point(s); expected R >= 2 "
                         "replicates of at least 2 base points each")
    return rep


def _complete_base_points(Y, rep, step, n_base, max_share):
    """The base points whose every row (A, AB_i, [BA_i,] B) is finite, and a note counting
    the rest; ``(None, None, 0, note)`` when more than ``max_share`` of them are left out,
    or fewer than two (with replicates, fewer than two in a replicate) are left.

    A base point with a failed row cannot enter the estimators (each uses the whole
    block); the indices are then those of the response where it did not fail, which the
    note says."""
    blocks = Y.reshape(-1, step)
    keep = np.all(np.isfinite(blocks), axis=1)
    enough = True
    if rep is not None:                     # every replicate keeps two base points or more
        r = rep.reshape(-1, step)[keep]
        ids, sizes = np.unique(r[:, 0], return_counts=True)
        enough = ids.size == np.unique(rep).size and sizes.min() >= 2
        rep = r.ravel()
    ok, note = complete_blocks_note(int((~np.isfinite(Y)).sum()), int(keep.sum()), n_base,
                                    "base points", "Saltelli indices", max_share, enough)
    return (blocks[keep].ravel(), rep, int(keep.sum()), note) if ok else (None, None, 0, note)


def _nan_result(space, second_order, notes):
    nan = np.full(space.d, np.nan)
    frame = pd.DataFrame({k: nan for k in _COLUMNS}, index=space.names)
    s2 = _s2_frame(space, None) if second_order else None
    return frame, s2, notes


def _s2_frame(space, r) -> pd.DataFrame:
    """Second-order indices, one row per pair, with their half-widths."""
    rows = []
    for i in range(space.d):
        for j in range(i + 1, space.d):
            rows.append({"input_1": space.names[i], "input_2": space.names[j],
                         "S2": np.nan if r is None else float(r["S2"][i, j]),
                         "S2_conf": np.nan if r is None else float(r["S2_conf"][i, j])})
    return pd.DataFrame(rows, columns=["input_1", "input_2", "S2", "S2_conf"])


def saltelli_analyze(space: InputSpace, Y, second_order: bool = False, seed: int = 1,
                     conf: float = 0.95, num_resamples: int = 200, *, N: int | None = None,
                     U=None, replicate=None, max_nan_share: float = MAX_NAN_SHARE):
    """Indices from outputs ``Y`` of :func:`saltelli_design` (one response).

    Parameters
    ----------
    space : InputSpace
        Independent inputs (a correlated space is refused).
    Y : array_like, shape (n,)
        Outputs in the design's row order, one-dimensional.
    second_order : bool
    seed : int
        Seed of the bootstrap (resamples drawn as SALib's ``analyze`` draws them with
        ``seed + 1``, so the half-widths are SALib's).
    conf : float
        Level of the half-widths.
    num_resamples : int
        Bootstrap resamples.
    N : int, optional
        Base sample size of the design: ``Y`` must have exactly ``N (d + 2)``
        (``N (2d + 2)``) values.
    U : ndarray, optional
        The design's unit-cube rows, checked to be a Saltelli design of ``space.d``
        inputs.  ``N`` or ``U`` is required: a length alone does not tell a design.
    replicate : array_like of int, optional
        Replicate of each row of a replicated design
        (:func:`~robustqual.uq.rqmc.replicated_saltelli_design`).  With it the
        half-widths are Student t across the replicates' estimates; without it they are
        the bootstrap's, which over-state the spread on a Sobol' design (a note says so).
    max_nan_share : float
        See :func:`~robustqual.uq.degenerate.degenerate_note`.

    Returns
    -------
    frame : DataFrame
        Index: input names; columns S1, S1_conf, ST, ST_conf (half-widths at ``conf``);
        NaN when the output is degenerate, or when more than ``max_nan_share`` of the base
        points have a failed row (see ``notes``).  Base points with a failed row are left
        out of the estimators, and a note counts them.
    s2 : DataFrame or None
        With ``second_order``: one row per pair, columns input_1, input_2, S2, S2_conf.
    notes : list of str
        Degenerate output, failed samples, the kind of interval, small N, wide intervals,
        the estimators' warnings.

    Raises
    ------
    ValueError
        Correlated inputs, neither ``N`` nor ``U``, ``Y`` (``U``, ``replicate``) not from a
        design of this space, N and order.
    """
    check_independent(space, "saltelli_analyze")
    Y = vector(Y, "Y", "saltelli_analyze")
    conf = level(conf, "saltelli_analyze")
    n_base = _check_saltelli_rows(space, Y, second_order, N, U)
    step = saltelli_step(space.d, second_order)
    rep = None if replicate is None else _check_replicates(replicate, Y.size, step)
    why = degenerate_note(Y, max_nan_share=max_nan_share)
    if why:
        return _nan_result(space, second_order, [why])
    first, n_design = [], n_base
    if not np.all(np.isfinite(Y)):
        Y, rep, n_base, note = _complete_base_points(Y, rep, step, n_base, max_nan_share)
        if Y is None:
            return _nan_result(space, second_order, [note])
        first.append(note)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r, constant = sobol_bootstrap(Y, space.d, second_order, num_resamples, conf,
                                      seed + 1)      # the seed SALib's analyze was given
        if rep is not None:
            r.update({k: v for k, v in replicate_halfwidths(Y, rep, space.d, second_order,
                                                            conf).items() if k != "R"})
    notes = first + [_interval_note(rep)]
    notes += [f"Saltelli: {n}" for n in constant]
    notes += sorted({f"Saltelli: {w.message}" for w in caught})
    frame = pd.DataFrame({k: np.asarray(r[k]) for k in _COLUMNS}, index=space.names)
    s2 = _s2_frame(space, r) if second_order else None
    return frame, s2, notes + _size_notes(n_design, frame, s2)   # the N the user chose


def _interval_note(rep) -> str:
    """What the half-widths are: Student t across replicates, or the bootstrap's."""
    if rep is not None:
        return (f"half-widths: Student t across the {np.unique(rep).size} replicates' "
                "estimates")
    return ("half-widths: bootstrap of the base points, which treats them as independent "
            "draws; on a Sobol' design they over-state the spread (replicate the design "
            "for intervals that fit it)")


def _size_notes(n_base, frame, s2) -> list:
    """Small base sample size, and half-widths above 0.1 (first/total, second order)."""
    notes = []
    if n_base < SMALL_N:
        notes.append(f"base sample size N = {n_base} < {SMALL_N}: indices may be unstable")
    if np.nanmax(frame[["S1_conf", "ST_conf"]].to_numpy()) > 0.1:
        notes.append("some confidence half-widths exceed 0.1: increase N for stable indices")
    if s2 is not None and len(s2) and np.nanmax(s2.S2_conf.to_numpy()) > 0.1:
        notes.append("some S2 half-widths exceed 0.1: increase N for stable second-order "
                     "indices")
    return notes


def saltelli_indices(fun, space: InputSpace, N: int, seed: int = 0,
                     second_order: bool = False, conf: float = 0.95):
    """Saltelli indices of a vectorized callable ``fun(X) -> Y (n,)``.

    Returns what :func:`saltelli_analyze` returns, plus the design's ``U`` and ``Y``.
    """
    U, X = saltelli_design(space, N, seed, second_order)
    Y = np.asarray(fun(X), float)
    frame, s2, notes = saltelli_analyze(space, Y, second_order, seed, conf, N=N, U=U)
    return frame, s2, notes, U, Y


def _pce_sample(U, Y, seed, holdout, max_points):
    """Finite rows, a seeded subset of at most ``max_points``, and a hold-out mask."""
    good = np.isfinite(Y)
    U, Y = U[good], Y[good]
    rng = np.random.default_rng(seed)
    if Y.size > max_points:
        keep = np.sort(rng.permutation(Y.size)[:max_points])
        U, Y = U[keep], Y[keep]
    test = np.zeros(Y.size, bool)
    test[rng.permutation(Y.size)[:max(1, int(holdout * Y.size))]] = True
    return U, Y, test


def _pce_degree(Phi, sizes, Y, test):
    """Degree with the smallest hold-out error, as ``(degree, error)``.

    ``sizes[p - 1]`` is the number of terms of degree <= p, a prefix of ``Phi``'s
    columns; every prefix is fitted on the training rows from one factorization.
    """
    sd = np.std(Y)                # > 0: a degenerate output never gets here
    best = None
    fits = prefix_fits(Phi[~test], Y[~test], sizes)
    for degree, (m, c) in enumerate(zip(sizes, fits, strict=True), start=1):
        err = float(np.sqrt(np.mean((Phi[test, :m] @ c - Y[test]) ** 2)) / sd)
        if best is None or err < best[1]:
            best = (degree, err)
    return best


def pce_indices(space: InputSpace, U, Y, max_degree: int = 6, seed: int = 0,
                holdout: float = 0.2, max_points: int = 4000,
                max_nan_share: float = MAX_NAN_SHARE):
    """Polynomial-chaos indices from samples ``(U, Y)`` on the unit-cube germs.

    Parameters
    ----------
    space : InputSpace
        Independent inputs (a correlated space is refused, see :func:`check_independent`).
    U : ndarray, shape (n, d)
        Unit-cube samples in [0, 1] (any design: Monte Carlo, Sobol', Saltelli's
        points), one column per input, finite.
    Y : ndarray, shape (n,)
        Outputs; non-finite rows are left out and counted.  The fit is made on ``Y``
        centred: the indices do not change when ``Y`` is shifted or scaled.
    max_degree : int
        Largest total degree tried; the one with the smallest hold-out error is kept.
    seed : int
        Seed of the hold-out split.
    holdout : float
        Fraction held out to choose the degree and report the error.
    max_points : int
        At most this many samples are used (a seeded random subset, held-out part
        included): a least-squares fit needs a few times more points than terms, and
        evaluating the basis on every point of a large campaign costs minutes.
    max_nan_share : float
        See :func:`~robustqual.uq.degenerate.degenerate_note`.

    Returns
    -------
    frame : DataFrame
        Index: input names; columns S1, ST (NaN for a degenerate output).
    info : dict
        ``degree``, ``holdout_rel_error`` (RMS error over the output's standard
        deviation), ``n_used``, ``n_failed``, ``hit_max_degree`` (the best degree is
        ``max_degree``: a higher one might fit better), ``degenerate`` and ``notes``.

    Raises
    ------
    ValueError
        Correlated inputs; ``Y`` not one-dimensional; ``U`` not (len(Y), d), not finite
        or outside [0, 1] (physical inputs passed for germs); too few samples for a fit.
    """
    check_independent(space, "pce_indices")
    Y = vector(Y, "Y", "pce_indices")
    U = unit_cube(U, "pce_indices", space.d, Y.size)
    n_failed = int((~np.isfinite(Y)).sum())
    info = {"degree": None, "holdout_rel_error": np.nan, "n_used": 0, "n_failed": n_failed,
            "hit_max_degree": False, "degenerate": False, "notes": []}
    why = degenerate_note(Y, max_nan_share=max_nan_share)
    if why:
        nan = np.full(space.d, np.nan)
        info.update(degenerate=True, notes=[why])
        return pd.DataFrame({"S1": nan, "ST": nan}, index=space.names), info
    U, Y, test = _pce_sample(U, Y, seed, holdout, max_points)
    Y = Y - Y.mean()              # the constant term absorbs a shift; this keeps 1e6 + x exact
    indices = total_degree_indices(space.d, max_degree)
    n_terms = np.cumsum(np.bincount(indices.sum(axis=1)))[1:]     # terms up to each degree
    sizes = [int(m) for m in n_terms if m <= 0.5 * (~test).sum()]  # a few rows per term
    if not sizes:
        raise ValueError(f"too few samples ({Y.size}) for a polynomial-chaos fit in "
                         f"{space.d} dimensions")
    Phi = legendre_basis(U, indices[:sizes[-1]])
    best, tried = _pce_degree(Phi, sizes, Y, test), len(sizes)
    degree, err = best
    m = sizes[degree - 1]
    coef = prefix_fits(Phi[:, :m], Y, [m])[0]                  # on all kept points
    s1, st = sobol_from_coefficients(indices[:m], coef)
    info.update(degree=degree, holdout_rel_error=err, n_used=int(Y.size),
                hit_max_degree=degree == max_degree)
    if degree == max_degree:
        info["notes"].append(f"PCE stopped at its maximum degree {max_degree} (hold-out "
                             f"error {err:.3g}): a higher degree might fit better")
    elif degree == tried < max_degree:
        info["notes"].append(f"PCE degree {degree} is the largest the {Y.size} samples "
                             "allow: more samples might fit better")
    return pd.DataFrame({"S1": s1, "ST": st}, index=space.names), info


def compare_indices(saltelli: pd.DataFrame, pce: pd.DataFrame, pce_error: float,
                    floor: float = 0.01) -> pd.DataFrame:
    """Side by side, with a flag where the estimators disagree beyond their intervals.

    The allowance is the Saltelli half-width plus ``max(floor, pce_error)`` (the
    expansion's hold-out relative error standing for its own uncertainty).
    """
    out = pd.DataFrame(index=saltelli.index)
    for k in ("S1", "ST"):
        out[f"{k}_saltelli"] = saltelli[k]
        out[f"{k}_saltelli_conf"] = saltelli[f"{k}_conf"]
        out[f"{k}_pce"] = pce[k]
        allow = saltelli[f"{k}_conf"] + max(floor, pce_error)
        out[f"{k}_disagree"] = (np.abs(saltelli[k] - pce[k]) > allow)
    return out
