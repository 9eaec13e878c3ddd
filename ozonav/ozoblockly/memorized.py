"""Memorized-path programs (Barták et al.): one program per robot, and the line-grid screen they run on."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path as FilePath

from ..errors import ConfigError, PlanError
from ..plan import trimmed
from ..types import Cell, Path, Plan
from .blocks import _block, _chain, _color, _compare, _delays, _number, _workspace, ozobot_int, write_ozocode


# Headings on the grid, y pointing down the screen: a turn's sign is the z of heading x move.
_DIRECTIONS = {"forward": "DIRECTION_FORWARD", "left": "DIRECTION_LEFT", "right": "DIRECTION_RIGHT"}


@dataclass(frozen=True)
class Step:
    """One instruction of a memorized path: a move (``forward``, ``left``, ``right``, ``back``:
    relative to the robot's heading) or ``wait`` for ``count`` plan steps, due at ``time``."""

    action: str
    time: int
    count: int = 1


def heading_at_start(path: Path) -> Cell:
    """The direction ``(dx, dy)`` the robot must face at its start: that of its first move.

    A robot that never moves may face any way; it gets ``(1, 0)`` (right).

    >>> heading_at_start([(2, 2), (2, 2), (2, 1)])
    (0, -1)
    """
    for a, b in zip(path, path[1:]):
        if a != b:
            return (b[0] - a[0], b[1] - a[1])
    return (1, 0)


def memorized_steps(path: Path) -> list[Step]:
    """A path as robot instructions relative to its heading; waits at the goal are dropped.

    >>> [s.action for s in memorized_steps([(0, 0), (1, 0), (1, 1), (0, 1), (1, 1)])]
    ['forward', 'right', 'right', 'back']
    """
    path = trimmed(path)
    heading = heading_at_start(path)
    steps: list[Step] = []
    for t, (a, b) in enumerate(zip(path, path[1:])):
        move = (b[0] - a[0], b[1] - a[1])
        if move == (0, 0):
            if steps and steps[-1].action == "wait":
                steps[-1] = Step("wait", steps[-1].time, steps[-1].count + 1)
            else:
                steps.append(Step("wait", t))
            continue
        if abs(move[0]) + abs(move[1]) != 1:
            raise PlanError(f"time {t}: {a} -> {b} is not a move to a neighbouring cell")
        if move == heading:
            action = "forward"
        elif move == (-heading[0], -heading[1]):
            action = "back"
        else:
            # y grows down the screen, so a negative cross product is a turn to the left.
            action = "left" if heading[0] * move[1] - heading[1] * move[0] < 0 else "right"
        steps.append(Step(action, t))
        heading = move
    return steps


def _wait_for_red() -> ET.Element:
    # OzoNav's start, not Barták et al.'s (their robots waited on their proximity sensors for obstacles
    # lifted by hand, thesis 3.1): block until the colour sensor sees the screen's red flash (300 ms).
    return _block("controls_whileUntil", fields=[("MODE", "WHILE")],
                  values=[("BOOL", _compare("NEQ", _block("system_get_surface_color"), _color("red")))])


def memorized_program(path: Path, *, speed: float = 30, step_ms: int | None = None,
                      tile_mm: float = 52.0) -> ET.Element:
    """One robot's memorized-path program: wait for red, then its steps one after another.

    ``step_ms`` is how long one plan step (a wait) lasts; by default the time a move takes,
    ``tile_mm / speed``. A U-turn is two 90 degree rotations (180 does not fit in a program's
    integers) followed by a move straight on.

    >>> root = memorized_program([(0, 0), (1, 0), (1, 0), (0, 0)], speed=30)
    >>> [b.get("type") for b in root.iter("block")][:3]
    ['controls_whileUntil', 'logic_compare', 'system_get_surface_color']
    >>> [n.text for n in root.iter("field") if n.get("name") == "NUM"]
    ['30', '127', '46', '90', '30', '90', '30']
    """
    speed = ozobot_int(speed, what="line-following speed")
    if step_ms is None:
        step_ms = round(1000 * tile_mm / speed)
    if isinstance(step_ms, bool) or not isinstance(step_ms, int) or step_ms < 10:
        raise ConfigError(f"step_ms must be a whole number of milliseconds >= 10, not {step_ms!r}")
    blocks = [_wait_for_red(), _block("system_set_lf_speed", values=[("LF_SPEED_MMPS", _number(speed))])]
    for step in memorized_steps(path):
        if step.action == "wait":
            blocks += _delays(step.count * step_ms)
            continue
        if step.action == "back":
            blocks += [_block("system_rotate", values=[("ANGLE_DEG", _number(90)), ("SPEED_MMPS", _number(speed))])
                       for _ in range(2)]
        direction = _DIRECTIONS.get(step.action, "DIRECTION_FORWARD")
        blocks += [_block("ozobot_choose_way_at_intersection", fields=[("DIRECTION", direction)]),
                   _block("ozobot_go_to_next_intersection")]
    blocks.append(_block("ozobot_stopMotors"))
    first = _chain(blocks)
    first.set("x", "20")
    first.set("y", "20")
    return _workspace(first)


def export_plan(plan: Plan, directory: str | FilePath, *, prefix: str = "robot", **options) -> list[FilePath]:
    """Write one memorized-path program per agent, ``robot-01.ozocode``, ...; the files written.

    ``options`` go to :func:`memorized_program` (``speed``, ``step_ms``, ``tile_mm``).
    """
    directory = FilePath(directory)
    directory.mkdir(parents=True, exist_ok=True)
    files = []
    for agent, path in enumerate(plan, start=1):
        file = directory / f"{prefix}-{agent:02d}.ozocode"
        try:
            program = memorized_program(path, **options)
        except PlanError as e:
            raise PlanError(f"agent {agent}: {e.message}") from None
        write_ozocode(program, file)
        files.append(file)
    return files


def line_grid_timeline(instance, config=None, *, flash_s: float = 0.3):
    """The screen for memorized-path robots: a line along every edge of the map, the intersections
    at the tile centres (the printed map of Barták et al.), and the whole map red for ``flash_s``
    seconds at Start, the signal every memorized program waits for. The flash is OzoNav's design:
    Barták et al. started their robots by lifting obstacles from their proximity sensors (thesis 3.1).

    Show it with ``RobotDisplay(timeline=...)`` (:mod:`ozonav.display.live`) or draw it with
    :func:`ozonav.display.raster.figure`.

    >>> from ozonav.grid import Grid, Instance
    >>> from ozonav.display.scene import scene_at
    >>> tl = line_grid_timeline(Instance(Grid(2, 1), [(0, 0)], [(1, 0)]))
    >>> len(scene_at(tl, 0.1)) - len(scene_at(tl, 0.5)), tl.duration
    (1, 0.3)
    """
    from ..display.config import RED, DisplayConfig
    from ..display.geometry import Polyline, rectangle
    from ..display.scene import INF, Item, Timeline, cell_center, map_items
    config = DisplayConfig() if config is None else config
    if isinstance(flash_s, bool) or not isinstance(flash_s, (int, float)) or not flash_s > 0:
        raise ConfigError(f"flash_s must be a positive number of seconds, not {flash_s!r}")
    grid = instance.grid
    items = list(map_items(instance, config))
    items += [Item(Polyline((cell_center(a, config), cell_center(b, config)), config.line_color, config.line_mm),
                   -INF, INF, "map") for a, b in grid.edges()]
    size = (grid.width * config.tile_mm, grid.height * config.tile_mm)
    # Drawn last: over the lines too, so a robot standing on an intersection reads red.
    items.append(Item(rectangle(0.0, 0.0, size[0], size[1], RED), 0.0, float(flash_s), "plan"))
    return Timeline(tuple(items), size, float(flash_s), 0, config)


__all__ = ["Step", "heading_at_start", "memorized_steps", "memorized_program", "export_plan", "line_grid_timeline"]
