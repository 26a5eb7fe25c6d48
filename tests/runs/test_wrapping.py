"""Printed lines are wrapped without parting a number from its unit (robustqual.runs.wrapping)."""
import textwrap

from robustqual.runs.wrapping import fill, wrap


def test_a_number_keeps_its_unit_and_a_seed_its_number():
    text = ("estimate for the AV-4 backtest: 200,000 trajectories at most, batch up to 20,000, "
            "78.1 MB, about 1.0 s at this machine's measured rates (seed 1)")
    for width in range(30, 101):
        lines = wrap(text, width)
        assert " ".join(lines) == text                      # nothing lost, nothing added
        for a, b in zip(lines[:-1], lines[1:], strict=True):
            assert not (a[-1].isdigit() and b.split()[0] in ("s", "MB", "1)")), (width, a, b)
            assert not a.endswith("seed")
        assert all(len(x) <= width for x in lines)
    assert "\x00" not in fill(text, 40)


def test_text_without_units_wraps_as_textwrap_does():
    text = "the quick brown fox jumps over the lazy dog " * 5
    assert wrap(text, 33) == textwrap.wrap(text, 33)
    assert fill(text, 33, initial_indent="  ") == textwrap.fill(text, 33, initial_indent="  ")
