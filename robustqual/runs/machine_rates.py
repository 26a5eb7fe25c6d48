"""What this machine does per second, measured once and kept: the rates that turn a stage's
planned work into an estimate of its time.

A stage's work is counted in four units that do not depend on the machine
(:class:`Work`): integration steps of the compiled engine, batched calls of it, host
units -- the interpreter's and numpy's own work around the calls, in multiples of a fixed
reference workload (:func:`host_unit_seconds`) -- and compile units, multiples of a small
reference function's compile by numba (:func:`robustqual.sim.warmup.compile_probe_seconds`;
only a first run compiles the engine).  What each unit costs here (:class:`Rates`) is
measured by a probe the first time a command has the engine ready (the compile unit just
before a first compile), and kept in the estimates' cache
(:mod:`robustqual.runs.stage_times`) under a key of this machine: processor, cores, the
engine's thread count, Python and robustqual versions.  Until then the development
machine's rates (:data:`DEVELOPMENT`) stand in, and the estimate says so.

A damaged or missing cache is never an error: it means "not measured yet".
"""
from __future__ import annotations

import io
import math
import os
import platform
import time
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
import scipy.linalg
from threadpoolctl import threadpool_limits

from .stage_times import cache_file, read_cache, write_cache

__all__ = ["Work", "Rates", "DEVELOPMENT", "machine_key", "host_unit_seconds", "rates",
           "store_rates", "measured_rates", "store_compile_rate"]

_FILE = "machine_rates.json"


@dataclass(frozen=True)
class Work:
    """A stage's planned work, in units that do not depend on the machine.

    Attributes
    ----------
    steps : integration steps of the compiled engine, summed over trajectories [-]
    calls : batched calls of the engine [-]
    host : host units: work around the calls, in reference workloads [-]
    compiles : compile units: numba compiling the engine, in reference compiles [-]
    """

    steps: float = 0.0
    calls: float = 0.0
    host: float = 0.0
    compiles: float = 0.0

    def __add__(self, other: Work) -> Work:
        return Work(self.steps + other.steps, self.calls + other.calls,
                    self.host + other.host, self.compiles + other.compiles)


@dataclass(frozen=True)
class Rates:
    """What one unit of :class:`Work` costs on a machine.

    Attributes
    ----------
    step_s : time per integration step of a large batch, at the engine's thread count [s]
    call_s : fixed time per batched call (packing, one kernel start, unpacking) [s]
    host_s : time of one reference host workload (:func:`host_unit_seconds`) [s]
    compile_s : time of one reference compile
        (:func:`robustqual.sim.warmup.compile_probe_seconds`) [s]
    measured : step, call and host rates measured on this machine (False:
        :data:`DEVELOPMENT`'s standing in)
    compile_measured : the compile rate measured on this machine (False: the default
        ``compile_s``, :data:`DEVELOPMENT`'s)
    """

    step_s: float
    call_s: float
    host_s: float
    compile_s: float = 0.061
    measured: bool = True
    compile_measured: bool = False

    def seconds(self, work: Work) -> float:
        """The time of ``work`` at these rates [s]."""
        return (work.steps * self.step_s + work.calls * self.call_s + work.host * self.host_s
                + work.compiles * self.compile_s)


#: The development machine's rates (2 cores, 2 engine threads), medians of
#: :func:`robustqual.flighttest.run_costs.measure_rates` (steps 1.53e-7 to 1.92e-7 s) and of
#: :func:`robustqual.sim.warmup.compile_probe_seconds` there; they stand in until this
#: machine's own are measured.
DEVELOPMENT = Rates(step_s=1.6e-7, call_s=3.0e-4, host_s=1.6e-2, compile_s=0.061,
                    measured=False, compile_measured=False)


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


#: The probes' version, part of the cache key: rates measured by an earlier definition of
#: a unit (the host unit was the interpreter part alone in version 1) are never reused.
PROBE_VERSION = 2


def machine_key(threads: int) -> str:
    """The cache key of this machine running the engine on ``threads`` threads."""
    from .. import __version__

    return (f"{_cpu_model()} | {os.cpu_count()} cores | {threads} threads | "
            f"python {platform.python_version()} | robustqual {__version__} | "
            f"probes v{PROBE_VERSION}")


def _interpreter_part(rng) -> float:
    """Python loops, small numpy operations, dictionaries and formatting."""
    acc, table = 0.0, {}
    for i in range(100):
        a = rng.random(512)
        b = np.sort(a) * 2.0 + np.cumsum(a)
        acc += float(b.mean()) + float(np.percentile(b, 90.0))
        table[f"k{i % 40}"] = acc
        acc += len(",".join(f"{x:.4f}" for x in a[:16]))
    return acc


def _lapack_part(rng) -> float:
    """A least-squares fit's QR factorization on one BLAS thread, as the polynomial-chaos
    fits run (:func:`robustqual.uq.pce`; on two threads this size takes 4 or 13 ms on the
    development machine, by where the threads land)."""
    with threadpool_limits(1, user_api="blas"):
        r = scipy.linalg.qr(rng.random((1200, 120)), mode="economic")[1]
    return float(r[0, 0])


def _array_part(rng) -> float:
    """Large-array work: resampling, a polynomial basis, sorting, quantiles."""
    x = rng.random(150_000)
    p = 1.5 * x * x - 0.5
    return float(np.sort(x[rng.integers(0, x.size, x.size)])[-1] + np.quantile(p, 0.9)
                 + np.cumsum(p)[-1])


def _table_part(rng) -> float:
    """A table: a data frame built, grouped and written as parquet (in memory)."""
    df = pd.DataFrame({"a": rng.random(8000), "k": rng.integers(0, 20, 8000),
                       "s": ["x"] * 8000})
    g = df.groupby("k")["a"].agg(["mean", "std", "count"])
    buf = io.BytesIO()
    df.to_parquet(buf)
    return float(g["mean"].sum()) + len(buf.getvalue())


#: The host unit's parts: the kinds of work the stages do between the engine's calls.
_PARTS = (_interpreter_part, _lapack_part, _array_part, _table_part)


def host_unit_seconds(repeats: int = 7) -> float:
    """The time of one host unit on this machine [s]: the sum over its parts (interpreter
    and small numpy work, a QR factorization, large-array work, a table written as
    parquet; about equal times on the development machine) of the shortest of
    ``repeats`` runs of each.

    Parts of different kinds, because machines differ in their balance: on a second
    machine the interpreter part alone ran 3.7 times as fast as on the first while the
    stages' host work ran 1.6 to 3.3 times as fast.  The shortest, not the median: a
    shared machine has slow spells of a few seconds, and the stages' host coefficients
    were measured in units of the shortest time."""
    total = 0.0
    for part in _PARTS:
        times = []
        for _ in range(repeats):
            rng = np.random.default_rng(0)
            t = time.perf_counter()
            part(rng)
            times.append(time.perf_counter() - t)
        total += min(times)
    return float(total)


def _load() -> dict:
    return read_cache(cache_file().parent / _FILE)


def _positive(*values) -> bool:
    return all(math.isfinite(v) and v > 0 for v in values)


def _compile_s(d) -> float | None:
    try:
        v = float(d["compile_s"])
    except (TypeError, KeyError, ValueError):
        return None
    return v if _positive(v) else None


def _valid(d) -> Rates | None:
    try:
        r = Rates(float(d["step_s"]), float(d["call_s"]), float(d["host_s"]))
    except (TypeError, KeyError, ValueError):
        return None
    if not _positive(r.step_s, r.call_s, r.host_s):
        return None
    c = _compile_s(d)
    return replace(r, compile_s=c if c is not None else DEVELOPMENT.compile_s,
                   compile_measured=c is not None)


def measured_rates(key: str) -> Rates | None:
    """This machine's measured rates under ``key``, or None when not measured yet."""
    return _valid(_load().get(key))


def rates(key: str) -> Rates:
    """The rates of the estimates: measured under ``key``, else :data:`DEVELOPMENT` (with
    this machine's compile rate when that one is measured)."""
    r = measured_rates(key)
    if r is not None:
        return r
    c = _compile_s(_load().get(key))
    return DEVELOPMENT if c is None else replace(DEVELOPMENT, compile_s=c,
                                                 compile_measured=True)


def _store(key: str, entry: dict) -> None:
    data = _load()
    old = data.get(key) if isinstance(data.get(key), dict) else {}
    data[key] = {**old, **entry}
    write_cache(cache_file().parent / _FILE, data)


def store_rates(key: str, r: Rates) -> None:
    """Keep the step, call and host rates of ``r`` under ``key``, and its compile rate when
    measured (quietly nothing when the cache cannot be written)."""
    if not _positive(r.step_s, r.call_s, r.host_s):
        return
    entry = {"step_s": r.step_s, "call_s": r.call_s, "host_s": r.host_s}
    if r.compile_measured and _positive(r.compile_s):
        entry["compile_s"] = r.compile_s
    _store(key, entry)


def store_compile_rate(key: str, seconds: float) -> None:
    """Keep this machine's reference compile time under ``key`` [s]."""
    if _positive(seconds):
        _store(key, {"compile_s": float(seconds)})
