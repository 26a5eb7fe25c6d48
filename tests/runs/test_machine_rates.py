"""This machine's rates: a stage's work in steps, calls and host units costs
``steps * step_s + calls * call_s + host * host_s``; the rates are kept per machine key, and
a missing or damaged cache means the development machine's, said as such."""
import json

import pytest

from robustqual.runs import machine_rates as mr
from robustqual.runs.budget import Estimate, UnitCost


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ROBUSTQUAL_CACHE_DIR", str(tmp_path))
    return tmp_path / "machine_rates.json"


def test_work_costs_its_units_at_the_rates():
    r = mr.Rates(step_s=2e-7, call_s=1e-3, host_s=0.01)
    w = mr.Work(steps=5e6, calls=40, host=100) + mr.Work(steps=5e6)
    assert (w.steps, w.calls, w.host) == (1e7, 40, 100)
    assert r.seconds(w) == pytest.approx(2.0 + 0.04 + 1.0)


def test_rates_are_kept_per_machine_key(cache):
    key1, key2 = mr.machine_key(1), mr.machine_key(2)
    assert key1 != key2 and "1 threads" in key1
    assert mr.rates(key2) is mr.DEVELOPMENT and not mr.DEVELOPMENT.measured
    mr.store_rates(key2, mr.Rates(3e-7, 2e-3, 0.02))
    got = mr.rates(key2)
    assert got.measured and (got.step_s, got.call_s, got.host_s) == (3e-7, 2e-3, 0.02)
    assert mr.rates(key1) is mr.DEVELOPMENT                # another thread count: not yet


@pytest.mark.parametrize("text", ["", "{", "[1]", '{"k": {"step_s": "x"}}',
                                  '{"k": {"step_s": -1, "call_s": 1, "host_s": 1}}',
                                  '{"k": {"step_s": 1e400, "call_s": 1, "host_s": 1}}'])
def test_a_damaged_cache_means_not_measured(cache, text):
    cache.write_text(text)
    assert mr.measured_rates("k") is None and mr.rates("k") is mr.DEVELOPMENT
    mr.store_rates("k", mr.Rates(1e-7, 1e-3, 1e-2))           # and it heals
    assert mr.measured_rates("k") is not None


def test_nonsense_rates_are_not_stored(cache):
    mr.store_rates("k", mr.Rates(float("nan"), 1e-3, 1e-2))
    mr.store_rates("k", mr.Rates(0.0, 1e-3, 1e-2))
    assert not cache.exists() or "k" not in json.loads(cache.read_text())


def test_the_host_unit_is_a_positive_time():
    t = mr.host_unit_seconds(repeats=2)
    assert 0 < t < 5.0


def test_an_estimate_with_work_says_on_which_rates(cache):
    work = mr.Work(steps=1e7, calls=100, host=50)
    dev = Estimate("uncertainty run", "[uncertainty] n = 1", 10, 10, UnitCost(1e-4, 10),
                   work=work, rates=mr.DEVELOPMENT)
    assert dev.planned_seconds == pytest.approx(mr.DEVELOPMENT.seconds(work))
    assert dev.bound_seconds == pytest.approx(1e-3)         # the refusal's bound stays
    assert "development machine's rates" in " ".join(dev.line().split())
    here = Estimate("uncertainty run", "[uncertainty] n = 1", 10, 10, UnitCost(1e-4, 10),
                    work=work, rates=mr.Rates(1e-7, 1e-3, 1e-2))
    assert here.seconds == pytest.approx(1.0 + 0.1 + 0.5)
    assert "this machine's measured rates" in " ".join(here.line().split())


def test_the_compile_rate_is_kept_beside_the_others(cache):
    assert not mr.DEVELOPMENT.compile_measured
    mr.store_compile_rate("k", 0.07)            # measured before a first compile
    r = mr.rates("k")
    assert r.compile_measured and r.compile_s == 0.07 and not r.measured
    assert (r.step_s, r.call_s, r.host_s) == (mr.DEVELOPMENT.step_s, mr.DEVELOPMENT.call_s,
                                              mr.DEVELOPMENT.host_s)
    mr.store_rates("k", mr.Rates(3e-7, 2e-3, 0.02))        # the others, later: it stays
    r = mr.measured_rates("k")
    assert r.measured and r.compile_measured and r.compile_s == 0.07
    assert r.seconds(mr.Work(compiles=100.0, host=10.0)) == pytest.approx(7.0 + 0.2)
    mr.store_compile_rate("j", float("nan"))
    assert not mr.rates("j").compile_measured


def test_the_compile_probe_times_a_fresh_compile():
    from robustqual.sim.warmup import compile_probe_seconds

    t = compile_probe_seconds(repeats=1)
    assert 1e-3 < t < 10.0                     # a compile, not a cached call (~1e-6 s)


def test_the_host_units_qr_runs_on_one_blas_thread_as_the_fits_do(monkeypatch):
    # the polynomial-chaos fits factorize on one BLAS thread (robustqual.uq.pce); the
    # probe's QR does too, else it times OpenBLAS's thread placement, not the machine
    import numpy as np
    from threadpoolctl import threadpool_info

    seen = []
    qr = mr.scipy.linalg.qr

    def spying(*a, **k):
        seen.append([p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"])
        return qr(*a, **k)
    monkeypatch.setattr(mr.scipy.linalg, "qr", spying)
    mr._lapack_part(np.random.default_rng(0))
    assert seen and all(n == 1 for n in seen[0])
    assert len(mr._PARTS) == 4 and mr.host_unit_seconds(repeats=1) > 0


def test_rates_of_an_earlier_probe_definition_are_not_reused(cache, monkeypatch):
    key = mr.machine_key(2)
    assert key.endswith(f"probes v{mr.PROBE_VERSION}")
    mr.store_rates(key, mr.Rates(3e-7, 2e-3, 0.003))
    monkeypatch.setattr(mr, "PROBE_VERSION", mr.PROBE_VERSION + 1)
    assert mr.machine_key(2) != key and mr.measured_rates(mr.machine_key(2)) is None
