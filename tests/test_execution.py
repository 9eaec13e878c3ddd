"""The action dependency graph: collision-free, order-keeping execution under random delays."""

from __future__ import annotations

import numpy as np
import pytest

from ozonav.errors import PlanError
from ozonav.execution import (action_graph, delay_summary, execute_adg, execute_timed, random_delays,
                              visit_order)
from ozonav.exercises import random_instance
from ozonav.grid import Grid, Instance
from ozonav.plan import trimmed
from ozonav.solvers.cbs_fast import cbs_fast
from ozonav.validate import plan_findings


def solved_instances(count, seed=4):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        inst = random_instance(rng, 5, 4, int(rng.integers(2, 6)))
        r = cbs_fast(inst, node_limit=500)
        if r.solved:
            try:
                out.append((inst, r.plan, action_graph(r.plan)))
            except PlanError:
                pass  # a rotation: tested below
    return out


CASES = solved_instances(40)


def test_without_delays_adg_execution_is_the_plan():
    for _inst, plan, g in CASES:
        assert execute_adg(g) == [trimmed(p) for p in plan]


@pytest.mark.parametrize("p", [0.1, 0.3, 0.6])
def test_adg_execution_never_collides_and_keeps_the_order(p):
    for k, (inst, plan, g) in enumerate(CASES):
        delays = random_delays(inst.num_agents, 200, p=p, seed=k)
        trace = execute_adg(g, delays)
        assert plan_findings(inst, trace) == [], (plan, trace)
        assert visit_order(trace) == visit_order(plan)
        assert delay_summary(plan, trace)["executed_makespan"] >= delay_summary(plan, plan)["executed_makespan"]


def test_timed_execution_collides_where_the_adg_does_not():
    collided = 0
    for k, (inst, plan, g) in enumerate(CASES):
        delays = random_delays(inst.num_agents, 200, p=0.3, seed=k)
        if plan_findings(inst, execute_timed(plan, delays)):
            collided += 1
        assert plan_findings(inst, execute_adg(g, delays)) == []
    assert collided >= 5   # many of these plans collide once robots slip


def test_a_follower_waits_for_the_robot_ahead():
    # Agent 2 drives ahead of agent 1 along a row; agent 2 slips at ticks 0 and 1.
    plan = [[(0, 0), (1, 0), (2, 0)], [(1, 0), (2, 0), (3, 0)]]
    inst = Instance(Grid(4, 1), [(0, 0), (1, 0)], [(2, 0), (3, 0)])
    delays = np.array([[False] * 6, [True, True] + [False] * 4])
    timed = execute_timed(plan, delays)
    assert plan_findings(inst, timed)[0].kind == "vertex"
    adg = execute_adg(action_graph(plan), delays)
    assert plan_findings(inst, adg) == []
    assert adg == [[(0, 0), (0, 0), (0, 0), (1, 0), (2, 0)], [(1, 0), (1, 0), (1, 0), (2, 0), (3, 0)]]


def test_type_two_edges_point_from_leaving_to_entering():
    g = action_graph([[(0, 0), (1, 0)], [(1, 0), (1, 1)]])
    assert g.edges == (((1, 0), (0, 0)),)
    assert str(g.actions[1][0]) == "agent 2: (1, 0)->(1, 1) at t=0"
    assert sorted(g.graph().edges) == [((1, 0), (0, 0))]


def test_a_rotation_cannot_be_executed_in_order():
    # Four agents rotate around a 2x2 block in one step: each waits for the next one.
    cycle = [(0, 0), (1, 0), (1, 1), (0, 1)]
    plan = [[cycle[i], cycle[(i + 1) % 4]] for i in range(4)]
    with pytest.raises(PlanError, match="cycle"):
        action_graph(plan)


def test_delays_are_seeded_and_checked():
    assert (random_delays(3, 10, p=0.5, seed=1) == random_delays(3, 10, p=0.5, seed=1)).all()
    with pytest.raises(ValueError):
        random_delays(1, 1, p=1.0, seed=0)
