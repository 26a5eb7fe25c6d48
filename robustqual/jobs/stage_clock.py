"""The main job's stages timed: a line when each starts and when it ends, with its time,
and one line at the end whose times add up to the job's."""
from __future__ import annotations

import threading
import time
from contextlib import contextmanager

from ..runs.stage_times import record_stage
from ..runs.wrapping import fill

__all__ = ["StageClock"]


class StageClock:
    """``with clock.stage("backtest"):`` around each stage of a job.

    Parameters
    ----------
    say : callable
        ``say(text)`` for the lines.

    Attributes
    ----------
    times : dict
        ``{stage: seconds}`` of the stages finished, in order. [s]
    """

    #: Longest silence inside a stage before the clock says it goes on (4 s: with its 0.2 s
    #: poll, no stretch of a run is silent for 5 s). [s]
    HEARTBEAT_S = 4.0

    def __init__(self, say):
        self._say = say
        self._lock = threading.Lock()
        self.t0 = self.last = time.perf_counter()
        self.times: dict[str, float] = {}
        self.estimates: dict = {}

    def say(self, text: str):
        """``say`` of the job, noting when it last spoke (the heartbeat's clock); one line
        at a time (a stage's own heartbeat thread speaks through it too)."""
        with self._lock:
            self.last = time.perf_counter()
            self._say(text)

    def expect(self, estimates):
        """The stages' estimates (:class:`~robustqual.runs.budget.Estimate`, by name)."""
        self.estimates.update({e.what: e for e in estimates})

    def learn(self):
        """Record each estimated stage's measured time in the estimates' calibration, and
        return the line comparing them (empty without an estimated stage)."""
        pairs = [(k, self.estimates[k], t) for k, t in self.times.items()
                 if k in self.estimates]
        if not pairs:
            return ""
        text = "estimated against measured: " + ", ".join(
            f"{k} {e.seconds:.1f} s / {t:.1f} s" for k, e, t in pairs)
        for k, e, t in pairs:
            record_stage(k, e.planned_seconds, t, e.size)
        return fill(text, 100, subsequent_indent="  ")

    @contextmanager
    def stage(self, name: str, quiet_start: bool = False, heartbeat: bool = True):
        """Time one stage; ``quiet_start`` when the stage prints its own first line;
        ``heartbeat``: after :attr:`HEARTBEAT_S` without a line, say that it goes on."""
        if not quiet_start:
            self.say(f"\n{name} ...")
        t = time.perf_counter()
        done = threading.Event()
        beat = threading.Thread(target=self._beat, args=(name, t, done), daemon=True)
        if heartbeat:
            beat.start()
        try:
            yield
        finally:
            done.set()
            if heartbeat:
                beat.join()
            dt = time.perf_counter() - t
            self.times[name] = self.times.get(name, 0.0) + dt
        self.say(f"{name}: done in {dt:.1f} s")

    def _beat(self, name: str, t0: float, done: threading.Event):
        while not done.wait(0.2):
            with self._lock:          # the silence judged and broken under the same lock
                now = time.perf_counter()
                if now - self.last >= self.HEARTBEAT_S:
                    self.last = now
                    self._say(f"  {name}: still working ({now - t0:.0f} s)")

    @property
    def total(self) -> float:
        """Seconds since the clock started. [s]"""
        return time.perf_counter() - self.t0

    def line(self) -> str:
        """Every stage's time and the job's, in one line (wrapped at 100 columns)."""
        parts = ", ".join(f"{k} {v:.1f} s" for k, v in self.times.items())
        other = self.total - sum(self.times.values())
        return fill(f"job: {self.total:.1f} s in all: {parts}, and {other:.1f} s "
                             "between them (checks, files, printing)", 100,
                             subsequent_indent="  ")
