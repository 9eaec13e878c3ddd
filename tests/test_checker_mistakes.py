"""What makes the checkers reliable in class: a student's code that never ends is interrupted and
told the usual cause, and an answer that calls the library function it should replace fails.
Also the faulty answers of docs/CHECKERS.md that need more than a line."""

from __future__ import annotations

import heapq
import threading
import time
import types
from itertools import count

import pytest

from ozonav import exercises as ex
from ozonav.exercises import _common, spacetime
from ozonav.exercises._guard import Spent, limited
from ozonav.exercises.cbs import check_cbs
from ozonav.plan import cost, position, sum_of_costs
from ozonav.search import space_time_astar
from ozonav.solvers.cbs import split


# --- faulty answers ------------------------------------------------------------------------------

def uncapped_space_time_astar(grid, start, goal, constraints):
    """Right where a path exists; no time cap and no reachability test: endless where none does."""
    from test_exercises_course import make_space_time_astar
    return make_space_time_astar(capped=False)(grid, start, goal, constraints)


def _cbs(instance, *, keep_parent=True, both_children=True):
    from test_exercises_cbs import my_first_conflict, my_split

    def replan(agent, constraints):
        return space_time_astar(instance.grid, instance.starts[agent], instance.goals[agent],
                                constraints=constraints, agent=agent, max_time=30)
    root = [replan(i, ()) for i in range(instance.num_agents)]
    tie = count()
    OPEN = [(sum_of_costs(root), next(tie), (), root)]
    while OPEN:
        _, _, constraints, plan = heapq.heappop(OPEN)
        conflict = my_first_conflict(plan)
        if conflict is None:
            return plan
        for agent, new in my_split(conflict)[: 2 if both_children else 1]:
            kept = constraints + (new,) if keep_parent else (new,)
            path = replan(agent, kept)
            if path is not None:
                child = plan[:agent] + [path] + plan[agent + 1:]
                heapq.heappush(OPEN, (sum_of_costs(child), next(tie), kept, child))
    return None


def endless_cbs(instance):
    """Children that keep only their own new constraint: the tree never closes."""
    return _cbs(instance, keep_parent=False)


def one_child_cbs(instance):
    """Only the first agent of a conflict is constrained: the tree runs out on a solvable map."""
    return _cbs(instance, both_children=False)


def k_robust(*, window=0, vertex=True, vanish=False, wrap=False, one_way=False):
    """The lesson's is_k_robust; each flag one classic mistake."""
    def at(p, t):
        if vanish and t >= len(p):
            return None                                 # the agent has left the map
        return p[t] if wrap and t < 0 else position(p, t)

    def is_k_robust(plan, k):
        horizon = max(len(p) for p in plan)
        for t in range(horizon):
            for i, p in enumerate(plan):
                for j, q in enumerate(plan):
                    if i == j or (one_way and j < i):
                        continue
                    if vertex and i < j and at(p, t) is not None and at(p, t) == at(q, t):
                        return False
                    if t and at(p, t) is not None and at(p, t) != at(p, t - 1):
                        first = t - k if wrap else max(0, t - k - window)
                        if any(at(q, s) == at(p, t) for s in range(first, t)):
                            return False
        return True
    return is_k_robust


def cardinal(node, replan, c) -> bool:
    return all((p := replan(a, node.constraints + new)) is None or cost(p) > cost(node.paths[a]) for a, new in split(c))


def matching_h(node, replan):
    """The lesson's h: a greedy matching of cardinal conflicts (each agent at most once)."""
    used, total = set(), 0
    for c in node.conflicts:
        if c.a1 not in used and c.a2 not in used and cardinal(node, replan, c):
            used |= {c.a1, c.a2}
            total += 1
    return total


# --- budgets -------------------------------------------------------------------------------------

def test_budget_interrupts_a_pure_python_loop_even_if_it_swallows_the_interrupt():
    def swallowing():
        while True:
            try:
                while True:
                    pass
            except BaseException:
                pass
    began = time.monotonic()
    ok, said = _common._call(swallowing, seconds=0.3, cause="a loop with no end.")
    assert not ok and said == "your function did not finish within 0.3 s: a loop with no end."
    assert time.monotonic() - began < 3


def test_budget_outside_the_main_thread_uses_a_trace_hook():
    caught = []

    def endless():
        while True:
            pass

    def worker():
        try:
            with limited(0.2):
                endless()                   # student code: a frame the trace hook sees
        except Spent:
            caught.append(True)
    thread = threading.Thread(target=worker, daemon=True)
    thread.start()
    thread.join(5)
    assert caught and not thread.is_alive()


def test_budget_leaves_no_timer_behind():
    import signal
    ok, value = _common._call(lambda: 42, seconds=5)
    assert ok and value == 42
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_uncapped_space_time_astar_is_told_why_it_hangs(capsys, monkeypatch):
    monkeypatch.setattr(spacetime, "SECONDS", 0.5)
    assert not ex.check_space_time_astar(uncapped_space_time_astar)
    out = capsys.readouterr().out
    assert "did not finish within 0.5 s" in out and "where no path exists" in out
    assert "the states (cell, t) never run out" in out


def test_endless_cbs_is_told_the_usual_cause(capsys, monkeypatch):
    monkeypatch.setattr(_common, "CALL_SECONDS", 0.5)
    assert not check_cbs(endless_cbs)
    out = capsys.readouterr().out
    assert "did not finish within 0.5 s" in out and "drop their parent's constraints" in out


# --- delegation ----------------------------------------------------------------------------------

def _copy(fn):
    clone = types.FunctionType(fn.__code__, fn.__globals__, "mine", fn.__defaults__, fn.__closure__)
    clone.__kwdefaults__ = fn.__kwdefaults__
    return clone


ALIAS = space_time_astar
CLONE = _copy(space_time_astar)


def _by_alias(grid, s, g, c):
    return ALIAS(grid, s, g, constraints=c)


def _by_clone(grid, s, g, c):
    return CLONE(grid, s, g, constraints=c)


def _by_default(grid, s, g, c, _search=space_time_astar):
    return _search(grid, s, g, constraints=c)


def _by_module(grid, s, g, c):
    import ozonav.search as library
    try:
        return library.space_time_search(grid, s, g, constraints=c).path
    except BaseException:                   # hiding the stub's exception does not help
        return None


def _by_helper(grid, s, g, c):
    return _by_alias(grid, s, g, c)


@pytest.mark.parametrize("answer", [space_time_astar, _by_alias, _by_clone, _by_default, _by_module, _by_helper],
                         ids=["itself", "alias", "clone", "default", "module", "helper"])
def test_delegating_to_the_library_fails(answer, capsys):
    assert not ex.check_space_time_astar(answer)
    out = capsys.readouterr().out
    assert "calls the library's ozonav.search.space_time" in out and "write it yourself" in out


def test_guard_restores_the_library():
    import ozonav.search as library
    before = library.space_time_astar
    ex.check_space_time_astar(_by_alias)
    assert library.space_time_astar is before and ALIAS is before


# --- the Duckietown test -------------------------------------------------------------------------

def test_the_students_own_plan_drives_the_simulated_robots(capsys):
    from ozonav import maps
    from ozonav.exercises.drive import drive_your_plan
    from test_exercises_cbs import my_cbs
    assert drive_your_plan(maps.load("ordering"), my_cbs)
    assert "every robot reached its goal" in capsys.readouterr().out
    assert not drive_your_plan(maps.load("narrow_corridor"), my_cbs)     # optimal, turns back without a wait
    out = capsys.readouterr().out
    assert "lost_line" in out and "wait_before_turning_back" in out          # what lesson 04 says
    assert not drive_your_plan(maps.load("ordering"), lambda instance: None)
    assert "returned no plan" in capsys.readouterr().out


def test_guard_leaves_other_threads_the_real_function():
    from ozonav.exercises._guard import SEARCH, guarded
    from ozonav.grid import Grid
    import ozonav.search as library
    got, calls = [], []

    def other_thread():
        got.append(library.space_time_astar(Grid(2, 1), (0, 0), (1, 0)))
    with guarded(lambda: None, SEARCH, calls):
        thread = threading.Thread(target=other_thread)
        thread.start()
        thread.join(10)
    assert got == [[(0, 0), (1, 0)]] and calls == []
