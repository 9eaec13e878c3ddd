"""Checkers of notebooks 01 (graphs and grid maps) and 02 (A* and space-time A*)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

import numpy as np

from ..grid import Grid, Instance
from ..plan import cost, position
from ..search import distance_table
from ..types import Cell, Path
from ._common import Verdict, SEED, _call, _verdict, random_grid
from ._guard import DISTANCES, NEIGHBOURS

def check_edge_count(grid: Grid | Instance, answer: int) -> Verdict:
    """How many edges (possible moves, each pair once) the map's graph has."""
    grid = grid.grid if isinstance(grid, Instance) else grid
    expected = len(grid.edges())
    if answer == expected:
        return _verdict(True, f"the {grid.size} map has {expected} edges.")
    return _verdict(False, f"{answer} is not the number of edges of this {grid.size} map.",
                    "count each pair of neighbouring free tiles once; a wall or a blocked tile removes "
                    "edges. grid.graph().number_of_edges() checks you.")


def check_neighbours(neighbours: Callable[[Grid, Cell], Iterable[Cell]], *, trials: int = 20) -> Verdict:
    """``neighbours(grid, cell)``: the cells one move away (any order) on random maps."""
    rng = np.random.default_rng(SEED)
    for _ in range(trials):
        grid = random_grid(rng, int(rng.integers(2, 6)), int(rng.integers(2, 6)), blocked=0.2, walls=0.2)
        for cell in grid.cells:
            ok, got = _call(neighbours, grid, cell, seconds=5, forbid=NEIGHBOURS,
                            cause="a loop over the four directions that never ends.")
            if not ok:
                return _verdict(False, got, "call it like neighbours(grid, (x, y)).")
            expected = set(grid.neighbours(cell))
            try:
                got = set(map(tuple, got))
            except TypeError:
                return _verdict(False, f"neighbours returned {got!r}, not a list of (x, y) cells.")
            if got != expected:
                extra, lost = sorted(got - expected), sorted(expected - got)
                return _verdict(False, f"on a {grid.size} map with walls {_walls(grid)} and blocked {sorted(grid.blocked)}, "
                                f"cell {cell}: you gave {sorted(got)}, expected {sorted(expected)}"
                                + (f" ({extra} cannot be reached)" if extra else "") + (f" (missing {lost})" if lost else "") + ".",
                                "a neighbour is inside the grid, not blocked, and not behind a wall: "
                                "grid.in_bounds, grid.blocked, wall(a, b) in grid.walls.")
    return _verdict(True, f"your neighbours agree with Grid.neighbours on {trials} random maps.")


def _walls(grid: Grid) -> list[tuple[Cell, Cell]]:
    return sorted(tuple(sorted(w)) for w in grid.walls)


def check_distances(distances: Callable[[Grid, Cell], dict], *, trials: int = 20) -> Verdict:
    """``distances(grid, goal)``: the fewest moves from every cell that can reach ``goal``."""
    rng = np.random.default_rng(SEED + 1)
    for _ in range(trials):
        grid = random_grid(rng, int(rng.integers(2, 7)), int(rng.integers(2, 7)))
        goal = grid.cells[int(rng.integers(len(grid.cells)))]
        ok, got = _call(distances, grid, goal, seconds=5, forbid=DISTANCES, cause=f"on a {grid.size} map, goal {goal}: "
                        "a breadth-first search that puts cells back on the queue (mark a cell when first reached).")
        if not ok:
            return _verdict(False, got, "call it like distances(grid, goal) and return a dict {cell: moves}.")
        expected = distance_table(grid, goal)
        if not isinstance(got, dict):
            return _verdict(False, f"distances returned a {type(got).__name__}, not a dict {{cell: moves}}.")
        for cell in sorted(set(expected) | set(got)):
            if got.get(cell) != expected.get(cell):
                true = expected.get(cell)
                distance = "unreachable" if true is None else f"{true} move{'s' * (true != 1)} away"
                return _verdict(False, f"on a {grid.size} map, goal {goal}: cell {cell} is {distance}, "
                                f"you said {got.get(cell, 'nothing')}.",
                                "breadth-first search from the goal: a queue, and a cell's distance is set "
                                "the first time it is reached. Leave unreachable cells out.")
    return _verdict(True, f"your distances agree with BFS on {trials} random maps.")


# --- 02 A* and space-time A* --------------------------------------------------------------------

def check_heuristic(h: Callable[[Cell, Cell], float], *, trials: int = 15) -> Verdict:
    """``h(cell, goal)``: admissible (never above the true distance), 0 at the goal, consistent,
    and above 0 at every other cell (a cell other than the goal is at least one move away)."""
    rng = np.random.default_rng(SEED + 2)
    informed = 0.0
    pairs = 0
    blind: list = []                      # (cell, goal, distance) where h is 0 away from the goal
    for _ in range(trials):
        grid = random_grid(rng, int(rng.integers(3, 8)), int(rng.integers(3, 8)))
        goal = grid.cells[int(rng.integers(len(grid.cells)))]
        true = distance_table(grid, goal)
        for cell, d in true.items():
            ok, value = _call(h, cell, goal, seconds=2, cause="h is called at every expansion: it must be quick.")
            if not ok:
                return _verdict(False, value, "call it like h((x, y), (gx, gy)) and return a number.")
            if not isinstance(value, (int, float)) or isinstance(value, bool) or math.isnan(value):
                return _verdict(False, f"h{cell, goal} returned {value!r}, not a number.")
            if cell == goal and value != 0:
                return _verdict(False, f"h(goal, goal) is {value}, it must be 0.",
                                "at the goal no moves remain.")
            if value > d:
                return _verdict(False, f"h{cell, goal} = {value} but the goal is only {d} moves away "
                                f"on a {grid.size} map: h overestimates, so A* may return a longer path.",
                                "an admissible h never exceeds the true distance; walls only make paths longer.")
            for nxt in grid.neighbours(cell):
                _, other = _call(h, nxt, goal)
                if isinstance(other, (int, float)) and value > 1 + other:
                    return _verdict(False, f"h{cell, goal} = {value} but its neighbour {nxt} has h = {other}: "
                                    "h drops by more than one move, it is not consistent.",
                                    "consistent: h(a) <= 1 + h(b) for every move a -> b.")
            if d:
                informed += value / d
                pairs += 1
                if value <= 0:
                    blind.append((cell, goal, d))
    if informed == 0:
        return _verdict(False, "h is 0 everywhere: admissible, but A* then searches like Dijkstra.",
                        "use the grid geometry: how many moves at least separate two cells?")
    if blind:
        cell, goal, d = blind[0]
        return _verdict(False, f"h{cell, goal} is 0, but the goal is {d} move{'s' * (d != 1)} away "
                        f"({len(blind)} such cells): there A* knows nothing and searches like Dijkstra.",
                        "every cell other than the goal is at least one move away: an informed h is >= 1 there; "
                        "use both coordinates (a difference in x or in y alone is 0 on a whole column or row).")
    return _verdict(True, f"h is admissible and consistent; on average it knows {informed / pairs:.0%} "
                    "of the true distance.")


def check_space_time_path(grid: Grid, start: Cell, goal: Cell, constraints: Iterable, path: Path) -> Verdict:
    """A hand-made path that obeys ``constraints`` (vertex and edge constraints) and is shortest."""
    from ..search import EdgeConstraint, VertexConstraint, space_time_astar
    constraints = list(constraints)
    path = [tuple(c) for c in path]
    if not path or path[0] != start or path[-1] != goal:
        return _verdict(False, f"the path must start at {start} and end at {goal}.",
                        "a path lists the agent's cell at every time step, from t = 0 to its arrival.")
    for t, (a, b) in enumerate(zip(path, path[1:])):
        if a != b and not grid.has_edge(a, b):
            return _verdict(False, f"at t={t} the path jumps {a} -> {b}: not a move on this map.",
                            "each step is a wait or a move to a neighbour.")
    for c in constraints:
        if isinstance(c, VertexConstraint) and position(path, c.t) == c.cell:
            return _verdict(False, f"the path is at {c.cell} at t={c.t}, which a constraint forbids.",
                            "wait somewhere else, or go around.")
        if isinstance(c, EdgeConstraint) and len(path) > c.t + 1 and (path[c.t], path[c.t + 1]) == (c.from_cell, c.to_cell):
            return _verdict(False, f"the path moves {c.from_cell} -> {c.to_cell} at t={c.t}, which a constraint forbids.")
    best = space_time_astar(grid, start, goal, constraints=constraints)
    if best is None:
        return _verdict(False, "no path obeys these constraints, so no answer is right.")
    if cost(path) > cost(best):
        return _verdict(False, f"your path obeys the constraints but arrives at t={cost(path)}; "
                        f"t={cost(best)} is possible.", "a wait can be shorter than a detour.")
    return _verdict(True, f"the path obeys every constraint and arrives at t={cost(path)}, the earliest possible.")


__all__ = ['check_edge_count', 'check_neighbours', 'check_distances', 'check_heuristic', 'check_space_time_path']
