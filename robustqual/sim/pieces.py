"""The drag tables' linear pieces: which one a step integrates on, and where it leaves it.

The drag tables are piecewise linear in Mach number, so the right-hand side has a slope
jump at each breakpoint where a table's slope changes (its kinks, listed in the tables
array ``T``).  A Runge-Kutta step across one is not smooth: its error estimate sees the
jump, the step is rejected, and a retry must end on the kink.  Here a step never crosses
one.  Each step integrates on one piece, the Mach interval between two neighbouring kinks
of the two tables, with every table continued as the straight line of that piece beyond
it (:func:`~robustqual.sim.physics.drag_on_piece`): the right-hand side is smooth over the
whole step, and the step's error control and dense output are those of a smooth problem.
Where the step's end lies outside the piece, the driver locates the exit on the dense
output (Illinois, :func:`~robustqual.sim.events.illinois`), ends the step there, and the
next step starts on the neighbouring piece.  This is the standard treatment of a known
discontinuity, a switching point located as an event and the integration restarted from
it (Hairer, Norsett and Wanner, Solving ODEs I, Sec. II.6).

What it cost before, measured on the bench's 2,000 dispersed Earth tests: the retry onto
the kink gave 3.7 rejected steps per trajectory against 0.01 with constant drag tables,
and 2.4 more accepted ones.

A piece is kept by its index (the number of kinks below it), and each table's cell on it
is taken at a point strictly inside it, so that the cell and the piece agree also where a
table's grid puts a kink an ulp off (kinks closer than 1e-9 are merged, see
:func:`robustqual.sim.slots.merged_kinks`).  A Mach history that leaves a piece and comes
back inside one step is not seen (as for any event found by a sign change between a
step's ends): that excursion is integrated on the piece's line, an error of the order of
the slope jump times the overshoot.  It can happen: a steep Earth test (gamma0 -60 to
-80 deg) first speeds up after line stretch at Mach 3, by 0.002-0.007 in Mach, before the
canopy slows it; across the Mach 3.0 kink of ``paper_fit`` (slope jump about 0.1 per Mach)
that is at most about 7e-4 in C_D0 for part of a step.  Steps that end on the far side
are caught as exits, as for any other crossing.
"""
from __future__ import annotations

import numpy as np

from . import slots as L
from .events import MACH, illinois
from .jit import jit
from .physics import table_row

__all__ = ["set_piece", "enter_neighbour", "piece_exit", "bounds", "AT_START"]

#: A step that leaves its piece before this fraction of its length left it at its start
#: (a phase that starts on a kink, moving off the piece the Mach number was put on). [-]
AT_START = 1e-9


@jit(inline=True)
def _cell(mach, T, slot):
    """Cell index of ``mach`` in the drag table of header ``slot`` (clamped to it)."""
    k = table_row(mach, T, slot, 2)[0]
    return (k - int(T[slot + 3])) // 2


@jit(inline=True)
def _cell_on(at, inner, lo, hi, T, slot):
    """The table's cell of ``at`` if that cell reaches inside the piece ``[lo, hi]`` by
    more than rounding, else the cell of ``inner`` (a point well inside it)."""
    i = _cell(at, T, slot)
    c_lo = T[slot] + i / T[slot + 1]
    c_hi = c_lo + 1.0 / T[slot + 1]
    tol = 1e-9 * max(1.0, abs(at))
    return i if (c_lo < hi - tol and c_hi > lo + tol) else _cell(inner, T, slot)


@jit(inline=True)
def bounds(k, T):
    """Mach numbers [-] where piece ``k`` (between kinks ``k - 1`` and ``k``) ends below and
    above (infinite at the open ends)."""
    off, n = int(T[L.T_KINKS]), int(T[L.T_KINKS_N])
    return (T[off + k - 1] if k > 0 else -np.inf), (T[off + k] if k < n else np.inf)


@jit
def _install(w, k, T, at):
    """Make piece ``k`` the steps' piece: its index and each table's cell on it, that of
    the Mach number ``at`` where that cell is on the piece (NaN: none), else that of a
    point well inside the piece."""
    n = int(T[L.T_KINKS_N])
    lo, hi = bounds(k, T)
    half = 0.5 / max(T[L.T_CDP + 1], T[L.T_CDV + 1])    # half a cell of the finer table
    if k > 0 and k < n:
        inner = 0.5 * (lo + hi)
    elif k > 0:
        inner = lo + half
    elif k < n:
        inner = hi - half
    else:                          # no kinks: each table is one line
        inner = 0.0
    if np.isnan(at):
        at = inner
    w[L.S_PIECE], w[L.S_PIECE_K] = 1.0, k
    w[L.S_CELL_P] = _cell_on(at, inner, lo, hi, T, L.T_CDP)
    w[L.S_CELL_V] = _cell_on(at, inner, lo, hi, T, L.T_CDV)


@jit
def set_piece(w, mach, T):
    """Make the piece that holds ``mach`` the steps' piece (a kink at ``mach`` belongs to
    the piece above it, as a table's cell does)."""
    off, n = int(T[L.T_KINKS]), int(T[L.T_KINKS_N])
    k = 0
    while k < n and T[off + k] <= mach:
        k += 1
    _install(w, k, T, mach)


@jit
def enter_neighbour(w, down, T):
    """Make the piece below (``down``) or above the current one the steps' piece."""
    k = int(w[L.S_PIECE_K]) + (-1 if down else 1)
    _install(w, min(max(k, 0), int(T[L.T_KINKS_N])), T, np.nan)


@jit(inline=True)
def piece_exit(h, mach0, mach1, w, T):
    """Where the step in ``w`` (size ``h`` [s], Mach ``mach0`` to ``mach1``) leaves its
    piece: the fraction of the step in [0, 1] (inf if its end is on the piece; 0 if its
    start is not) and whether it leaves it downwards."""
    lo, hi = bounds(int(w[L.S_PIECE_K]), T)
    if mach1 < lo:
        if not mach0 > lo:
            return 0.0, True
        return min(illinois(MACH, lo, mach0 - lo, mach1 - lo, h, w, T), 1.0), True
    if mach1 > hi:
        if not mach0 < hi:
            return 0.0, False
        return min(illinois(MACH, hi, mach0 - hi, mach1 - hi, h, w, T), 1.0), False
    return np.inf, False
