"""The PDF risk report of a run folder, one small function per page (matplotlib PdfPages,
no system tools).

Reads only files of the run folder (:mod:`~robustqual.report.run_folder`):
``summary.json``, ``manifest.json``, ``samples.parquet``, ``load_bands.parquet`` and,
when present, ``robust_optimum.json``, ``backtest.json`` and the risk map's files.  Each
page function takes the :class:`~robustqual.report.run_folder.RunFolder` and returns a
figure (or None when the page does not apply), so that it can be built and tested alone.

A run without a single finite sample (every trajectory failed) gets the pages that still
say something -- the title page stating it, the dispersions, the statuses of the failed
samples, the provenance -- instead of empty figures (:data:`EMPTY_RUN_PAGES`).
"""
from __future__ import annotations

import os
from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.backends.backend_pdf import PdfPages

from .backtest_page import backtest_page
from .decision_page import decision_page
from .envelope_text import robust_models_page
from .figure_pages import convergence_page, load_bands_page, responses_page, robust_page, sobol_page
from .riskmap_pages import risk_band_page, risk_map_page
from ..runs.folders import sweep_debris
from ..runs.inventory import campaign_of, commit_stage
from .run_folder import REQUIRED_FILES, RunFolder, read_run_folder
from .scale_curve_page import scale_curve_page
from .text_pages import (dispersions_page, exceedance_page, failures_page, provenance_page,
                         title_page)

__all__ = ["PAGES", "EMPTY_RUN_PAGES", "REQUIRED_FILES", "RunFolder", "read_run_folder",
           "write_report"]

#: The report's pages, in order.
PAGES = (decision_page, title_page, scale_curve_page, dispersions_page, backtest_page,
         load_bands_page, responses_page, exceedance_page, sobol_page, robust_page,
         robust_models_page, risk_map_page, risk_band_page, convergence_page, provenance_page)
#: The pages of a run whose every sample failed.
EMPTY_RUN_PAGES = (title_page, dispersions_page, failures_page, provenance_page)


def _write_pdf(run: RunFolder, path: Path, progress=None) -> None:
    """Every page of the run, numbered, then the PDF's outline (one entry per page)."""
    makers = EMPTY_RUN_PAGES if run.empty else PAGES
    figs = []
    for make in makers:
        fig = make(run)
        if fig is not None:
            figs.append(fig)
        if progress is not None:        # numbered as in the PDF; a page left out says so
            progress(_progress_line(fig, make, len(figs)))
    titles = []
    with PdfPages(path) as pdf:
        for k, fig in enumerate(figs):
            fig.text(0.95, 0.015, f"page {k + 1} of {len(figs)}", fontsize=8, ha="right")
            titles.append(fig.get_suptitle() or f"page {k + 1}")
            pdf.savefig(fig)
            plt.close(fig)
    _outline(path, titles)


def _progress_line(fig, make, number: int) -> str:
    """``report page 3: Dispersions``, or what a page the run has nothing for is."""
    if fig is None:
        name = make.__name__.removesuffix("_page").replace("_", " ")
        return f"  report: no {name} page in this run"
    title = " ".join((fig.get_suptitle() or "untitled").split())
    return f"  report page {number}: {title}"[:100]


def _outline(path: Path, titles: list) -> None:
    """Bookmarks of the PDF's pages (pypdf), so a reader's sidebar lists them."""
    from pypdf import PdfReader, PdfWriter

    writer = PdfWriter(clone_from=PdfReader(path))
    for k, title in enumerate(titles):
        writer.add_outline_item(title=title, page_number=k)
    writer.page_mode = "/UseOutlines"
    with open(path, "wb") as fh:
        writer.write(fh)


def write_report(run_dir, out: Path | None = None, progress=None) -> Path:
    """Write the report of a run folder; returns its path.

    Without ``out`` it is the folder's ``report.pdf``, committed to the run's inventory as
    the ``report`` stage; with ``out`` a file elsewhere (outside the inventory).
    ``progress(text)``, if given, hears of each page as it is drawn.  The pages are
    numbered and the PDF's outline lists them.

    Raises
    ------
    ValueError
        If a file is missing, unreadable or changed (the message names it and the piece).
    """
    run = read_run_folder(run_dir)
    sweep_debris(run.path, names=("report.pdf",))          # a killed report's half-PDF
    if out is None:
        commit_stage(run.path, "report", campaign_of(run.manifest),
                     {"report.pdf": lambda p: _write_pdf(run, p, progress)})
        return run.path / "report.pdf"
    out = Path(out)
    sweep_debris(out.parent, names=(out.name,))
    tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
    try:
        _write_pdf(run, tmp, progress)
        os.replace(tmp, out)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OSError(f"cannot write {out}: {exc.strerror or exc}") from None
    return out
