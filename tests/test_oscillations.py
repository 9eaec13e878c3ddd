"""Oscillation counting and removal: validity and cost kept, blocked waits left alone."""

from __future__ import annotations

import random

import pytest

from ozonav import maps
from ozonav.grid import Grid, Instance
from ozonav.oscillations import count_oscillations, find_oscillations, remove_oscillations
from ozonav.plan import cost, sum_of_costs
from ozonav.solvers.cbs import cbs
from ozonav.validate import is_valid, plan_findings

EXPERIMENT_MAPS = ["snake", "rotation", "swap", "ordering", "evacuation", "roundabout"]


def test_find_and_count():
    plan = [[(0, 0), (1, 0), (0, 0), (1, 0), (0, 0)], [(3, 0), (3, 1), (3, 1), (3, 0)]]
    assert find_oscillations(plan) == [(0, 1), (0, 2), (0, 3)]
    assert count_oscillations(plan) == 3
    assert count_oscillations([[(0, 0)], [(1, 0), (1, 0)]]) == 0


def test_repeated_oscillation_is_removed_in_passes():
    inst = Instance(Grid(2, 1), [(0, 0)], [(0, 0)])
    plan, removed = remove_oscillations(inst, [[(0, 0), (1, 0), (0, 0), (1, 0), (0, 0)]])
    assert plan == [[(0, 0)] * 5] and removed == 2
    assert count_oscillations(plan) == 0


T_MAP = Grid(3, 2, blocked={(0, 1), (2, 1)})  # a corridor (0,0)-(1,0)-(2,0) with a pocket (1,1)


def test_oscillation_needed_to_make_way_is_kept():
    # Agent 1 steps into the pocket so that agent 2 can pass along the corridor.
    inst = Instance(T_MAP, [(1, 0), (0, 0)], [(1, 0), (2, 0)])
    plan = [[(1, 0), (1, 1), (1, 0)], [(0, 0), (1, 0), (2, 0)]]
    assert is_valid(inst, plan) and count_oscillations(plan) == 1
    assert remove_oscillations(inst, plan) == (plan, 0)


def test_useless_dodge_is_removed():
    inst = Instance(T_MAP, [(1, 0), (0, 0)], [(1, 0), (0, 0)])
    plan = [[(1, 0), (1, 1), (1, 0)], [(0, 0)]]
    out, removed = remove_oscillations(inst, plan)
    assert removed == 1 and out == [[(1, 0)] * 3, [(0, 0)]]


def test_robust_removal_does_not_add_robustness_violations():
    # Classic-valid plan: agent 2 enters (1, 0) one step after agent 1 would wait there. Removing
    # the dodge is fine for k = 0 only when nobody is on (1, 0) at t=1 - here agent 2 is there at
    # t=2, so with k = 1 the wait would be followed too closely.
    inst = Instance(T_MAP, [(1, 0), (0, 0)], [(1, 1), (2, 0)])
    plan = [[(1, 0), (1, 1), (1, 0), (1, 1)], [(0, 0), (0, 0), (0, 0), (0, 0), (1, 0), (2, 0)]]
    assert is_valid(inst, plan)
    out0, removed0 = remove_oscillations(inst, plan)
    assert removed0 >= 1 and is_valid(inst, out0)
    late = [[(1, 0), (1, 1), (1, 0), (1, 1)], [(0, 0), (0, 0), (0, 0), (0, 0), (0, 0), (1, 0), (2, 0)]]
    for candidate in (plan, late):
        out, _ = remove_oscillations(inst, candidate, robust=1)
        before = len(plan_findings(inst, candidate, robust=1))
        assert len(plan_findings(inst, out, robust=1)) <= before


@pytest.mark.parametrize("seed", range(20))
def test_removal_keeps_validity_and_costs(seed):
    rng = random.Random(seed)
    w, h = rng.randint(3, 5), rng.randint(2, 4)
    grid = Grid(w, h, blocked={(rng.randrange(w), rng.randrange(h)) for _ in range(rng.randint(0, 3))})
    n = min(4, len(grid.cells) // 3)
    inst = Instance(grid, rng.sample(grid.cells, n), rng.sample(grid.cells, n))
    robust = seed % 2
    result = cbs(inst, robust=robust, time_limit=20)
    if not result.solved:
        return
    # put extra oscillations into waits (also the waits after arriving) where the plan stays valid
    plan = [list(p) + [p[-1]] * 3 for p in result.plan]
    injected = 0
    for agent in range(n):
        for t in range(1, len(plan[agent]) - 1):
            path = plan[agent]
            if not path[t - 1] == path[t] == path[t + 1]:
                continue
            for nxt in grid.neighbours(path[t]):
                trial = [list(p) for p in plan]
                trial[agent][t] = nxt
                if is_valid(inst, trial, robust=robust):
                    plan, injected = trial, injected + 1
                    break
    out, removed = remove_oscillations(inst, plan, robust=robust)
    assert plan_findings(inst, out, robust=robust) == []
    assert all(cost(b) <= cost(a) for a, b in zip(plan, out))
    assert [len(p) for p in out] == [len(p) for p in plan]
    # a wait never creates an oscillation and each removal takes away at least one
    assert count_oscillations(out) <= count_oscillations(plan) - removed
    assert removed >= 0 and (injected == 0 or removed >= 1)
    assert result.sum_of_costs <= sum_of_costs(out) <= sum_of_costs(plan)
    if count_oscillations(result.plan) == 0:
        # every injected oscillation can go back to the wait it replaced
        assert count_oscillations(out) == 0 and sum_of_costs(out) == result.sum_of_costs


@pytest.mark.parametrize("name, robust", [(n, k) for n in EXPERIMENT_MAPS for k in (0, 1)
                                          if (n, k) != ("evacuation", 1)])  # > 30 s for plain CBS
def test_experiment_maps_keep_only_needed_oscillations(name, robust):
    inst = maps.load(name)
    result = cbs(inst, robust=robust, prefer_fewer_moves=True, time_limit=30)
    assert result.solved
    assert result.sum_of_costs == cbs(inst, robust=robust, time_limit=30).sum_of_costs
    plan, _ = remove_oscillations(inst, result.plan, robust=robust)
    assert is_valid(inst, plan, robust=robust) and sum_of_costs(plan) == result.sum_of_costs
    # What is left is needed: a wait instead of any remaining oscillation breaks the plan. (The swap's
    # optimal plan keeps one; the prototype's hand-cleaned swap plan avoids it by other paths.)
    for agent, t in find_oscillations(plan):
        waited = [list(p) for p in plan]
        waited[agent][t] = waited[agent][t - 1]
        assert not is_valid(inst, waited, robust=robust), (agent, t)


def test_wrong_agent_count_is_refused():
    from ozonav.errors import PlanError
    with pytest.raises(PlanError):
        remove_oscillations(Instance(Grid(2, 1), [(0, 0)], [(1, 0)]), [])
