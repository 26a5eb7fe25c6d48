"""Each stage's planned work, counted from its settings: the closed forms of
robustqual/flighttest/stage_work.py on the counts of robustqual/data/stage_costs.toml, and
every stage of the main job estimated before it runs."""
import pytest

from robustqual.flighttest import run_costs
from robustqual.flighttest import stage_work as sw
from robustqual.jobs.main_job import STAGES, preflight
from robustqual.runs.machine_rates import DEVELOPMENT, Rates


def test_every_stage_has_its_counts_and_host_coefficients():
    c = sw.stage_costs()
    assert set(c["steps_per_trajectory"]) == {"earth", "backtest", "calibration", "optimizer"}
    assert set(c["host"]) >= set(STAGES) - {"risk map"}
    assert all(v > 0 for v in c["steps_per_trajectory"].values())
    for v in c["typical"].values():
        assert all(x > 0 for x in v.values()) if isinstance(v, dict) else v > 0


def test_the_optimizer_flies_its_global_points_then_typical_starts():
    c = sw.stage_costs()
    t, spt = c["typical"], c["steps_per_trajectory"]["optimizer"]
    w = sw.optimizer_work(n_global=200, n_starts=4)            # 200 -> 256 Sobol' points
    assert w.steps == pytest.approx(spt * (256 + 5 * t["optimizer_points"]["literature"]))
    assert w.calls == 1 + 5 * t["optimizer_calls"]["literature"]
    hard = sw.optimizer_work(200, 4, model_set="paper_fit")
    other = sw.optimizer_work(200, 4, model_set="a set never measured")
    assert hard.calls == 1 + 5 * t["optimizer_calls"]["paper_fit"] > w.calls
    assert other.calls == 1 + 5 * max(t["optimizer_calls"].values())
    two = sw.optimizer_work(200, 4, runs=2)
    assert (two.steps, two.calls, two.host) == pytest.approx((2 * w.steps, 2 * w.calls,
                                                              2 * w.host))


def test_the_robust_search_counts_rows_per_point_and_the_checks():
    c = sw.stage_costs()
    pts = c["typical"]["robust_points"]
    w = sw.robust_work(rows_per_point=2000, n_global=32, n_starts=2, check_trajectories=16000,
                       hard=False)
    traj = 2000 * (32 + 3 * pts) + 16000
    assert w.steps == pytest.approx(c["steps_per_trajectory"]["earth"] * traj)
    hard = sw.robust_work(2000, 32, 2, 16000, hard=True)      # worst-model: twice the points
    assert hard.steps == pytest.approx(c["steps_per_trajectory"]["earth"]
                                       * (2000 * (32 + 6 * pts) + 16000))
    h = c["host"]["robust optimization"]                      # and each model's own search
    assert w.host == pytest.approx(h["base"] + h["trajectories"] * traj / 1e5)
    assert hard.host == pytest.approx(h["base"] + h["hard"] + h["trajectories"]
                                      * (2000 * (32 + 6 * pts) + 16000) / 1e5)


def test_the_uncertainty_runs_fits_stop_growing_at_4000_rows():
    a = sw.uncertainty_work(10_000, 10, sobol_rows=4000, models=1)
    b = sw.uncertainty_work(10_000, 10, sobol_rows=40_000, models=1)
    none = sw.uncertainty_work(10_000, 10, sobol_rows=0, models=1)
    assert a.host == b.host > none.host
    assert a.host - none.host == pytest.approx(sw.stage_costs()["host"]["uncertainty run"]["pce"])


def test_the_backtest_flies_its_samples_and_the_shares_runs():
    c = sw.stage_costs()
    w = sw.backtest_work(20_000, targeting_model=False)
    per_model = 20_000 + c["typical"]["backtest_roles"] * 2500
    assert w.steps == pytest.approx(c["steps_per_trajectory"]["backtest"] * (2 * per_model + 2))
    refit = sw.backtest_work(20_000, targeting_model=True)    # the targeting refit: host only
    assert refit.steps == w.steps and refit.host == pytest.approx(
        w.host + c["host"]["AV-4 backtest"]["targeting"])
    small = sw.backtest_work(800, False)                      # the shares' runs: >= 256 each
    assert small.steps == pytest.approx(c["steps_per_trajectory"]["backtest"]
                                        * (2 * (800 + c["typical"]["backtest_roles"] * 256) + 2))


def test_a_cold_engine_costs_its_compile_and_the_probe_once():
    warm, cold = sw.engine_work(True, True), sw.engine_work(False, False)
    h = sw.stage_costs()["host"]["engine"]
    assert cold.host - warm.host == pytest.approx(h["probe"])
    assert warm.compiles == 0 and cold.compiles == sw.stage_costs()["compile"]["engine"]
    r = Rates(5e-7, 1e-3, 0.01, compile_s=0.06, compile_measured=True)
    assert r.seconds(cold) - r.seconds(warm) == pytest.approx(
        0.06 * sw.stage_costs()["compile"]["engine"] + 0.01 * h["probe"])


def test_a_first_compile_is_estimated_at_this_machines_compile_speed(tmp_path, monkeypatch):
    from robustqual.jobs import main_job as mj
    from robustqual.sim import warmup

    monkeypatch.setenv("ROBUSTQUAL_CACHE_DIR", str(tmp_path))
    probes = []
    monkeypatch.setattr(run_costs, "compile_probe_seconds", lambda: probes.append(1) or 0.05)
    monkeypatch.setattr(warmup, "is_compiled", lambda: False)
    e = mj.engine_estimate()
    units = sw.stage_costs()["compile"]["engine"]
    assert e.rates.compile_measured and not e.rates.measured and e.rates.compile_s == 0.05
    assert e.planned_seconds == pytest.approx(0.05 * units + DEVELOPMENT.seconds(
        sw.engine_work(True, False)))
    assert "at this machine's measured compile speed" in " ".join(e.line().split())
    mj.engine_estimate()
    assert probes == [1]                                    # measured once, then cached


def test_every_stage_of_the_default_campaign_is_estimated_before_it_runs():
    import robustqual as rq

    ests = preflight(rq.load_campaign("campaigns/default.toml"), report=True)
    names = [e.what for e in ests]
    assert names == ["engine", "deterministic optimization", "constants' calibration",
                     "uncertainty run", "AV-4 backtest", "robust optimization", "report"]
    robust = ests[names.index("robust optimization")]
    assert "the flights' weights are known only after the calibration" in robust.why
    assert all(e.work is not None and e.rates is not None and e.scope == "default"
               for e in ests)
    assert all(0 < e.planned_seconds < 600 for e in ests)


def test_the_rates_are_measured_once_then_read_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ROBUSTQUAL_CACHE_DIR", str(tmp_path))
    calls, said = [], []
    fake = Rates(5e-7, 1e-3, 0.012)
    monkeypatch.setattr(run_costs, "measure_rates", lambda: calls.append(1) or fake)
    assert run_costs.current_rates() is DEVELOPMENT
    assert run_costs.ensure_rates(said.append) == Rates(5e-7, 1e-3, 0.012)
    assert run_costs.ensure_rates(said.append).measured and len(calls) == 1
    assert run_costs.current_rates().measured and len(said) == 1
    assert "500 ns per step" in said[0]
    assert all(len(x) <= 100 for x in said[0].splitlines())   # wrapped at 100 columns


def test_the_probe_measures_positive_rates():
    r = run_costs.measure_rates(n=256)
    assert r.measured and 1e-9 < r.step_s < 1e-4 and 0 < r.call_s < 0.1 and 0 < r.host_s < 5
