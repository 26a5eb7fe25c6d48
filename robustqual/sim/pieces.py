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

A Mach history that leaves a piece and comes back inside one step is not seen (as for
any event found by a sign change between a step's ends); the Mach numbers of these
trajectories are monotone between phase ends.
"""
from __future__ import annotations

import numpy as np

from . import slots as L
from .events import MACH, illinois
from .jit import jit
from .physics import table_row

__all__ = ["set_piece", "enter_neighbour", "piece_exit", "AT_START"]

#: A step that leaves its piece before this fraction of its length left it at its start
#: (a phase that starts on a kink, moving off the piece the Mach number was put on). [-]
AT_START = 1e-9


@jit(inline=True)
def _cell(mach, T, slot):
    """Cell index of ``mach`` in the drag table of header ``slot`` (clamped to it)."""
    k = table_row(mach, T, slot, 2)[0]
    return (k - int(T[slot + 3])) // 2


@jit
def set_piece(w, mach, T):
    """Make the piece that holds ``mach`` the steps' piece (a kink at ``mach`` belongs to
    the piece above it, as a table's cell does)."""
    off, n = int(T[L.T_KINKS]), int(T[L.T_KINKS_N])
    lo, hi = -np.inf, np.inf
    for k in range(n):
        mk = T[off + k]
        if mk <= mach:
            lo = mk
        elif mk < hi:
            hi = mk
    w[L.S_PIECE], w[L.S_PIECE_LO], w[L.S_PIECE_HI] = 1.0, lo, hi
    w[L.S_CELL_P], w[L.S_CELL_V] = _cell(mach, T, L.T_CDP), _cell(mach, T, L.T_CDV)


@jit
def enter_neighbour(w, down, T):
    """Make the piece below (``down``) or above the current one the steps' piece."""
    lo, hi = w[L.S_PIECE_LO], w[L.S_PIECE_HI]
    off, n = int(T[L.T_KINKS]), int(T[L.T_KINKS_N])
    bound = lo if down else hi
    beyond = np.nan               # the next kink past the one crossed
    for k in range(n):
        mk = T[off + k]
        if (down and mk < bound) or (not down and mk > bound):
            if np.isnan(beyond) or abs(mk - bound) < abs(beyond - bound):
                beyond = mk
    if np.isnan(beyond):          # none: half a cell of the finer table past the kink
        half = 0.5 / max(T[L.T_CDP + 1], T[L.T_CDV + 1])
        beyond = bound - 2.0 * half if down else bound + 2.0 * half
    set_piece(w, 0.5 * (bound + beyond), T)


@jit(inline=True)
def piece_exit(h, mach0, mach1, w, T):
    """Where the step in ``w`` (size ``h`` [s], Mach ``mach0`` to ``mach1``) leaves its
    piece: the fraction of the step (inf if its end is on the piece) and whether it
    leaves it downwards."""
    lo, hi = w[L.S_PIECE_LO], w[L.S_PIECE_HI]
    if mach1 < lo:
        return illinois(MACH, lo, mach0 - lo, mach1 - lo, h, w, T), True
    if mach1 > hi:
        return illinois(MACH, hi, mach0 - hi, mach1 - hi, h, w, T), False
    return np.inf, False
