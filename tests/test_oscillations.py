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


def test_printed_oscillations_number_agents_as_the_messages_do():
    # Regression: notebooks 06 and 07 printed [(1, 3)], a code index, beside "agent 2" of the
    # same plan. Printed, agents count from 1 (validate, the display); as data, from 0.
    from ozonav.display.live import plan_warnings
    plan = [[(3, 0), (3, 1)], [(0, 0), (1, 0), (0, 0)]]
    found = find_oscillations(plan)
    assert str(found) == "[agent 2 at t=1]" and plan_warnings(plan)[0].startswith("agent 2 turns back")
    assert found == [(1, 1)] and plan[found[0].agent][found[0].t] == (1, 0)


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


def _all_plans_of_cost(instance: Instance, soc: int, horizon: int) -> list:
    """Every plan (paths of ``horizon + 1`` cells) with sum of costs ``soc``: an independent search."""
    grid, goals = instance.grid, instance.goals
    dist = [{c: abs(c[0] - g[0]) + abs(c[1] - g[1]) for c in grid.cells} for g in goals]  # a lower bound
    found = []

    def bound(paths):
        t = len(paths[0]) - 1
        total = 0
        for i, p in enumerate(paths):
            if p[-1] == goals[i]:
                k = t
                while k > 0 and p[k - 1] == goals[i]:
                    k -= 1
                total += k
            else:
                total += t + dist[i][p[-1]]
        return total

    def extend(paths):
        if bound(paths) > soc:
            return
        if len(paths[0]) == horizon + 1:
            if all(p[-1] == g for p, g in zip(paths, goals)) and sum_of_costs(paths) == soc:
                found.append([list(p) for p in paths])
            return
        options = [[p[-1], *grid.neighbours(p[-1])] for p in paths]
        for a in options[0]:
            for b in options[1]:
                if a == b or (a == paths[1][-1] and b == paths[0][-1]):
                    continue
                extend([paths[0] + [a], paths[1] + [b]])

    extend([[instance.starts[0]], [instance.starts[1]]])
    return found


def test_every_optimal_narrow_corridor_plan_turns_back_without_a_wait():
    inst = maps.load("narrow_corridor")
    optimum = cbs(inst).sum_of_costs
    assert optimum == 11
    optimal = _all_plans_of_cost(inst, optimum, horizon=8)
    assert optimal and all(plan_findings(inst, p) == [] for p in optimal)
    assert all(count_oscillations(remove_oscillations(inst, p)[0]) >= 1 for p in optimal)


def test_wait_before_turning_back_gives_the_robot_friendly_corridor_plan():
    from ozonav.maneuvers import maneuver_report
    from ozonav.oscillations import wait_before_turning_back
    from ozonav.solvers.cbs_fast import cbs_fast
    inst = maps.load("narrow_corridor")
    plan = cbs_fast(inst).plan
    assert count_oscillations(plan) == 1 and remove_oscillations(inst, plan)[1] == 0
    friendly, changed = wait_before_turning_back(inst, plan)
    assert changed == 1 and is_valid(inst, friendly) and count_oscillations(friendly) == 0
    assert sum_of_costs(friendly) == sum_of_costs(plan) + 1                 # one step more
    assert maneuver_report(friendly).total.color_codes == 1                  # where the U-turn code shows
    # No plan of the optimal cost is free of turn-backs: 12 is the least a robot can drive.
    assert not [p for p in _all_plans_of_cost(inst, 11, horizon=8) if count_oscillations(p) == 0]
    assert [p for p in _all_plans_of_cost(inst, 12, horizon=8) if count_oscillations(p) == 0]


def test_wait_before_turning_back_keeps_validity_on_random_plans(plan_for, make_instance):
    from ozonav.oscillations import wait_before_turning_back
    rng = random.Random(7)
    checked = 0
    for _ in range(80):
        inst = make_instance(rng, max_side=5, max_agents=3)
        plan = plan_for(inst)
        if plan is None:
            continue
        # Oscillations into neighbours wherever an agent waits and the plan stays valid.
        plan = [list(p) + [p[-1]] * 2 for p in plan]
        for agent, path in enumerate(plan):
            for t in range(1, len(path) - 1):
                if path[t - 1] == path[t] == path[t + 1]:
                    for nxt in inst.grid.neighbours(path[t]):
                        trial = [list(p) for p in plan]
                        trial[agent][t] = nxt
                        if is_valid(inst, trial):
                            plan = trial
                            break
        removed, _ = remove_oscillations(inst, plan)
        out, changed = wait_before_turning_back(inst, plan)
        assert is_valid(inst, out)
        assert count_oscillations(out) + changed == count_oscillations(removed)
        assert sum_of_costs(out) <= sum_of_costs(removed) + changed
        checked += 1
    assert checked > 20
