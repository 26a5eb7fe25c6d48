"""Robust Earth-test conditions: reduction to the deterministic problem, CRN, the CLI."""
import json

import numpy as np
import pytest

from robustqual.cli.main import main
from robustqual.flighttest.robust_problem import EarthRobustProblem
from robustqual.flighttest.uncertain import UncertainTest
from robustqual.studies.earth_problem import EarthTestProblem, mars_target
from robustqual.uq.distributions import Dispersion, InputSpace

from ..campaign_text import two_inputs

DESIGN = {"vehicle_mass_kg": 2641.4, "altitude_m": 39096.0, "flight_path_angle_deg": -25.43,
          "mach": 3.0}
BOUNDS = {"vehicle_mass_kg": (2200.0, 3200.0), "altitude_m": (37e3, 41e3),
          "flight_path_angle_deg": (-50.0, 10.0)}


def test_zero_dispersion_reduces_to_the_deterministic_optimum():
    # with every dispersion degenerate, mean + k std of the load error with E[dFp_max] = 0
    # and |E[dt_M1.5]| <= 10 % is the deterministic problem of Section 3
    space = InputSpace((Dispersion("altitude", "normal", {"mean": 0.0, "std": 0.0}),))
    test = UncertainTest(DESIGN, space, rtol=1e-8, trigger="altitude")
    rob = EarthRobustProblem(test, np.zeros((2, 1)), BOUNDS, "mean_std")
    det = EarthTestProblem(mars_target(-30.0), bounds=BOUNDS)
    kw = dict(seed=3, n_global=32, n_starts=1)
    r_rob, r_det = rob.optimize(**kw), det.optimize(**kw)
    assert r_rob.feasible and r_det.feasible
    np.testing.assert_allclose(r_rob.x, r_det.x, rtol=1e-6)
    assert r_rob.objective == pytest.approx(r_det.objective, rel=1e-6)


def test_common_samples_make_repeated_evaluations_identical():
    space = InputSpace((Dispersion("altitude", "normal", {"mean": 0.0, "std": 2.0}),
                        Dispersion("cx", "normal", {"mean": 0.0, "std": 5.0})))
    test = UncertainTest(DESIGN, space, trigger="altitude")
    X = space.transform(np.random.default_rng(0).random((64, 2)))
    prob = EarthRobustProblem(test, X, BOUNDS, "max_p_all")
    d = np.array([[2641.4, 39096.0, -25.43], [2641.4, 39096.0, -25.43],
                  [2700.0, 39000.0, -20.0]])
    f1 = prob.batch_fun(d)[0]
    f2 = prob.batch_fun(d[::-1])[0][::-1]
    assert f1[0] == f1[1] != f1[2]
    np.testing.assert_array_equal(f1, f2)            # order of designs does not matter


def test_robust_cli_writes_the_comparison(tmp_path, capsys):
    f = tmp_path / "r.toml"
    f.write_text("""
[campaign]
name = "r"
[earth.bounds]
vehicle_mass_kg = [2300.0, 3000.0]
altitude_m = [38000.0, 40500.0]
flight_path_angle_deg = [-45.0, 10.0]
[uncertainty]
dispersions = "none"
""" + two_inputs("0.8", cx=False) + """[robust]
n_samples = 64
n_check = 200
n_global = 8
n_starts = 1
""")
    assert main(["robust", str(f), "--out", str(tmp_path / "o")]) == 0
    r = json.loads((tmp_path / "o" / "robust_optimum.json").read_text())
    assert set(r["robust_design"]) == {"vehicle_mass_kg", "altitude_m", "flight_path_angle_deg"}
    p = {row["design"]: row["p"] for row in r["out_of_sample"] if row["response"] == "all"}
    # the robust optimum is at least as good in sample; out of sample, within noise
    ins = r["in_sample_counted"]
    assert ins["robust"]["p_all_within"] >= ins["deterministic"]["p_all_within"] - 1e-12
    assert p["robust"] >= p["deterministic"] - 0.1
    out = capsys.readouterr().out
    assert "Out-of-sample check" in out and "Ranking of the inputs" in out
    assert r["status"] == "converged" and "(pce_total)" in out
    # the designs as good within noise hold the optimum itself, and are printed
    no = r["near_optimal"]
    assert no["n_designs"] >= 1 and no["p_best"] >= -r["objective_smoothed"] - 1e-12
    for k, (lo, hi) in no["ranges"].items():
        assert lo <= r["robust_design"][k] <= hi
    assert "as good: " in out and "standard errors of the best smoothed P" in " ".join(out.split())
