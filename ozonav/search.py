"""Single-agent search on a grid: BFS distance tables, A*, and space-time A*.

Every search breaks ties the same way (neighbour order of :data:`ozonav.grid.STEPS`, then
insertion order), so the same input always gives the same path.

Space-time A* plans one agent through ``(cell, t)`` states while other agents are represented only
by *constraints*: "agent ``a`` may not be at ``cell`` at time ``t``" (:class:`VertexConstraint`) and
"agent ``a`` may not move from ``from_cell`` at ``t`` to ``to_cell`` at ``t + 1``"
(:class:`EdgeConstraint`). This is the low level of Conflict-Based Search.

>>> grid = Grid(3, 1)
>>> space_time_astar(grid, (0, 0), (2, 0), constraints=[VertexConstraint(0, (1, 0), 1)])
[(0, 0), (0, 0), (1, 0), (2, 0)]
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from itertools import count

from .grid import Grid
from .types import Cell, Path


def breadth_first(source, neighbours: Callable, blocked=frozenset()):
    """The layers of a breadth-first search: nodes at 0, 1, 2, ... moves from ``source``.

    The one breadth-first search of the package: ``neighbours(node)`` gives a node's neighbours
    (cells of a :class:`Grid`, or vertex indices of the solvers' compact grid); nodes in
    ``blocked`` are walls. A generator of lists, so a caller can stop early or check a deadline
    between layers.

    >>> list(breadth_first(0, {0: [1, 2], 1: [0, 3], 2: [0], 3: [1]}.__getitem__))
    [[0], [1, 2], [3]]
    """
    if source in blocked:
        return
    seen = {source}
    add = seen.add
    layer = [source]
    while layer:
        yield layer
        following = []
        for node in layer:
            for nxt in neighbours(node):
                if nxt not in seen and nxt not in blocked:
                    add(nxt)
                    following.append(nxt)
        layer = following


def distance_table(grid: Grid, goal: Cell) -> dict[Cell, int]:
    """Shortest move counts from every cell that can reach ``goal`` (BFS from the goal).

    >>> d = distance_table(Grid(3, 2, blocked={(1, 0)}), (0, 0))
    >>> d[(0, 0)], d[(2, 0)]
    (0, 4)
    """
    return {cell: d for d, layer in enumerate(breadth_first(goal, grid.neighbours)) for cell in layer}


def manhattan(a: Cell, b: Cell) -> int:
    """The grid distance ignoring obstacles: a lower bound on the number of moves.

    >>> manhattan((0, 0), (2, 3))
    5
    """
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def _path_from(parents: dict, node) -> list:
    path = [node]
    while parents[node] is not None:
        node = parents[node]
        path.append(node)
    return path[::-1]


def astar(grid: Grid, start: Cell, goal: Cell, *,
          heuristic: Mapping[Cell, int] | Callable[[Cell], int] | None = None) -> Path | None:
    """A shortest path from ``start`` to ``goal`` on the map graph (no time, no other agents).

    Parameters
    ----------
    heuristic
        A distance table to ``goal`` (see :func:`distance_table`) or a function of a cell; the
        default is the Manhattan distance to ``goal``. It must never overestimate.

    Returns ``None`` when ``goal`` cannot be reached. Among shortest paths the one found first in
    the neighbour order right, down, left, up is returned.

    >>> astar(Grid(3, 2, blocked={(1, 0)}), (0, 0), (2, 0))
    [(0, 0), (0, 1), (1, 1), (2, 1), (2, 0)]
    >>> astar(Grid(3, 1, blocked={(1, 0)}), (0, 0), (2, 0)) is None
    True
    """
    if not (grid.is_free(start) and grid.is_free(goal)):
        return None
    if heuristic is None:
        def h(cell: Cell) -> int:
            return manhattan(cell, goal)
    elif isinstance(heuristic, Mapping):
        def h(cell: Cell) -> int:
            return heuristic.get(cell, 0)
    else:
        h = heuristic
    tie = count()
    # Equal f: prefer the larger g (the node nearer the goal), then insertion order.
    open_heap = [(h(start), 0, next(tie), start)]
    g_best = {start: 0}
    parents: dict[Cell, Cell | None] = {start: None}
    closed: set[Cell] = set()
    while open_heap:
        _, neg_g, _, cell = heapq.heappop(open_heap)
        if cell in closed:
            continue
        if cell == goal:
            return _path_from(parents, cell)
        closed.add(cell)
        g = -neg_g + 1
        for nxt in grid.neighbours(cell):
            if nxt not in closed and g < g_best.get(nxt, g + 1):
                g_best[nxt] = g
                parents[nxt] = cell
                heapq.heappush(open_heap, (g + h(nxt), -g, next(tie), nxt))
    return None


@dataclass(frozen=True)
class VertexConstraint:
    """Agent ``agent`` may not be at ``cell`` at time ``t``.

    >>> VertexConstraint(0, (1, 2), 3)
    VertexConstraint(agent=0, cell=(1, 2), t=3)
    """

    agent: int
    cell: Cell
    t: int

    def __str__(self) -> str:
        return f"agent {self.agent + 1} not at {self.cell} at t={self.t}"


@dataclass(frozen=True)
class EdgeConstraint:
    """Agent ``agent`` may not move from ``from_cell`` (at ``t``) to ``to_cell`` (at ``t + 1``).

    Only moves along an edge are constrained this way; to forbid waiting use vertex constraints.

    >>> str(EdgeConstraint(1, (0, 0), (1, 0), 4))
    'agent 2 not (0, 0)->(1, 0) at t=4'
    """

    agent: int
    from_cell: Cell
    to_cell: Cell
    t: int

    def __str__(self) -> str:
        return f"agent {self.agent + 1} not {self.from_cell}->{self.to_cell} at t={self.t}"


Constraint = VertexConstraint | EdgeConstraint


@dataclass(frozen=True)
class SearchOutcome:
    """What :func:`space_time_search` found: the path (or ``None``) and how hard it looked."""

    path: Path | None
    expanded: int
    generated: int


def space_time_search(grid: Grid, start: Cell, goal: Cell, *,
                      constraints: Iterable[Constraint] = (), agent: int | None = None,
                      max_time: int | None = None, heuristic: Mapping[Cell, int] | None = None,
                      prefer_fewer_moves: bool = False) -> SearchOutcome:
    """Space-time A* with its search statistics; see :func:`space_time_astar`.

    >>> out = space_time_search(Grid(2, 1), (0, 0), (1, 0))
    >>> out.path, out.expanded
    ([(0, 0), (1, 0)], 2)
    """
    table = distance_table(grid, goal) if heuristic is None else heuristic
    if not grid.is_free(start) or start not in table:
        return SearchOutcome(None, 0, 0)
    vertex_forbidden: set[tuple[Cell, int]] = set()
    edge_forbidden: set[tuple[Cell, Cell, int]] = set()
    last_constraint = -1  # after this time nothing is forbidden, so time no longer matters
    goal_free_after = -1  # the path may end at the goal only after the last constraint there
    for c in constraints:
        if agent is not None and c.agent != agent:
            continue
        if isinstance(c, VertexConstraint):
            vertex_forbidden.add((c.cell, c.t))
            if c.cell == goal:
                goal_free_after = max(goal_free_after, c.t)
        else:
            edge_forbidden.add((c.from_cell, c.to_cell, c.t))
        last_constraint = max(last_constraint, c.t)
    if (start, 0) in vertex_forbidden:
        return SearchOutcome(None, 0, 0)
    horizon = last_constraint + 1

    # A node is (cell, t); beyond `horizon` every time is alike, so (cell, t) with t > horizon is
    # the same state as (cell, horizon): the earlier arrival dominates and the space stays finite.
    # g is (t, moves) compared lexicographically when prefer_fewer_moves, else t alone; the
    # distance table bounds both (each remaining step is at least one move), so A* stays optimal.
    def key(cell: Cell, t: int) -> tuple[Cell, int]:
        return (cell, t if t <= horizon else horizon)

    tie = count()
    h0 = table[start]
    # Heap entries: (f, secondary f, -g, tie, cell, t, moves). Equal f: larger g first (deeper).
    open_heap = [(h0, h0 if prefer_fewer_moves else 0, 0, next(tie), start, 0, 0)]
    parents: dict[tuple[Cell, int], tuple[Cell, int] | None] = {(start, 0): None}
    best: dict[tuple[Cell, int], tuple[int, int]] = {key(start, 0): (0, 0)}
    closed: set[tuple[Cell, int]] = set()
    expanded = 0
    generated = 1
    while open_heap:
        _, _, _, _, cell, t, moves = heapq.heappop(open_heap)
        k = key(cell, t)
        if k in closed:
            continue
        closed.add(k)
        expanded += 1
        if cell == goal and t > goal_free_after:
            path = [c for c, _ in _path_from(parents, (cell, t))]
            return SearchOutcome(path, expanded, generated)
        nt = t + 1
        if max_time is not None and nt > max_time:
            continue
        # Waiting first, then the moves in STEPS order: the fixed order keeps results deterministic.
        for nxt in (cell, *grid.neighbours(cell)):
            if nxt not in table or (nxt, nt) in vertex_forbidden:
                continue
            if nxt != cell and (cell, nxt, t) in edge_forbidden:
                continue
            nk = key(nxt, nt)
            if nk in closed:
                continue
            nmoves = moves + (nxt != cell)
            g = (nt, nmoves if prefer_fewer_moves else 0)
            if g >= best.get(nk, (nt + 1, 0)):
                continue
            best[nk] = g
            parents[(nxt, nt)] = (cell, t)
            h = table[nxt]
            generated += 1
            heapq.heappush(open_heap, (nt + h, nmoves + h if prefer_fewer_moves else 0, -nt,
                                       next(tie), nxt, nt, nmoves))
    return SearchOutcome(None, expanded, generated)


def space_time_astar(grid: Grid, start: Cell, goal: Cell, *,
                     constraints: Iterable[Constraint] = (), agent: int | None = None,
                     max_time: int | None = None, heuristic: Mapping[Cell, int] | None = None,
                     prefer_fewer_moves: bool = False) -> Path | None:
    """A path of least cost from ``start`` at time 0 to ``goal`` that obeys ``constraints``.

    The agent may wait. Its cost is the time it arrives at the goal for good: the path ends at
    the goal at a time after the last vertex constraint on the goal cell, so the agent can stay
    there forever (it does not stop on the goal while a later constraint would push it off).

    Parameters
    ----------
    constraints
        :class:`VertexConstraint` and :class:`EdgeConstraint` values; with ``agent`` given only
        that agent's constraints are used, otherwise all of them.
    max_time
        The latest arrival time allowed (``None``: no bound; the search still ends, because
        after the last constraint the time is irrelevant and states repeat).
    heuristic
        The distance table to ``goal`` (:func:`distance_table`), passed in to reuse it across
        calls. Cells missing from it cannot reach the goal and are never entered.
    prefer_fewer_moves
        Among paths of least cost return one with the fewest moves (waits are free).

    Returns ``None`` when no such path exists. Ties are broken deterministically.

    >>> grid = Grid(3, 2)
    >>> space_time_astar(grid, (0, 0), (2, 0), constraints=[EdgeConstraint(0, (0, 0), (1, 0), 0)])
    [(0, 0), (0, 0), (1, 0), (2, 0)]
    >>> space_time_astar(grid, (0, 0), (1, 0), constraints=[VertexConstraint(0, (1, 0), 3)])
    [(0, 0), (1, 0), (1, 0), (2, 0), (1, 0)]
    """
    return space_time_search(grid, start, goal, constraints=constraints, agent=agent,
                             max_time=max_time, heuristic=heuristic,
                             prefer_fewer_moves=prefer_fewer_moves).path


__all__ = ["distance_table", "manhattan", "astar", "VertexConstraint", "EdgeConstraint", "Constraint",
           "SearchOutcome", "space_time_search", "space_time_astar"]
