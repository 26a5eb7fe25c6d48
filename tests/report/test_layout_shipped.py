"""The layout check on every page of every shipped campaign's report (slow: nine main
jobs, about 10 s each).

``tests/report/test_layout.py`` checks the pages of the report tests' small run; here every
campaign of ``campaigns/`` that is a main job (it has a ``[campaign]`` table) is run as a
user runs it -- the default one with a small risk map, so that its two pages are drawn --
and every page of its report must pass
:func:`~robustqual.report.layout_check.layout_problems`.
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


#: The pages each campaign must draw (beyond those every run has).
MUST = {"default": {"risk_map_page", "risk_band_page", "robust_page"},
        "robust_envelope": {"robust_page", "robust_models_page", "backtest_page"}}
SHIPPED = sorted(f.stem for f in CAMPAIGNS.glob("*.toml")
                 if "\n[campaign]" in "\n" + f.read_text())


def test_the_shipped_main_job_campaigns_are_found():
    assert len(SHIPPED) >= 9 and {"default", "robust_envelope"} <= set(SHIPPED)


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
def test_every_page_of_a_shipped_campaigns_report_is_laid_out_cleanly(tmp_path, name):
    must = {"decision_page", "title_page", "exceedance_page", "provenance_page"} | \
        MUST.get(name, set())
    f = tmp_path / f"{name}.toml"
    f.write_text((CAMPAIGNS / f"{name}.toml").read_text()
                 + (SMALL_RISKMAP if name == "default" else ""))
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
