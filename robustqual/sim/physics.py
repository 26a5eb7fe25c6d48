"""The right-hand side of one trajectory, compiled from the models' own source.

The physics is written once, in :mod:`robustqual.models`, as plain arithmetic on scalars
or arrays; here numba compiles those same functions (:func:`~robustqual.sim.jit.jitable`) and
assembles Eq. 1 for one sample.  The engine and the ``solve_ivp`` reference
(:mod:`robustqual.sim.reference`) both call these compiled functions, so that they agree
on every operation, including ``pow``.

About ``pow``: NumPy's array ``**`` (SIMD) and the C library's ``pow`` differ in the last
bit in a few percent of calls, which moves F_p,avg by up to a few 1e-4 relative through the
step-size choice.  The compiled code uses the C library's ``pow`` (Greene's
``1/(gamma - 1)`` power of Eq. 7, the controller's exponents) and, for Eq. 8's
``tau^(n-1)`` with a whole ``n - 1 <= 8``, repeated multiplication (:func:`whole_power`);
the reference calls the same compiled functions, so both paths do the same operations
(no fast-math flags, see :mod:`robustqual.sim.jit`).  NumPy's ``**`` only appears in the
models' public NumPy functions and in the per-sample constants packed once per call
(:func:`robustqual.sim.slots.pack_inputs`), which both paths share.

State ``y`` of one sample (5,): speed V [m/s], flight path angle gamma [rad], altitude h
[m], downrange x [m], int F_p dt [N s].  Phases: 0 before line stretch (vehicle alone),
1 inflation, 2 inflated.
"""
from __future__ import annotations

import numpy as np

from ..models.atmosphere import offset_speed_of_sound
from ..models.fill_time import shock_stagnation_ratio
from ..models.loads import (area_ratio, canopy_terms, canopy_terms_inflated, power,
                             riser_load)
from ..models.tables import cell
from . import slots as L
from .dynamics import INFLATED, INFLATING, PRE_DEPLOY
from .jit import jit, jitable, overload_with

__all__ = ["PRE_DEPLOY", "INFLATING", "INFLATED", "table_row", "atmosphere_at",
           "drag_coefficient", "drag_on_piece", "derivatives", "fill_time", "mach_of"]

# the models' functions, compiled from their own source where the code below calls them
jitable(cell, offset_speed_of_sound, area_ratio, canopy_terms, canopy_terms_inflated,
        riser_load, shock_stagnation_ratio)


@overload_with(power)
def whole_power(x, m):
    """``x ** m`` in compiled code: repeated multiplication for a whole ``0 <= m <= 8``
    (Eq. 8 with the paper's n = 5 needs tau^4 in every inflating evaluation), the C
    library's ``pow`` otherwise."""
    if m == np.floor(m) and 0.0 <= m <= 8.0:
        r = 1.0
        for _ in range(int(m)):
            r *= x
        return r
    return x ** m


@jit(inline=True)
def table_row(x, T, slot, width):
    """Offset in ``T`` of the cell row of ``x``, its weight and in-range flag.

    ``slot`` is the table's header slot (x0, inv_dx, n, offset of the rows), ``width`` the
    number of values per row (values then slopes).
    """
    i, w, inside = cell((x - T[slot]) * T[slot + 1], int(T[slot + 2]))
    return int(T[slot + 3]) + width * int(i), w, inside


@jit(inline=True)
def atmosphere_at(h, rho_scale, dT, T):
    """Density [kg/m^3], speed of sound [m/s], gravity [m/s^2] and in-range flag at ``h``.

    ``rho_scale`` scales the density; ``dT`` [K] acts on the speed of sound only.
    """
    k, w, inside = table_row(h, T, L.T_ATM, 8)
    rho = (T[k] + w * T[k + 4]) * rho_scale
    a = T[k + 1] + w * T[k + 5]
    if dT != 0.0:                    # exact either way: the offset is 1 for dT = 0
        a = offset_speed_of_sound(a, T[k + 2] + w * T[k + 6], dT)
    return rho, a, T[k + 3] + w * T[k + 7], inside


@jit(inline=True)
def drag_coefficient(mach, T, slot):
    """C_D at ``mach`` from the drag table of header ``slot``, and whether it is on it."""
    k, w, inside = table_row(mach, T, slot, 2)
    return T[k] + w * T[k + 1], inside


@jit(inline=True)
def drag_on_piece(mach, T, slot, i):
    """C_D at ``mach`` on the line through cell ``i`` of the drag table of header ``slot``
    (extended beyond the cell), and whether ``mach`` is on the table.

    Inside cell ``i`` this is :func:`drag_coefficient`'s value, bit for bit.
    """
    u = (mach - T[slot]) * T[slot + 1]
    k = int(T[slot + 3]) + 2 * i
    inside = u >= -1e-9 and u <= T[slot + 2] - 1.0 + 1e-9
    return T[k] + (u - i) * T[k + 1], inside


@jit(inline=True)
def mach_of(w, iy, T):
    """Mach number [-] of the state at ``w[iy:iy + 5]`` (speed of sound with dT)."""
    return w[iy] / atmosphere_at(w[iy + 2], w[L.RHO_SCALE], w[L.DT], T)[1]


@jit(inline=True)
def derivatives(t, w, iy, idy, phase, T):
    """Eq. 1 coupled to the load model (Eqs. 2-8) for one sample.

    Parameters
    ----------
    t : float
        Time. [s]
    w : ndarray
        The trajectory's work array: parameters (:mod:`robustqual.sim.slots`), fill time.
    iy, idy : int
        Offsets in ``w`` of the state (5,) (see the module docstring) and of the output,
        its time derivative (5,).
    phase : int
        0 before line stretch, 1 inflating, 2 inflated.
    T : ndarray
        Atmosphere and drag tables.  The drag coefficients are the tables' at the Mach
        number, or with ``w[S_PIECE]`` set, those of the linear piece of the tables the
        step integrates on (:mod:`robustqual.sim.pieces`), continued beyond it.

    Returns
    -------
    load : float
        Riser load F_p. [N]
    mach : float
        Mach number. [-]
    inside : bool
        False where the altitude or the Mach number left a model's range.
    """
    v, fpa = w[iy], w[iy + 1]
    rho, a, g, in_atm = atmosphere_at(w[iy + 2], w[L.RHO_SCALE], w[L.DT], T)
    mach = v / a
    q = 0.5 * rho * v * v
    if w[L.S_PIECE] != 0.0:      # the engine: on the tables' piece of the step
        cd0, in_p = drag_on_piece(mach, T, L.T_CDP, int(w[L.S_CELL_P]))
        cdv, in_v = drag_on_piece(mach, T, L.T_CDV, int(w[L.S_CELL_V]))
    else:
        cd0, in_p = drag_coefficient(mach, T, L.T_CDP)
        cdv, in_v = drag_coefficient(mach, T, L.T_CDV)
    m_p = w[L.M_P]
    if phase == INFLATING:
        t_fill = w[L.S_T_FILL]
        tau = min(max((t - w[L.T_SI]) / t_fill, 0.0), 1.0)   # Eq. 2's normalized time
        drag, m_a, dm_a = canopy_terms(q, rho, cd0, w[L.CD_S0], w[L.VOL], w[L.C_OPEN],
                                       w[L.K0], w[L.N_EXP], tau, t_fill, 1.0)
    elif phase == INFLATED:
        drag, m_a, dm_a = canopy_terms_inflated(q, rho, cd0, w[L.CD_S0], w[L.VOL], w[L.K0])
    else:                         # before line stretch the canopy is not on the riser
        drag, m_a, dm_a, m_p = 0.0, 0.0, 0.0, 0.0
    sin_f = np.sin(fpa)
    cos_f = np.sqrt(max(1.0 - sin_f * sin_f, 0.0))           # |gamma| < 90 deg
    dv, load = riser_load(drag, m_a, dm_a, v, q * cdv * w[L.CD_A_V], w[L.M_V], m_p,
                          w[L.KAPPA], g, sin_f)              # Eq. 1 with Eq. 2 or 3
    w[idy] = dv
    w[idy + 1] = -g * cos_f / v                              # Eq. 1, no lift
    w[idy + 2] = v * sin_f
    w[idy + 3] = v * cos_f
    w[idy + 4] = load
    return load, mach, in_atm and in_p and in_v


@jit
def fill_time(w, iy, T):
    """Fill time at line stretch and the Mach number there.

    The given ``t_fill`` of the sample, else Greene's ``L / V`` (Eq. 7, infinite mass);
    NaN for a subsonic line stretch under Greene's model.

    Returns
    -------
    t_fill : float
        [s]
    mach : float
        Mach number at line stretch. [-]
    inside : bool
        Whether the altitude is inside the atmosphere.
    """
    rho, a, g, inside = atmosphere_at(w[iy + 2], w[L.RHO_SCALE], w[L.DT], T)
    v = w[iy]
    mach = v / a
    if not np.isnan(w[L.T_FILL]):
        return w[L.T_FILL], mach, inside
    if not mach > 1.0:
        return np.nan, mach, inside
    ratio = shock_stagnation_ratio(mach * mach, T[L.T_GAMMA])
    return ratio * w[L.ALPHA] * w[L.D0] / v, mach, inside
