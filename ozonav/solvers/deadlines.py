"""Deadlines and the memory estimate shared by the search engines (CBS, improved CBS, joint search).

A search is given ``time_limit`` seconds; :func:`deadline` turns that into a clock reading (or
``None`` for no limit) and rejects what is not a limit. Every phase that can take long - the
per-agent root searches, distance tables, MDDs, the heuristic's sub-searches, the proof of
unsolvability - reads the clock through :class:`Clock` and gives up with :class:`OutOfTime`,
which the engine turns into status ``limit``.

Distance tables (one per goal) are the one structure whose size is known before any work: an
instance whose tables would not fit in the memory budget (:func:`ozonav.limits.memory_budget`)
is refused up front with :class:`~ozonav.errors.LimitError` (the message gives the estimate).

>>> deadline(None) is None
True
>>> deadline(float("nan"))
Traceback (most recent call last):
...
ozonav.errors.LimitError: time_limit must be a number of seconds >= 0, not nan
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Iterator

from ..errors import LimitError
from ..limits import check_memory
#: Bytes per cell of one distance table: a list slot (8) and, beyond the small cached ints, an int
#: object (28) for most reachable cells.
TABLE_BYTES_PER_CELL = 36


class OutOfTime(Exception):
    """Raised inside a search phase when its deadline has passed."""


#: What the end of a :class:`Clock`'s CPU budget does while :func:`on_cpu_budget` is active.
_budget_over: Callable[[], bool] | None = None


@contextlib.contextmanager
def on_cpu_budget(handler: Callable[[], bool]) -> Iterator[None]:
    """Within the block, a search whose CPU budget (``cpu_at``) is over calls ``handler()`` first:
    ``True`` ends it there as usual (:class:`OutOfTime`), ``False`` lets it go on without the budget.

    The portfolio's quick phase (:mod:`ozonav.solvers.portfolio`) forks there: the child goes on
    with the search where it is, the parent ends its own copy and races the child against the
    other engines, so that none of the favourite's work is done twice (issue 25).
    """
    global _budget_over
    previous, _budget_over = _budget_over, handler
    try:
        yield
    finally:
        _budget_over = previous


def deadline(time_limit: float | None) -> float | None:
    """The ``time.perf_counter()`` reading at which a search must stop (``None``: never)."""
    if time_limit is None:
        return None
    if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) \
            or math.isnan(time_limit) or time_limit < 0:
        raise LimitError(f"time_limit must be a number of seconds >= 0, not {time_limit!r}")
    return time.perf_counter() + time_limit


class Clock:
    """A deadline that is cheap to poll in inner loops: the clock is read every ``every`` calls.

    ``cpu_at``: a second deadline in this process's CPU time (``time.process_time()``), for a
    budget of *work* that a busy machine does not shorten (the portfolio's quick phase).

    >>> c = Clock(None)
    >>> c.tick(), c.expired()
    (None, False)
    >>> Clock(None, cpu_at=time.process_time() - 1).expired()
    True
    """

    __slots__ = ("at", "every", "_left", "cpu_at")

    def __init__(self, at: float | None, every: int = 256, *, cpu_at: float | None = None):
        self.at, self.every, self._left, self.cpu_at = at, every, every, cpu_at

    def expired(self) -> bool:
        if self.at is not None and time.perf_counter() > self.at:
            return True
        if self.cpu_at is None or time.process_time() <= self.cpu_at:
            return False
        if _budget_over is not None and not _budget_over():
            self.cpu_at = None  # the search goes on without its budget (see on_cpu_budget)
            return False
        return True

    def tick(self) -> None:
        """Count one unit of work; raise :class:`OutOfTime` once the deadline has passed."""
        if self.at is None and self.cpu_at is None:
            return None
        self._left -= 1
        if self._left <= 0:
            self._left = self.every
            if self.expired():
                raise OutOfTime
        return None

    def check(self) -> None:
        """Raise :class:`OutOfTime` if the deadline has passed (reads the clock now)."""
        if self.expired():
            raise OutOfTime

    def left(self) -> float | None:
        return None if self.at is None else max(0.0, self.at - time.perf_counter())


def check_tables(cells: int, goals: int) -> None:
    """Refuse distance tables for ``goals`` goals on ``cells`` cells that would exceed the budget.

    >>> check_tables(512 * 512, 10_000)
    Traceback (most recent call last):
    ...
    ozonav.errors.LimitError: the distance tables of 10000 goals on 262144 cells would need about 88 GB, more than the memory budget of 4 GB (OZONAV_MEMORY_BUDGET or --memory-budget to change it); use fewer agents or a smaller map
    """
    check_memory(cells * goals * TABLE_BYTES_PER_CELL, f"the distance tables of {goals} goals on {cells} cells",
                 "use fewer agents or a smaller map")


__all__ = ["OutOfTime", "Clock", "deadline", "check_tables", "on_cpu_budget"]
