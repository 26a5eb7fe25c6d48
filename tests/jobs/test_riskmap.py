"""The risk map: zero dispersion reproduces Figure 6's deterministic grid,
common random numbers, the intervals, the command and its report pages."""
import json
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from robustqual.campaign import load_campaign
from robustqual.cli.main import main
from robustqual.jobs.main_job import uncertainty_spec
from robustqual.jobs.problems import earth_problems
from robustqual.jobs.design_risk import common_samples, design_probabilities, risk_grid
from robustqual.report.riskmap_pages import risk_band_page, risk_map_page
from robustqual.studies.design import design_grid
from robustqual.studies.responses import RESPONSES
from robustqual.uq.exceedance import exceedance_table

from robustqual.runs.inventory import commit_stage, ensure_manifest

from ..campaign_text import two_inputs


def _robust_stage(out, f, text):
    """A robust stage of campaign ``f`` in folder ``out`` (as ``robustqual robust`` leaves
    it), its ``robust_optimum.json`` holding ``text``."""
    sha = load_campaign(f).sha256
    ensure_manifest(out, sha, str(f))
    commit_stage(out, "robust", sha, {"robust_optimum.json": lambda p: p.write_text(text)})


def _folder(path):
    """What the risk-map pages read of a folder: its path and its listed files."""
    return SimpleNamespace(path=path, has=lambda name: (path / name).is_file())

ZERO = """
[campaign]
name = "zero"
[uncertainty]
dispersions = "none"
rtol = 1e-8
""" + two_inputs("0.0", "0.0") + """[riskmap]
vehicle_mass_kg = 2641.4
flight_path_angle_deg = [-50.0, 10.0]
altitude_m = [37500.0, 40500.0]
n_fpa = 7
n_altitude = 6
n_samples = 3
"""

DISPERSED = """
[campaign]
name = "crn"
[uncertainty]
dispersions = "none"
""" + two_inputs("1.0", "4.0") + """[riskmap]
vehicle_mass_kg = 2641.4
flight_path_angle_deg = [-40.0, 0.0]
altitude_m = [38000.0, 40000.0]
n_fpa = 5
n_altitude = 5
n_samples = 48
seed = 3
"""


def _campaign(tmp_path, text, name="c.toml"):
    f = tmp_path / name
    f.write_text(text)
    return load_campaign(f)


def _setup(c):
    spec = uncertainty_spec(c)
    test = spec.test()
    X, rep = common_samples(test.space, c.riskmap)
    return spec, test, X, rep


def test_zero_dispersion_reproduces_the_deterministic_figure6_pattern(tmp_path):
    # Figure 6's grid (studies.design.design_grid, the deterministic problem) with the
    # ±10 % band decides each design: inside (all three responses) or outside
    c = _campaign(tmp_path, ZERO)
    spec, test, X, rep = _setup(c)
    rm = c.riskmap
    grid = risk_grid(test, rm, rm.vehicle_mass_kg, X, rep, 10.0, 0.95)
    p = earth_problems(c, ["inflation_curve"])["inflation_curve"]
    det = design_grid(p, rm.vehicle_mass_kg, rm.flight_path_angle_deg, rm.altitude_m,
                      rm.n_fpa, rm.n_altitude)
    assert np.array_equal(grid.flight_path_angle_deg, det.flight_path_angle_deg)
    assert np.array_equal(grid.altitude_m, det.altitude_m)
    Y = det[list(RESPONSES)].to_numpy()
    inside = np.all(np.abs(Y) <= 10.0, axis=1)
    assert 0 < inside.sum() < len(inside)               # the band cuts through this grid
    assert np.array_equal(grid.p_all_within.to_numpy(), inside.astype(float))
    for j, r in enumerate(RESPONSES):
        assert np.array_equal(grid[f"p_out_{r}"].to_numpy(),
                              (np.abs(Y[:, j]) > 10.0).astype(float))
    assert (grid.n == 3).all() and (grid.n_failed == 0).all()


def test_common_random_numbers_wherever_the_design_sits_and_whatever_the_chunks(tmp_path):
    c = _campaign(tmp_path, DISPERSED)
    spec, test, X, rep = _setup(c)
    rm = c.riskmap
    a = risk_grid(test, rm, rm.vehicle_mass_kg, X, rep, 10.0, 0.95)
    moved = replace(rm, flight_path_angle_deg=(-30.0, 10.0), altitude_m=(38500.0, 40500.0))
    b = risk_grid(test, moved, rm.vehicle_mass_kg, X, rep, 10.0, 0.95)
    keys = ["flight_path_angle_deg", "altitude_m"]
    both = a.merge(b, on=keys, suffixes=("_a", "_b"))
    assert len(both) == 16                               # 4 x 4 designs on both grids
    for col in [k for k in a.columns if k.startswith("p_")]:
        assert np.array_equal(both[f"{col}_a"], both[f"{col}_b"]), col
    assert ((a.p_all_within > 0) & (a.p_all_within < 1)).sum() >= 10   # not all 0 or 1
    for chunk in (1, 48 * 7, 10**6):                     # part of a design, 7 designs, all
        other = risk_grid(test, replace(rm, chunk_size=chunk), rm.vehicle_mass_kg, X, rep,
                          10.0, 0.95)
        pd.testing.assert_frame_equal(other, a, check_exact=True)


def test_a_design_probability_is_the_exceedance_table_of_its_samples(tmp_path):
    # one design flown alone on the common samples, through the uq engine's table
    c = _campaign(tmp_path, DISPERSED)
    spec, test, X, rep = _setup(c)
    d = np.array([2641.4, 39000.0, -20.0])
    row = design_probabilities(test, d[None], X, 10.0, 0.95, 10_000).iloc[0]
    df = test.evaluate(X, designs=np.repeat(d[None], len(X), axis=0))
    t = exceedance_table({r: df[r].to_numpy() for r in RESPONSES}, 10.0, 0.95)
    allrow = t[t.response == "all"].iloc[0]
    assert row.p_all_within == allrow.p and row.n == allrow.n
    assert (row.p_all_within_lo, row.p_all_within_hi) == (allrow.wilson_lo, allrow.wilson_hi)
    for r in RESPONSES:
        e = t[(t.response == r) & t.event.str.startswith("|d|")].iloc[0]
        assert row[f"p_out_{r}"] == e.p and row[f"p_out_{r}_hi"] == e.wilson_hi


def test_replicated_qmc_samples_give_student_t_intervals(tmp_path):
    c = _campaign(tmp_path, DISPERSED.replace("n_samples = 48", "n_samples = 64\n"
                                              "sampling = \"sobol\"\nreplicates = 4"))
    spec, test, X, rep = _setup(c)
    assert rep is not None and np.array_equal(np.bincount(rep), [16] * 4)
    d = np.array([[2641.4, 39000.0, -20.0], [2641.4, 39500.0, -10.0]])
    rows = design_probabilities(test, d, X, 10.0, 0.95, 100, replicate=rep)
    for i in range(2):
        df = test.evaluate(X, designs=np.repeat(d[i:i + 1], len(X), axis=0))
        t = exceedance_table({r: df[r].to_numpy() for r in RESPONSES}, 10.0, 0.95,
                             replicate=rep)
        allrow = t[t.response == "all"].iloc[0]
        assert rows.p_all_within[i] == pytest.approx(allrow.p, abs=1e-15)
        assert rows.p_all_within_lo[i] == pytest.approx(allrow.lo, abs=1e-15)
        assert rows.p_all_within_hi[i] == pytest.approx(allrow.hi, abs=1e-15)
        assert rows.p_all_within_interval[i] == allrow.interval


@pytest.mark.parametrize("text, msg", [
    ("[riskmap]\nn_fpa = 1\n", "[riskmap]: n_fpa = 1: expected in [2, 10000]"),
    ("[riskmap]\naltitude_m = [44000.0, 34000.0]\n", "altitude_m = [44000.0, 34000.0]: "
     "expected lower < upper"),
    ("[riskmap]\nflight_path_angle_deg = [-100.0, 0.0]\n", "flight_path_angle_deg = "
     "[-100.0, 0.0]: expected a list [lower, upper] of two numbers within (-90, 90) deg"),
    ("[riskmap]\nsampling = 'grid'\n", "sampling = 'grid': expected one of"),
    ("[riskmap]\nsampling = 'sobol'\nn_samples = 1000\n", "[riskmap] n_samples = 1000: "
     "expected a power of two >= 2 times replicates (8)"),
    ("[riskmap]\nn_sample = 10\n", "unknown key 'n_sample'"),
    ("[riskmap]\nvehicle_mass_kg = -1.0\n", "vehicle_mass_kg = -1.0: expected in [0, 100000] kg"),
    ("[riskmap]\nn_fpa = 100000000\n", "[riskmap]: n_fpa = 100000000: expected in [2, 10000]"),
    ("[riskmap]\nn_samples = 100000000\n", "n_samples = 100000000: expected in [2, 10000000]"),
    ("[riskmap]\nchunk_size = 0\n", "chunk_size = 0: expected in [1, 10000000]"),
    # 4 million designs x 1,000 samples: the estimate refuses it before any work
    (DISPERSED.replace("n_fpa = 5", "n_fpa = 2000").replace("n_altitude = 5", "n_altitude = 2000")
     .replace("n_samples = 48", "n_samples = 1000"), "[riskmap] n_fpa = 2000, n_altitude = "
     "2000, n_samples = 1000, n_masses = 8: the risk map could run up to"),
])
def test_bad_riskmap_values_exit_2_naming_the_field(tmp_path, capsys, text, msg):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    assert main(["riskmap", str(f), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert msg in err and "Traceback" not in err and str(f) in err
    assert not (tmp_path / "o").exists()


SMALL = DISPERSED.replace("n_fpa = 5", "n_fpa = 4").replace("n_samples = 48", """n_samples = 32
masses_kg = [2500.0, 2800.0]
n_masses = 2""") + """
[optimize]
n_global = 16
n_starts = 1
[design]
vehicle_mass_kg = 2641.4
altitude_m = 39096.0
flight_path_angle_deg = -25.43
"""


def test_riskmap_command_writes_tables_figures_and_marks_the_robust_optimum(tmp_path,
                                                                          capsys):
    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    out = tmp_path / "o"
    out.mkdir()
    robust = {"vehicle_mass_kg": 2700.0, "altitude_m": 39050.0, "flight_path_angle_deg": -20.0}
    _robust_stage(out, f, json.dumps({"robust_design": robust}))
    assert main(["riskmap", str(f), "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "Risk map -- crn" in printed and "robust optimum: 2700.0 kg" in printed
    s = json.loads((out / "riskmap.json").read_text())
    grid = pd.read_parquet(out / "riskmap_grid.parquet")
    mass = pd.read_parquet(out / "riskmap_mass.parquet")
    assert len(grid) == 20 and s["grid"]["n_trajectories"] == 20 * 32
    assert list(mass.vehicle_mass_kg) == [2500.0, 2800.0] and mass.feasible.all()
    m = s["marked"]
    assert m["deterministic"]["label"] == "design ([design] table)"
    assert m["deterministic"]["on_grid_slice"] and not m["robust"]["on_grid_slice"]
    assert m["robust"]["altitude_m"] == 39050.0 and 0 <= m["robust"]["p_all_within"] <= 1
    said = printed.split("estimate for the risk map: ")[1]
    assert int(said.split(" trajectories")[0].replace(",", "")) >= (20 + 2 + 2) * 32
    for png in ("riskmap_grid.png", "riskmap_mass.png"):
        assert (out / png).stat().st_size > 10_000
    run = _folder(out)
    for make in (risk_map_page, risk_band_page):
        fig = make(run)
        assert fig is not None and len(fig.axes) >= 3
    assert risk_map_page(_folder(tmp_path)) is None       # no risk map there
    # a second risk map into the folder: refused unless --force (the first one kept)
    before = (out / "riskmap.json").read_bytes()
    assert main(["riskmap", str(f), "--out", str(out), "--no-progress"]) == 2
    assert "already holds a risk map (riskmap.json, riskmap_grid.parquet" in \
        capsys.readouterr().err
    assert (out / "riskmap.json").read_bytes() == before
    assert main(["riskmap", str(f), "--out", str(out), "--no-progress", "--force"]) == 0
    assert (out / "riskmap.json").read_bytes() != before              # its time_s at least


def test_a_non_finite_robust_optimum_is_refused_before_the_map(tmp_path, capsys):
    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    out = tmp_path / "o"
    out.mkdir()
    _robust_stage(out, f, json.dumps(
        {"robust_design": {"vehicle_mass_kg": 2700.0, "altitude_m": None,
                           "flight_path_angle_deg": -20.0}}))
    assert main(["riskmap", str(f), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "robust_optimum.json: not a robust optimum to mark" in err, err
    _robust_stage(out, f, '{"robust_design": {"vehicle_mass_kg": 2700.0, "altitude_m": NaN, '
                  '"flight_path_angle_deg": -20.0}}')
    assert main(["riskmap", str(f), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "is not finite: nothing to mark" in err and "Traceback" not in err, err
    assert not (out / "riskmap.json").exists()


@pytest.mark.slow
def test_main_job_runs_the_risk_map_stage_and_the_report_shows_it(tmp_path):
    # a campaign with [riskmap]: the main job adds the stage, the report its two pages
    pypdf = pytest.importorskip("pypdf")
    from robustqual.jobs.main_job import run_main_job

    c = _campaign(tmp_path, SMALL.replace('dispersions = "none"', 'dispersions = "none"\n'
                                          'method = "montecarlo"\nn = 64\npce_max_degree = 2'))
    said = []
    r = run_main_job(c, tmp_path / "run", progress=False, report=True, say=said.append)
    assert r.riskmap is not None and r.riskmap["grid"]["n_designs"] == 20
    assert "risk map ..." in "\n".join(said) and (tmp_path / "run" / "riskmap.json").is_file()
    text = [p.extract_text() for p in pypdf.PdfReader(r.report).pages]
    assert any("Risk map at 2,641 kg" in t for t in text)
    assert any("Acceptable masses as a probability" in t for t in text)


def test_a_corrupt_robust_optimum_stops_before_the_map(tmp_path, capsys):
    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    out = tmp_path / "o"
    out.mkdir()
    _robust_stage(out, f, '{"robust_design": {"altitude_m": 1}}')
    assert main(["riskmap", str(f), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "robust_optimum.json: not a robust optimum to mark" in err
    assert "Traceback" not in err


def test_a_grid_where_nothing_flies_is_refused(tmp_path, capsys):
    """Every trajectory of the grid fails (80-85 deg at 1-1.5 km): a message naming the
    grid, not a NaN maximum (or pandas' error); nothing is written."""
    f = tmp_path / "allfail.toml"
    f.write_text(DISPERSED.replace("flight_path_angle_deg = [-40.0, 0.0]",
                                   "flight_path_angle_deg = [80.0, 85.0]")
                 .replace("altitude_m = [38000.0, 40000.0]", "altitude_m = [1000.0, 1500.0]")
                 .replace("n_fpa = 5", "n_fpa = 2").replace("n_altitude = 5", "n_altitude = 2")
                 .replace("n_samples = 48", "n_samples = 4"))
    out = tmp_path / "o"
    assert main(["riskmap", str(f), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "[riskmap]: every trajectory of all 4 designs failed (flight_path_angle_deg = " \
        "[80.0, 85.0], altitude_m = [1000.0, 1500.0] at 2641.4 kg)" in err, err
    assert "Traceback" not in err and not (out / "riskmap.json").exists()


def test_the_pages_read_null_probabilities_as_nan(tmp_path):
    """Strict JSON holds a marked design's failed probability as null: the pages draw it
    (as NaN), they do not fail on it."""
    from robustqual.report.riskmap_pages import _with_nan

    s = {"marked": {"robust": {"p_all_within": None, "p_all_within_lo": None,
                               "p_all_within_hi": 0.5, "label": "robust optimum"}},
         "mass": {"p_all_within": [0.9, None]}}
    out = _with_nan(s)
    m = out["marked"]["robust"]
    assert np.isnan(m["p_all_within"]) and np.isnan(m["p_all_within_lo"])
    assert m["p_all_within_hi"] == 0.5
    assert out["mass"]["p_all_within"][0] == 0.9 and np.isnan(out["mass"]["p_all_within"][1])
    assert f"{m['p_all_within']:.3f}" == "nan"
