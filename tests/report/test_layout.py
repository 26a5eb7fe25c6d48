"""Every page of a report is checked for what a reader would trip over: text leaving the
page or its table cell, the page's texts over each other or over the axes, a legend over
the data, a marker outside its axes (:mod:`robustqual.report.layout_check`)."""
import matplotlib.pyplot as plt
import numpy as np
import pytest

from robustqual.report import PAGES, read_run_folder
from robustqual.report.layout import page, table
from robustqual.report.layout_check import layout_problems

from .test_report import run_dir  # noqa: F401  (the report tests' run, reused)


def _fig(draw):
    return page("A page", "Its caption.", draw)


@pytest.mark.parametrize("draw, expect", [
    (lambda f: table(f.add_axes([0.1, 0.5, 0.3, 0.3]), [["a" * 80, "b"]], ["x", "y"],
                     [0.5, 0.5]), "leaves the cell"),
    (lambda f: f.text(0.9, 0.5, "a long line that runs past the right edge of the page"),
     "leaves the page"),
    (lambda f: f.text(0.05, 0.035, "a note on the caption"), "overlap"),
    (lambda f: (lambda ax: (ax.plot(np.linspace(0, 1, 50), np.linspace(0.95, 0.96, 50),
                                    label="data"), ax.set_ylim(0, 1),
                            ax.legend(loc="upper right")))(
        f.add_axes([0.1, 0.2, 0.8, 0.6])), "the legend covers"),
    (lambda f: (lambda ax: (ax.fill_between([0, 1], [0.8, 0.8], [1, 1], label="band"),
                            ax.set_ylim(0, 1), ax.legend(loc="upper right")))(
        f.add_axes([0.1, 0.2, 0.8, 0.6])), "the legend covers part of the band"),
    # a text narrower than its cell but pushed past its right edge by the cell's padding
    (lambda f: table(f.add_axes([0.1, 0.5, 0.3, 0.3]), [["x" * 21, "b"]], ["x", "y"],
                     [0.5, 0.5]), "leaves the cell"),
    # a band drawn as a thick two-point line under the legend (the backtest page's bands)
    (lambda f: (lambda ax: (ax.plot([0.0, 0.97], [0.93, 0.93], lw=8, label="95 % band"),
                            ax.plot([0.0, 1.0], [0.0, 0.1]), ax.set_xlim(0, 1),
                            ax.set_ylim(0, 1), ax.legend(loc="upper right")))(
        f.add_axes([0.1, 0.2, 0.8, 0.6])), "the legend covers"),
    (lambda f: (lambda ax: (ax.plot([0, 1], [0, 1]), ax.plot([2.0], [0.5], "*", label="opt"),
                            ax.set_xlim(0, 1)))(f.add_axes([0.1, 0.2, 0.8, 0.6])),
     "marker 'opt' at (2, 0.5) lies outside its axes"),
])
def test_the_check_finds_each_kind_of_fault(draw, expect):
    fig = _fig(draw)
    try:
        assert any(expect in p for p in layout_problems(fig)), layout_problems(fig)
    finally:
        plt.close(fig)


def test_a_clean_page_has_no_problem():
    def draw(f):
        ax = f.add_axes([0.1, 0.2, 0.6, 0.6])
        ax.plot([0, 1], [0, 1], label="line")
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
        table(f.add_axes([0.75, 0.2, 0.2, 0.3]), [["a", "b"]], ["x", "y"], [0.5, 0.5])
    fig = _fig(draw)
    try:
        assert layout_problems(fig) == []
    finally:
        plt.close(fig)


@pytest.mark.parametrize("make", PAGES, ids=[p.__name__ for p in PAGES])
def test_every_page_of_a_report_is_laid_out_cleanly(run_dir, make):  # noqa: F811
    fig = make(read_run_folder(run_dir))
    if fig is None:
        return                                          # a stage this run does not have
    try:
        assert layout_problems(fig) == []
    finally:
        plt.close(fig)


def test_an_index_axis_shows_every_interval_and_says_when_they_rank_nothing():
    from robustqual.report.figure_pages import WIDE_INTERVAL, _indices_axis

    rows = [{"input": "a", "ST": 0.001, "ST_conf": 2.4}, {"input": "b", "ST": 0.9,
                                                          "ST_conf": 0.05}]
    e = {"saltelli": rows, "pce": [{"input": "a", "ST": 0.8}, {"input": "b", "ST": 0.2}]}
    fig = plt.figure()
    ax = fig.add_subplot()
    _indices_axis(ax, "dt_mach15_pct", e)
    lo, hi = ax.get_ylim()
    assert lo <= 0.001 - 2.4 and hi >= 0.001 + 2.4 and WIDE_INTERVAL == 0.5
    assert "Saltelli's intervals up to ±2.4: they rank nothing" in ax.get_title()
    narrow = {"saltelli": [dict(r, ST=0.1, ST_conf=0.05) for r in rows]}    # none below 0
    ax2 = fig.add_subplot(2, 1, 2)
    _indices_axis(ax2, "dt_mach15_pct", narrow)
    assert "rank nothing" not in ax2.get_title() and ax2.get_ylim()[0] == 0.0
    plt.close(fig)
