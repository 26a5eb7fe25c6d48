"""Estimates that learn from this machine: each stage's measured time against its planned
one, kept in a small cache, corrects the next estimate of that stage.

A stage's planned time is its work at this machine's measured rates
(:mod:`robustqual.runs.machine_rates`); what the plan cannot know -- how many iterates an
optimizer takes, how the machine's load varies -- the measured times can.  After each stage
the job records ``measured / planned`` under the stage and its size (the keys that set it,
``[robust] n_samples = 1000, ...``); the next estimate of that stage is the planned time times
the median of the last :data:`KEEP` ratios of the same stage and size, or, for a size not run
before, of every size of that stage.  The cache lives in
``$ROBUSTQUAL_CACHE_DIR`` (default ``~/.cache/robustqual``); it is only ever a correction, so
a missing or damaged file means no correction, never an error.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

__all__ = ["CACHE_ENV", "KEEP", "cache_file", "read_cache", "write_cache",
           "stage_factor", "record_stage"]

#: Environment variable of the cache's folder.
CACHE_ENV = "ROBUSTQUAL_CACHE_DIR"
#: Ratios kept per stage (the median of these is the correction).
KEEP = 7
#: The ratios are against the work-based plan (:mod:`~robustqual.runs.machine_rates`); an
#: older ``stage_times.json`` held ratios against a plan of constant per-trajectory cost and
#: is not read.
_FILE = "stage_ratios.json"


def cache_file() -> Path:
    """The cache file: ``$ROBUSTQUAL_CACHE_DIR/stage_ratios.json``, else under
    ``$XDG_CACHE_HOME`` or ``~/.cache``."""
    d = os.environ.get(CACHE_ENV)
    if not d:
        d = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "robustqual"
    return Path(d) / _FILE


def read_cache(f: Path) -> dict:
    """A cache file's JSON object, or ``{}`` when it is missing, unreadable or not an
    object (a damaged cache means "nothing measured yet", never an error)."""
    try:
        data = json.loads(f.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def write_cache(f: Path, data: dict) -> None:
    """Replace a cache file by ``data`` atomically (a temporary file, then a rename);
    quietly nothing when it cannot be written."""
    try:
        f.parent.mkdir(parents=True, exist_ok=True)
        tmp = f.with_name(f".{f.name}.tmp-{os.getpid()}")
        tmp.write_text(json.dumps(data, indent=1))
        os.replace(tmp, f)
    except OSError:
        pass


def _load() -> dict:
    data = read_cache(cache_file())
    return {k: [float(x) for x in v if isinstance(x, (int, float)) and math.isfinite(x)
                and x > 0]
            for k, v in data.items() if isinstance(v, list)}


def _median(r: list) -> float:
    r = sorted(r)
    m = len(r) // 2
    return r[m] if len(r) % 2 else 0.5 * (r[m - 1] + r[m])


def _sized(what: str, size: str) -> str:
    return f"{what} | {size}"


def stage_factor(what: str, size: str = "") -> tuple[float, int]:
    """``(measured / planned, runs)`` of a stage: the median of the recorded ratios of the
    same ``size``, else of every size of the stage, and how many there are (``(1.0, 0)``
    without any)."""
    data = _load()
    same = data.get(_sized(what, size), []) if size else []
    if same:
        return _median(same), len(same)
    every = [x for k, v in data.items() if k == what or k.startswith(what + " | ")
             for x in v]
    if not every:
        return 1.0, 0
    return _median(every), len(every)


def record_stage(what: str, planned_s: float, measured_s: float, size: str = "") -> None:
    """Keep ``measured_s / planned_s`` [s / s] for the stage ``what`` of ``size`` (quietly
    nothing when either is not a positive number or the cache cannot be written)."""
    if not (planned_s > 0 and measured_s > 0 and math.isfinite(planned_s / measured_s)):
        return
    data = _load()
    key = _sized(what, size) if size else what
    data[key] = (data.get(key, []) + [measured_s / planned_s])[-KEEP:]
    write_cache(cache_file(), data)
