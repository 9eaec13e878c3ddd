"""Checkers for the notebook exercises: each tests a student's answer against the library.

Every checker takes the student's answer (a function or a value), prints one line that starts
with ``right:`` or ``not yet:`` (and, when not yet, a hint), and returns ``True`` or ``False``.
Functions are tried on small seeded random maps and compared with OzoNav's own algorithms, so a
checker never trusts a hard-coded answer. A student function that raises is reported, not raised.

>>> from ozonav.grid import Grid
>>> check_edge_count(Grid(2, 2), 4)
right: the 2x2 map has 4 edges.
True
>>> check_heuristic(lambda cell, goal: 0)
not yet: h is 0 everywhere: admissible, but A* then searches like Dijkstra.
  hint: use the grid geometry: how many moves at least separate two cells?
False
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

import numpy as np

from .grid import STEPS, Grid, Instance, wall
from . import plan as metrics
from .plan import cost, position
from .search import distance_table
from .types import Cell, Path, Plan

#: The seed of every random map a checker builds: the same answer always gets the same verdict.
SEED = 2020


def _verdict(ok: bool, message: str, hint: str = "") -> bool:
    print(("right: " if ok else "not yet: ") + message)
    if not ok and hint:
        print("  hint: " + hint)
    return ok


def _call(fn: Callable, *args):
    """Run the student's function; ``(True, value)`` or ``(False, 'what went wrong')``."""
    try:
        return True, fn(*args)
    except Exception as e:  # a student's function may fail in any way: report it, do not crash
        return False, f"your function raised {type(e).__name__}: {e}"


# --- random material -----------------------------------------------------------------------------

def random_grid(rng: np.random.Generator, width: int, height: int, *, blocked: float = 0.15,
                walls: float = 0.1) -> Grid:
    """A grid with about ``blocked`` of its tiles blocked and ``walls`` of its borders walled.

    >>> g = random_grid(np.random.default_rng(1), 4, 3)
    >>> (g.width, g.height) == (4, 3)
    True
    """
    cells = [(x, y) for y in range(height) for x in range(width)]
    blocked_cells = {c for c in cells if rng.random() < blocked}
    borders = [((x, y), (x + dx, y + dy)) for x, y in cells for dx, dy in STEPS[:2]
               if x + dx < width and y + dy < height]
    wall_set = {wall(a, b) for a, b in borders if rng.random() < walls}
    return Grid(width, height, blocked=blocked_cells, walls=wall_set)


def random_instance(rng: np.random.Generator, width: int, height: int, agents: int, **density) -> Instance:
    """A random instance whose every goal is reachable from its start (it may still be unsolvable)."""
    while True:
        grid = random_grid(rng, width, height, **density)
        free = list(grid.cells)
        if len(free) < agents:
            continue
        order = rng.permutation(len(free))
        starts = [free[i] for i in order[:agents]]
        goals = [free[i] for i in rng.permutation(len(free))[:agents]]
        if all(s in distance_table(grid, g) for s, g in zip(starts, goals)):
            return Instance(grid, starts, goals, name=f"random {width}x{height}")


def random_plan(rng: np.random.Generator, grid: Grid, agents: int, length: int) -> Plan:
    """Random walks (moves and waits) from distinct cells: plans that often collide."""
    free = list(grid.cells)
    starts = [free[i] for i in rng.permutation(len(free))[:agents]]
    plan = []
    for cell in starts:
        path = [cell]
        for _ in range(length - 1):
            options = [path[-1], *grid.neighbours(path[-1])]
            path.append(options[rng.integers(len(options))])
        plan.append(path)
    return plan


# --- 01 graphs and grid maps -----------------------------------------------------------------

def check_edge_count(grid: Grid | Instance, answer: int) -> bool:
    """How many edges (possible moves, each pair once) the map's graph has."""
    grid = grid.grid if isinstance(grid, Instance) else grid
    expected = len(grid.edges())
    if answer == expected:
        return _verdict(True, f"the {grid.size} map has {expected} edges.")
    return _verdict(False, f"{answer} is not the number of edges of this {grid.size} map.",
                    "count each pair of neighbouring free tiles once; a wall or a blocked tile removes "
                    "edges. grid.graph().number_of_edges() checks you.")


def check_neighbours(neighbours: Callable[[Grid, Cell], Iterable[Cell]], *, trials: int = 20) -> bool:
    """``neighbours(grid, cell)``: the cells one move away (any order) on random maps."""
    rng = np.random.default_rng(SEED)
    for _ in range(trials):
        grid = random_grid(rng, int(rng.integers(2, 6)), int(rng.integers(2, 6)), blocked=0.2, walls=0.2)
        for cell in grid.cells:
            ok, got = _call(neighbours, grid, cell)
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


def check_distances(distances: Callable[[Grid, Cell], dict], *, trials: int = 20) -> bool:
    """``distances(grid, goal)``: the fewest moves from every cell that can reach ``goal``."""
    rng = np.random.default_rng(SEED + 1)
    for _ in range(trials):
        grid = random_grid(rng, int(rng.integers(2, 7)), int(rng.integers(2, 7)))
        goal = grid.cells[int(rng.integers(len(grid.cells)))]
        ok, got = _call(distances, grid, goal)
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

def check_heuristic(h: Callable[[Cell, Cell], float], *, trials: int = 15) -> bool:
    """``h(cell, goal)``: admissible (never above the true distance), 0 at the goal, consistent,
    and not 0 everywhere."""
    rng = np.random.default_rng(SEED + 2)
    informed = 0.0
    pairs = 0
    for _ in range(trials):
        grid = random_grid(rng, int(rng.integers(3, 8)), int(rng.integers(3, 8)))
        goal = grid.cells[int(rng.integers(len(grid.cells)))]
        true = distance_table(grid, goal)
        for cell, d in true.items():
            ok, value = _call(h, cell, goal)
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
    if informed == 0:
        return _verdict(False, "h is 0 everywhere: admissible, but A* then searches like Dijkstra.",
                        "use the grid geometry: how many moves at least separate two cells?")
    return _verdict(True, f"h is admissible and consistent; on average it knows {informed / pairs:.0%} "
                    "of the true distance.")


def check_space_time_path(grid: Grid, start: Cell, goal: Cell, constraints: Iterable, path: Path) -> bool:
    """A hand-made path that obeys ``constraints`` (vertex and edge constraints) and is shortest."""
    from .search import EdgeConstraint, VertexConstraint, space_time_astar
    constraints = list(constraints)
    path = [tuple(c) for c in path]
    if not path or path[0] != start or path[-1] != goal:
        return _verdict(False, f"the path must start at {start} and end at {goal}.")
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


# --- 03 MAPF: conflicts, validity, metrics -----------------------------------------------------

def check_metrics(plan: Plan, *, soc: int, makespan: int, fuel: int) -> bool:
    """Sum of costs, makespan and fuel of ``plan`` worked out by hand."""
    expected = (metrics.sum_of_costs(plan), metrics.makespan(plan), metrics.fuel(plan))
    wrong = [f"{name} is {e}, not {g}" for name, e, g in
             zip(("the sum of costs", "the makespan", "the fuel"), expected, (soc, makespan, fuel)) if e != g]
    if not wrong:
        return _verdict(True, f"sum of costs {expected[0]}, makespan {expected[1]}, fuel {expected[2]}.")
    return _verdict(False, "; ".join(wrong) + ".",
                    "an agent's cost is the time it reaches its goal for good (waits at the end are free); "
                    "fuel counts moves only.")


def check_conflict_finder(find: Callable[[Plan], Iterable[tuple[int, int, int]]], *, trials: int = 150) -> bool:
    """``find(plan)``: every vertex and swap conflict as ``(t, i, j)`` with agents ``i < j``.

    A swap is reported at the time the two agents arrive (they left at ``t - 1``), as
    :func:`ozonav.validate.plan_findings` does; random plans are compared with it.
    """
    from itertools import combinations
    from .validate import plan_findings
    rng = np.random.default_rng(SEED + 3)
    grid = Grid(3, 3, blocked={(1, 1)})
    for _ in range(trials):
        agents = int(rng.integers(2, 5))
        plan = random_plan(rng, grid, agents, int(rng.integers(2, 7)))
        plan = [p[: int(rng.integers(1, len(p) + 1))] for p in plan]   # paths of different lengths
        if len({p[-1] for p in plan}) < agents:       # an instance needs distinct goals
            continue
        instance = Instance(grid, [p[0] for p in plan], [p[-1] for p in plan])
        expected = {(f.time, i, j) for f in plan_findings(instance, plan)
                    if f.kind in ("vertex_conflict", "swap_conflict") for i, j in combinations(sorted(f.agents), 2)}
        ok, got = _call(find, plan)
        if not ok:
            return _verdict(False, got, "call it like find(plan), plan a list of paths.")
        try:
            got = {(int(t), *sorted((int(i), int(j)))) for t, i, j in got}
        except (TypeError, ValueError):
            return _verdict(False, f"find returned {got!r}, not a list of (t, i, j).")
        if got != expected:
            extra, lost = sorted(got - expected), sorted(expected - got)
            return _verdict(False, f"plan {plan}: " + (f"{extra} are not conflicts; " if extra else "")
                            + (f"you missed {lost}" if lost else "").rstrip("; ") + ".",
                            "vertex: two agents on one cell at the same t (an agent stays at its last cell "
                            "after its path ends); swap: i goes a -> b while j goes b -> a between t - 1 and t.")
    return _verdict(True, f"your conflicts agree with ozonav.validate on {trials} random plans.")


# --- 04-05 and 10: solvers ------------------------------------------------------------------------

def check_solver(solver: Callable[[Instance], object], *, objective: str = "soc", optimal: bool = True,
                 complete: bool = True, trials: int = 6, size: tuple[int, int] = (4, 4), agents: int = 3) -> bool:
    """``solver(instance)`` returns a valid plan (or a Result) of optimal ``objective`` on small maps.

    With ``optimal=False`` a valid plan is enough; with ``complete=False`` the solver may also give
    up (return None) on a solvable map, as long as it solves at least one (prioritized planning).

    Only maps where the agents' shortest paths collide are used. The optimum comes from the SAT
    solver; an instance it proves unsolvable must get ``None``.
    """
    from .search import astar
    from .solvers.cbs import first_conflict
    from .solvers.sat import sat
    from .validate import plan_findings
    if objective not in ("soc", "makespan"):
        raise ValueError(f"objective must be 'soc' or 'makespan', not {objective!r}")
    measure = metrics.sum_of_costs if objective == "soc" else metrics.makespan
    rng = np.random.default_rng(SEED + 5)
    trial = gave_up = 0
    while trial < trials:
        instance = random_instance(rng, *size, agents)
        # Only maps where the agents' own shortest paths collide: a solver must coordinate them.
        if first_conflict([astar(instance.grid, s, g) for s, g in zip(instance.starts, instance.goals)]) is None:
            continue
        trial += 1
        reference = sat(instance, objective=objective, time_limit=20)
        if reference.status.value == "limit":
            continue
        ok, got = _call(solver, instance)
        if not ok:
            return _verdict(False, got, "solver(instance) takes an Instance and returns a plan, a list of paths.")
        plan = getattr(got, "plan", got)
        where = f"random map {trial} ({instance.grid.size}, {agents} agents, starts {list(instance.starts)}, goals {list(instance.goals)})"
        if reference.plan is None:
            if plan is not None:
                return _verdict(False, f"{where} has no plan ({reference.reason}), but your solver returned one.")
            continue
        if plan is None:
            if not complete:
                gave_up += 1
                continue
            return _verdict(False, f"your solver found no plan for {where}; one exists.",
                            "a solver that plans agents one by one can block itself: let agents give way.")
        findings = plan_findings(instance, plan)
        if findings:
            return _verdict(False, f"on {where} your plan is invalid: {findings[0]}",
                            "check every vertex and swap conflict between every pair of agents.")
        if optimal and measure(plan) != measure(reference.plan):
            name = "sum of costs" if objective == "soc" else "makespan"
            return _verdict(False, f"on {where} your plan is valid but its {name} is {measure(plan)}; "
                            f"{measure(reference.plan)} is optimal.",
                            "expand nodes in order of cost, and stop only when the cheapest node has no conflict.")
    if gave_up == trials:
        return _verdict(False, f"your solver found no plan on any of the {trials} random maps.",
                        "return a list of paths, one per agent, each from its start to its goal.")
    if not optimal:
        solved = f"{trials - gave_up} of {trials}" if gave_up else f"all {trials}"
        return _verdict(True, f"valid plans on {solved} random maps" + (f" (it gave up on {gave_up}: not complete)." if gave_up else "."))
    return _verdict(True, f"valid and optimal ({objective}) on {trials} random maps.")


# --- 04 CBS ----------------------------------------------------------------------------------------

def check_split(conflict, answer: Iterable) -> bool:
    """The constraints of the two children of a CBS conflict (one per agent, classic CBS).

    ``answer`` lists the new constraints, e.g. ``[VertexConstraint(0, (1, 0), 2), VertexConstraint(1, (1, 0), 2)]``.
    """
    from .solvers.cbs import split
    expected = {c for _, constraints in split(conflict) for c in constraints}
    try:
        got = set(answer)
    except TypeError:
        return _verdict(False, f"give a list of constraints, not {answer!r}.")
    if got == expected:
        return _verdict(True, f"{conflict} splits into: " + "; ".join(sorted(map(str, expected))) + ".")
    kinds = "EdgeConstraint(agent, from_cell, to_cell, t)" if conflict.kind == "swap" else "VertexConstraint(agent, cell, t)"
    return _verdict(False, f"expected one constraint per agent of the conflict; you gave {sorted(map(str, got))}.",
                    f"each child forbids one of the two agents what it did in the conflict: {kinds}, "
                    "agents counted from 0 in code.")


# --- 05 SAT ----------------------------------------------------------------------------------------

def check_makespan_lower_bound(instance: Instance, answer: int) -> bool:
    """The bound the makespan loop of the SAT solver starts from (thesis Algorithm 2)."""
    expected = max((distance_table(instance.grid, g)[s] for s, g in zip(instance.starts, instance.goals)), default=0)
    if answer == expected:
        return _verdict(True, f"no plan is faster than the longest shortest path: {expected} steps.")
    return _verdict(False, f"{answer} is not the lower bound.",
                    "each agent needs at least its own shortest distance; all agents must have arrived.")


def check_time_expanded_size(grid: Grid, horizon: int, *, nodes: int, arcs: int) -> bool:
    """Nodes (cell, t) for t = 0..horizon and arcs (cell, t) -> (cell', t + 1) of a wait or a move."""
    v, e = len(grid.cells), len(grid.edges())
    expected = (v * (horizon + 1), horizon * (v + 2 * e))
    if (nodes, arcs) == expected:
        return _verdict(True, f"{expected[0]} nodes and {expected[1]} arcs up to t={horizon}.")
    hint = ("one copy of every free cell per time step 0..T." if nodes != expected[0] else
            "between two layers: one wait arc per cell, and each edge gives two arcs (both directions).")
    return _verdict(False, f"{nodes} nodes and {arcs} arcs is not right for {v} cells, {e} edges, T={horizon}.", hint)


# --- 06 robust plans and oscillations --------------------------------------------------------------

def check_oscillation_finder(find: Callable[[Path], Iterable[int]], *, trials: int = 200) -> bool:
    """``find(path)``: the times ``t`` at which the agent stands on B in an A -> B -> A with no wait."""
    from .maneuvers import is_oscillation, visits
    rng = np.random.default_rng(SEED + 6)
    grid = Grid(3, 3)
    for _ in range(trials):
        path = random_plan(rng, grid, 1, int(rng.integers(2, 9)))[0]
        expected = [v.arrive for v in visits(path) if is_oscillation(v)]
        ok, got = _call(find, path)
        if not ok:
            return _verdict(False, got, "call it like find(path) with a list of (x, y) cells.")
        try:
            got = sorted(int(t) for t in got)
        except (TypeError, ValueError):
            return _verdict(False, f"find returned {got!r}, not a list of times.")
        if got != expected:
            return _verdict(False, f"path {path}: oscillations at t={expected}, you found t={got}.",
                            "an oscillation is path[t-1] == path[t+1] != path[t]; a wait on B (path[t+1] == path[t]) "
                            "is not one.")
    return _verdict(True, f"your finder agrees with ozonav.maneuvers on {trials} random paths.")


# --- 07-08 from plan to screen, the robot display ------------------------------------------------

def check_robot_speed(config, answer: float) -> bool:
    """The black line speed (mm/s) a robot needs to keep up with ``config``'s animation."""
    from .display.config import robot_speeds
    expected = robot_speeds(config)["black"]
    if isinstance(answer, (int, float)) and not isinstance(answer, bool) and abs(answer - expected) <= 0.05:
        return _verdict(True, f"{expected} mm/s: one {config.tile_mm:g} mm tile per {config.step_time_s:g} s step.")
    return _verdict(False, f"{answer!r} mm/s is not the black speed of this configuration.",
                    "on black the robot must move one tile per plan step: tile size / step time.")


def check_tile_pixels(screen, tile_mm: float, answer: float) -> bool:
    """How many device pixels one tile of ``tile_mm`` millimetres takes on ``screen``."""
    expected = tile_mm * screen.px_per_mm
    if isinstance(answer, (int, float)) and not isinstance(answer, bool) and abs(answer - expected) <= 0.5:
        return _verdict(True, f"{expected:.1f} px ({screen.px_per_mm:.3f} px per mm).")
    return _verdict(False, f"{answer!r} px is not one {tile_mm:g} mm tile on this screen.",
                    "pixels per mm = resolution / physical size, averaged over width and height "
                    "(screen.width_px / screen.width_mm ...); then times the tile size.")


def check_memorized_steps(path: Path, answer: Iterable[str]) -> bool:
    """A path as memorized-path instructions (``forward``, ``left``, ``right``, ``back``, ``wait``
    per plan step; the robot starts facing its first move; waits at the goal are left out)."""
    from .ozoblockly import memorized_steps
    expected = [s.action for s in memorized_steps(path) for _ in range(s.count)]
    got = list(answer)
    if got == expected:
        return _verdict(True, f"{len(expected)} instructions: " + ", ".join(expected) + ".")
    first = next((i for i, (a, b) in enumerate(zip(got, expected)) if a != b), min(len(got), len(expected)))
    return _verdict(False, f"instruction {first + 1} should be {expected[first] if first < len(expected) else 'nothing'!r}"
                    f", you wrote {got[first] if first < len(got) else 'nothing'!r}.",
                    "turns are relative to where the robot faces after its last move; y grows down the "
                    "screen, so facing right (+x), a move down (+y) is a right turn.")


# --- 09 experiments ---------------------------------------------------------------------------------

def check_turn_counter(turns: Callable[[Path], int], *, trials: int = 200) -> bool:
    """``turns(path)``: 90-degree turns made without waiting (thesis Table 5.2 "Turns")."""
    from .maneuvers import is_turn, visits
    rng = np.random.default_rng(SEED + 9)
    grid = Grid(4, 4)
    for _ in range(trials):
        path = random_plan(rng, grid, 1, int(rng.integers(2, 10)))[0]
        expected = sum(map(is_turn, visits(path)))
        ok, got = _call(turns, path)
        if not ok:
            return _verdict(False, got, "call it like turns(path) with a list of (x, y) cells.")
        if got != expected:
            return _verdict(False, f"path {path} has {expected} turn{'s' * (expected != 1)} without a wait; you counted {got!r}.",
                            "compare the direction into a cell with the direction out of it; a wait in between "
                            "makes it a wait on a turn, not a turn, and a U-turn is not a turn.")
    return _verdict(True, f"your turn counter agrees with ozonav.maneuvers on {trials} random paths.")


__all__ = ["SEED", "random_grid", "random_instance", "random_plan", "check_edge_count", "check_neighbours",
           "check_distances", "check_heuristic", "check_space_time_path", "check_metrics", "check_conflict_finder", "check_solver",
           "check_split", "check_makespan_lower_bound", "check_time_expanded_size", "check_oscillation_finder",
           "check_robot_speed", "check_tile_pixels", "check_memorized_steps", "check_turn_counter"]
