"""The default solver: a portfolio that races the optimal engines and keeps the first proof.

No engine is best everywhere: improved CBS is fast on open maps with few interactions, SAT on
small dense maps full of forced waits (the thesis prototype's classroom maps), and only a
joint-state search proves a small instance unsolvable quickly. :func:`portfolio` runs them so a
lecturer never meets the wrong one:

1. **Quick, in process.** Improved CBS with a budget of *work*: :data:`QUICK_NODES` expanded
   nodes and at most :data:`QUICK_SECONDS` of CPU time (a fifth where SAT is the
   :func:`favourite`; a busy machine stretches the wall clock, not this budget). Most classroom
   instances end here, without a process started. Its compact grid and distance tables stay in
   the set-up cache (:mod:`ozonav.solvers.prepared`): the race's processes inherit them.
2. **The race.** Each engine of :data:`ENGINES` (improved CBS, SAT, and the joint-state proof
   when the joint state space is small) runs in its own process: forked when this process has a
   single thread (a command line), started fresh (``spawn``) otherwise (a Jupyter kernel has
   threads). The first *proof* wins: an optimal plan or a proof of unsolvability; the others
   are terminated and joined; an engine that stops at its limit drops out. The engines run in
   parallel only on two cores that other work leaves *idle*
   (:class:`~ozonav.solvers.schedule.CoreSample`); otherwise they take turns on one core
   (:class:`~ozonav.solvers.schedule.Turns`): the favourite first, the others stopped, turns of
   CPU seconds that double every round, no work lost between turns.
3. **One process.** ``processes=1`` (or a system without turns) interleaves the engines in
   process: time slices that double each round (an engine restarts in each slice, so this
   costs at most a small constant factor over the fastest engine alone).

**Determinism.** Every engine is exact, so the *status and the sum of costs* never depend on who
wins (the tests hold them against the exhaustive oracle). The *plan* is the winning engine's
own plan, exactly the one that engine returns when run alone. After the quick phase that is
the same plan unless its CPU budget, not its node budget, ends it. In a race, which engine
finishes first can change from run to run on close calls, and so can the plan (never its cost).
``result.stats["winner"]`` names the engine; for a reproducible plan on every instance, pick one
engine (``solve(..., solver="cbs_fast")``).

>>> from ozonav.grid import Grid, Instance
>>> r = portfolio(Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)]))
>>> r.solver, r.stats["winner"], r.stats["phase"], r.sum_of_costs
('portfolio', 'cbs_fast', 'quick', 6)
"""

from __future__ import annotations

import dataclasses
import os
import time

from ..grid import Instance
from .result import Result, Status

#: The engines of the race, in the order their results are preferred when several are ready.
ENGINES = ("cbs_fast", "sat", "joint")
#: Nodes improved CBS may expand in the quick in-process phase (and at most QUICK_SECONDS of CPU).
QUICK_NODES = 50
QUICK_SECONDS = 0.15
#: Where SAT is the favourite (classroom-sized maps) the quick phase gets this share of
#: QUICK_SECONDS: SAT proves most such maps in a few hundredths of a CPU second, so a longer
#: quick phase was most of the portfolio's time there (``bench classroom``).
QUICK_SHARE_BEFORE_SAT = 0.2
#: CPU seconds of the first turn of each engine when the engines share one core (doubling).
FIRST_TURN = 0.25
#: The joint-state proof races only where it can finish: at most this many joint states.
JOINT_MAX_STATES = 2_000_000
#: ``os.nice`` increments of race processes (see :func:`niceness`).
JOINT_NICENESS = 10
SMALL_CBS_NICENESS = 10
#: First time slice of the one-core interleaving (seconds); it doubles every round.
FIRST_SLICE = 0.25
#: How often a race process looks whether its parent is still there (seconds).
PARENT_POLL_S = 0.2


@dataclasses.dataclass(frozen=True)
class EngineOptions:
    """What one portfolio call asks of its engines, the same in every phase (quick, race, in turn).

    ``improvements``: keyword flags of :func:`~ozonav.solvers.cbs_fast.cbs_fast` (``heuristic``,
    ``bypass``, ...); the other engines have none.

    >>> EngineOptions(robust=1, improvements={"bypass": False}).cbs_fast_keywords
    {'robust': 1, 'prefer_fewer_moves': False, 'bypass': False}
    """

    robust: int = 0
    prefer_fewer_moves: bool = False
    improvements: dict = dataclasses.field(default_factory=dict)

    @property
    def cbs_fast_keywords(self) -> dict:
        """The keyword arguments of improved CBS for these options."""
        # dict(), not a literal: a flag that repeats robust or prefer_fewer_moves is a TypeError.
        return dict(robust=self.robust, prefer_fewer_moves=self.prefer_fewer_moves, **self.improvements)


def run_engine(engine: str, instance: Instance, options: EngineOptions,
               time_limit: float | None) -> Result:
    """One engine of the portfolio, as it runs in a race process (or in the one-core loop)."""
    if engine == "cbs_fast":
        from .cbs_fast import cbs_fast
        return cbs_fast(instance, time_limit=time_limit, **options.cbs_fast_keywords)
    if engine == "sat":
        from .sat import sat
        return sat(instance, objective="soc", robust=options.robust, time_limit=time_limit,
                   prefer_fewer_moves=options.prefer_fewer_moves)
    if engine == "joint":
        from .joint import prove_unsolvable
        began = time.perf_counter()
        reason = prove_unsolvable(instance, robust=options.robust, max_states=JOINT_MAX_STATES,
                                  time_limit=time_limit)
        status = Status.UNSOLVABLE if reason else Status.LIMIT
        return Result(status, None, solver="joint", objective="soc",
                      runtime_s=time.perf_counter() - began,
                      reason=reason or "the joint search proves only that no plan exists")
    raise ValueError(f"unknown engine {engine!r}: use one of {', '.join(ENGINES)}")


def niceness(engine: str, instance: Instance) -> int:
    """How much a race process yields the CPU when the machine is busy (no effect on an idle one).

    The joint proof can only prove "no plan": where a plan exists it would take CPU from the
    engines that find it, so it runs on what they leave idle. Where SAT is the
    :func:`favourite`, improved CBS yields to it.
    """
    if engine == "joint":
        return JOINT_NICENESS
    if engine == "cbs_fast":
        return SMALL_CBS_NICENESS if favourite(instance) == "sat" else 0
    return 0


def favourite(instance: Instance) -> str:
    """The engine expected to win a race the quick phase did not settle.

    SAT on classroom-sized instances (:func:`ozonav.solvers.sat_bounds.classroom_sized`: small
    dense maps full of forced waits, SAT's ground), improved CBS elsewhere.
    """
    from .sat_bounds import classroom_sized
    return "sat" if classroom_sized(instance) else "cbs_fast"


def _end_with_parent(parent: int) -> None:
    """End this race process within a second of its parent, however the parent ends (even SIGKILL).

    Linux: the kernel sends SIGKILL when the parent dies (``PR_SET_PDEATHSIG``). Everywhere: a
    thread that sees the parent gone (this process re-parented) ends the process.
    """
    import signal
    import threading
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)   # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError, TypeError):
        pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    if os.getppid() != parent:                    # the parent died before the signal was armed
        os._exit(1)
    threading.Thread(target=watch, name="ozonav-parent-watch", daemon=True).start()


def _worker(conn, engine: str, instance: Instance, options: EngineOptions,
            time_limit: float | None, parent: int | None = None, memory_budget: int | None = None) -> None:
    """The body of a race process: run the engine, send its result (or its error) back.

    ``memory_budget``: this process's share of the command's budget (the engines estimate
    their large structures against it), so that the race as a whole stays within the budget.
    """
    import signal
    if parent is not None:
        _end_with_parent(parent)
    # A forked child inherits the command line's handlers; the parent stops a loser with
    # SIGTERM, which must end it at once, even inside the SAT solver's C code.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the parent, which stops us
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
    if memory_budget is not None:
        from .. import limits
        limits.set_memory_budget(memory_budget)
    if hasattr(os, "nice"):
        os.nice(niceness(engine, instance))
    try:
        conn.send(("ok", run_engine(engine, instance, options, time_limit)))
    except BaseException as error:  # noqa: BLE001 - any failure is reported to the parent
        conn.send(("error", f"{type(error).__name__}: {error}"))
    finally:
        conn.close()


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def portfolio(instance: Instance, *, robust: int = 0, time_limit: float | None = None,
              prefer_fewer_moves: bool = False, engines: tuple[str, ...] | None = None,
              processes: int | None = None, quick: bool = True,
              improvements: dict | None = None) -> Result:
    """A least-sum-of-costs plan from the first engine that proves one (see the module doc).

    Parameters
    ----------
    engines
        The engines that may race (default :data:`ENGINES`; ``"joint"`` only joins when the
        instance's joint state space is small).
    processes
        ``1`` interleaves the engines in this process; ``2`` or more races them in parallel;
        default: race in parallel when two cores are idle, else in turns on one core.
    quick
        ``False`` skips the quick in-process phase (the race or the interleaving at once).
    improvements
        Keyword flags of :func:`~ozonav.solvers.cbs_fast.cbs_fast` (``heuristic``, ``bypass``,
        ...) for its runs here, quick phase and race alike (``ozonav solve --heuristic cg``);
        the other engines have none.

    ``result.stats``: ``winner`` (the engine whose result this is), ``phase`` (``"quick"``,
    ``"race"``, ``"turns"`` or ``"interleaved"``), ``engines`` (per engine: its status and
    seconds, or ``"stopped"``), ``free_cores`` (the idle cores measured, when it raced) and
    ``engine_stats`` (the winner's own statistics).
    """
    from .. import arguments
    from .deadlines import deadline as deadline_of
    from .joint import joint_state_bound
    robust, time_limit = arguments.solver_arguments(instance, robust, time_limit)
    options = EngineOptions(robust, prefer_fewer_moves, dict(improvements or {}))
    began = time.perf_counter()
    deadline = deadline_of(time_limit)
    chosen = tuple(ENGINES if engines is None else engines)
    unknown = [e for e in chosen if e not in ENGINES]
    if unknown or not chosen:
        raise ValueError(f"engines must be some of {', '.join(ENGINES)}, not {engines!r}")
    if "joint" in chosen and joint_state_bound(instance, robust=robust) > JOINT_MAX_STATES:
        chosen = tuple(e for e in chosen if e != "joint")
    report: dict[str, object] = {}
    extra: dict[str, object] = {}
    from .schedule import CoreSample, can_take_turns
    sample = CoreSample()

    def finish(result: Result, engine: str, phase: str) -> Result:
        return dataclasses.replace(
            result, solver="portfolio", runtime_s=time.perf_counter() - began,
            stats={"winner": engine, "phase": phase, "engines": report, **extra,
                   "engine_stats": dict(result.stats)})

    if quick and "cbs_fast" in chosen:
        from .cbs_fast import cbs_fast
        budget = QUICK_SECONDS * (QUICK_SHARE_BEFORE_SAT if "sat" in chosen and favourite(instance) == "sat" else 1)
        first = cbs_fast(instance, node_limit=QUICK_NODES, time_limit=time_limit, cpu_limit=budget,
                         **options.cbs_fast_keywords)
        report["cbs_fast (quick)"] = {"status": first.status.value, "seconds": round(first.runtime_s, 4)}
        if first.status is not Status.LIMIT:
            return finish(first, "cbs_fast", "quick")
    left = None if deadline is None else deadline - time.perf_counter()
    if left is not None and left <= 0:
        chosen = ()
    if chosen and len(chosen) > 1 and processes is None and cores() > 1:
        extra["free_cores"] = sample.free()  # idle cores since the portfolio began (>= 50 ms)
    if not chosen:
        outcome, phase = None, "quick"
    elif len(chosen) > 1 and (processes or 1) > 1:
        outcome = _race(chosen, instance, options, left, report)
        phase = "race"
    elif len(chosen) > 1 and processes is None and cores() > 1:
        turns = extra["free_cores"] < 2 and can_take_turns()
        order = sorted(chosen, key=lambda e: (e != favourite(instance), ENGINES.index(e)))
        outcome = _race(order, instance, options, left, report, turns=turns)
        phase = "turns" if turns else "race"
    else:  # one core (or one engine): in turn, in this process
        outcome = _interleave(chosen, instance, options, deadline, report)
        phase = "interleaved"
    if outcome is not None:
        return finish(outcome[1], outcome[0], phase)
    return Result(Status.LIMIT, None, solver="portfolio", objective="soc",
                  runtime_s=time.perf_counter() - began,
                  stats={"winner": None, "phase": phase, "engines": report},
                  reason=f"time limit {time_limit} s reached by every engine"
                  if time_limit is not None else "no engine proved an answer")


def _race(engines, instance, options, time_limit, report, *, turns: bool = False):
    """Each engine in its own process; ``(engine, result)`` of the first proof, or ``None``.

    ``turns``: the processes share one core in CPU-time turns, ``engines[0]`` first
    (:class:`~ozonav.solvers.schedule.Turns`)."""
    import multiprocessing
    import threading
    from multiprocessing.connection import wait
    context = multiprocessing.get_context("fork" if threading.active_count() == 1
                                          and "fork" in multiprocessing.get_all_start_methods()
                                          else "spawn")
    if context.get_start_method() == "fork" and "sat" in engines:
        from . import sat  # noqa: F401 - imported once here, not in the child while it races

    from .. import limits
    share = limits.memory_budget() // len(engines)   # the race, not each engine, keeps to the budget
    began = time.perf_counter()
    running = {}  # receiving end -> (engine, process)
    taking = None  # the Turns of the processes, when they share one core

    def start(engine: str) -> int:
        left = None if time_limit is None else max(0.0, began + time_limit - time.perf_counter())
        receive, send = context.Pipe(duplex=False)
        process = context.Process(target=_worker, name=f"ozonav-{engine}", daemon=True,
                                  args=(send, engine, instance, options, left, os.getpid(), share))
        process.start()
        send.close()  # the child holds the only sending end: EOF when it dies
        running[receive] = (engine, process)
        report[engine] = {"status": "running", "pid": process.pid}
        return process.pid

    try:
        if turns:  # an engine's process starts at its first turn: one fork where the favourite wins
            from .schedule import POLL_S, Turns
            taking = Turns(list(engines), FIRST_TURN, start)
        else:
            for engine in engines:
                start(engine)
        # Engines stop themselves at the limit; the parent waits a little longer for them.
        until = None if time_limit is None else began + time_limit + 0.2
        while running:
            timeout = None if until is None else max(until - time.perf_counter(), 0.0)
            if taking is not None:
                timeout = POLL_S if timeout is None else min(timeout, POLL_S)
            ready = wait(list(running), timeout=timeout)
            if not ready:
                if taking is None or (until is not None and time.perf_counter() >= until):
                    return None
                taking.step()
                continue
            winners, ended = [], []
            for receive in ready:
                engine, process = running.pop(receive)
                ended.append(engine)
                if taking is not None:
                    taking.resume(engine)  # it may have answered just before its turn ended
                try:
                    kind, value = receive.recv()
                except EOFError:
                    kind, value = "error", f"the {engine} process ended without an answer"
                receive.close()
                process.join()
                if kind == "error":
                    report[engine] = {"status": "error", "error": value, "pid": process.pid}
                elif value.status is not Status.LIMIT:
                    winners.append((engine, value))
                if kind != "error":
                    report[engine] = {"status": value.status.value, "seconds": round(value.runtime_s, 4),
                                      "pid": process.pid}
            if taking is not None and not winners:
                for engine in ended:
                    taking.drop(engine)  # no answer: the next engine's turn (started if need be)
            if winners:  # two at once: the fixed order of ENGINES decides, not the clock
                return min(winners, key=lambda w: ENGINES.index(w[0]))
        return None
    finally:
        if taking is not None:
            report["turns"] = {"order": taking.turns}  # whose turn it was, in order
            taking.release()  # a stopped process would not act on SIGTERM
        for engine, process in running.values():
            report[engine] = {"status": "stopped", "pid": process.pid}
            process.terminate()
        for receive, (_, process) in running.items():
            process.join(2)
            if process.is_alive():
                process.kill()
                process.join()
            receive.close()


def _interleave(engines, instance, options, deadline, report):
    """The engines in turn in this process, with doubling time slices (one core)."""
    slice_s, engines = FIRST_SLICE, list(engines)
    while engines:
        for engine in list(engines):
            left = None if deadline is None else deadline - time.perf_counter()
            if left is not None and left <= 0:
                return None
            budget = slice_s if left is None else min(slice_s, left)
            result = run_engine(engine, instance, options, budget)
            report[engine] = {"status": result.status.value, "seconds": round(result.runtime_s, 4),
                              "slice": budget}
            if result.status is not Status.LIMIT:
                return engine, result
            if engine == "joint" and result.runtime_s < 0.9 * budget:
                engines.remove(engine)  # searched to the end without a proof: a plan exists
        slice_s *= 2
    return None


__all__ = ["portfolio", "run_engine", "EngineOptions", "ENGINES", "QUICK_NODES", "cores"]
