"""The layout check on every page of shipped campaigns' reports (slow: two main jobs).

``tests/report/test_layout.py`` checks the pages of the report tests' small run; here the
default campaign (with a small risk map, so that its two pages are drawn) and
``robust_envelope`` (the worst-model robust pages) are run as a user runs them, and every
page of their reports must pass :func:`~robustqual.report.layout_check.layout_problems`.
"""
from pathlib import Path

import matplotlib.pyplot as plt
import pytest

from robustqual.campaign import load_campaign
from robustqual.jobs import main_job as mj
from robustqual.report import PAGES, read_run_folder
from robustqual.report.layout_check import layout_problems

CAMPAIGNS = Path(__file__).resolve().parents[2] / "campaigns"
SMALL_RISKMAP = """
[riskmap]
n_fpa = 12
n_altitude = 10
n_masses = 3
n_samples = 200
"""


def _pages(run: Path) -> dict:
    folder = read_run_folder(run)
    return {make.__name__: make(folder) for make in PAGES}


@pytest.mark.slow
@pytest.mark.parametrize("name, extra, must", [
    ("default", SMALL_RISKMAP, {"risk_map_page", "risk_band_page", "robust_page"}),
    ("robust_envelope", "", {"robust_page", "robust_models_page", "backtest_page"}),
])
def test_every_page_of_a_shipped_campaigns_report_is_laid_out_cleanly(tmp_path, name, extra,
                                                                      must):
    f = tmp_path / f"{name}.toml"
    f.write_text((CAMPAIGNS / f"{name}.toml").read_text() + extra)
    mj.run_main_job(load_campaign(f), tmp_path / "run", progress=False, report=True)
    figs = _pages(tmp_path / "run")
    try:
        drawn = {k for k, fig in figs.items() if fig is not None}
        assert must <= drawn, sorted(must - drawn)
        problems = {k: layout_problems(fig) for k, fig in figs.items() if fig is not None}
        assert not any(problems.values()), {k: v for k, v in problems.items() if v}
    finally:
        for fig in figs.values():
            if fig is not None:
                plt.close(fig)
