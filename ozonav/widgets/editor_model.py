"""The map editor's model: the map being drawn, every editing rule and the undo history.

Plain Python (no widget, no canvas), so every rule is unit-tested without a browser;
:class:`~ozonav.widgets.editor.MapEditor` draws an :class:`EditorModel` on an ipycanvas and turns
clicks into its operations, finding what was clicked with :func:`tile_at` and :func:`border_at`.

>>> m = EditorModel(3, 2, agents=2)
>>> m.place_start((0, 0)), m.place_start((2, 0)), m.place_finish((2, 1)), m.place_finish((0, 1))
(0, 1, 0, 1)
>>> m.toggle_wall((0, 0), (1, 0))
True
>>> inst = m.to_instance()
>>> inst.starts, inst.goals, len(inst.grid.walls)
(((0, 0), (2, 0)), ((2, 1), (0, 1)), 1)
>>> m.undo(); len(m.to_instance().grid.walls)
True
0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..errors import InstanceError
from ..grid import Grid, Instance, are_neighbours, wall
from ..types import Cell

#: Editing modes and their keys (the thesis editor's w / s / f, plus b for blocked tiles).
MODES: dict[str, str] = {"wall": "w", "start": "s", "finish": "f", "block": "b"}

Wall = frozenset[Cell]


@dataclass(frozen=True)
class EditorState:
    """One version of the map being edited; ``None`` marks an agent not placed yet."""

    width: int
    height: int
    walls: frozenset[Wall] = frozenset()
    blocked: frozenset[Cell] = frozenset()
    starts: tuple[Cell | None, ...] = ()
    goals: tuple[Cell | None, ...] = ()
    name: str = ""

    @property
    def agents(self) -> int:
        return len(self.starts)


class EditorModel:
    """The editor's state and every editing operation, with an undo history.

    Operations that make no sense (a start on a blocked tile, a wall between tiles that are not
    neighbours, a fourth start for three agents) raise :class:`~ozonav.errors.InstanceError` and
    change nothing; the view shows the message.
    """

    def __init__(self, width: int = 5, height: int = 5, agents: int = 2, *, name: str = ""):
        self._history: list[EditorState] = []
        self.state = self._fresh(width, height, agents, name)
        self.mode = "wall"

    @staticmethod
    def _fresh(width: int, height: int, agents: int, name: str) -> EditorState:
        Grid(width, height)                                  # checks the size, names the bad value
        if isinstance(agents, bool) or not isinstance(agents, int) or agents < 0:
            raise InstanceError(f"the number of agents must be a whole number >= 0, not {agents!r}")
        return EditorState(width, height, starts=(None,) * agents, goals=(None,) * agents, name=name)

    @classmethod
    def from_instance(cls, instance: Instance) -> "EditorModel":
        """An editor holding ``instance`` (its walls, blocked tiles, starts and goals)."""
        model = cls(instance.grid.width, instance.grid.height, instance.num_agents, name=instance.name)
        model.state = _state_of(instance)
        return model

    # -- history ---------------------------------------------------------------------------
    def _commit(self, state: EditorState) -> None:
        self._history.append(self.state)
        self.state = state

    def undo(self) -> bool:
        """Go back one change; False when there is nothing to undo."""
        if not self._history:
            return False
        self.state = self._history.pop()
        return True

    @property
    def can_undo(self) -> bool:
        return bool(self._history)

    # -- whole-map operations --------------------------------------------------------------
    def new(self, width: int, height: int, agents: int, *, name: str = "") -> None:
        """Start an empty ``width`` x ``height`` map for ``agents`` agents (undoable)."""
        self._commit(self._fresh(width, height, agents, name))

    def load_instance(self, instance: Instance) -> None:
        """Replace the map by ``instance`` (undoable)."""
        self._commit(_state_of(instance))

    # -- tile operations -------------------------------------------------------------------
    def _check_cell(self, cell: Cell) -> Cell:
        cell = (int(cell[0]), int(cell[1]))
        if not (0 <= cell[0] < self.state.width and 0 <= cell[1] < self.state.height):
            raise InstanceError(f"tile {cell} lies outside the {self.state.width}x{self.state.height} map")
        return cell

    def toggle_wall(self, a: Cell, b: Cell) -> bool:
        """Put a wall between neighbouring tiles ``a`` and ``b``, or remove it; True if now there."""
        a, b = self._check_cell(a), self._check_cell(b)
        if not are_neighbours(a, b):
            raise InstanceError(f"a wall stands between neighbouring tiles, and {a} and {b} are not neighbours")
        w = wall(a, b)
        walls = self.state.walls - {w} if w in self.state.walls else self.state.walls | {w}
        self._commit(replace(self.state, walls=walls))
        return w in walls

    def toggle_blocked(self, cell: Cell) -> bool:
        """Block a free tile or free a blocked one; True if now blocked."""
        cell = self._check_cell(cell)
        for kind, cells in (("start", self.state.starts), ("goal", self.state.goals)):
            if cell in cells:
                raise InstanceError(f"agent {cells.index(cell) + 1}'s {kind} is on {cell}: remove it before blocking the tile")
        blocked = self.state.blocked ^ {cell}
        self._commit(replace(self.state, blocked=blocked))
        return cell in blocked

    def place_start(self, cell: Cell) -> int | None:
        """Place the next agent's start on ``cell`` (its index), or remove the start there (None)."""
        return self._place("start", cell)

    def place_finish(self, cell: Cell) -> int | None:
        """Place the next agent's goal on ``cell`` (its index), or remove the goal there (None)."""
        return self._place("goal", cell)

    def _place(self, kind: str, cell: Cell) -> int | None:
        cell = self._check_cell(cell)
        key = "starts" if kind == "start" else "goals"
        cells = list(getattr(self.state, key))
        if cell in cells:                        # clicking a placed one removes it (thesis editor)
            cells[cells.index(cell)] = None
            self._commit(replace(self.state, **{key: tuple(cells)}))
            return None
        if cell in self.state.blocked:
            raise InstanceError(f"tile {cell} is blocked: a {kind} must be on a free tile")
        if None not in cells:
            raise InstanceError(f"all {len(cells)} {key} are placed: click one to remove it, or make a map with more agents")
        agent = cells.index(None)                # the lowest-numbered agent still without one
        cells[agent] = cell
        self._commit(replace(self.state, **{key: tuple(cells)}))
        return agent

    def apply(self, mode: str, cell: Cell, other: Cell | None = None) -> object:
        """Do what a click in ``mode`` does: on a border (``cell``, ``other``) or on a tile."""
        if mode == "wall":
            if other is None:
                raise InstanceError("wall mode: click on the border between two tiles")
            return self.toggle_wall(cell, other)
        if mode == "start":
            return self.place_start(cell)
        if mode == "finish":
            return self.place_finish(cell)
        if mode == "block":
            return self.toggle_blocked(cell)
        raise InstanceError(f"unknown editor mode {mode!r}; modes: {', '.join(MODES)}")

    # -- the result ------------------------------------------------------------------------
    @property
    def grid(self) -> Grid:
        s = self.state
        return Grid(s.width, s.height, blocked=s.blocked, walls=s.walls)

    @property
    def is_blank(self) -> bool:
        """Nothing placed yet: no wall, no blocked tile, no start or goal."""
        s = self.state
        return not (s.walls or s.blocked or any(c is not None for c in s.starts + s.goals))

    def missing(self) -> list[str]:
        """What still has to be placed, e.g. ``['agent 2: goal']``."""
        return [f"agent {i + 1}: {kind}" for i, (s, g) in enumerate(zip(self.state.starts, self.state.goals))
                for kind, c in (("start", s), ("goal", g)) if c is None]

    def to_instance(self) -> Instance:
        """The map as an instance for the solvers; InstanceError if an agent is not placed."""
        missing = self.missing()
        if missing:
            raise InstanceError("the map is not finished: place " + ", ".join(missing))
        return Instance(self.grid, self.state.starts, self.state.goals, self.state.name)


def _state_of(instance: Instance) -> EditorState:
    g = instance.grid
    return EditorState(g.width, g.height, g.walls, g.blocked, tuple(instance.starts), tuple(instance.goals),
                       instance.name)


# --- click geometry (pixels -> tiles and borders) -----------------------------------------------

def tile_at(x: float, y: float, *, width: int, height: int, tile: float, margin: float = 0) -> Cell | None:
    """The tile under pixel ``(x, y)`` of a map drawn at ``margin`` with ``tile`` px tiles, or None.

    >>> tile_at(45, 10, width=3, height=2, tile=40), tile_at(130, 10, width=3, height=2, tile=40)
    ((1, 0), None)
    """
    fx, fy = (x - margin) / tile, (y - margin) / tile
    if not (0 <= fx < width and 0 <= fy < height):
        return None
    return (int(fx), int(fy))


def border_at(x: float, y: float, *, width: int, height: int, tile: float, margin: float = 0,
              tolerance: float = 0.25) -> tuple[Cell, Cell] | None:
    """The inner tile border nearest pixel ``(x, y)``, as its two tiles, if within ``tolerance``.

    ``tolerance`` is a fraction of the tile; the outer border of the map is always a wall and
    never returned. Near a corner the nearer of the two borders wins.

    >>> border_at(41, 20, width=3, height=2, tile=40)      # just right of the line x = 40
    ((0, 0), (1, 0))
    >>> border_at(60, 38, width=3, height=2, tile=40)      # just above the line y = 40
    ((1, 0), (1, 1))
    >>> border_at(60, 20, width=3, height=2, tile=40) is None   # the middle of a tile
    True
    """
    fx, fy = (x - margin) / tile, (y - margin) / tile
    if not (-tolerance <= fx <= width + tolerance and -tolerance <= fy <= height + tolerance):
        return None
    lx, ly = round(fx), round(fy)                       # nearest vertical and horizontal grid line
    dx, dy = abs(fx - lx), abs(fy - ly)
    candidates = []
    row, col = math.floor(fy), math.floor(fx)
    if dx <= tolerance and 0 < lx < width and 0 <= row < height:
        candidates.append((dx, ((lx - 1, row), (lx, row))))
    if dy <= tolerance and 0 < ly < height and 0 <= col < width:
        candidates.append((dy, ((col, ly - 1), (col, ly))))
    return min(candidates)[1] if candidates else None


__all__ = ["EditorModel", "EditorState", "MODES", "border_at", "tile_at"]
