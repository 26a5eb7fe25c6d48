"""When an output carries no information for a sensitivity analysis: one shared rule.

An output is *degenerate* when

* too few of its samples are finite (the share of NaN/inf above ``max_nan_share``, or fewer
  than ``min_finite`` finite values), or
* it does not vary: all its finite values are equal, or its standard deviation is at most
  ``rounding_ulps`` units in the last place of its largest magnitude (4096 by default, a
  spread of 9e-13 of the values: what rounding through a chain of operations leaves, far
  below any response to the inputs), or at most ``abs_std_tol`` (1e-12 by default, in the
  output's units: a spread about 0, such as a percent difference between two equal
  numbers, is rounding that the values themselves cannot show, since their own rounding
  unit is tiny).

The rounding rule compares the spread with the rounding of the values themselves, so it
does not change when the output is shifted (``1e6 + X1`` varies by billions of rounding
units) or scaled; the absolute floor is the one part that depends on the unit.  The
toolkit's outputs are in SI units or percent, where 1e-12 is far below any response; an
output whose meaningful scale is that small passes ``abs_std_tol=0`` (or is rescaled).

Every sensitivity engine (Saltelli, polynomial chaos, Shapley) asks :func:`degenerate_note`
first and returns this note and no indices when it is not ``None``; the campaign summary
calls the same function, so the rule and its wording are defined once.
"""
from __future__ import annotations

import numpy as np

__all__ = ["MAX_NAN_SHARE", "ROUNDING_ULPS", "ABS_STD_TOL", "degenerate_note", "spread",
           "complete_blocks_note"]

#: Largest share of non-finite samples for which indices are still computed.
MAX_NAN_SHARE = 0.10
#: Standard deviations at most this many units in the last place of the largest value
#: count as no variance. [-]
ROUNDING_ULPS = 4096
#: Standard deviations at most this (in the output's units) count as no variance.
ABS_STD_TOL = 1e-12


def spread(y) -> tuple[float, float]:
    """Standard deviation and largest magnitude of finite values, without underflow.

    The values are scaled by a power of two near their largest magnitude first (exact), so
    that a spread of 1e-300 is not squared to 0.

    Returns
    -------
    std, top : float
        In the values' unit.
    """
    y = np.asarray(y, float)
    top = float(np.max(np.abs(y))) if y.size else 0.0
    if top == 0.0:
        return 0.0, 0.0
    scale = 2.0 ** np.floor(np.log2(top))
    return float(np.std(y / scale)) * scale, top


def degenerate_note(y, name: str = "output", max_nan_share: float = MAX_NAN_SHARE,
                    min_finite: int = 2, rounding_ulps: float = ROUNDING_ULPS,
                    abs_std_tol: float = ABS_STD_TOL) -> str | None:
    """Why ``y`` cannot carry sensitivity indices, or ``None`` when it can.

    Parameters
    ----------
    y : array_like
        Output samples; NaN or inf marks a failed sample.
    name : str
        Output name used in the note.
    max_nan_share : float
        Largest share of non-finite samples accepted, in [0, 1].
    min_finite : int
        Fewest finite samples accepted.
    rounding_ulps : float
        Degenerate when the standard deviation is at most this many units in the last
        place (``numpy.spacing``) of the largest finite magnitude. [-]
    abs_std_tol : float
        Absolute threshold: degenerate when the standard deviation is at most this, in the
        output's units.

    Returns
    -------
    str or None
        A one-line note ending in "no sensitivity indices", or ``None``.
    """
    if not 0 <= max_nan_share <= 1:
        raise ValueError(f"max_nan_share = {max_nan_share!r}: expected a share in [0, 1]")
    if not rounding_ulps >= 0:
        raise ValueError(f"rounding_ulps = {rounding_ulps!r}: expected >= 0")
    if not abs_std_tol >= 0:
        raise ValueError(f"abs_std_tol = {abs_std_tol!r}: expected >= 0")
    y = np.asarray(y, float).ravel()
    good = np.isfinite(y)
    n, n_good = y.size, int(good.sum())
    if n == 0:
        return f"{name}: no samples; no sensitivity indices"
    share = 1 - n_good / n
    if share > max_nan_share:
        return (f"{name}: {n - n_good} of {n} samples failed ({100 * share:.1f} % > "
                f"{100 * max_nan_share:g} % allowed); no sensitivity indices")
    if n_good < min_finite:
        return (f"{name}: only {n_good} finite samples (at least {min_finite} needed); no "
                "sensitivity indices")
    yg = y[good]
    mean = float(np.mean(yg))
    if np.ptp(yg) == 0:             # (np.var of equal values can be 1e-32, not 0)
        return f"{name}: constant ({mean:.6g} in all {n_good} samples); no sensitivity indices"
    std, top = spread(yg)
    ulps = std / float(np.spacing(top))
    if ulps <= rounding_ulps:
        return (f"{name}: constant up to rounding (std {std:.2g} around mean {mean:.6g}, "
                f"{ulps:.3g} rounding units of values up to {top:.6g}, <= {rounding_ulps:g}); "
                "no sensitivity indices")
    if std <= abs_std_tol:
        return (f"{name}: constant up to rounding (std {std:.2g} <= {abs_std_tol:g} around "
                f"mean {mean:.6g}); no sensitivity indices")
    return None


def complete_blocks_note(n_bad: int, kept: int, total: int, unit: str, estimate: str,
                         max_share: float = MAX_NAN_SHARE, enough: bool = True):
    """The rule and the note for an estimator whose samples come in blocks (Saltelli's base
    points, Shapley's outer samples) when some rows failed: a block with a failed row is
    left out, and the estimate stands on the rest unless more than ``max_share`` of the
    blocks, or all but one, are left out (or ``enough`` is False: the caller's own
    minimum).  Returns ``(ok, note)``."""
    head = f"{n_bad} failed samples"
    if not enough or kept < 2 or total - kept > max_share * total:
        return False, (f"{head}: {kept} of {total} {unit} have every row (at most "
                       f"{max_share:.0%} may be left out); {estimate} not computed")
    return True, (f"{head}: {estimate} on the {kept} of {total} {unit} whose every row "
                  f"succeeded ({total - kept} left out): those of the response where it did "
                  "not fail")
