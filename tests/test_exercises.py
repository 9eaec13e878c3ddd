"""The exercise checkers: a right answer passes, a wrong one fails and says why, with a hint."""

from __future__ import annotations

import numpy as np

from ozonav import exercises as ex
from ozonav.grid import STEPS, Grid, Instance, wall
from ozonav.search import EdgeConstraint, VertexConstraint, astar, distance_table, manhattan, space_time_astar


def verdict(capsys, ok: bool) -> str:
    out = capsys.readouterr().out
    assert out.startswith("right:" if ok else "not yet:"), out
    if not ok:
        assert "\n  hint: " in out or "raised" in out or "returned" in out, out
    return out


# --- 01 ------------------------------------------------------------------------------------------

def test_edge_count(capsys):
    g = Grid(3, 2, blocked={(2, 1)}, walls={wall((0, 0), (1, 0))})
    assert ex.check_edge_count(g, len(g.edges()))
    verdict(capsys, True)
    assert not ex.check_edge_count(g, 7)
    assert "wall" in verdict(capsys, False)


def good_neighbours(grid, cell):
    x, y = cell
    return [(x + dx, y + dy) for dx, dy in STEPS
            if grid.is_free((x + dx, y + dy)) and wall(cell, (x + dx, y + dy)) not in grid.walls]


def neighbours_ignoring_walls(grid, cell):
    x, y = cell
    return [(x + dx, y + dy) for dx, dy in STEPS if grid.is_free((x + dx, y + dy))]


def test_neighbours(capsys):
    assert ex.check_neighbours(good_neighbours)
    verdict(capsys, True)
    assert not ex.check_neighbours(neighbours_ignoring_walls)
    assert "cannot be reached" in verdict(capsys, False)
    assert not ex.check_neighbours(lambda grid, cell: 1 / 0)
    assert "ZeroDivisionError" in verdict(capsys, False)


def bfs_distances(grid, goal):
    from collections import deque
    dist, queue = {goal: 0}, deque([goal])
    while queue:
        cell = queue.popleft()
        for nxt in grid.neighbours(cell):
            if nxt not in dist:
                dist[nxt] = dist[cell] + 1
                queue.append(nxt)
    return dist


def test_distances(capsys):
    assert ex.check_distances(bfs_distances)
    verdict(capsys, True)
    assert not ex.check_distances(lambda grid, goal: dict(distance_table(grid, goal)))   # the library's own
    assert "calls the library's ozonav.search.distance_table" in verdict(capsys, False)
    manhattan_table = lambda grid, goal: {c: manhattan(c, goal) for c in bfs_distances(grid, goal)}
    assert not ex.check_distances(manhattan_table)
    assert "breadth-first" in verdict(capsys, False)


# --- 02 ------------------------------------------------------------------------------------------

def test_heuristic(capsys):
    assert ex.check_heuristic(manhattan)
    assert "100%" not in verdict(capsys, True)          # walls make Manhattan an underestimate
    assert not ex.check_heuristic(lambda c, g: 2 * manhattan(c, g))
    assert "overestimates" in verdict(capsys, False)
    assert not ex.check_heuristic(lambda c, g: 0)
    assert "Dijkstra" in verdict(capsys, False)
    assert not ex.check_heuristic(lambda c, g: manhattan(c, g) + 1)  # 1 at the goal
    assert "must be 0" in verdict(capsys, False)


def test_heuristic_consistency(capsys):
    # admissible but not consistent: half the distance, except exact on the main diagonal
    def h(c, g):
        return manhattan(c, g) if c[0] == c[1] else manhattan(c, g) // 2
    assert not ex.check_heuristic(h)
    assert "not consistent" in verdict(capsys, False)


def test_space_time_path(capsys):
    grid = Grid(3, 2)
    constraints = [VertexConstraint(0, (1, 0), 1)]
    best = space_time_astar(grid, (0, 0), (2, 0), constraints=constraints)
    assert ex.check_space_time_path(grid, (0, 0), (2, 0), constraints, best)
    verdict(capsys, True)
    assert not ex.check_space_time_path(grid, (0, 0), (2, 0), constraints, [(0, 0), (1, 0), (2, 0)])
    assert "forbids" in verdict(capsys, False)
    slow = [(0, 0), (0, 0), (0, 0), (1, 0), (2, 0)]
    assert not ex.check_space_time_path(grid, (0, 0), (2, 0), constraints, slow)
    assert "t=3 is possible" in verdict(capsys, False)
    edge = [EdgeConstraint(0, (0, 0), (1, 0), 0)]
    assert not ex.check_space_time_path(grid, (0, 0), (2, 0), edge, [(0, 0), (1, 0), (2, 0)])
    assert not ex.check_space_time_path(grid, (0, 0), (2, 0), [], [(0, 0), (2, 0)])
    assert "jumps" in capsys.readouterr().out


# --- 03 ------------------------------------------------------------------------------------------

def test_metrics(capsys):
    plan = [[(0, 0), (1, 0), (1, 0)], [(2, 0), (2, 1), (2, 0), (2, 0)]]
    assert ex.check_metrics(plan, soc=3, makespan=2, fuel=3)
    verdict(capsys, True)
    assert not ex.check_metrics(plan, soc=5, makespan=3, fuel=3)
    out = verdict(capsys, False)
    assert "sum of costs is not 5 (too high)" in out and "makespan is not 3 (too high)" in out
    assert "3" not in out.replace("not 3", "")           # the right values are the student's to find


def all_conflicts(plan):
    from ozonav.plan import position
    horizon = max(len(p) for p in plan)
    found = []
    for t in range(horizon):
        for i in range(len(plan)):
            for j in range(i + 1, len(plan)):
                if position(plan[i], t) == position(plan[j], t):
                    found.append((t, i, j))
                elif t > 0 and (position(plan[i], t - 1), position(plan[i], t)) == (position(plan[j], t), position(plan[j], t - 1)):
                    found.append((t, i, j))
    return found


def test_conflict_finder(capsys):
    assert ex.check_conflict_finder(all_conflicts)
    verdict(capsys, True)
    vertex_only = lambda plan: [c for c in all_conflicts(plan)
                                if plan[c[1]][min(c[0], len(plan[c[1]]) - 1)] == plan[c[2]][min(c[0], len(plan[c[2]]) - 1)]]
    assert not ex.check_conflict_finder(vertex_only)
    assert "you missed" in verdict(capsys, False)
    # forgetting that an agent stays at its goal after its path ends
    def no_staying(plan):
        return [(t, i, j) for t, i, j in all_conflicts(plan) if t < len(plan[i]) and t < len(plan[j])]
    assert not ex.check_conflict_finder(no_staying)
    verdict(capsys, False)


# --- 04 ------------------------------------------------------------------------------------------

def test_split(capsys):
    from ozonav.solvers.cbs import Conflict
    c = Conflict("vertex", 0, 1, (1, 0), 2, 2)
    assert ex.check_split(c, [VertexConstraint(1, (1, 0), 2), VertexConstraint(0, (1, 0), 2)])
    verdict(capsys, True)
    assert not ex.check_split(c, [VertexConstraint(0, (1, 0), 2), VertexConstraint(1, (1, 0), 3)])
    verdict(capsys, False)
    swap = Conflict("swap", 0, 1, (0, 0), 3, 3, (1, 0))
    right = [EdgeConstraint(0, (0, 0), (1, 0), 3), EdgeConstraint(1, (1, 0), (0, 0), 3)]
    assert ex.check_split(swap, right)
    capsys.readouterr()
    assert not ex.check_split(swap, [VertexConstraint(0, (1, 0), 4), VertexConstraint(1, (0, 0), 4)])
    assert "EdgeConstraint" in verdict(capsys, False)


# --- 05 ------------------------------------------------------------------------------------------

def test_makespan_lower_bound(capsys):
    inst = Instance(Grid(4, 1), starts=[(0, 0), (3, 0)], goals=[(3, 0), (2, 0)])
    assert ex.check_makespan_lower_bound(inst, 3)
    verdict(capsys, True)
    assert not ex.check_makespan_lower_bound(inst, 4)      # the sum of distances
    verdict(capsys, False)


def test_time_expanded_size(capsys):
    g = Grid(2, 2)                                             # 4 cells, 4 edges
    assert ex.check_time_expanded_size(g, 3, nodes=16, arcs=36)
    verdict(capsys, True)
    assert not ex.check_time_expanded_size(g, 3, nodes=16, arcs=24)   # forgot one direction
    assert "both directions" in verdict(capsys, False)
    assert not ex.check_time_expanded_size(g, 3, nodes=12, arcs=36)   # forgot t = 0
    assert "0..T" in verdict(capsys, False)
    assert not ex.check_time_expanded_size(g, 3, nodes=16, arcs=12)   # one step only, not all three
    assert "count all 3 steps" in verdict(capsys, False)


# --- 06 ------------------------------------------------------------------------------------------

def good_finder(path):
    return [t for t in range(1, len(path) - 1) if path[t - 1] == path[t + 1] != path[t]]


def test_oscillation_finder(capsys):
    assert ex.check_oscillation_finder(good_finder)
    verdict(capsys, True)
    loose = lambda path: [t for t in range(1, len(path) - 1) if path[t - 1] == path[t + 1]]  # counts waits
    assert not ex.check_oscillation_finder(loose)
    verdict(capsys, False)


# --- solvers ---------------------------------------------------------------------------------------

def test_solver(capsys):
    from ozonav.solvers.sat import sat
    assert ex.check_solver(lambda inst: sat(inst, objective="soc").plan, trials=3)
    verdict(capsys, True)
    assert ex.check_solver(lambda inst: sat(inst, objective="makespan"), objective="makespan", trials=3)
    verdict(capsys, True)

    def independent(inst):               # shortest paths, ignoring the other agents
        return [astar(inst.grid, s, g) for s, g in zip(inst.starts, inst.goals)]
    assert not ex.check_solver(independent, trials=6)
    assert "invalid" in verdict(capsys, False)


def test_random_material_is_seeded():
    a = ex.random_instance(np.random.default_rng(3), 4, 4, 3)
    b = ex.random_instance(np.random.default_rng(3), 4, 4, 3)
    assert a == b
    assert all(s in distance_table(a.grid, g) for s, g in zip(a.starts, a.goals))


# --- 07-08 ---------------------------------------------------------------------------------------

def test_robot_speed(capsys):
    from ozonav.display.config import DisplayConfig
    config = DisplayConfig(tile_mm=52, step_time_s=1.6)
    assert ex.check_robot_speed(config, 32.5)
    verdict(capsys, True)
    assert not ex.check_robot_speed(config, 30)
    assert "tile size / step time" in verdict(capsys, False)


def test_tile_pixels(capsys):
    from ozonav.display.config import Screen
    screen = Screen(1920, 1080, 480, 270)                    # exactly 4 px per mm
    assert ex.check_tile_pixels(screen, 50, 200)
    verdict(capsys, True)
    assert not ex.check_tile_pixels(screen, 50, 50 * 1920 / 1080)
    verdict(capsys, False)
    monitor = Screen(1920, 1080, 344, 194)              # notebook 08: the densities differ by 0.3 %
    assert ex.check_tile_pixels(monitor, 50, 50 * monitor.px_per_mm)
    verdict(capsys, True)
    assert not ex.check_tile_pixels(monitor, 50, 50 * 1920 / 344)  # width only: 0.36 px off
    assert "width only" in verdict(capsys, False)
    assert not ex.check_tile_pixels(monitor, 50, 50 * 1080 / 194)  # height only
    assert "height only" in verdict(capsys, False)
    assert not ex.check_tile_pixels(monitor, 50, 0)
    verdict(capsys, False)


def test_memorized_steps(capsys):
    path = [(0, 0), (1, 0), (1, 0), (1, 1), (0, 1), (1, 1)]
    assert ex.check_memorized_steps(path, ["forward", "wait", "right", "right", "back"])
    verdict(capsys, True)
    assert not ex.check_memorized_steps(path, ["forward", "wait", "left", "left", "back"])
    assert "instruction 3 should be 'right'" in verdict(capsys, False)


def test_solver_validity_only(capsys):
    from ozonav.solvers.sat import sat
    makespan_optimal = lambda inst: sat(inst, objective="makespan").plan   # valid, SoC not always least
    assert ex.check_solver(makespan_optimal, optimal=False, trials=3)
    assert "valid plans" in verdict(capsys, True)


# --- 09 ------------------------------------------------------------------------------------------

def good_turns(path):
    runs, stayed = [], []                  # the cells visited in order, and whether the agent waited there
    for i, c in enumerate(path):
        if i == 0 or c != path[i - 1]:
            runs.append(c)
            stayed.append(False)
        else:
            stayed[-1] = True
    count = 0
    for k in range(1, len(runs) - 1):
        a, b, c = runs[k - 1], runs[k], runs[k + 1]
        if (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]) == 0 and not stayed[k]:
            count += 1
    return count


def test_turn_counter(capsys):
    assert ex.check_turn_counter(good_turns)
    verdict(capsys, True)

    def counting_waits_too(path):                    # also counts waits on a turn
        runs = [c for i, c in enumerate(path) if i == 0 or c != path[i - 1]]
        return sum(1 for k in range(1, len(runs) - 1)
                   if (runs[k][0] - runs[k - 1][0]) * (runs[k + 1][0] - runs[k][0])
                   + (runs[k][1] - runs[k - 1][1]) * (runs[k + 1][1] - runs[k][1]) == 0)
    assert not ex.check_turn_counter(counting_waits_too)
    assert "wait on a turn" in verdict(capsys, False)


def test_incomplete_solver_passes_only_when_allowed(capsys):
    from ozonav.plan import position
    from ozonav.search import space_time_astar

    def prioritized(inst):                # agents one by one, each avoiding the earlier ones
        plan = []
        for k, (s, g) in enumerate(zip(inst.starts, inst.goals)):
            cons = [VertexConstraint(k, position(p, t), t) for p in plan for t in range(50)]
            cons += [EdgeConstraint(k, p[t + 1], p[t], t) for p in plan for t in range(len(p) - 1)]
            path = space_time_astar(inst.grid, s, g, constraints=cons, agent=k, max_time=50)
            if path is None:
                return None
            plan.append(path)
        return plan
    assert ex.check_solver(prioritized, optimal=False, complete=False)
    assert "gave up on 1" in verdict(capsys, True)
    assert not ex.check_solver(prioritized)
    assert "found no plan" in verdict(capsys, False)
    assert not ex.check_solver(lambda inst: None, optimal=False, complete=False)
    verdict(capsys, False)


# --- the older checkers: a second typical wrong answer and a trivial one each ---------------------

def test_older_checkers_reject_trivial_and_second_wrong_answers(capsys):
    g = Grid(3, 2, blocked={(2, 1)}, walls={wall((0, 0), (1, 0))})
    assert not ex.check_edge_count(g, 7)                    # counts the wall's edge
    assert not ex.check_edge_count(g, None)                 # the starter
    assert "not the number of edges" in verdict(capsys, False)
    grid = Grid(3, 2)
    constraints = [VertexConstraint(0, (1, 0), 1)]
    assert not ex.check_space_time_path(grid, (0, 0), (2, 0), constraints, [])
    assert "must start at (0, 0)" in verdict(capsys, False)
    plan = [[(0, 0), (1, 0), (1, 0)], [(2, 0), (2, 1), (2, 0), (2, 0)]]
    assert not ex.check_metrics(plan, soc=5, makespan=3, fuel=3)  # counts the trailing waits
    assert not ex.check_metrics(plan, soc=3, makespan=2, fuel=4)  # counts a wait as a move
    assert "the fuel is not 4 (too high)" in verdict(capsys, False)
    assert not ex.check_metrics(plan, soc=0, makespan=0, fuel=0)
    verdict(capsys, False)
    assert not ex.check_conflict_finder(lambda plan: [])
    assert "you missed" in verdict(capsys, False)
    inst = Instance(Grid(4, 1), starts=[(0, 0), (3, 0)], goals=[(3, 0), (2, 0)])
    assert not ex.check_makespan_lower_bound(inst, 1)       # the shortest distance, not the longest
    assert not ex.check_makespan_lower_bound(inst, 0)
    verdict(capsys, False)
    assert not ex.check_time_expanded_size(Grid(2, 2), 3, nodes=0, arcs=0)
    verdict(capsys, False)
    assert not ex.check_oscillation_finder(lambda path: [t for t in range(1, len(path) - 1) if path[t] != path[t + 1]])
    assert "oscillations at" in verdict(capsys, False)
    assert not ex.check_oscillation_finder(lambda path: [])
    verdict(capsys, False)
