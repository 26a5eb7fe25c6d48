"""The PDF risk report: pages and their text, and clear errors for broken run folders."""
import json
import shutil

import pytest

import matplotlib.pyplot as plt
from matplotlib.container import BarContainer

from robustqual.campaign import load_campaign, resolve_run_spec
from robustqual.cli.main import main
from robustqual.flighttest.backtest import run_backtest
from robustqual.flighttest.runner import run_campaign
from robustqual.jobs.av4_backtest import backtest_model
from robustqual.report import PAGES, read_run_folder
from robustqual.report.backtest_page import backtest_page
from robustqual.report.figure_pages import robust_page
from robustqual.report.text_pages import title_page
from robustqual.runs.inventory import commit_stage, read_sealed_manifest, write_manifest

from ..campaign_text import two_inputs

CAMPAIGN = """
[campaign]
name = "rep"
[uncertainty]
method = "saltelli"
n = 64
dispersions = "none"
pce_max_degree = 3
""" + two_inputs("0.8", "4.0") + """"""


@pytest.fixture(scope="session")        # shared by the modules that import it
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("rep")
    f = d / "rep.toml"
    f.write_text(CAMPAIGN)
    run_campaign(resolve_run_spec(load_campaign(f)), d / "run", progress=False)
    # the main job's backtest stage commits backtest.json; here a small one of the defaults
    r = run_backtest(backtest_model(load_campaign(None), n=300))
    commit_stage(d / "run", "backtest", read_sealed_manifest(d / "run")["campaign_sha256"],
                 {"backtest.json": lambda p: p.write_text(json.dumps(r))})
    return d / "run"


def _without(folder, name):
    """The run folder without a stage's file (as if the stage had not run)."""
    m = read_sealed_manifest(folder)
    del m["inventory"][name]
    (folder / name).unlink()
    write_manifest(folder, m)


def test_report_has_the_expected_pages(run_dir, tmp_path, monkeypatch, capsys):
    pypdf = pytest.importorskip("pypdf")
    monkeypatch.chdir(tmp_path)
    assert main(["report", str(run_dir), "--copy"]) == 0
    reader = pypdf.PdfReader(run_dir / "report.pdf")
    text = [p.extract_text() for p in reader.pages]
    for title in ("Decision for campaign", "Campaign summary", "Dispersions",
                  "Load histories", "Responses",
                  "Would this uncertainty model have predicted AV-4?",
                  "Exceedance probabilities", "Which uncertainties drive the risk",
                  "Convergence with sample size", "Provenance"):
        assert any(title in t for t in text), title
    # page one is the decision; page two the campaign behind it
    one = " ".join(text[0].split())
    assert text[0].splitlines()[1] in ("GO", "NO-GO") and "is required" in one
    assert "What would change the verdict" in one and "What drives the peak load" in one
    assert "targeting_model" in text[1] and "P(all three responses within" in text[1]
    assert all(f"page {k + 1} of {len(text)}" in t for k, t in enumerate(text))
    # the outline lists every page by its title
    outline = [(o.title, reader.get_destination_page_number(o)) for o in reader.outline]
    assert [k for _, k in outline] == list(range(len(text)))
    assert outline[0][0] == "Decision for campaign rep" and outline[-1][0] == "Provenance"
    assert (tmp_path / "reports" / "run.pdf").is_file()


TITLES = {"decision_page": "Decision for campaign rep",
          "title_page": "Campaign summary: rep", "dispersions_page": "Dispersions",
          "backtest_page": "Would this uncertainty model have predicted AV-4?",
          "load_bands_page": "Load histories after full inflation",
          "responses_page": "Responses", "exceedance_page": "Exceedance probabilities",
          "sobol_page": "Which uncertainties drive the risk",
          "convergence_page": "Convergence with sample size", "provenance_page": "Provenance"}


@pytest.mark.parametrize("make", PAGES, ids=[p.__name__ for p in PAGES])
def test_each_page_builds_alone(run_dir, make):
    run = read_run_folder(run_dir)
    fig = make(run)
    if make.__name__ in ("robust_page", "robust_models_page", "risk_map_page",
                         "risk_band_page", "scale_curve_page"):
        assert fig is None                     # no robust stage, risk map or scale curve
        return
    try:
        assert fig._suptitle.get_text() == TITLES[make.__name__]
        texts = [t.get_text() for t in fig.texts]
        assert any(len(t) > 40 for t in texts)             # the caption
        if make.__name__ in ("responses_page", "sobol_page"):
            assert len(fig.axes) == (6 if make.__name__ == "responses_page" else 3)
    finally:
        plt.close(fig)


def test_backtest_page_shows_both_models_and_is_absent_without_a_backtest(run_dir, tmp_path):
    run = read_run_folder(run_dir)
    fig = backtest_page(run)
    try:
        cells = [c.get_text().get_text() for ax in fig.axes for t in ax.tables
                 for c in t.get_celld().values()]
        assert any("inflation_curve: F_p,max" in c for c in cells)
        assert any("apparent_mass: fill time" in c for c in cells)
        assert "72.0" in cells and any(c in ("inside", "OUTSIDE") for c in cells)
    finally:
        plt.close(fig)
    d = tmp_path / "nobt"
    shutil.copytree(run_dir, d)
    _without(d, "backtest.json")
    run = read_run_folder(d)
    assert backtest_page(run) is None
    assert run.missing == ("backtest (not run, or stopped before it wrote its files)",) or \
        "backtest" not in " ".join(run.missing)


def test_robust_page_with_a_robust_result(run_dir):
    run = read_run_folder(run_dir)
    rows = [{"design": d, "response": r, "event": e, "p": p, "wilson_lo": p - 0.01,
             "wilson_hi": p + 0.01}
            for d, p in (("robust", 0.9), ("deterministic", 0.8))
            for r, e in (("dFp_max_pct", "|d| > 10%"), ("dt_mach15_pct", "|d| > 10%"),
                         ("dFp_avg_pct", "|d| > 10%"), ("all", "all within ±10%"))]
    design = {"vehicle_mass_kg": 2700.0, "altitude_m": 39_000.0, "flight_path_angle_deg": -21.0}
    robust = {"robust_design": design, "deterministic_design": design, "out_of_sample": rows,
              "n_check": 100, "formulation": "max_p_all", "n_common_samples": 50}
    fig = PAGES[PAGES.index(robust_page)](type(run)(**{**run.__dict__, "robust": robust}))
    try:
        assert fig._suptitle.get_text() == "Robust against deterministic optimum"
        bars = [p for ax in fig.axes for p in ax.patches]   # 4 events x 2 designs
        assert sorted(round(b.get_height(), 6) for b in bars) == [0.8] * 4 + [0.9] * 4
        assert len(fig.axes[0].tables) == 1                  # the two designs' table
    finally:
        plt.close(fig)


@pytest.mark.parametrize("damage, msg", [
    ("summary.json", "summary.json is missing (the run's inventory lists it)"),
    ("manifest.json:corrupt", "manifest.json (run manifest): corrupt JSON"),
    ("samples.parquet:corrupt", "samples.parquet: its SHA-256 differs from the inventory's"),
])
def test_broken_run_folder_fails_clearly(run_dir, tmp_path, capsys, damage, msg):
    d = tmp_path / "broken"
    shutil.copytree(run_dir, d)
    name, _, how = damage.partition(":")
    if how == "corrupt":
        (d / name).write_text("{not json")
    else:
        (d / name).unlink()
    assert main(["report", str(d)]) == 2
    err = capsys.readouterr().err
    assert msg in err and "Traceback" not in err


def test_robust_page_with_a_zero_probability(run_dir):
    # at p = 0 the Wilson lower end can exceed p by a rounding error (5e-20 seen in a run)
    run = read_run_folder(run_dir)
    rows = [{"design": d, "response": r, "event": e, "p": 0.0, "wilson_lo": 5e-20,
             "wilson_hi": 1e-3}
            for d in ("robust", "deterministic")
            for r, e in (("dFp_max_pct", "|d| > 10%"), ("all", "all within ±10%"))]
    design = {"vehicle_mass_kg": 2700.0, "altitude_m": 39_000.0, "flight_path_angle_deg": -21.0}
    robust = {"robust_design": design, "deterministic_design": design, "out_of_sample": rows,
              "n_check": 100, "formulation": "max_p_all", "n_common_samples": 50}
    fig = robust_page(type(run)(**{**run.__dict__, "robust": robust}))
    assert fig is not None
    try:
        assert fig._suptitle.get_text() == "Robust against deterministic optimum"
        assert any("on 100 fresh samples" in t.get_text() for t in fig.texts)
        ax = fig.axes[1]
        bars = [c for c in ax.containers if isinstance(c, BarContainer)]
        assert [len(b) for b in bars] == [2, 2]          # 2 events x 2 designs
        assert [p.get_height() for b in bars for p in b] == [0.0] * 4
        for b in bars:
            # the interval drawn from 0 (the lower end clipped, not below p = 0) to 1e-3
            for seg in b.errorbar.lines[2][0].get_segments():
                assert seg[:, 1].min() == 0.0 and seg[:, 1].max() == pytest.approx(1e-3)
        labels = [t.get_text() for t in ax.get_xticklabels()]
        assert len(labels) == 2 and labels[-1].startswith("all three")
    finally:
        plt.close(fig)


def test_title_page_says_how_far_the_designs_as_good_as_the_optimum_reach(run_dir):
    run = read_run_folder(run_dir)
    rows = [{"design": d, "response": "all", "event": "all within ±10%", "p": p,
             "wilson_lo": p - 0.01, "wilson_hi": p + 0.01}
            for d, p in (("robust", 0.99), ("deterministic", 0.8))]
    design = {"vehicle_mass_kg": 2700.0, "altitude_m": 39_000.0, "flight_path_angle_deg": -21.0}
    near = {"p_best": 0.995, "standard_error": 0.0016, "k_se": 2.0, "p_threshold": 0.9918,
            "n_designs": 12, "n_evaluated": 80,
            "ranges": {"vehicle_mass_kg": [2650.0, 2760.0], "altitude_m": [38900.0, 39400.0],
                       "flight_path_angle_deg": [-44.5, -20.0]}}
    robust = {"robust_design": design, "deterministic_design": design, "out_of_sample": rows,
              "formulation": "max_p_all", "status": "converged", "near_optimal": near}
    fig = title_page(type(run)(**{**run.__dict__, "robust": robust}))
    try:
        text = " ".join(" ".join(t.get_text() for t in fig.texts).split())
        assert ("As good within noise: 12 of the 80 feasible designs the optimizer evaluated "
                "are within 2 standard errors of the best smoothed P (>= 0.9918, se 0.0016 "
                "of one design's estimate): m_v 2,650 to 2,760 kg, h0 38,900 to 39,400 m, "
                "gamma0 -44.5 to -20.0 deg") in text
    finally:
        plt.close(fig)
    # without the entry (an older run folder) the page has no such line
    del robust["near_optimal"]
    fig = title_page(type(run)(**{**run.__dict__, "robust": robust}))
    try:
        assert "As good within noise" not in " ".join(t.get_text() for t in fig.texts)
    finally:
        plt.close(fig)


def test_the_report_says_each_page_by_its_title_as_it_goes(run_dir, tmp_path):
    from robustqual.report import PAGES, write_report

    said = []
    write_report(run_dir, tmp_path / "r.pdf", progress=said.append)
    assert len(said) == len(PAGES)
    assert said[0] == f"  report page 1: {TITLES['decision_page']}"
    # a page the run has nothing for (no risk map here) says so, by its name, unnumbered;
    # the numbers are the PDF's
    assert "  report: no risk map page in this run" in said
    drawn = [x for x in said if x.startswith("  report page ")]
    assert [int(x.split()[2].rstrip(":")) for x in drawn] == list(range(1, len(drawn) + 1))
    assert drawn[-1] == f"  report page {len(drawn)}: Provenance"
    import pypdf
    assert len(pypdf.PdfReader(tmp_path / "r.pdf").pages) == len(drawn)
    assert all(len(x) <= 100 for x in said)


def test_the_backtest_page_says_what_av4_sized_as_the_run_does(run_dir):
    import copy
    from dataclasses import replace

    from robustqual.report import read_run_folder
    from robustqual.report.backtest_page import backtest_page

    run = read_run_folder(run_dir)
    if run.backtest is None:
        pytest.skip("the report tests' run has no backtest")
    for sized, words in ((False, "Sized with AV-4 itself: nothing"),
                         (True, "Sized with AV-4 itself: constants (the band cannot fail")):
        b = copy.deepcopy(run.backtest)
        b["sized_by_av4"] = {"targeting": False, "constants": sized, "discrepancy": False}
        fig = backtest_page(replace(run, backtest=b))
        text = " ".join(" ".join(t.get_text() for t in fig.texts).split())
        assert words in text and "calibrated on AV-4 itself" not in text
        assert f"flown {b['models'][next(iter(b['models']))]['Fp_max']['flown'] / 1e3:.1f} kN" \
            in [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
        plt.close(fig)
