"""Making the compiled engine ready before a command starts, and saying so when it is cold.

The first call of the batch kernel compiles it; numba keeps the machine code in its
on-disk cache (``cache=True``), so later processes only load it.  :func:`is_compiled`
reads that cache's index (cheap); :func:`warm_up` compiles or loads the kernel on a tiny
batch, telling ``progress`` first when it has to compile::

    from robustqual.sim import warmup
    warmup.warm_up(lambda msg: bar.set_description(msg))   # says it only when cold

:func:`compile_probe_seconds` times numba compiling a small reference function on this
machine: the unit the engine's compile time is estimated in (it takes about 245 of them).
"""
from __future__ import annotations

import threading
import time

import numba
import numpy as np

from ..models.aero import constant_drag
from ..models.atmosphere import mars_glenn
from . import slots as L
from .dynamics import Environment, batch_inputs
from .engine import StopCondition
from .kernel import launch, run_batch

__all__ = ["is_compiled", "warm_up", "compile_probe_seconds", "COLD_COMPILE_S",
           "HEARTBEAT_S"]

#: Typical cold compile time of the engine on the 2-core development machine (``robustqual
#: bench`` measures it, cold and warm; 15-18 s on a fresh clone there, 38 s on an earlier
#: one), said when the caller has no estimate of its own. [s]
COLD_COMPILE_S = 20
#: Seconds between the lines that say a cold compile is still going (under the main job's
#: 4 s stage heartbeat, so that this one speaks first and the job's stays silent). [s]
HEARTBEAT_S = 3.5


def _sample_args(n=2):
    """A tiny valid batch in the engine's array types, to compile or time the kernel."""
    env = Environment(mars_glenn(), constant_drag(0.5), constant_drag(1.5))
    inp = batch_inputs(m_v=1000.0, d0=10.0, area_v=1.0, h0=8000.0, v0=700.0, fpa0=-0.2,
                       model=np.arange(n) % 2)
    P, reason = L.pack_inputs(inp, env)
    opt, ref = L.pack_options(StopCondition(), 1.5, 600.0, 1e-7, np.inf, None)
    return (P, reason == "", L.pack_environment(env, ref), opt, np.empty((n, L.N_RESULTS)),
            np.empty(n, np.int8), np.empty((n, 3), np.int64), np.full((1, 1), np.nan),
            np.empty((0, len(L.HISTORY_COLUMNS))), np.zeros(n + 1, np.int64))


def is_compiled() -> bool:
    """True when the engine is ready without compiling: compiled in this process already,
    or found (fresh) in numba's on-disk cache.  Cheap: it reads the cache index only."""
    if run_batch.signatures:
        return True
    try:
        sig = tuple(numba.typeof(a) for a in _sample_args())
        cache = run_batch._cache
        key = cache._index_key(sig, run_batch.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # noqa: BLE001 - an unreadable cache means "not ready"
        return False


def _reference():
    """A fresh copy of the reference function (loops, branches, math, a 2-D array), so
    that every call of :func:`compile_probe_seconds` compiles it anew."""
    def reference(x, y, out):
        acc = 0.0
        for i in range(x.shape[0]):
            a = x[i] * y[i]
            if a > 0.5:
                acc += np.sqrt(a) + np.exp(-a)
            else:
                acc -= np.log1p(a) * np.sin(a)
            for j in range(out.shape[1]):
                out[i, j] = acc * (j + 1) + np.cos(x[i] - y[i] * j)
        return acc
    return reference


def compile_probe_seconds(repeats: int = 2) -> float:
    """The time numba takes here to compile the reference function [s]: the shortest of
    ``repeats`` compiles after a first one (which also pays numba's start-up in this
    process).  About 0.06 s each, 0.25 s for the first; the engine's compile scales with it
    (measured 239-253 times it, idle and on a shared core)."""
    x, out = np.linspace(0.1, 0.9, 8), np.empty((8, 3))
    times = []
    for _ in range(repeats + 1):
        t = time.perf_counter()
        numba.njit(cache=False)(_reference())(x, x[::-1].copy(), out)
        times.append(time.perf_counter() - t)
    return float(min(times[1:]))


def _heartbeat(progress, t0: float, done: threading.Event):
    """Say every :data:`HEARTBEAT_S` that the compile goes on, until ``done``."""
    while not done.wait(HEARTBEAT_S):
        progress(f"  still compiling the engine: {time.perf_counter() - t0:.0f} s")


def warm_up(progress=None, expected_s: float | None = None) -> float:
    """Make the engine ready; returns the seconds it took.

    Parameters
    ----------
    progress : callable, optional
        ``progress(message)`` is called before a cold compile, with the expected time
        ("compiling the engine (first run only, ~20 s)"), then every
        :data:`HEARTBEAT_S` seconds while it lasts, and once when it is done.
    expected_s : float, optional
        The compile's expected time on this machine [s] (default :data:`COLD_COMPILE_S`).
    """
    t0 = time.perf_counter()
    if is_compiled() or progress is None:
        launch(*_sample_args())
        return time.perf_counter() - t0
    expected = COLD_COMPILE_S if expected_s is None else expected_s
    progress(f"compiling the engine (first run only, ~{max(1, round(expected))} s)")
    done = threading.Event()
    beat = threading.Thread(target=_heartbeat, args=(progress, t0, done), daemon=True)
    beat.start()
    try:
        launch(*_sample_args())
    finally:
        done.set()
        beat.join()
    t = time.perf_counter() - t0
    progress(f"  engine compiled in {t:.0f} s (kept in numba's cache for later runs)")
    return t
