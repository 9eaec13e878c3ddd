"""Grid maps and MAPF instances: the one map model of OzoNav.

A :class:`Grid` is ``width`` x ``height`` tiles. A tile is free or blocked; two free tiles that
share a side are joined by an edge unless a wall stands between them. :meth:`Grid.graph` exposes
the map as a networkx graph whose nodes are ``(x, y)`` cells, so students can use networkx on it.
An :class:`Instance` is a grid plus one start and one goal per agent.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

from . import arguments
from .errors import GridSizeError, InstanceError, MapFormatError
from .limits import MAX_AGENTS, check_count, check_tiles
from .types import Cell

if TYPE_CHECKING:  # networkx loads only when a graph is asked for (it takes ~0.2 s)
    from collections.abc import Callable

    import networkx as nx

#: Neighbour offsets in the fixed order every search uses: right, down, left, up.
STEPS: tuple[Cell, ...] = ((1, 0), (0, 1), (-1, 0), (0, -1))


def wall(a: Cell, b: Cell) -> frozenset[Cell]:
    """The wall between two neighbouring cells (an unordered pair)."""
    return frozenset((a, b))


def are_neighbours(a: Cell, b: Cell) -> bool:
    """Whether two cells share a side."""
    return abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1


@dataclass(frozen=True)
class Grid:
    """A grid map: tiles, blocked tiles and walls between neighbouring tiles.

    >>> g = Grid(3, 2, blocked={(2, 1)}, walls={wall((0, 0), (1, 0))})
    >>> g.neighbours((1, 0))
    [(2, 0), (1, 1)]
    >>> g.index((1, 1)), g.cell(4)
    (4, (1, 1))
    >>> sorted(g.graph().edges((0, 0)))
    [((0, 0), (0, 1))]
    """

    width: int
    height: int
    blocked: frozenset[Cell] = field(default_factory=frozenset)
    walls: frozenset[frozenset[Cell]] = field(default_factory=frozenset)

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise GridSizeError(f"grid {name} must be a positive whole number, not {value!r}")
        check_tiles(self.width, self.height)
        object.__setattr__(self, "blocked", frozenset(arguments.cell(c, "a blocked cell") for c in _cells(self.blocked)))
        object.__setattr__(self, "walls", frozenset(frozenset(arguments.cell(c, "a wall's cell") for c in _cells(w))
                                                    for w in _cells(self.walls)))
        for cell in self.blocked:
            if not self.in_bounds(cell):
                raise MapFormatError(f"blocked cell {cell} lies outside the {self.size} grid")
        for w in self.walls:
            a, b = sorted(w) if len(w) == 2 else (min(w), min(w))
            if not (self.in_bounds(a) and self.in_bounds(b) and are_neighbours(a, b)):
                raise MapFormatError(f"a wall must stand between two neighbouring cells of the grid, not {a}-{b}")

    @classmethod
    def of_checked_cells(cls, width: int, height: int, blocked: frozenset[Cell], walls: frozenset,
                         free: set[Cell] | None = None) -> "Grid":
        """A grid from a map reader that has checked every cell (``(x, y)`` ints inside the grid,
        walls between neighbours): the millions of blocked tiles of a large map are not checked
        again, one by one, as :class:`Grid` does with what a caller gives it. ``free``: the free
        cells when the reader knows them (a mostly blocked map is then never scanned tile by tile)."""
        check_tiles(width, height)
        grid = object.__new__(cls)
        for name, value in (("width", width), ("height", height), ("blocked", blocked), ("walls", walls)):
            object.__setattr__(grid, name, value)
        if free is not None:
            grid.__dict__["cells"] = tuple(sorted(free, key=lambda c: (c[1], c[0])))   # what cached_property does
        return grid

    @property
    def size(self) -> str:
        """``'WxH'``, as map file names spell it."""
        return f"{self.width}x{self.height}"

    def in_bounds(self, cell: Cell) -> bool:
        x, y = cell
        return 0 <= x < self.width and 0 <= y < self.height

    def is_free(self, cell: Cell) -> bool:
        """Whether a robot may stand on ``cell`` (inside the grid and not blocked)."""
        return self.in_bounds(cell) and cell not in self.blocked

    def index(self, cell: Cell) -> int:
        """The thesis vertex index ``y * width + x``."""
        return cell[1] * self.width + cell[0]

    def cell(self, index: int) -> Cell:
        """The cell of a vertex index."""
        return (index % self.width, index // self.width)

    @cached_property
    def cells(self) -> tuple[Cell, ...]:
        """The free cells in vertex-index order."""
        return tuple((x, y) for y in range(self.height) for x in range(self.width)
                     if (x, y) not in self.blocked)

    @cached_property
    def _adjacency(self) -> dict[Cell, tuple[Cell, ...]]:
        return self._neighbour_table()

    def prepare(self, check: Callable[[], object] | None = None) -> None:
        """Build the neighbour table now (it is built on first use otherwise), calling ``check()``
        once a row: on a large map (seconds) a solver's deadline check can raise and stop it."""
        if "_adjacency" not in self.__dict__:
            self.__dict__["_adjacency"] = self._neighbour_table(check)   # what cached_property does

    def _neighbour_table(self, check: Callable[[], object] | None = None) -> dict[Cell, tuple[Cell, ...]]:
        blocked, walls, w, h = self.blocked, self.walls, self.width, self.height  # plain lookups: fast
        adjacency = {}
        if "cells" in self.__dict__ and len(self.cells) < w * h // 2:   # a reader's free cells: only those
            for i, (x, y) in enumerate(self.cells):
                if check is not None and i % 1024 == 0:
                    check()
                adjacency[(x, y)] = tuple(
                    n for dx, dy in STEPS
                    if 0 <= (n := (x + dx, y + dy))[0] < w and 0 <= n[1] < h and n not in blocked
                    and not (walls and wall((x, y), n) in walls))
            return adjacency
        for y in range(h):
            if check is not None:
                check()
            for x in range(w):
                if (x, y) not in blocked:
                    adjacency[(x, y)] = tuple(
                        n for dx, dy in STEPS
                        if 0 <= (n := (x + dx, y + dy))[0] < w and 0 <= n[1] < h and n not in blocked
                        and not (walls and wall((x, y), n) in walls))
        return adjacency

    def neighbours(self, cell: Cell) -> list[Cell]:
        """Cells one move away, in the order right, down, left, up (no waiting)."""
        return list(self._adjacency.get(cell, ()))

    def has_edge(self, a: Cell, b: Cell) -> bool:
        """Whether a robot can move from ``a`` to ``b`` in one step."""
        return b in self._adjacency.get(a, ())

    def edges(self) -> list[tuple[Cell, Cell]]:
        """Every edge once, ``(a, b)`` with ``index(a) < index(b)``, in index order."""
        return [(a, b) for a in self.cells for b in self._adjacency[a] if self.index(a) < self.index(b)]

    def graph(self) -> nx.Graph:
        """A fresh networkx graph of the map: nodes are free cells, edges the possible moves."""
        import networkx as nx
        g = nx.Graph()
        g.add_nodes_from(self.cells)
        g.add_edges_from(self.edges())
        return g


@dataclass(frozen=True)
class Instance:
    """A MAPF instance: a grid and, per agent, a start and a goal cell.

    >>> inst = Instance(Grid(3, 1), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 0)])
    >>> inst.num_agents
    2
    """

    grid: Grid
    starts: tuple[Cell, ...]
    goals: tuple[Cell, ...]
    name: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.grid, Grid):
            raise arguments.ArgumentTypeError(f"grid must be an ozonav.grid.Grid, not {type(self.grid).__name__}")
        for kind in ("starts", "goals"):
            cells = _cells(getattr(self, kind))
            check_count(len(cells), MAX_AGENTS, "agents")
            object.__setattr__(self, kind, tuple(arguments.cell(c, f"agent {a}: {kind[:-1]}")
                                                 for a, c in enumerate(cells, start=1)))
        if not isinstance(self.name, str):
            raise arguments.ArgumentTypeError(f"name must be a str, not {type(self.name).__name__}")
        if len(self.starts) != len(self.goals):
            raise InstanceError(f"{len(self.starts)} starts but {len(self.goals)} goals")
        for kind, cells in (("start", self.starts), ("goal", self.goals)):
            seen: dict[Cell, int] = {}
            for agent, cell in enumerate(cells, start=1):
                if not self.grid.in_bounds(cell):
                    raise InstanceError(f"agent {agent}: {kind} {cell} lies outside the {self.grid.size} grid")
                if cell in self.grid.blocked:
                    raise InstanceError(f"agent {agent}: {kind} {cell} is a blocked cell")
                if cell in seen:
                    raise InstanceError(f"agents {seen[cell]} and {agent} share the {kind} {cell}")
                seen[cell] = agent

    @property
    def num_agents(self) -> int:
        return len(self.starts)

    def with_agents(self, k: int) -> "Instance":
        """The same map with only the first ``k`` agents."""
        if not 0 <= k <= self.num_agents:
            raise InstanceError(f"asked for {k} agents, the instance has {self.num_agents}")
        return Instance(self.grid, self.starts[:k], self.goals[:k], self.name)


def _cells(value: object) -> tuple:
    """A collection of cells as a tuple (a list, tuple, set or frozenset; not a lone string or cell)."""
    if not isinstance(value, (list, tuple, set, frozenset)):
        raise arguments.ArgumentTypeError(f"expected a list or set of cells, not {type(value).__name__}")
    return tuple(value)


__all__ = ["Grid", "Instance", "STEPS", "wall", "are_neighbours"]
