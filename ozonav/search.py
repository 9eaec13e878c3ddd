"""Single-agent search on a grid: BFS distance tables, A*, and space-time A*.

Every search breaks ties the same way (neighbour order of :data:`ozonav.grid.STEPS`, then
insertion order), so the same input always gives the same path.
"""

from __future__ import annotations

from collections import deque

from .grid import Grid
from .types import Cell


def distance_table(grid: Grid, goal: Cell) -> dict[Cell, int]:
    """Shortest move counts from every cell that can reach ``goal`` (BFS from the goal).

    >>> d = distance_table(Grid(3, 2, blocked={(1, 0)}), (0, 0))
    >>> d[(0, 0)], d[(2, 0)]
    (0, 4)
    """
    dist = {goal: 0}
    queue = deque([goal])
    while queue:
        cell = queue.popleft()
        for nxt in grid.neighbours(cell):
            if nxt not in dist:
                dist[nxt] = dist[cell] + 1
                queue.append(nxt)
    return dist
