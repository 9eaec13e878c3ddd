"""Plan validation: exact findings on tiny maps, seeded property tests against independent oracles."""

from __future__ import annotations

import json
import random
import re
from collections import deque

import pytest

from conftest import prioritized_plan, random_instance
from ozonav.errors import InvalidPlanError, PlanError
from ozonav.grid import Grid, Instance, wall
from ozonav.plan import padded, position
from ozonav.validate import KINDS, Finding, check_plan, is_valid, plan_findings

LINE = Instance(Grid(4, 1), starts=[(0, 0), (3, 0)], goals=[(3, 0), (0, 0)])
# 3x2 with a wall between (0,0) and (1,0) and a blocked (2,1)
WALLED = Instance(Grid(3, 2, blocked={(2, 1)}, walls={wall((0, 0), (1, 0))}), starts=[(0, 0)], goals=[(1, 0)])


def messages(instance, plan, **kw):
    return [str(f) for f in plan_findings(instance, plan, **kw)]


# --------------------------------------------------------------------------- each kind, exactly

def test_a_valid_plan_has_no_finding():
    inst = Instance(Grid(3, 2), [(0, 0), (2, 0)], [(2, 0), (0, 0)])
    plan = [[(0, 0), (1, 0), (2, 0)], [(2, 0), (2, 1), (1, 1), (0, 1), (0, 0)]]
    assert plan_findings(inst, plan) == [] and is_valid(inst, plan) and check_plan(inst, plan) is None


def test_vertex_conflict():
    (f,) = plan_findings(LINE, [[(0, 0), (1, 0), (2, 0), (3, 0)], [(3, 0), (2, 0), (2, 0), (1, 0), (0, 0)]])
    assert f == Finding("vertex", (0, 1), ((2, 0),), 2, "vertex conflict: agents 1 and 2 at (2, 0) at t=2")


def test_three_agents_in_one_cell_are_one_finding():
    inst = Instance(Grid(3, 3), [(1, 0), (0, 1), (2, 1)], [(1, 2), (2, 2), (0, 0)])
    plan = [[(1, 0), (1, 1), (1, 2)], [(0, 1), (1, 1), (1, 2), (2, 2)], [(2, 1), (1, 1), (0, 1), (0, 0)]]
    assert messages(inst, plan)[:2] == ["vertex conflict: agents 1, 2 and 3 at (1, 1) at t=1",
                                        "vertex conflict: agents 1 and 2 at (1, 2) at t=2"]


def test_swap_conflict():
    inst = Instance(Grid(2, 1), [(0, 0), (1, 0)], [(1, 0), (0, 0)])
    (f,) = plan_findings(inst, [[(0, 0), (1, 0)], [(1, 0), (0, 0)]])
    assert f == Finding("swap", (0, 1), ((0, 0), (1, 0)), 1,
                        "swap conflict: agents 1 and 2 swap (0, 0) <-> (1, 0) between t=0 and t=1")


def test_conflict_with_an_agent_parked_at_its_goal():
    inst = Instance(Grid(3, 2), [(0, 0), (2, 0)], [(1, 0), (0, 1)])
    # agent 1 is at its goal (1, 0) from t=1 on and its path ends; agent 2 walks through it at t=3
    plan = [[(0, 0), (1, 0)], [(2, 0), (2, 1), (2, 0), (1, 0), (0, 0), (0, 1)]]
    assert messages(inst, plan) == ["vertex conflict: agents 1 and 2 at (1, 0) at t=3"]


def test_wrong_start_and_goal():
    plan = [[(1, 0), (2, 0), (3, 0)], [(3, 0), (3, 0)]]
    assert messages(LINE, plan) == [
        "wrong start: agent 1 starts at (1, 0), its start is (0, 0)",
        "wrong goal: agent 2 ends at (3, 0) at t=1, its goal is (0, 0)",
        "vertex conflict: agents 1 and 2 at (3, 0) at t=2",
    ]
    assert [f.kind for f in plan_findings(LINE, plan)] == ["wrong_start", "wrong_goal", "vertex"]


@pytest.mark.parametrize("step, why", [
    ((1, 0), "through a wall"),
    ((-1, 0), "off the 3x2 grid"),
    ((2, 0), "a jump of 2 cells"),
    ((1, 1), "a jump of 2 cells"),
])
def test_bad_moves_say_why(step, why):
    plan = [[(0, 0), step, (0, 0), (0, 1), (1, 1), (1, 0)]]
    found = plan_findings(WALLED, plan)
    assert found[0].kind == "bad_move" and found[0].time == 1 and found[0].cells == ((0, 0), step)
    assert str(found[0]) == f"bad move: agent 1 moves (0, 0) -> {step} at t=1: {why}"


def test_move_into_a_blocked_cell():
    plan = [[(0, 0), (0, 1), (1, 1), (2, 1), (2, 0), (1, 0)]]
    assert messages(WALLED, plan) == ["bad move: agent 1 moves (1, 1) -> (2, 1) at t=3: into a blocked cell",
                                      "bad move: agent 1 moves (2, 1) -> (2, 0) at t=4: out of a cell that is not free"]


def test_robustness_forbids_following_and_looks_back_k_steps():
    inst = Instance(Grid(4, 1), [(1, 0), (0, 0)], [(3, 0), (2, 0)])
    follow = [[(1, 0), (2, 0), (3, 0)], [(0, 0), (1, 0), (2, 0)]]
    assert plan_findings(inst, follow) == []
    assert messages(inst, follow, robust=1) == [
        "1-robustness: agent 2 enters (1, 0) at t=1, agent 1 was there at t=0",
        "1-robustness: agent 2 enters (2, 0) at t=2, agent 1 was there at t=1"]
    gap = [[(1, 0), (2, 0), (3, 0)], [(0, 0), (0, 0), (1, 0), (2, 0)]]
    assert is_valid(inst, gap, robust=1) and not is_valid(inst, gap, robust=2)
    assert [f.agents for f in plan_findings(inst, gap, robust=2)] == [(1, 0), (1, 0)]
    assert all(f.kind == "robust" and f.time in (2, 3) for f in plan_findings(inst, gap, robust=2))


def test_robustness_does_not_repeat_a_vertex_or_swap_conflict():
    inst = Instance(Grid(2, 1), [(0, 0), (1, 0)], [(1, 0), (0, 0)])
    assert [f.kind for f in plan_findings(inst, [[(0, 0), (1, 0)], [(1, 0), (0, 0)]], robust=3)] == ["swap"]


def test_wrong_agent_count_and_empty_path():
    assert messages(LINE, [[(0, 0), (1, 0), (2, 0), (3, 0)]]) == ["the plan has 1 paths, the instance has 2 agents"]
    found = plan_findings(LINE, [[], [(3, 0), (2, 0), (1, 0), (0, 0)]])
    assert [(f.kind, f.agents) for f in found] == [("empty_path", (0,))]


def test_check_plan_raises_with_the_first_finding_and_all_of_them():
    plan = [[(1, 0), (2, 0), (3, 0)], [(3, 0), (3, 0)]]
    with pytest.raises(InvalidPlanError) as caught:
        check_plan(LINE, plan, source="p.json")
    assert str(caught.value) == "p.json: wrong start: agent 1 starts at (1, 0), its start is (0, 0) (and 2 more)"
    assert caught.value.findings == tuple(plan_findings(LINE, plan))


def test_to_json_is_json_with_agents_from_one():
    (f,) = plan_findings(LINE, [[(0, 0), (1, 0), (2, 0), (3, 0)], [(3, 0), (2, 0), (2, 0), (1, 0), (0, 0)]])
    data = json.loads(json.dumps(f.to_json()))
    assert data == {"kind": "vertex", "agents": [1, 2], "cells": [[2, 0]], "time": 2,
                    "message": "vertex conflict: agents 1 and 2 at (2, 0) at t=2"}


@pytest.mark.parametrize("plan, words", [
    ([[(0, 0), (1.5, 0)], [(3, 0)]], "agent 1, time 1: expected an [x, y] cell of two whole numbers, got [1.5, 0]"),
    ([[(0, 0)], "path"], "agent 2: the path must be a non-empty list"),
    ([[(0, 0), (True, 0)], [(3, 0)]], "agent 1, time 1"),
    ("plan", "a plan must be a list of paths"),
])
def test_unusable_plans_raise_plan_error(plan, words):
    with pytest.raises(PlanError, match=re.escape("p.json: " + words)):
        plan_findings(LINE, plan, source="p.json")


def test_negative_robust_is_a_value_error():
    with pytest.raises(ValueError, match="robust must be a whole number from 0 to 100, not -1"):
        plan_findings(LINE, [[(0, 0)], [(3, 0)]], robust=-1)


def test_lists_as_cells_are_accepted():
    assert is_valid(LINE, [[[0, 0], [0, 0]], [[3, 0]]]) is False                # wrong goals, but readable
    assert {f.kind for f in plan_findings(LINE, [[[0, 0]], [[3, 0]]])} == {"wrong_goal"}


# --------------------------------------------------------------------------- seeded properties

def _valid_cases(count, **options):
    """(seed, instance, plan) for seeded random instances where prioritized planning succeeds."""
    cases = []
    for seed in range(count):
        inst = random_instance(random.Random(seed), **options)
        plan = prioritized_plan(inst, seed=seed)
        if plan is not None:
            cases.append((seed, inst, plan))
    return cases


CASES = _valid_cases(120)
MULTI = [c for c in CASES if c[1].num_agents >= 2 and max(map(len, c[2])) >= 2]


def test_enough_random_cases_to_mean_something():
    assert len(CASES) >= 100 and len(MULTI) >= 40


def _vertex_swap_oracle(plan):
    """Pairs in vertex or swap conflict, by brute force over padded paths."""
    paths = padded(plan)
    found = set()
    for t in range(len(paths[0])):
        for i in range(len(paths)):
            for j in range(i + 1, len(paths)):
                if paths[i][t] == paths[j][t]:
                    found.add(("vertex", i, j, t))
                if t and paths[i][t] == paths[j][t - 1] and paths[j][t] == paths[i][t - 1] \
                        and paths[i][t] != paths[i][t - 1]:
                    found.add(("swap", i, j, t))
    return found


def _reported_pairs(findings):
    pairs = set()
    for f in findings:
        if f.kind in ("vertex", "swap"):
            pairs |= {(f.kind, a, b, f.time) for a in f.agents for b in f.agents if a < b}
    return pairs


@pytest.mark.parametrize("seed, inst, plan", CASES, ids=[f"seed{c[0]}" for c in CASES])
def test_random_valid_plans_pass_also_with_trailing_waits(seed, inst, plan):
    assert plan_findings(inst, plan) == []
    assert is_valid(inst, padded(plan, max(map(len, plan), default=0) + 3))


@pytest.mark.parametrize("k", [1, 2, 3])
def test_robustness_agrees_with_the_pairwise_definition(k):
    # For conflict-free plans, k-robust <=> no i != j, t, 1 <= d <= k with pos_i(t) == pos_j(t - d).
    robust_count = 0
    for _, inst, plan in CASES:
        horizon = max(map(len, plan), default=0)
        oracle = not any(position(plan[i], t) == position(plan[j], t - d)
                         for i in range(len(plan)) for j in range(len(plan)) if i != j
                         for t in range(horizon + k) for d in range(1, k + 1) if t - d >= 0)
        assert is_valid(inst, plan, robust=k) == oracle
        robust_count += oracle
    assert 0 < robust_count < len(CASES)                    # both answers occur


def _free_cells_far_from(inst, cell, distance):
    return [c for c in inst.grid.cells if abs(c[0] - cell[0]) + abs(c[1] - cell[1]) >= distance]


def _bfs_path(grid, a, b):
    parents, queue = {a: None}, deque([a])
    while queue:
        c = queue.popleft()
        if c == b:
            path = []
            while c is not None:
                path.append(c)
                c = parents[c]
            return path[::-1]
        for n in grid.neighbours(c):
            if n not in parents:
                parents[n] = c
                queue.append(n)
    return None


def _mutations(rng, inst, plan):
    """Yield (kind, must-appear predicate, mutated plan) for every mutation that applies."""
    k = len(plan)
    i = rng.randrange(k)
    p = [list(path) for path in plan]
    others = [c for c in inst.grid.cells if c != inst.starts[i]]
    if others:
        q = [list(path) for path in plan]
        q[i][0] = rng.choice(others)
        yield "wrong_start", lambda f: f.agents == (i,), q
    ns = inst.grid.neighbours(inst.goals[i])
    if ns:
        q = [list(path) for path in plan]
        q[i].append(rng.choice(ns))
        yield "wrong_goal", lambda f: f.agents == (i,), q
    t = rng.randrange(1, len(p[i]) + 1)
    far = _free_cells_far_from(inst, p[i][t - 1], 2)
    if far:
        q = [list(path) for path in plan]
        q[i].insert(t, rng.choice(far))
        yield "bad_move", lambda f: f.time == t and "jump" in f.message, q
    q = [list(path) for path in plan]
    q[i].insert(t, (-1, p[i][t - 1][1]))
    yield "bad_move", lambda f: f.time == t and "off the" in f.message, q
    x, y = p[i][t - 1]
    for dx, dy in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        n = (x + dx, y + dy)
        if n in inst.grid.blocked:
            q = [list(path) for path in plan]
            q[i].insert(t, n)
            yield "bad_move", lambda f, n=n: f.time == t and f.cells[1] == n and "blocked" in f.message, q
        elif wall((x, y), n) in inst.grid.walls:
            q = [list(path) for path in plan]
            q[i].insert(t, n)
            yield "bad_move", lambda f, n=n: f.time == t and f.cells[1] == n and "wall" in f.message, q
    q = [list(path) for path in plan]
    del q[rng.randrange(k)]
    yield "wrong_agent_count", lambda f: f.agents == (), q
    q = [list(path) for path in plan]
    q[i] = []
    yield "empty_path", lambda f: f.agents == (i,), q
    if k < 2:
        return
    j = rng.choice([a for a in range(k) if a != i])
    detour = _bfs_path(inst.grid, inst.goals[j], inst.goals[i])
    if detour:                                             # j ends on i's goal, where i is parked
        q = [list(path) for path in plan]
        q[j] = q[j] + detour[1:]
        end = max(len(q[i]), len(q[j])) - 1
        yield "vertex", lambda f: {i, j} <= set(f.agents) and f.time == end, q
    moving = [s for s in range(1, len(p[i])) if p[i][s] != p[i][s - 1]]
    if moving:
        s = rng.choice(moving)
        a, b = p[i][s - 1], p[i][s]
        q = padded([list(path) for path in plan])
        q[j][s - 1], q[j][s] = b, a
        yield "swap", lambda f: set(f.agents) == {i, j} and f.time == s, q
        q = padded([list(path) for path in plan])
        if q[j][s - 1] not in (a, b):
            q[j][s] = a                                     # j enters a just as i leaves it
            yield "robust", lambda f: f.agents == (j, i) and f.time == s, q


@pytest.mark.parametrize("seed, inst, plan", CASES, ids=[f"seed{c[0]}" for c in CASES])
def test_every_mutation_is_flagged_with_its_kind(seed, inst, plan):
    if not plan:
        return
    rng = random.Random(seed)
    for kind, expected, mutated in _mutations(rng, inst, plan):
        robust = 1 if kind == "robust" else 0
        found = plan_findings(inst, mutated, robust=robust)
        assert any(f.kind == kind and expected(f) for f in found), (kind, mutated, [str(f) for f in found])
        assert not is_valid(inst, mutated, robust=robust)
        with pytest.raises(InvalidPlanError):
            check_plan(inst, mutated, robust=robust)
        if kind != "wrong_agent_count":
            # vertex and swap findings are exactly the brute-force pairs
            live = [path for path in mutated if path]
            if len(live) == len(mutated):
                assert _reported_pairs(found) == _vertex_swap_oracle(mutated)


def test_mutations_cover_every_kind():
    seen = set()
    for seed, inst, plan in MULTI:
        seen |= {kind for kind, _, _ in _mutations(random.Random(seed), inst, plan)}
    assert seen == set(KINDS)


@pytest.mark.parametrize("seed, inst, plan", MULTI[:30], ids=[f"seed{c[0]}" for c in MULTI[:30]])
def test_findings_are_deterministic_and_ordered(seed, inst, plan):
    rng = random.Random(seed)
    for _, _, mutated in _mutations(rng, inst, plan):
        first, again = plan_findings(inst, mutated, robust=2), plan_findings(inst, mutated, robust=2)
        assert first == again
        times = [-1 if f.time is None else f.time for f in first]
        assert times == sorted(times)
