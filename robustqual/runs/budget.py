"""How much memory and time a job will take, estimated before any work.

A job's size is checked against the machine before a single row is evaluated: the
estimate (evaluations, the largest batch, memory, serial time) is printed, and a job that
cannot fit in memory, or would run for days, is refused with a message naming the keys
that set its size.  The bound is the evaluations at the caller's :class:`UnitCost` (the
flight test's is :data:`robustqual.flighttest.run_costs.TRAJECTORY`); the expected time is
the stage's planned :class:`~robustqual.runs.machine_rates.Work` at this machine's measured
:class:`~robustqual.runs.machine_rates.Rates`, corrected by the stage's earlier measured
times (:mod:`robustqual.runs.stage_times`).
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from .machine_rates import Rates, Work
from .stage_times import stage_factor
from .wrapping import fill

__all__ = ["MAX_HOURS", "MEMORY_SHARE", "BudgetError", "UnitCost", "Estimate",
           "available_memory"]

MAX_HOURS = 72.0             #: longest serial time accepted [h]
MEMORY_SHARE = 0.8           #: share of the available memory a job may plan to use


class BudgetError(ValueError):
    """A job would not fit in memory or would run longer than :data:`MAX_HOURS`."""


@dataclass(frozen=True)
class UnitCost:
    """What one evaluation of a batch costs.

    Attributes
    ----------
    seconds : serial time per evaluation [s]
    bytes : peak memory per evaluation of a batch [B]
    noun : what an evaluation is called in messages (plural)
    """

    seconds: float
    bytes: int
    noun: str = "evaluations"


def available_memory() -> int:
    """Memory available to a new job [B] (``MemAvailable`` of /proc/meminfo, else the
    physical memory)."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 1 << 34


def _size(b: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if b < 1024 or unit == "PB":
            return f"{b:,.0f} {unit}" if unit == "B" else f"{b:,.1f} {unit}"
        b /= 1024
    return f"{b:.3g} PB"


def _duration(s: float) -> str:
    if s < 120:
        return f"{s:,.1f} s"
    if s < 7200:
        return f"{s / 60:,.1f} min"
    return f"{s / 3600:,.1f} h"


@dataclass(frozen=True)
class Estimate:
    """The size of a job before it runs.

    Attributes
    ----------
    what : the job (``uncertainty run``, ``robust optimization``, ...)
    fields : the keys that set its size, as ``[table] key = value`` text
    evaluations : evaluations in all
    batch : evaluations of the largest batched call
    cost : what one evaluation costs
    rows_kept : result rows held in memory at once
    row_bytes : memory per kept row [B]
    why : extra work a setting switched on, with its reason (printed under the line)
    work : the work the stage is expected to do (None: the evaluations at the unit cost)
    rates : this machine's rates for ``work``
    scope : what else tells this stage's runs apart in the estimates' cache (the campaign)
    """

    what: str
    fields: str
    evaluations: int
    batch: int
    cost: UnitCost
    rows_kept: int = 0
    row_bytes: int = 0
    why: str = ""
    work: Work | None = None
    rates: Rates | None = None
    scope: str = ""

    @property
    def size(self) -> str:
        """The key of this stage's measured times (:mod:`~robustqual.runs.stage_times`):
        its scope and the keys that set its size."""
        return f"{self.scope}: {self.fields}" if self.scope else self.fields

    @property
    def memory(self) -> int:
        """Planned peak memory [B]."""
        return self.rows_kept * self.row_bytes + self.batch * self.cost.bytes

    @property
    def bound_seconds(self) -> float:
        """Serial time of every evaluation at the unit cost: the bound a job is refused by
        [s]."""
        return self.evaluations * self.cost.seconds

    @property
    def planned_seconds(self) -> float:
        """Time of the planned work at this machine's rates [s] (the bound without a
        work plan)."""
        if self.work is not None and self.rates is not None:
            return self.rates.seconds(self.work)
        return self.bound_seconds

    @property
    def seconds(self) -> float:
        """Expected time [s]: the planned time corrected by this stage's measured times on
        this machine (:mod:`robustqual.runs.stage_times`)."""
        return self.planned_seconds * stage_factor(self.what, self.size)[0]

    def _basis(self, runs: int) -> str:
        if runs:
            return f"corrected by {runs} earlier run{'s' * (runs > 1)}"
        if self.work is None or self.rates is None:
            return "serial"
        if self.rates.measured:
            return "at this machine's measured rates"
        if self.work.compiles and self.rates.compile_measured:
            return "at this machine's measured compile speed"
        return "at the development machine's rates (this one's not measured yet)"

    def line(self) -> str:
        """Printable text: evaluations, batch, memory, time; then why, if it says."""
        n = self.cost.noun
        factor, runs = stage_factor(self.what, self.size)
        if not self.evaluations:
            return fill(f"estimate for the {self.what} ({self.fields}): about "
                                 f"{_duration(self.planned_seconds * factor)} "
                                 f"{self._basis(runs)}", 100, subsequent_indent="  ")
        head = (f"estimate for the {self.what}: {self.evaluations:,} {n} at most, batch up "
                f"to {self.batch:,}, {_size(self.memory)}, about "
                f"{_duration(self.planned_seconds * factor)} {self._basis(runs)}")
        head = fill(head, 100, subsequent_indent="  ", break_on_hyphens=False)
        if not self.why:
            return head
        return head + "\n" + fill(self.why, 100, initial_indent="  ",
                                            subsequent_indent="  ", break_on_hyphens=False)

    def check(self, where: str | None = None, available: int | None = None):
        """Refuse a job that cannot fit or would run for days.

        Parameters
        ----------
        where : str, optional
            The campaign file, named first in the message.
        available : int, optional
            Memory available [B] (default: :func:`available_memory`).

        Raises
        ------
        BudgetError
            Naming the file, the keys that set the size, the estimate and the limit.
        """
        avail = available_memory() if available is None else available
        pre = f"{where} " if where else ""
        if self.memory > MEMORY_SHARE * avail:
            raise BudgetError(f"{pre}{self.fields}: the {self.what} would need about "
                              f"{_size(self.memory)} of memory ({self.evaluations:,} "
                              f"{self.cost.noun}, largest batch {self.batch:,}); "
                              f"{_size(avail)} is available: reduce it")
        if self.bound_seconds > MAX_HOURS * 3600:
            raise BudgetError(f"{pre}{self.fields}: the {self.what} could run up to "
                              f"{_duration(self.bound_seconds)} serial ({self.evaluations:,} "
                              f"{self.cost.noun} at {self.cost.seconds:g} s each), above the "
                              f"{MAX_HOURS:g} h limit: reduce it or split the campaign")
