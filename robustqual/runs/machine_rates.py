"""What this machine does per second, measured once and kept: the rates that turn a stage's
planned work into an estimate of its time.

A stage's work is counted in three units that do not depend on the machine
(:class:`Work`): integration steps of the compiled engine, batched calls of it, and host
units -- the interpreter's and numpy's own work around the calls, in multiples of a fixed
reference workload (:func:`host_unit_seconds`).  What each unit costs here (:class:`Rates`)
is measured by a probe the first time a command has the engine ready, and kept in the
estimates' cache (:mod:`robustqual.runs.stage_times`) under a key of this machine:
processor, cores, the engine's thread count, Python and robustqual versions.  Until then
the development machine's rates (:data:`DEVELOPMENT`) stand in, and the estimate says so.

A damaged or missing cache is never an error: it means "not measured yet".
"""
from __future__ import annotations

import json
import math
import os
import platform
import time
from dataclasses import asdict, dataclass

import numpy as np

from .stage_times import cache_file

__all__ = ["Work", "Rates", "DEVELOPMENT", "machine_key", "host_unit_seconds", "rates",
           "store_rates", "measured_rates"]

_FILE = "machine_rates.json"


@dataclass(frozen=True)
class Work:
    """A stage's planned work, in units that do not depend on the machine.

    Attributes
    ----------
    steps : integration steps of the compiled engine, summed over trajectories [-]
    calls : batched calls of the engine [-]
    host : host units: work around the calls, in reference workloads [-]
    """

    steps: float = 0.0
    calls: float = 0.0
    host: float = 0.0

    def __add__(self, other: Work) -> Work:
        return Work(self.steps + other.steps, self.calls + other.calls,
                    self.host + other.host)


@dataclass(frozen=True)
class Rates:
    """What one unit of :class:`Work` costs on a machine.

    Attributes
    ----------
    step_s : time per integration step of a large batch, at the engine's thread count [s]
    call_s : fixed time per batched call (packing, one kernel start, unpacking) [s]
    host_s : time of one reference host workload (:func:`host_unit_seconds`) [s]
    measured : measured on this machine (False: :data:`DEVELOPMENT` standing in)
    """

    step_s: float
    call_s: float
    host_s: float
    measured: bool = True

    def seconds(self, work: Work) -> float:
        """The time of ``work`` at these rates [s]."""
        return work.steps * self.step_s + work.calls * self.call_s + work.host * self.host_s


#: The development machine's rates (2 cores, 2 engine threads), measured by
#: :func:`robustqual.flighttest.run_costs.measure_rates`; they stand in until this machine's
#: own are measured.
DEVELOPMENT = Rates(step_s=4.6e-7, call_s=7.4e-4, host_s=1.18e-2, measured=False)


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_key(threads: int) -> str:
    """The cache key of this machine running the engine on ``threads`` threads."""
    from .. import __version__

    return (f"{_cpu_model()} | {os.cpu_count()} cores | {threads} threads | "
            f"python {platform.python_version()} | robustqual {__version__}")


def host_unit_seconds(repeats: int = 7) -> float:
    """The time of one host unit on this machine [s]: the shortest of ``repeats`` runs of a
    fixed workload of small numpy operations, Python loops, dictionaries and formatting,
    the kind of work the stages do between the engine's calls.

    The shortest, not the median: a shared machine has slow spells of a few seconds (the
    same Python loop runs up to twice as long in them), and the stages' host coefficients
    were measured in units of the shortest time, over runs that met such spells."""
    def workload():
        rng = np.random.default_rng(0)
        acc, table = 0.0, {}
        for i in range(100):
            a = rng.random(512)
            b = np.sort(a) * 2.0 + np.cumsum(a)
            acc += float(b.mean()) + float(np.percentile(b, 90.0))
            table[f"k{i % 40}"] = acc
            acc += len(",".join(f"{x:.4f}" for x in a[:16]))
        return acc

    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        workload()
        times.append(time.perf_counter() - t)
    return float(min(times))


def _load() -> dict:
    try:
        data = json.loads((cache_file().parent / _FILE).read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _valid(d) -> Rates | None:
    try:
        r = Rates(float(d["step_s"]), float(d["call_s"]), float(d["host_s"]))
    except (TypeError, KeyError, ValueError):
        return None
    ok = all(math.isfinite(v) and v > 0 for v in (r.step_s, r.call_s, r.host_s))
    return r if ok else None


def measured_rates(key: str) -> Rates | None:
    """This machine's measured rates under ``key``, or None when not measured yet."""
    return _valid(_load().get(key))


def rates(key: str) -> Rates:
    """The rates of the estimates: measured under ``key``, else :data:`DEVELOPMENT`."""
    return measured_rates(key) or DEVELOPMENT


def store_rates(key: str, r: Rates) -> None:
    """Keep ``r`` under ``key`` (quietly nothing when the cache cannot be written)."""
    if _valid(asdict(r)) is None:
        return
    data = _load()
    data[key] = {k: v for k, v in asdict(r).items() if k != "measured"}
    f = cache_file().parent / _FILE
    try:
        f.parent.mkdir(parents=True, exist_ok=True)
        tmp = f.with_name(f".{f.name}.tmp-{os.getpid()}")
        tmp.write_text(json.dumps(data, indent=1))
        os.replace(tmp, f)
    except OSError:
        pass
