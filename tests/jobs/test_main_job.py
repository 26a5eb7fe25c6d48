"""The main job as a library function: optimizer -> uncertainty run, new objects per stage."""
import json

import pytest

import robustqual.jobs.main_job as mj
from robustqual.campaign import load_campaign
from robustqual.cli.main import main
from robustqual.studies.earth_problem import EarthTestProblem, mars_target

from ..campaign_text import campaign, two_inputs

CHAIN = """
[campaign]
name = "chain"
[earth.bounds]
vehicle_mass_kg = [2300.0, 3000.0]
altitude_m = [38000.0, 40500.0]
flight_path_angle_deg = [-45.0, 10.0]
[optimize]
n_global = 16
n_starts = 1
[uncertainty]
method = "montecarlo"
n = 16
dispersions = "none"
pce_max_degree = 1
""" + two_inputs("0.0", cx=False) + """"""


def test_run_takes_the_design_from_the_optimizer_when_none_is_given(tmp_path):
    # [optimize] and no [design]: the deterministic optimum is the design under study
    f = tmp_path / "chain.toml"
    f.write_text(CHAIN)
    c = load_campaign(f)
    said = []
    r = mj.run_main_job(c, tmp_path / "o", progress=False, say=said.append)
    d = r.campaign.design
    assert r.spec.design == d and c.design != d          # a new campaign, the file's intact
    p = EarthTestProblem(mars_target(-30.0))
    e = p.evaluate([[d.vehicle_mass_kg, d.altitude_m, d.flight_path_angle_deg]])
    # Section 3 constraints at the optimum: F_max,Earth = F_max,Mars, |dt_M1.5| <= 10 %
    assert abs(e["dFp_max_pct"][0]) < 1e-2 and abs(e["dt_mach15_pct"][0]) <= 10 + 1e-4
    # each stage says when it starts and ends, with its time; the job's line adds them up
    ends = [x for x in said if ": done in " in x]
    assert [x.split(":")[0] for x in ends] == [
        "engine", "deterministic optimization", "uncertainty run"]
    times = [float(x.split("done in ")[1].removesuffix(" s")) for x in ends]
    total = float(said[-1].split("job: ")[1].split(" s in all")[0])
    assert sum(times) <= total + 0.1 and said[-1].count(" s") >= len(ends) + 2
    # the estimates come first (the optimizer's before it starts, the run's when it starts)
    said = [x for x in said if ": done in " not in x          # (and the rates' probe, when
            and not (x.startswith("\n") and x.endswith(" ..."))  # this process is the
            and not x.startswith("  measured this machine's rates")]  # first to run one)
    assert said[0].startswith("estimate for the deterministic optimization: ")
    assert said[1] == "deterministic optimization (inflation_curve) ..."
    assert said[2].startswith("  optimum: ")
    assert said[3].startswith("estimate for the uncertainty run: 217 trajectories")
    assert said[4].startswith("\nDecision: NO-GO -- P(all within) = ")
    printed = said[4].splitlines()                     # the decision's lines, then a blank
    assert printed[printed.index("", 1) + 1].startswith("Campaign chain:")
    assert r.robust is None and r.report is None
    # the summary and the manifest record the design that was run
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    m = json.loads((tmp_path / "o" / "manifest.json").read_text())
    assert s["design"] == d.to_dict() == m["campaign"]["design"]
    assert m["campaign"]["given"] == ["campaign", "dispersions", "earth", "optimize",
                                      "trigger", "uncertainty"]


def test_uncertainty_errors_stop_the_job_before_the_optimizer(tmp_path, capsys,
                                                              monkeypatch):
    def no_optimizer(*a, **k):
        raise AssertionError("the optimizer ran before the campaign was checked")

    monkeypatch.setattr(mj, "deterministic_design", no_optimizer)
    f = tmp_path / "bad.toml"
    f.write_text(CHAIN + '[correlations]\npairs = [["altitude", "mach", 0.5]]\n')
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "[correlations]: 'mach' is not a dispersion" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_interrupt_during_the_run_keeps_the_chunks(tmp_path, capsys, monkeypatch):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(mj, "run_campaign", interrupted)
    f = tmp_path / "c.toml"
    f.write_text(CHAIN.replace("[optimize]", "[design]\n[optimize]"))
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-progress"]) == 130
    assert "finished chunks are kept in" in capsys.readouterr().err
    with pytest.raises(mj.RunInterrupted):
        mj.run_main_job(load_campaign(f), tmp_path / "o", progress=False)


AV4 = campaign("av4", """
method = "montecarlo"
n = 32
sigma_convention = "3-sigma"
pce_max_degree = 1
""", after="[backtest]\nn = 300\n")


def test_av4_builder_run_records_roles_deploy_state_and_its_backtest(tmp_path):
    f = tmp_path / "av4.toml"
    f.write_text(AV4)
    said = []
    r = mj.run_main_job(load_campaign(f), tmp_path / "o", progress=False, say=said.append)
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    roles = {d["name"]: d["role"] for d in s["dispersions"]}
    assert roles == {"mach": "targeting", "dynamic_pressure": "targeting",
                     "atm_density": "atmosphere", "atm_temperature": "atmosphere",
                     "load_constant": "constant", "alpha": "constant",
                     "peak_load_discrepancy": "discrepancy"}
    # the constants from the flights: the run's load model's constant and alpha
    assert s["trigger"] == "mach_q" and set(s["calibration"]) == {"cx", "alpha"}
    # montecarlo sampling: the gas-law density-temperature correlation is in the copula
    assert r.spec.correlation is not None and r.spec.space().correlated_pairs()[0][:2] == (
        "atm_density", "atm_temperature")
    import pandas as pd
    df = pd.read_parquet(tmp_path / "o" / "samples.parquet")
    assert {"deploy_altitude_m", "deploy_mach", "deploy_q_Pa", "deploy_velocity_m_s"} <= set(df)
    b = json.loads((tmp_path / "o" / "backtest.json").read_text())
    assert b["n"] == 300 and set(b["models"]) == {"inflation_curve", "apparent_mass"}
    assert any(line.lstrip().startswith("AV-4 backtest: trigger mach_q") for line in said)
