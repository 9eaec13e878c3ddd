"""Checker of notebook 02's main exercise: space-time A* written by the student."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..grid import Grid
from ..plan import cost, position
from ..search import EdgeConstraint, VertexConstraint, distance_table, space_time_astar
from ..types import Cell
from ._common import Verdict, SEED, _call, _verdict, random_grid
from ._guard import SEARCH
from .graphs import _walls

#: The signature the exercise asks for.
SIGNATURE = "my_space_time_astar(grid, start, goal, constraints)"
#: What usually makes a space-time search run out of time: it has no end when no path exists.
ENDLESS = ("when no path exists the states (cell, t) never run out, so a search without a time cap "
           "never ends; stop at t = the last constraint's time + the number of cells, and return None.")
SECONDS = 5.0


def no_path_cases(rng: np.random.Generator, count: int = 6) -> list:
    """Maps, starts, goals and constraints with no allowed path: a goal out of reach (another part
    of the map), or a start on a tile with no way out that a vertex constraint forbids later."""
    cases = []
    while len(cases) < count:
        grid = random_grid(rng, int(rng.integers(3, 6)), int(rng.integers(2, 5)), blocked=0.3, walls=0.3)
        start, goal = (grid.cells[int(i)] for i in rng.integers(len(grid.cells), size=2))
        if start not in distance_table(grid, goal):
            cases.append((grid, start, goal, []))
        elif not grid.neighbours(start):
            cases.append((grid, start, start, [VertexConstraint(0, start, int(rng.integers(1, 4)))]))
    return cases


def random_constraints(rng: np.random.Generator, grid: Grid, start: Cell, goal: Cell) -> list:
    """A few vertex and edge constraints for agent 0 near the shortest path, some on the goal later."""
    path = space_time_astar(grid, start, goal) or [start]
    constraints: list = []
    for _ in range(int(rng.integers(1, 5))):
        t = int(rng.integers(1, len(path) + 2))
        kind = rng.random()
        if kind < 0.45:
            constraints.append(VertexConstraint(0, position(path, t), t))
        elif kind < 0.8 and len(path) > 1:
            s = int(rng.integers(len(path) - 1))
            if path[s] != path[s + 1]:
                constraints.append(EdgeConstraint(0, path[s], path[s + 1], s))
        else:
            constraints.append(VertexConstraint(0, goal, len(path) + int(rng.integers(0, 3))))
    return list(dict.fromkeys(constraints))  # no duplicates, in a fixed order


def _broken(grid: Grid, start: Cell, goal: Cell, constraints: list, path: list) -> str | None:
    """Why ``path`` is not an allowed path for agent 0, or None."""
    if not path or path[0] != start:
        return f"it does not start at {start} at t=0"
    if path[-1] != goal:
        return f"it ends at {path[-1]}, not at the goal {goal}"
    for t, (a, b) in enumerate(zip(path, path[1:])):
        if a != b and not grid.has_edge(a, b):
            return f"at t={t} it jumps {a} -> {b}, which is not a move on this map"
    for c in constraints:
        if isinstance(c, VertexConstraint) and position(path, c.t) == c.cell:
            stays = " (it has arrived and stays on its goal)" if c.t >= len(path) else ""
            return f"it is at {c.cell} at t={c.t}{stays}, which a vertex constraint forbids"
        if isinstance(c, EdgeConstraint) and c.t + 1 < len(path) and (path[c.t], path[c.t + 1]) == (c.from_cell, c.to_cell):
            return f"it moves {c.from_cell} -> {c.to_cell} at t={c.t}, which an edge constraint forbids"
    return None


def check_space_time_astar(search: Callable, *, trials: int = 60) -> Verdict:
    """``search(grid, start, goal, constraints)``: a path of least cost obeying vertex and edge
    constraints (agent 0's), or ``None`` when there is none; compared with :func:`space_time_astar`."""
    rng = np.random.default_rng(SEED + 10)
    cases = []
    while len(cases) < trials:
        grid = random_grid(rng, int(rng.integers(2, 6)), int(rng.integers(2, 5)), blocked=0.15, walls=0.1)
        start, goal = (grid.cells[int(i)] for i in rng.integers(len(grid.cells), size=2))
        if start in distance_table(grid, goal):
            cases.append((grid, start, goal, random_constraints(rng, grid, start, goal)))
    # A no-path case early (the 3rd), and more at the end: an uncapped search is told at once.
    impossible = no_path_cases(rng)
    cases = cases[:2] + impossible[:1] + cases[2:] + impossible[1:]
    for grid, start, goal, constraints in cases:
        where = (f"on a {grid.size} map (blocked {sorted(grid.blocked)}, walls {_walls(grid)}), "
                 f"{start} -> {goal} with constraints [{'; '.join(map(str, constraints))}]")
        best = space_time_astar(grid, start, goal, constraints=constraints, max_time=40)
        ok, got = _call(search, grid, start, goal, list(constraints), seconds=SECONDS,
                        cause=f"{where}{', where no path exists' if best is None else ''}", forbid=SEARCH)
        if not ok:
            hint = (ENDLESS if best is None else "keep a closed set of (cell, t) states; pop the least f first.") \
                if "did not finish" in got else f"call it like {SIGNATURE}; return a list of cells or None."
            return _verdict(False, got, hint)
        if got is None:
            if best is None:
                continue
            return _verdict(False, f"{where}: you found no path, but {best} obeys every constraint.",
                            "the agent may wait: a state is (cell, t), and waiting is a move to (cell, t + 1).")
        try:
            path = [tuple(c) for c in got]
        except TypeError:
            return _verdict(False, f"you returned {got!r}, not a list of (x, y) cells.")
        why = _broken(grid, start, goal, constraints, path)
        if why:
            hint = ("an agent that has arrived stays on its goal: accept the goal only after the last "
                    "constraint on it." if "stays on its goal" in why else
                    "check both kinds of constraint when you generate a successor (cell, t + 1).")
            return _verdict(False, f"{where}: your path {path} is not allowed: {why}.", hint)
        if best is None:
            return _verdict(False, f"{where}: no path obeys the constraints, yet you returned {path}.")
        if cost(path) > cost(best):
            return _verdict(False, f"{where}: your path arrives at t={cost(path)}, but {best} arrives at "
                            f"t={cost(best)}.", "expand states in order of f = t + h; a wait is often "
                            "shorter than a detour.")
    return _verdict(True, f"your space-time A* agrees with the library on {len(cases)} random maps "
                    f"(vertex, edge and goal constraints; {len(impossible)} with no path).")


__all__ = ["check_space_time_astar", "random_constraints"]
