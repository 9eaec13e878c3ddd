"""How the portfolio shares the machine: which cores are free, and CPU-time turns on one core.

The portfolio's race gives each engine a process. That pays only when each gets a core of its
own: on a machine where other work keeps the cores busy, engines that share one core each run at
half speed and the race loses to its own best engine. So the portfolio asks first how many of
its cores are *idle* (:class:`CoreSample`: the kernel's per-core counters in ``/proc/stat``
over a window, minus this process's own CPU time), and races in parallel only onto cores that
are free. Otherwise the race processes take turns (:class:`Turns`): one runs, the others are
stopped (``SIGSTOP``, so no work is lost, unlike a restart), and the one that runs changes when
it has used its share of *CPU* seconds, which a busy machine does not shorten.

Both need Linux's ``/proc``; elsewhere every core counts as free and turns are not taken.
"""

from __future__ import annotations

import os
import signal
import time

#: A core counts as busy when other processes used at least this share of it in the window.
BUSY_SHARE = 0.5
#: The shortest window over which idle cores are measured (seconds).
MIN_WINDOW_S = 0.05
#: How often the parent looks at whose turn it is (seconds).
POLL_S = 0.02
#: The favourite's turns are this many times as long as the other engines' turns together, so
#: that where it wins (most races) they cost it an eighth at most (issue 25: within 20 % of the
#: best engine alone; with a share of 4 for each of two others that was up to half).
FAVOURITE_SHARE = 8


def _cpu_ids() -> list[int]:
    try:
        return sorted(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return list(range(os.cpu_count() or 1))


def _core_times(ids: list[int]) -> tuple[int, int] | None:
    """``(busy, total)`` clock ticks of cores ``ids`` since boot, or ``None`` without ``/proc``."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            lines = f.read().splitlines()
    except OSError:
        return None
    wanted = {f"cpu{i}" for i in ids}
    busy = total = 0
    for line in lines:
        name, *fields = line.split()
        if name in wanted:
            ticks = [int(v) for v in fields[:8]]  # user nice system idle iowait irq softirq steal
            total += sum(ticks)
            busy += sum(ticks) - ticks[3] - ticks[4]
    return busy, total


class CoreSample:
    """The start of a window over which :meth:`free` counts this process's idle cores.

    >>> sample = CoreSample()
    >>> 1 <= sample.free() <= len(_cpu_ids())
    True
    """

    def __init__(self):
        self.ids = _cpu_ids()
        self.times = _core_times(self.ids)
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def free(self) -> int:
        """Cores of this process's affinity that other processes left idle since the sample.

        Waits until the window is :data:`MIN_WINDOW_S` long (a fraction of the work that needs
        a race). Never less than 1: this process runs on one of them.
        """
        if self.times is None:
            return len(self.ids)
        rest = MIN_WINDOW_S - (time.perf_counter() - self.wall)
        if rest > 0:
            time.sleep(rest)
        now = _core_times(self.ids)
        wall = time.perf_counter() - self.wall
        if now is None or now[1] <= self.times[1]:
            return len(self.ids)
        busy, total = now[0] - self.times[0], now[1] - self.times[1]
        per_core = total / len(self.ids)            # ticks of one core over the window
        ours = (time.process_time() - self.cpu) / wall * per_core
        others = max(0.0, busy - ours) / per_core   # cores' worth of other processes' work
        return max(1, len(self.ids) - int(others + 1 - BUSY_SHARE))


def process_cpu(pid: int) -> float | None:
    """CPU seconds (user + system) that process ``pid`` has used, or ``None`` if unknown."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def can_take_turns() -> bool:
    """Whether :class:`Turns` works here (stoppable processes and their CPU times)."""
    return hasattr(signal, "SIGSTOP") and process_cpu(os.getpid()) is not None


class Turns:
    """Race processes on one core: one runs at a time, for a share of CPU seconds that doubles.

    ``order`` lists the engines, the one expected to win first (the *favourite*); each gets
    ``first`` CPU seconds in its first turn, the favourite :data:`FAVOURITE_SHARE` times as
    many as all the others together, and twice as many in each round after (as the in-process
    interleaving, but a stopped process keeps its work). Where the favourite wins, the others
    cost it 1 / :data:`FAVOURITE_SHARE` at most.
    ``start(engine)`` starts an engine's process and returns its pid; it is called at the
    engine's first turn, so where the favourite wins no other process is started at all.
    :meth:`step` is called from the race's wait loop.
    """

    def __init__(self, order: list[str], first: float, start):
        self.order, self.share, self.start = list(order), first, start
        self.favourite = self.current = self.order[0]
        self.stopped: set[str] = set()
        self.pids = {self.current: start(self.current)}
        self.until = self._cpu(self.current) + self._share(self.current)
        self.turns = [self.current]

    def _share(self, engine: str) -> float:
        others = max(len(self.order) - 1, 1)
        return self.share * (FAVOURITE_SHARE * others if engine == self.favourite else 1)

    def _cpu(self, engine: str) -> float:
        return process_cpu(self.pids[engine]) or 0.0 if engine in self.pids else 0.0

    def _signal(self, engine: str, sig: int) -> None:
        if engine not in self.pids:
            return
        try:
            os.kill(self.pids[engine], sig)
        except ProcessLookupError:  # it has just ended: its result is in the pipe
            pass
        (self.stopped.add if sig == signal.SIGSTOP else self.stopped.discard)(engine)

    def step(self) -> None:
        """Hand the core to the next engine when the current one has used its share."""
        if len(self.order) < 2 or self._cpu(self.current) < self.until:
            return
        at = self.order.index(self.current)
        following = self.order[(at + 1) % len(self.order)]
        if at + 1 == len(self.order):
            self.share *= 2  # a round is over
        self._switch(following)

    def _switch(self, engine: str, *, stop: bool = True) -> None:
        if engine != self.current:
            if stop:
                self._signal(self.current, signal.SIGSTOP)
            if engine in self.pids:
                self._signal(engine, signal.SIGCONT)
            else:
                self.pids[engine] = self.start(engine)
        self.current = engine
        self.until = self._cpu(engine) + self._share(engine)
        self.turns.append(engine)

    def resume(self, engine: str) -> None:
        """Let ``engine``'s process run to its exit: it has answered, maybe just before its
        turn ended, and a stopped process never exits (joining it would wait for ever)."""
        if engine in self.stopped:
            self._signal(engine, signal.SIGCONT)

    def drop(self, engine: str) -> None:
        """``engine`` ended without a proof: it leaves the turns, the next one's turn begins."""
        self.resume(engine)
        if engine not in self.order:
            return
        at = self.order.index(engine)
        self.order.remove(engine)
        if engine == self.current and self.order:
            self._switch(self.order[at % len(self.order)], stop=False)

    def release(self) -> None:
        """Continue every stopped process (so that it can be terminated or run to its end)."""
        for engine in list(self.stopped):
            self._signal(engine, signal.SIGCONT)


__all__ = ["CoreSample", "Turns", "process_cpu", "can_take_turns", "BUSY_SHARE"]
