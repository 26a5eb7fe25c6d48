"""What the flight test's jobs cost: the memory per trajectory and per kept sample row, and
the probe that measures this machine's rates (:mod:`robustqual.runs.machine_rates`).

* :data:`TRAJECTORY` -- peak memory of one trajectory of a batch
  (:data:`robustqual.sim.engine.BYTES_PER_TRAJECTORY`) and its serial time, used only for
  the bound a job is refused by (:data:`~robustqual.sim.engine.SECONDS_PER_TRAJECTORY`);
* :func:`row_bytes` -- memory per kept sample row of ``d`` inputs (the unit-cube and
  physical inputs, responses, statuses; three copies while the samples table is built);
* :func:`measure_rates` -- the engine's time per integration step and per call on this
  machine, and the host unit's time, from dispersed Earth tests like the stages fly;
* :func:`current_rates` -- the rates the estimates use: this machine's, measured once
  (after the engine is ready) and cached, else the development machine's;
* :func:`ensure_compile_rate` -- this machine's compile rate, measured before a first
  compile (the engine's compile is estimated in its units).
"""
from __future__ import annotations

import time

import numba
import numpy as np

from ..runs.budget import UnitCost
from ..runs.machine_rates import (Rates, host_unit_seconds, machine_key, measured_rates,
                                  rates, store_compile_rate, store_rates)
from ..sim.engine import BYTES_PER_TRAJECTORY, SECONDS_PER_TRAJECTORY, simulate
from ..sim.warmup import compile_probe_seconds
from ..runs.wrapping import fill

__all__ = ["TRAJECTORY", "row_bytes", "measure_rates", "current_rates", "ensure_rates",
           "ensure_compile_rate"]

#: One trajectory of a batch.
TRAJECTORY = UnitCost(seconds=SECONDS_PER_TRAJECTORY, bytes=BYTES_PER_TRAJECTORY,
                      noun="trajectories")


def row_bytes(d: int) -> int:
    """Memory of one kept sample row with ``d`` uncertain inputs [B]."""
    return 3 * (8 * (2 * d + 14) + 200) + 16 * d


def _probe_batch(n: int):
    """``n`` dispersed Earth tests from line stretch, flown to Mach 1.5 (seeded)."""
    from ..studies.scenarios import earth_environment, earth_test_inputs

    rng = np.random.default_rng(2026)
    inp = earth_test_inputs(m_v=rng.uniform(2400.0, 3400.0, n), h0=rng.uniform(37e3, 42e3, n),
                            fpa0_deg=rng.uniform(-60.0, 0.0, n),
                            mach0=rng.normal(3.0, 0.05, n), model=np.arange(n) % 2)
    return inp, earth_environment()


def _timed(inp, env, repeats: int) -> tuple[float, float]:
    """Shortest time of ``repeats`` calls [s] (see
    :func:`~robustqual.runs.machine_rates.host_unit_seconds`) and the steps of one call [-]."""
    times, steps = [], 0.0
    for _ in range(repeats):
        t = time.perf_counter()
        r = simulate(inp, env)
        times.append(time.perf_counter() - t)
        steps = float(np.sum(r.accepted_steps) + np.sum(r.rejected_steps))
    return float(min(times)), steps


def measure_rates(n: int = 4096) -> Rates:
    """This machine's rates: a batch of ``n`` Earth tests gives the time per step, single
    trajectories the time per call, :func:`host_unit_seconds` the host unit (about 0.5 s
    in all on the development machine; the engine must be compiled)."""
    big, env = _probe_batch(n)
    one, _ = _probe_batch(1)
    host = host_unit_seconds()
    t_one, s_one = _timed(one, env, 21)
    t_big, s_big = _timed(big, env, 5)
    step = max((t_big - t_one) / max(s_big - s_one, 1.0), 1e-12)
    call = max(t_one - s_one * step, 1e-7)
    return Rates(step_s=step, call_s=call, host_s=min(host, host_unit_seconds()))


def _key() -> str:
    return machine_key(numba.get_num_threads())


def current_rates() -> Rates:
    """The rates of the estimates: this machine's when measured, else the development
    machine's (:data:`~robustqual.runs.machine_rates.DEVELOPMENT`, ``measured`` False)."""
    return rates(_key())


def ensure_rates(say=None) -> Rates:
    """This machine's rates, measured now if they are not cached yet (the engine must be
    ready); ``say(text)`` is told when a measurement is made."""
    r = measured_rates(_key())
    if r is not None:
        return r
    t = time.perf_counter()
    r = measure_rates()
    store_rates(_key(), r)
    r = measured_rates(_key()) or r          # with the compile rate, when measured
    if say is not None:
        say(fill(
            f"measured this machine's rates for the estimates in {time.perf_counter() - t:.1f} "
            f"s: {r.step_s * 1e9:.0f} ns per step, {r.call_s * 1e3:.2f} ms per call, "
            f"{r.host_s * 1e3:.1f} ms per host unit", 100, initial_indent="  ",
            subsequent_indent="    "))
    return r


def ensure_compile_rate() -> Rates:
    """The estimates' rates with this machine's compile rate, measured now (about 0.4 s,
    most of it numba's start-up, which a compile pays anyway) when it is not cached yet."""
    r = current_rates()
    if not r.compile_measured:
        store_compile_rate(_key(), compile_probe_seconds())
        r = current_rates()
    return r
