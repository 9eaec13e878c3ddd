"""Notebook 04's checkers: the model solution passes, typical wrong answers get the feedback they need,
and trivial answers are rejected. The model solution here is the one in lessons/04."""

from __future__ import annotations

import heapq
from itertools import count

from ozonav.exercises import check_split
from ozonav.exercises.cbs import check_cbs, check_first_conflict
from ozonav.plan import position, sum_of_costs
from ozonav.search import EdgeConstraint, VertexConstraint, space_time_astar
from ozonav.solvers.cbs import Conflict


# --- the model solution (lessons/04-conflict-based-search.md) ------------------------------------

def my_first_conflict(plan):
    horizon = max(len(p) for p in plan)
    for t in range(horizon):
        for i in range(len(plan)):
            for j in range(i + 1, len(plan)):
                if position(plan[i], t) == position(plan[j], t):
                    return Conflict("vertex", i, j, position(plan[i], t), t, t)
        for i in range(len(plan)):
            for j in range(i + 1, len(plan)):
                if t > 0 and position(plan[i], t - 1) == position(plan[j], t) != position(plan[i], t) \
                        == position(plan[j], t - 1):
                    return Conflict("swap", i, j, position(plan[i], t - 1), t - 1, t - 1, position(plan[i], t))
    return None


def my_split(c):
    if c.kind == "swap":
        return [(c.a1, EdgeConstraint(c.a1, c.cell, c.to_cell, c.t1)),
                (c.a2, EdgeConstraint(c.a2, c.to_cell, c.cell, c.t1))]
    return [(c.a1, VertexConstraint(c.a1, c.cell, c.t1)), (c.a2, VertexConstraint(c.a2, c.cell, c.t1))]


def my_cbs(instance, *, pop=heapq.heappop, push=heapq.heappush):
    def replan(agent, constraints):
        return space_time_astar(instance.grid, instance.starts[agent], instance.goals[agent],
                                constraints=constraints, agent=agent)
    root = [replan(i, ()) for i in range(instance.num_agents)]
    tie = count()
    OPEN = [(sum_of_costs(root), next(tie), (), root)]
    while OPEN:
        _, _, constraints, plan = pop(OPEN)
        conflict = my_first_conflict(plan)
        if conflict is None:
            return plan
        for agent, new in my_split(conflict):
            path = replan(agent, constraints + (new,))
            if path is not None:
                child = plan[:agent] + [path] + plan[agent + 1:]
                push(OPEN, (sum_of_costs(child), next(tie), constraints + (new,), child))
    return None


def said(capsys):
    return capsys.readouterr().out


# --- check_split ------------------------------------------------------------------------------------

VERTEX = Conflict("vertex", 0, 1, (3, 1), 4, 4)
SWAP = Conflict("swap", 0, 2, (1, 0), 2, 2, (1, 1))


def test_split_right(capsys):
    assert check_split(VERTEX, [VertexConstraint(0, (3, 1), 4), VertexConstraint(1, (3, 1), 4)])
    assert check_split(SWAP, [EdgeConstraint(0, (1, 0), (1, 1), 2), EdgeConstraint(2, (1, 1), (1, 0), 2)])
    assert said(capsys).startswith("right:")


def test_split_wrong_direction_is_named(capsys):
    assert not check_split(SWAP, [EdgeConstraint(0, (1, 0), (1, 1), 2), EdgeConstraint(2, (1, 0), (1, 1), 2)])
    assert "direction: agent 2 moves (1, 1) -> (1, 0)" in said(capsys)


def test_split_arrival_time_on_an_edge_is_named(capsys):
    assert not check_split(SWAP, [EdgeConstraint(0, (1, 0), (1, 1), 3), EdgeConstraint(2, (1, 1), (1, 0), 3)])
    assert "time: agent 0 should be constrained at t=2 (an edge constraint carries the time the move starts)" \
        in said(capsys)


def test_split_agents_counted_from_one_is_named(capsys):
    assert not check_split(VERTEX, [VertexConstraint(1, (3, 1), 4), VertexConstraint(2, (3, 1), 4)])
    assert "agent index: the conflict is between agents 1 and 2, which are 0 and 1 in code" in said(capsys)


def test_split_vertex_constraints_for_a_swap_are_named(capsys):
    assert not check_split(SWAP, [VertexConstraint(0, (1, 1), 3), VertexConstraint(2, (1, 0), 3)])
    assert "a swap conflict needs EdgeConstraints" in said(capsys)


def test_split_trivial_and_half_answers_rejected(capsys):
    assert not check_split(VERTEX, [])
    assert "give 2, you gave 0" in said(capsys)
    assert not check_split(VERTEX, [VertexConstraint(0, (3, 1), 4)])
    assert "give 2, you gave 1" in said(capsys)
    assert not check_split(VERTEX, None)
    assert "give a list of constraints" in said(capsys)


# --- check_first_conflict -----------------------------------------------------------------------------

def test_first_conflict_right(capsys):
    assert check_first_conflict(my_first_conflict)
    assert said(capsys).startswith("right:")


def test_first_conflict_without_swaps_is_told_about_swaps(capsys):
    def vertex_only(plan):
        c = my_first_conflict(plan)
        return c if c is None or c.kind == "vertex" else None
    assert not check_first_conflict(vertex_only)
    assert "you found no conflict, but there is swap conflict" in said(capsys)


def test_first_conflict_swap_timed_by_arrival_is_told_the_convention(capsys):
    def arrival_time(plan):
        c = my_first_conflict(plan)
        if c is not None and c.kind == "swap":
            return Conflict("swap", c.a1, c.a2, c.cell, c.t1 + 1, c.t1 + 1, c.to_cell)
        return c
    assert not check_first_conflict(arrival_time)
    assert "t1 of a swap is the time the agents leave" in said(capsys)


def test_first_conflict_that_forgets_agents_at_their_goals_is_told(capsys):
    def only_while_moving(plan):
        # compares p[t] only while both paths last: misses an agent standing on its goal
        shorter = [[p[t] for t in range(len(p))] for p in plan]
        for t in range(min(len(p) for p in shorter)):
            for i in range(len(plan)):
                for j in range(i + 1, len(plan)):
                    if shorter[i][t] == shorter[j][t]:
                        return Conflict("vertex", i, j, shorter[i][t], t, t)
        return my_first_conflict([p[:min(len(q) for q in plan)] for p in plan])
    assert not check_first_conflict(only_while_moving)
    out = said(capsys)
    assert "an agent stays at its last cell after its path ends" in out


def test_first_conflict_trivial_rejected(capsys):
    assert not check_first_conflict(lambda plan: None)
    assert "you found no conflict" in said(capsys)


# --- check_cbs ------------------------------------------------------------------------------------------

def test_cbs_right(capsys):
    assert check_cbs(my_cbs)
    assert said(capsys).startswith("right:")


def test_cbs_that_returns_the_root_is_told_it_is_invalid(capsys):
    def root_only(instance):
        return [space_time_astar(instance.grid, s, g) for s, g in zip(instance.starts, instance.goals)]
    assert not check_cbs(root_only)
    assert "your plan is invalid: vertex conflict" in said(capsys)


def test_cbs_breadth_first_is_told_it_is_not_optimal(capsys):
    fifo = lambda instance: my_cbs(instance, pop=lambda q: q.pop(0), push=lambda q, x: q.append(x))  # noqa: E731
    assert not check_cbs(fifo)
    out = said(capsys)
    assert "is optimal" in out and "pop the node of least cost" in out


def test_cbs_starter_is_not_done_yet(capsys):
    assert not check_cbs(lambda instance: None)
    assert "not done yet" in said(capsys)


def test_cbs_that_raises_is_reported(capsys):
    assert not check_cbs(lambda instance: 1 / 0)
    assert "ZeroDivisionError" in said(capsys)
