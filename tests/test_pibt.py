"""PIBT: every plan it returns is valid, it scales to hundreds of agents on open maps, and it is honest
about what it cannot do."""

from __future__ import annotations

import numpy as np
import pytest

from ozonav.exercises import random_instance
from ozonav.grid import Grid, Instance
from ozonav.solvers.pibt import pibt, pibt_step
from ozonav.validate import plan_findings


def random_open_instance(rng, width, height, agents, blocked=0.0):
    # Pillars only on odd-odd cells: the free cells stay connected.
    grid = Grid(width, height, blocked={(x, y) for y in range(1, height, 2) for x in range(1, width, 2)
                                        if rng.random() < blocked})
    free = list(grid.cells)
    starts = [free[i] for i in rng.permutation(len(free))[:agents]]
    goals = [free[i] for i in rng.permutation(len(free))[:agents]]
    return Instance(grid, starts, goals)


def test_valid_plans_on_many_random_instances():
    rng = np.random.default_rng(7)
    solved = 0
    for trial in range(200):
        inst = random_instance(rng, 5, 4, int(rng.integers(2, 7)))
        r = pibt(inst, seed=trial, max_steps=200)
        assert r.status.value in ("solved", "limit")
        if r.solved:
            solved += 1
            assert plan_findings(inst, r.plan) == [], (inst, r.plan)
            assert [p[0] for p in r.plan] == list(inst.starts)
            assert [p[-1] for p in r.plan] == list(inst.goals)
    assert solved > 120   # most small random instances are solved; the rest end at the limit


def test_every_step_is_conflict_free_even_when_the_run_fails():
    # A ring with 5 agents for 6 cells: crowded, yet no step may collide.
    grid = Grid(3, 2)
    inst = Instance(grid, [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1)], [(1, 1), (0, 0), (1, 0), (2, 0), (2, 1)])
    rng = np.random.default_rng(0)
    from ozonav.search import distance_table
    dist = [distance_table(grid, g) for g in inst.goals]
    here, prio = list(inst.starts), [0.1, 0.2, 0.3, 0.4, 0.5]
    plan = [[c] for c in here]
    for _ in range(30):
        here = pibt_step(inst, here, prio, dist, rng)
        for p, c in zip(plan, here):
            p.append(c)
    assert [f for f in plan_findings(Instance(grid, inst.starts, [p[-1] for p in plan]), plan)
            if f.kind in ("vertex", "swap", "bad_move")] == []


@pytest.mark.parametrize("agents", [100, 300])
def test_hundreds_of_agents_reach_their_goals_on_an_open_map(agents):
    inst = random_open_instance(np.random.default_rng(agents), 32, 32, agents, blocked=0.4)
    r = pibt(inst, seed=1)
    assert r.solved, r.reason
    assert plan_findings(inst, r.plan) == []


def test_same_seed_same_plan_other_seed_may_differ():
    inst = random_open_instance(np.random.default_rng(3), 8, 8, 20)
    assert pibt(inst, seed=5).plan == pibt(inst, seed=5).plan


def test_incomplete_where_agents_must_pass_in_a_corridor_it_stops_at_the_limit():
    # Solvable (a pocket), but greedy PIBT on this map may circle: it must end with "limit", never "unsolvable".
    inst = Instance(Grid(3, 1), [(0, 0), (2, 0)], [(2, 0), (0, 0)])
    r = pibt(inst, max_steps=40)
    assert r.status.value == "limit" and "not complete" in r.reason


def test_unreachable_goal_is_unsolvable():
    inst = Instance(Grid(3, 1, blocked={(1, 0)}), [(0, 0)], [(2, 0)])
    assert pibt(inst).status.value == "unsolvable"


def test_not_optimal_but_close_on_a_small_map():
    # A sanity bound against the optimum: PIBT is greedy, not arbitrary.
    from ozonav.solvers.cbs_fast import cbs_fast
    rng = np.random.default_rng(11)
    for _ in range(10):
        inst = random_open_instance(rng, 6, 6, 6)
        r, best = pibt(inst, seed=0), cbs_fast(inst, time_limit=10)
        if r.solved and best.solved:
            assert best.sum_of_costs <= r.sum_of_costs <= 3 * best.sum_of_costs + 10
