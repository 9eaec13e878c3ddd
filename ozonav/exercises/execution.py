"""Checker of notebook 08b: the type-2 edges of the action dependency graph, written by the student.

>>> check_dependencies(lambda plan: [])
not yet: you returned no edge; plan [[(2, 0), (1, 0), (1, 1)], [(2, 1), (1, 1), (0, 1)]] has 1.
  hint: an edge (i, k) -> (j, l): agent j's action l enters the cell that agent i's action k leaves, no earlier.
Verdict(False)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import PlanError
from ._common import SEED, _call, _verdict, random_instance
from ._guard import DEPENDENCIES


def _plans(count: int):
    from ..execution import action_graph
    from ..solvers.pibt import pibt
    rng = np.random.default_rng(SEED + 80)
    while count:
        instance = random_instance(rng, 3, 3, int(rng.integers(2, 5)), blocked=0.1, walls=0.0)
        r = pibt(instance, seed=int(rng.integers(1000)), max_steps=40)
        if not r.solved:
            continue
        try:
            graph = action_graph(r.plan)
        except PlanError:
            continue          # a rotation: no order exists
        if graph.edges:
            count -= 1
            yield r.plan, graph


def check_dependencies(fn: Callable[[list], object], *, trials: int = 30):
    """``fn(plan)``: the type-2 edges ``((i, k), (j, l))`` of the plan's ADG (actions = moves only)."""
    answers = []
    for plan, graph in _plans(trials):
        ok, got = _call(fn, [list(p) for p in plan], seconds=5, forbid=DEPENDENCIES,
                        cause=f"on plan {plan}: " "a loop that never reaches its end (an index never increased, or no bound).")
        if not ok:
            return _verdict(False, got, "call it like fn(plan) and return a list of ((i, k), (j, l)) pairs.")
        try:
            got = {((int(a[0]), int(a[1])), (int(b[0]), int(b[1]))) for a, b in got}
        except (TypeError, ValueError, IndexError):
            return _verdict(False, f"{got!r} is not a list of ((i, k), (j, l)) pairs.")
        answers.append((plan, graph, got))
    if not any(got for _, _, got in answers):
        plan, graph, _ = answers[0]
        return _verdict(False, f"you returned no edge; plan {plan} has {len(graph.edges)}.",
                        "an edge (i, k) -> (j, l): agent j's action l enters the cell that agent i's action k "
                        "leaves, no earlier.")
    for plan, graph, got in answers:
        expected = set(graph.edges)
        if got == expected:
            continue
        if got == {(b, a) for a, b in expected}:
            return _verdict(False, f"plan {plan}: your edges point backwards: the robot that *leaves* a cell "
                            "comes first, the one that enters it waits.",
                            "write (leaving action, entering action).")
        lost, extra = sorted(expected - got), sorted(got - expected)
        same_time = [e for e in lost if graph.actions[e[0][0]][e[0][1]].t == graph.actions[e[1][0]][e[1][1]].t]
        if same_time and not extra:
            a, b = same_time[0]
            return _verdict(False, f"plan {plan}: you miss {a} -> {b}: agent {b[0] + 1} enters the cell agent "
                            f"{a[0] + 1} leaves in the same step (it follows it); a late leader must hold it back.",
                            "use t_k <= t_l, not t_k < t_l.")
        what = (f"you miss {lost[:3]}" if lost else "") + ("; " if lost and extra else "") + \
            (f"{extra[:3]} are not dependencies" if extra else "")
        return _verdict(False, f"plan {plan}: {what}.", "actions are moves only (waits dropped), numbered from 0 "
                        "per agent; only pairs of different agents.")
    return _verdict(True, f"your edges equal ozonav.execution.action_graph on {trials} random plans.")


__all__ = ["check_dependencies"]
