"""The default solver: a portfolio that races the optimal engines and keeps the first proof.

No engine is best everywhere: improved CBS is fast on open maps with few interactions, SAT on
small dense maps full of forced waits (the thesis prototype's classroom maps), and only a
joint-state search proves a small instance unsolvable quickly. :func:`portfolio` runs them so a
lecturer never meets the wrong one:

1. **Quick, in process.** Improved CBS with a budget of *work*: at most :data:`QUICK_SECONDS`
   of CPU time (a busy machine stretches the wall clock, not this budget). Where improved CBS is
   the :func:`favourite` and a race may follow, the search is *forked* where the budget ends
   (:class:`~ozonav.solvers.race.Fork`): the child goes on with it as the race's improved-CBS
   process, so the race never searches again what the quick phase searched (issue 25: that
   restart was most of the portfolio's loss to improved CBS alone). Where SAT is the favourite,
   improved CBS gets a fifth of the budget and :data:`QUICK_NODES` nodes, and then SAT
   :data:`QUICK_SAT_SECONDS` of CPU time in process. Most classroom instances end here, without
   a process started (a fork and the race's first turns cost more than SAT's work on them). The
   compact grid and distance tables stay in the set-up cache (:mod:`ozonav.solvers.prepared`):
   the race's processes inherit them.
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
own plan, exactly the one that engine returns when run alone. Where improved CBS wins, in the
quick phase or in its forked continuation, that is its own plan (SAT's may differ where its
conflict slices fall differently). In a race, which engine
finishes first can change from run to run on close calls, and so can the plan (never its cost).
``result.stats["winner"]`` names the engine; for a reproducible plan on every instance, pick one
engine (``solve(..., solver="cbs_fast")``).

>>> from ozonav.grid import Grid, Instance
>>> r = portfolio(Instance(Grid(3, 2), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)]))
>>> r.solver, r.stats["winner"], r.stats["phase"], r.sum_of_costs
('portfolio', 'cbs_fast', 'quick', 6)
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import time

from ..grid import Instance
from .result import Result, Status

#: The engines of the race, in the order their results are preferred when several are ready.
ENGINES = ("cbs_fast", "sat", "joint")
#: Nodes improved CBS may expand in the quick in-process phase when it is not forked (a search
#: that is forked goes on where it is, so it needs no node budget): see :func:`_quick`.
QUICK_NODES = 50
#: CPU seconds of the quick phase's improved CBS (where it is forked: before the fork).
QUICK_SECONDS = 0.15
#: Where SAT is the favourite (classroom-sized maps) the quick phase gets this share of
#: QUICK_SECONDS: SAT proves most such maps in a few hundredths of a CPU second, so a longer
#: quick phase was most of the portfolio's time there (``bench classroom``).
QUICK_SHARE_BEFORE_SAT = 0.2
#: ... and then SAT gets this many CPU seconds in process (about half the favourite's first turn
#: when the engines take turns, ``schedule.Turns``), without a fork and without starting again
#: from scratch in the race. Every classroom map SAT wins needs less
#: (6x3_6a, the most: 0.4-0.6 s); what it may cost is this second on a classroom-sized map that
#: SAT cannot do and improved CBS can in parallel on an idle machine (none of the 44 maps).
QUICK_SAT_SECONDS = 1.0
#: The joint-state proof races only where it can finish: at most this many joint states.
JOINT_MAX_STATES = 2_000_000
#: ``os.nice`` increments of race processes (see :func:`niceness`).
JOINT_NICENESS = 10
SMALL_CBS_NICENESS = 10
#: First time slice of the one-core interleaving (seconds); it doubles every round.
FIRST_SLICE = 0.25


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
    robust, time_limit = arguments.solver_arguments(instance, robust, time_limit)
    options = EngineOptions(robust, prefer_fewer_moves, dict(improvements or {}))
    began = time.perf_counter()
    deadline = deadline_of(time_limit)
    chosen = tuple(ENGINES if engines is None else engines)
    unknown = [e for e in chosen if e not in ENGINES]
    if unknown or not chosen:
        raise ValueError(f"engines must be some of {', '.join(ENGINES)}, not {engines!r}")
    report: dict[str, object] = {}
    extra: dict[str, object] = {}
    from .schedule import CoreSample, can_take_turns
    sample = CoreSample()

    def finish(result: Result, engine: str, phase: str) -> Result:
        return dataclasses.replace(
            result, solver="portfolio", runtime_s=time.perf_counter() - began,
            stats={"winner": engine, "phase": phase, "engines": report, **extra,
                   "engine_stats": dict(result.stats)})

    fork = None
    if quick:
        fork = _fork(chosen, instance, processes)
        found = _quick(chosen, instance, options, deadline, report, fork)
        if found is not None:
            return finish(found[1], found[0], "quick")
    from .joint import joint_state_bound
    from .race import race  # imported only here: a solve that ends in the quick phase never needs it
    if "joint" in chosen and joint_state_bound(instance, robust=robust) > JOINT_MAX_STATES:
        chosen = tuple(e for e in chosen if e != "joint")
    left = None if deadline is None else deadline - time.perf_counter()
    if left is not None and left <= 0:
        chosen = ()
    adopted = {}
    if fork is not None and fork.running:
        if chosen:
            adopted, extra["continued"] = {fork.engine: fork.running}, fork.engine
        else:
            fork.stop()
    if chosen and len(chosen) > 1 and processes is None and cores() > 1:
        extra["free_cores"] = sample.free()  # idle cores since the portfolio began (>= 50 ms)
    if not chosen:
        outcome, phase = None, "quick"
    elif adopted and len(chosen) == 1:  # the forked quick phase is the one engine left: it goes on
        outcome, phase = race(chosen, instance, options, left, report, adopted=adopted), "race"
    elif len(chosen) > 1 and (processes or 1) > 1:
        outcome = race(chosen, instance, options, left, report, adopted=adopted)
        phase = "race"
    elif len(chosen) > 1 and processes is None and cores() > 1:
        turns = extra["free_cores"] < 2 and can_take_turns()
        order = sorted(chosen, key=lambda e: (e != favourite(instance), ENGINES.index(e)))
        outcome = race(order, instance, options, left, report, turns=turns, adopted=adopted)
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


def _fork(engines, instance, processes) -> object | None:
    """The :class:`~ozonav.solvers.race.Fork` of the quick phase's improved CBS, or ``None``: only
    where it is the favourite, a race may follow (two engines, two cores, ``processes`` not 1)
    and this process may fork (one thread)."""
    if "cbs_fast" not in engines or len(engines) < 2 or processes == 1 or cores() < 2 \
            or favourite(instance) != "cbs_fast":
        return None
    from . import race
    if not race.can_fork():
        return None
    from .. import limits
    return race.Fork("cbs_fast", instance, limits.memory_budget() // len(engines))


def _quick(engines, instance, options, deadline, report, fork=None):
    """The quick phase in process: ``(engine, result)`` of a proof within budgets of CPU work, or ``None``.

    Improved CBS first (:data:`QUICK_SECONDS`; with ``fork``, forked where that ends, see the
    module doc); where SAT is the :func:`favourite`, a fifth of that and :data:`QUICK_NODES`
    nodes, and then SAT for :data:`QUICK_SAT_SECONDS`, so that the many classroom maps SAT proves
    in a few hundredths of a second start no process.
    """
    sat_first = "sat" in engines and favourite(instance) == "sat"
    if "cbs_fast" in engines:
        from .cbs_fast import cbs_fast
        from .deadlines import on_cpu_budget
        budget = QUICK_SECONDS * (QUICK_SHARE_BEFORE_SAT if sat_first else 1)
        try:
            with on_cpu_budget(fork) if fork else contextlib.nullcontext():
                first = cbs_fast(instance, node_limit=None if fork else QUICK_NODES, time_limit=_left(deadline),
                                 cpu_limit=budget, **options.cbs_fast_keywords)
        except BaseException as error:
            if fork is not None and fork.child:
                fork.fail(error)           # the forked search's error goes to the race; never returns
            raise
        if fork is not None and fork.child:
            fork.answer(first)             # the forked search's result goes to the race; never returns
        report["cbs_fast (quick)"] = {"status": "forked" if fork is not None and fork.running else first.status.value,
                                      "seconds": round(first.runtime_s, 4)}
        if first.status is not Status.LIMIT:
            return "cbs_fast", first
    if sat_first:
        from .sat import sat
        found = sat(instance, objective="soc", robust=options.robust, time_limit=_left(deadline),
                    prefer_fewer_moves=options.prefer_fewer_moves, cpu_limit=QUICK_SAT_SECONDS)
        report["sat (quick)"] = {"status": found.status.value, "seconds": round(found.runtime_s, 4)}
        if found.status is not Status.LIMIT:
            return "sat", found
    return None


def _left(deadline: float | None) -> float | None:
    """Seconds until ``deadline`` (``None``: no limit), never negative."""
    return None if deadline is None else max(0.0, deadline - time.perf_counter())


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
