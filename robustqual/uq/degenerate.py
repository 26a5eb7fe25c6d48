"""When an output carries no information for a sensitivity analysis: one shared rule.

An output is *degenerate* when

* too few of its samples are finite (the share of NaN/inf above ``max_nan_share``, or fewer
  than ``min_finite`` finite values), or
* it does not vary: all its finite values are equal, or its variance is at most
  ``rel_var_tol`` times its squared mean (a standard deviation below 1e-6 of the mean by
  default: rounding error, or the integrator's tolerance, rather than a response to the
  inputs), or its standard deviation is at most ``abs_std_tol`` (1e-12 by default: the
  relative rule says nothing about an output whose mean is about 0, such as a percent
  difference, where a spread of 5.6e-17 is rounding too).  The toolkit's outputs are in SI
  units or percent, where 1e-12 is far below any response; an output whose meaningful
  scale is that small passes ``abs_std_tol=0`` (or is rescaled).

Every sensitivity engine (Saltelli, polynomial chaos, Shapley) asks :func:`degenerate_note`
first and returns this note and no indices when it is not ``None``; the campaign summary
calls the same function, so the rule and its wording are defined once.
"""
from __future__ import annotations

import numpy as np

__all__ = ["MAX_NAN_SHARE", "REL_VAR_TOL", "ABS_STD_TOL", "degenerate_note"]

#: Largest share of non-finite samples for which indices are still computed.
MAX_NAN_SHARE = 0.10
#: Variances at most this times the squared mean count as no variance.
REL_VAR_TOL = 1e-12
#: Standard deviations at most this (in the output's units) count as no variance.
ABS_STD_TOL = 1e-12


def degenerate_note(y, name: str = "output", max_nan_share: float = MAX_NAN_SHARE,
                    rel_var_tol: float = REL_VAR_TOL, min_finite: int = 2,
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
    rel_var_tol : float
        Relative variance threshold: degenerate when ``var <= rel_var_tol * mean**2``
        (and always when all finite values are equal).
    min_finite : int
        Fewest finite samples accepted.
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
    if rel_var_tol < 0:
        raise ValueError(f"rel_var_tol = {rel_var_tol!r}: expected >= 0")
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
    var = float(np.var(yg))
    if np.ptp(yg) == 0:             # (np.var of equal values can be 1e-32, not 0)
        return f"{name}: constant ({mean:.6g} in all {n_good} samples); no sensitivity indices"
    std = float(np.sqrt(var))
    if var <= rel_var_tol * mean**2 and mean**2 > 0:
        return (f"{name}: constant up to rounding (std {std:.2g} around mean "
                f"{mean:.6g}, relative variance {var / mean**2:.2g} <= {rel_var_tol:g}); no "
                "sensitivity indices")
    if std <= abs_std_tol:
        return (f"{name}: constant up to rounding (std {std:.2g} <= {abs_std_tol:g} around "
                f"mean {mean:.6g}); no sensitivity indices")
    return None
