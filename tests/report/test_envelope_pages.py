"""Page 1 leads with the model envelope; the robust designs under every model."""
import json
import shutil

import matplotlib.pyplot as plt
import pytest

from robustqual.campaign import load_campaign, resolve_run_spec
from robustqual.flighttest.robust_stage import run_robust
from robustqual.flighttest.runner import run_campaign
from robustqual.report import PAGES, read_run_folder
from robustqual.report.figure_pages import robust_page
from robustqual.report.envelope_text import envelope_lines, robust_models_page
from robustqual.report.text_pages import title_page

from ..campaign_text import two_inputs

CAMPAIGN = """
[campaign]
name = "env"
model_set = "paper_fit"
[uncertainty]
method = "montecarlo"
n = 32
dispersions = "none"
pce_max_degree = 2
""" + two_inputs("0.8", "4.0") + """[epistemic]
load_models = ["inflation_curve", "apparent_mass"]
weights = [0.25, 0.75]
[robust]
n_samples = 8
n_global = 2
n_starts = 1
n_check = 20
"""


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("env")
    f = d / "env.toml"
    f.write_text(CAMPAIGN)
    c = load_campaign(f)
    spec = resolve_run_spec(c)
    run_campaign(spec, d / "run", progress=False)
    run_robust(spec, c.robust, c.earth.bounds.as_dict(), d / "run", claim=False)
    return d / "run"


def _text(fig) -> str:
    """Every text of a page, the tables' cells after the page's lines."""
    out = " ".join(t.get_text() for t in fig.texts)
    for ax in fig.axes:
        for tab in ax.tables:
            out += " " + " ".join(c.get_text().get_text() for c in tab.get_celld().values())
    return out


def test_page_one_leads_with_the_envelope(run_dir):
    run = read_run_folder(run_dir)
    e = run.summary["epistemic"]
    lo, hi = e["envelope"]["min"], e["envelope"]["max"]
    fig = title_page(run)
    text = _text(fig)
    plt.close(fig)
    lead = envelope_lines(run.summary)[0]
    assert lead.startswith(f"P(all within ±10 %) between {lo:.3f} ({e['envelope']['argmin']})"
                           f" and {hi:.3f} ({e['envelope']['argmax']})")
    body = text.split("Question")[1]
    assert body.index("between") < body.index("Test design")     # it leads the page
    assert "paper_fit/apparent_mass" in text and "paper_fit/inflation_curve" in text
    assert f"{e['mixture']['p_all_within']:.3f}" in text          # the mixture, weighted
    assert f"{e['models'][1]['p_all_within']:.3f}" in text        # the per-model table


def test_robust_designs_under_every_model_page(run_dir):
    run = read_run_folder(run_dir)
    fig = robust_models_page(run)
    text = _text(fig)
    plt.close(fig)
    for x in run.robust["epistemic"]["out_of_sample"]:
        assert f"{x['p_all_within']:.3f}" in text
    assert PAGES.index(robust_models_page) == PAGES.index(robust_page) + 1


def _page_one_extents(run, n_models):
    """Page 1 of ``run`` with ``n_models`` models: the bottom of its text and the top and
    bottom of the per-model table, as fractions of the page height."""
    e = run.summary["epistemic"]
    models = [{**e["models"][k % len(e["models"])], "model_set": f"set_{k}"}
              for k in range(n_models)]
    summary = {**run.summary, "epistemic": {**e, "models": models}}
    fig = title_page(type(run)(**{**run.__dict__, "summary": summary}))
    try:
        r = fig.canvas.get_renderer()
        inv = fig.transFigure.inverted()
        body = [t for t in fig.texts if t.get_text().startswith("Question")][0]
        text_bottom = body.get_window_extent(r).transformed(inv).y0
        table_ax = [ax for ax in fig.axes if ax.tables][0]
        box = table_ax.get_position()
        return text_bottom, box.y1, box.y0, table_ax.tables[0]
    finally:
        plt.close(fig)


@pytest.mark.parametrize("n_models", [14, 40])
def test_page_one_text_never_runs_into_the_model_table(run_dir, tmp_path, n_models):
    # the default campaign's page 1 (14 models, a robust design with its near-optimal
    # set, the AV-4 backtest) overlapped before; 40 models do not fit at full size: the
    # text shrinks to its smallest size and the table squeezes
    folder = tmp_path / "run"
    shutil.copytree(run_dir, folder)
    band = {"flown": 72_043.0, "n": 20_000, "flown_percentile": 93.4, "p2_5": 63441.0,
            "p97_5": 73257.0, "inside_95": True, "halfwidth_pct": 7.2, "informative": True}
    (folder / "backtest.json").write_text(json.dumps(
        {"models": {"inflation_curve": {"Fp_max": band}, "apparent_mass": {"Fp_max": band}}}))
    run = read_run_folder(folder)
    text_bottom, table_top, table_bottom, tab = _page_one_extents(run, n_models)
    assert table_top < text_bottom
    assert table_bottom >= 0.1 - 1e-9                       # above the caption
    assert len(tab.get_celld()) == 7 * (n_models + 1)        # every model is on it
