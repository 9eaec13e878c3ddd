"""Prioritized planning: valid plans, the order matters, and a failure is reported as what it is."""

from __future__ import annotations

from itertools import permutations

import numpy as np
import pytest

from ozonav.exercises import random_instance
from ozonav.grid import Grid, Instance
from ozonav.solvers.cbs import cbs
from ozonav.solvers.prioritized import fails_in_every_order, prioritized
from ozonav.validate import is_valid

#: Prioritized planning fails in both orders, CBS solves it (notebook 03b ends with it).
BLOCKING = Instance(Grid(4, 2, blocked={(2, 0)}), starts=[(1, 1), (3, 1)], goals=[(3, 0), (2, 1)])
#: Agent 0 sits on its goal, next to agent 1's way: planned second, agent 0 is pushed off it.
ORDER = Instance(Grid(3, 2), starts=[(1, 0), (0, 0)], goals=[(1, 0), (1, 1)])


def test_every_plan_is_valid_and_first_agent_takes_a_shortest_path():
    rng = np.random.default_rng(7)
    solved = 0
    for _ in range(30):
        inst = random_instance(rng, 4, 3, 3)
        for order in ([0, 1, 2], [2, 1, 0]):
            r = prioritized(inst, order=order)
            if r.solved:
                solved += 1
                assert is_valid(inst, r.plan)
                first = order[0]
                assert len(r.plan[first]) - 1 == cbs(Instance(inst.grid, [inst.starts[first]], [inst.goals[first]])).sum_of_costs
                assert r.sum_of_costs >= cbs(inst).sum_of_costs          # never better than optimal
            else:
                assert r.status.value == "limit" and r.plan is None
    assert solved > 40


def test_order_matters():
    a, b = prioritized(ORDER, order=[0, 1]), prioritized(ORDER, order=[1, 0])
    assert (a.sum_of_costs, b.sum_of_costs) == (2, 4)
    assert a.plan[0] == [(1, 0)] and b.plan[0] != [(1, 0)]


def test_failure_is_honest_and_cbs_solves_it():
    for order in permutations(range(2)):
        r = prioritized(BLOCKING, order=order)
        assert r.status.value == "limit" and r.plan is None
        assert "incomplete" in r.reason and f"agent {order[1] + 1} finds no path" in r.reason
        assert r.stats["failed_agent"] == order[1]
    assert fails_in_every_order(BLOCKING)
    best = cbs(BLOCKING)
    assert best.solved and is_valid(BLOCKING, best.plan) and best.sum_of_costs == 11


def test_bad_order_is_an_error():
    with pytest.raises(ValueError, match="each of the 2 agents"):
        prioritized(ORDER, order=[0, 0])


def test_deterministic():
    assert prioritized(BLOCKING.with_agents(1)).plan == prioritized(BLOCKING.with_agents(1)).plan
