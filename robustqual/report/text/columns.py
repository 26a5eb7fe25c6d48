"""What every printed table shares: the width, number cells and wrapped lines.

A line longer than :data:`WIDTH` is wrapped at a space (never inside a word or at a
hyphen, so that ``-25.4`` and ``Earth-Mars`` stay whole), its continuation lines indented
past the line's own indentation.
"""
from __future__ import annotations

import math
import numbers

from ...runs.wrapping import wrap as wrap_units

__all__ = ["WIDTH", "num", "wrap", "fit", "pack"]

#: The most characters a printed line holds.
WIDTH = 100


def num(v, fmt: str = ".3f") -> str:
    """``v`` formatted by ``fmt``, or ``n/a`` for None and a value that is not finite.

    Parameters
    ----------
    v : float or None
    fmt : str
        A format specification (``format(v, fmt)``).

    Returns
    -------
    str
    """
    if v is None or (isinstance(v, numbers.Real) and not math.isfinite(v)):
        return "n/a"
    return format(v, fmt)


def wrap(line: str, hang: int = 2, width: int = WIDTH) -> list[str]:
    """One line as lines of at most ``width`` characters.

    Parameters
    ----------
    line : str
        The text, with its indentation (leading spaces).
    hang : int
        How much deeper than the first line the continuation lines are indented.
    width : int

    Returns
    -------
    list of str
        ``[line]`` when it fits; a word longer than the width is left whole.
    """
    if len(line) <= width:
        return [line]
    lead = " " * (len(line) - len(line.lstrip(" ")))
    return wrap_units(line.strip(), width, initial_indent=lead,
                      subsequent_indent=lead + " " * hang, break_long_words=False,
                      break_on_hyphens=False) or [line]


def fit(lines, hang: int = 2, width: int = WIDTH) -> list[str]:
    """Every line of ``lines`` wrapped by :func:`wrap` (a line with newlines is split first).

    Parameters
    ----------
    lines : iterable of str
    hang : int
        Continuation indent past each line's own.
    width : int

    Returns
    -------
    list of str
    """
    out = []
    for line in lines:
        for part in line.split("\n"):
            out += wrap(part, hang, width)
    return out


def pack(first: str, items, indent: int, sep: str = ", ", width: int = WIDTH) -> list[str]:
    """``first`` followed by ``items`` joined by ``sep``, each item kept whole on a line.

    Parameters
    ----------
    first : str
        The start of the first line (with its indentation).
    items : iterable of str
    indent : int
        Indentation of the continuation lines.
    sep : str
    width : int

    Returns
    -------
    list of str
        An item longer than a line by itself is wrapped (:func:`wrap`).
    """
    items = list(items)
    pieces = [x + sep for x in items[:-1]] + items[-1:]
    lines, line = [], first
    for piece in pieces:
        if len(line) + len(piece.rstrip()) > width and line.strip() and line != first:
            lines.append(line.rstrip())
            line = " " * indent
        line += piece
    lines.append(line.rstrip())
    return [x for ln in lines for x in wrap(ln, 2, width)]
