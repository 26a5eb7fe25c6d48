"""Wrapping printed lines without parting a number from its unit.

:func:`textwrap.wrap` breaks at any space, so "about 1.0 s" could end one line with "1.0"
and start the next with "s".  :func:`wrap` joins each number to the unit (or the count
word) after it and each "seed"/"n =" to its number before wrapping, then gives the spaces
back::

    wrap("... about 1.0 s at this machine's measured rates", 40)
"""
from __future__ import annotations

import re
import textwrap

__all__ = ["wrap", "fill"]

#: A number and the unit after it, or a word and the number it names.
_GLUED = re.compile(r"(?<=\d) (?=(?:s|ms|ns|kg|m|km|MB|GB|kB|B|deg|%|N|kN|Pa|K|px)\b)"
                    r"|(?<=\bseed) (?=\d)|(?<=\bn =) (?=\d)|(?<=\b[nN]) (?==)")
_JOIN = "\x00"      # a character textwrap never breaks at (not whitespace)


def wrap(text: str, width: int, **kw) -> list[str]:
    """:func:`textwrap.wrap` of ``text`` keeping numbers with their units."""
    lines = textwrap.wrap(_GLUED.sub(_JOIN, text), width, **kw)
    return [line.replace(_JOIN, " ") for line in lines]


def fill(text: str, width: int, **kw) -> str:
    """:func:`wrap`, joined by newlines."""
    return "\n".join(wrap(text, width, **kw))
