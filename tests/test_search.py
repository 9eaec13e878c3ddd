"""Single-agent search: distance tables, A*, space-time A* against brute-force layer sweeps."""

from __future__ import annotations

import random

import pytest

from conftest import random_grid
from ozonav.grid import Grid
from ozonav.plan import position
from ozonav.search import (EdgeConstraint, VertexConstraint, astar, distance_table, manhattan,
                           space_time_astar, space_time_search)

SPARSE = dict(blocked=0.25, walls=0.1)      # a quarter of the cells blocked, a few walls


def is_walk(grid: Grid, path) -> bool:
    return all(grid.is_free(c) for c in path) and all(
        a == b or grid.has_edge(a, b) for a, b in zip(path, path[1:]))


def brute_force(grid: Grid, start, goal, constraints):
    """(cost, fewest moves at that cost) by sweeping time layers, or None; independent of A*."""
    vertex = {(c.cell, c.t) for c in constraints if isinstance(c, VertexConstraint)}
    edge = {(c.from_cell, c.to_cell, c.t) for c in constraints if isinstance(c, EdgeConstraint)}
    goal_last = max([c.t for c in constraints if isinstance(c, VertexConstraint) and c.cell == goal],
                    default=-1)
    horizon = max([c.t for c in constraints], default=0) + len(grid.cells) + 2
    if (start, 0) in vertex:
        return None
    layer = {start: 0}  # cell -> fewest moves to stand there at time t
    for t in range(horizon + 1):
        if goal in layer and t > goal_last:
            return t, layer[goal]
        nxt = {}
        for cell, moves in layer.items():
            for to in [cell, *grid.neighbours(cell)]:
                if (to, t + 1) in vertex or (to != cell and (cell, to, t) in edge):
                    continue
                m = moves + (to != cell)
                if m < nxt.get(to, m + 1):
                    nxt[to] = m
        layer = nxt
    return None


def test_distance_table_is_zero_at_goal_and_manhattan_is_admissible():
    rng = random.Random(7)
    for _ in range(30):
        grid = random_grid(rng, rng.randint(2, 7), rng.randint(2, 7), **SPARSE)
        goal = rng.choice(grid.cells) if grid.cells else None
        if goal is None:
            continue
        table = distance_table(grid, goal)
        assert table[goal] == 0
        for cell, d in table.items():
            assert manhattan(cell, goal) <= d
            # consistency: neighbours differ by at most one move
            assert all(abs(table[n] - d) <= 1 for n in grid.neighbours(cell))


@pytest.mark.parametrize("seed", range(5))
def test_astar_finds_shortest_paths(seed):
    rng = random.Random(seed)
    grid = random_grid(rng, 7, 6, **SPARSE)
    for _ in range(20):
        start, goal = rng.choice(grid.cells), rng.choice(grid.cells)
        table = distance_table(grid, goal)
        for heuristic in (None, table):
            path = astar(grid, start, goal, heuristic=heuristic)
            if start not in table:
                assert path is None
                continue
            assert path[0] == start and path[-1] == goal and is_walk(grid, path)
            assert len(path) - 1 == table[start]


def test_astar_tie_break_is_fixed():
    # Two equally short routes around a block: the result is always the same one.
    grid = Grid(3, 3, blocked={(1, 1)})
    assert astar(grid, (0, 0), (2, 2)) == [(0, 0), (1, 0), (2, 0), (2, 1), (2, 2)]


def test_waits_when_the_next_cell_is_taken():
    grid = Grid(3, 1)
    path = space_time_astar(grid, (0, 0), (2, 0), constraints=[VertexConstraint(0, (1, 0), 1)])
    assert path == [(0, 0), (0, 0), (1, 0), (2, 0)]


def test_edge_constraint_blocks_only_that_move_at_that_time():
    grid = Grid(2, 1)
    c = [EdgeConstraint(0, (0, 0), (1, 0), 0)]
    assert space_time_astar(grid, (0, 0), (1, 0), constraints=c) == [(0, 0), (0, 0), (1, 0)]
    # the reverse direction is another move
    assert space_time_astar(grid, (1, 0), (0, 0), constraints=c) == [(1, 0), (0, 0)]


def test_goal_stay_rule_leaves_the_goal_for_a_later_constraint():
    grid = Grid(3, 1)
    path = space_time_astar(grid, (0, 0), (1, 0), constraints=[VertexConstraint(0, (1, 0), 4)])
    assert path[-1] == (1, 0) and len(path) - 1 == 5
    assert path[4] != (1, 0)


def test_start_at_goal_with_a_later_goal_constraint_must_step_aside():
    grid = Grid(2, 1)
    path = space_time_astar(grid, (0, 0), (0, 0), constraints=[VertexConstraint(0, (0, 0), 2)])
    assert path == [(0, 0), (0, 0), (1, 0), (0, 0)]


def test_constraints_of_other_agents_are_ignored_when_agent_is_given():
    grid = Grid(3, 1)
    c = [VertexConstraint(1, (1, 0), 1)]
    assert space_time_astar(grid, (0, 0), (2, 0), constraints=c, agent=0) == [(0, 0), (1, 0), (2, 0)]


def test_unreachable_goal_returns_none_without_searching():
    grid = Grid(3, 1, blocked={(1, 0)})
    out = space_time_search(grid, (0, 0), (2, 0))
    assert out.path is None and out.expanded == 0


def test_forbidden_start_and_max_time_give_none():
    grid = Grid(3, 1)
    assert space_time_astar(grid, (0, 0), (2, 0), constraints=[VertexConstraint(0, (0, 0), 0)]) is None
    assert space_time_astar(grid, (0, 0), (2, 0), max_time=1) is None
    assert space_time_astar(grid, (0, 0), (2, 0), max_time=2) == [(0, 0), (1, 0), (2, 0)]


def test_infeasible_constraints_terminate():
    # The goal is forbidden at time 2 and 3 while the only way there is a dead end; the search
    # must end (no unbounded time dimension) and say None.
    grid = Grid(2, 1)
    constraints = [VertexConstraint(0, (1, 0), t) for t in range(1, 30)]
    constraints += [VertexConstraint(0, (0, 0), t) for t in range(1, 30)]
    assert space_time_astar(grid, (0, 0), (1, 0), constraints=constraints) is None


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("fewer_moves", [False, True])
def test_space_time_astar_matches_brute_force(seed, fewer_moves):
    rng = random.Random(100 + seed)
    grid = random_grid(rng, rng.randint(3, 6), rng.randint(2, 5), blocked=0.2, walls=0.1)
    for _ in range(15):
        start, goal = rng.choice(grid.cells), rng.choice(grid.cells)
        constraints = []
        for _ in range(rng.randint(0, 12)):
            t = rng.randint(0, 8)
            cell = rng.choice(grid.cells)
            if rng.random() < 0.6:
                constraints.append(VertexConstraint(0, cell, t))
            elif grid.neighbours(cell):
                constraints.append(EdgeConstraint(0, cell, rng.choice(grid.neighbours(cell)), t))
        expected = brute_force(grid, start, goal, constraints)
        path = space_time_astar(grid, start, goal, constraints=constraints,
                                prefer_fewer_moves=fewer_moves)
        if expected is None:
            assert path is None
            continue
        assert path is not None and path[0] == start and path[-1] == goal and is_walk(grid, path)
        assert len(path) - 1 == expected[0]
        for c in constraints:
            if isinstance(c, VertexConstraint):
                assert position(path, c.t) != c.cell  # also after the end, staying at the goal
            elif c.t + 1 < len(path):
                assert (path[c.t], path[c.t + 1]) != (c.from_cell, c.to_cell)
        moves = sum(a != b for a, b in zip(path, path[1:]))
        if fewer_moves:
            assert moves == expected[1]
        else:
            assert moves >= expected[1]


def test_fewer_moves_avoids_a_detour_that_costs_the_same():
    # Forced off the corridor cell (1, 0) at t=1: waiting at the start costs the same as any detour.
    grid = Grid(3, 2)
    c = [VertexConstraint(0, (1, 0), 1), VertexConstraint(0, (1, 1), 1)]
    path = space_time_astar(grid, (0, 0), (2, 0), constraints=c, prefer_fewer_moves=True)
    assert len(path) - 1 == 3 and sum(a != b for a, b in zip(path, path[1:])) == 2


def test_same_input_same_path():
    rng = random.Random(3)
    grid = random_grid(rng, 6, 6, blocked=0.1, walls=0.1)
    start, goal = grid.cells[0], grid.cells[-1]
    c = [VertexConstraint(0, rng.choice(grid.cells), rng.randint(0, 6)) for _ in range(6)]
    assert space_time_astar(grid, start, goal, constraints=c) == space_time_astar(
        grid, start, goal, constraints=list(reversed(c)))
