"""The thesis failure classes (Table 5.3): why a run failed, told from what the robots did.

A run fails when a robot does not end on its goal tile, or at the first severe collision. The
first failing robot is classified, as the thesis author did by watching, from what the robot did
and where it was in its plan:

===========  ===================================================================================
SC           severe collision: two robots pushed into each other and lost their lines
MI           missed intersection: a robot did not notice an (artificial) intersection shortly
             before it lost the line (no speed update before a curve)
CC           Color Code failure: lost where the robot had to make a U-turn (code read no time,
             or twice, or no code shown at all)
WoT          wait on a turn: lost where the robot waits on a turn
EC           exit from a curve: lost on a curve or just after it (curved versions)
wrong_way    took a way at an intersection that leaves its path (random direction problem)
orientation  placed facing another way than its first move and never got going on its path
lost_line    any other loss of the line (desynchronization, a robot too slow or too fast)
===========  ===================================================================================


>>> FAILURE_CLASSES[:5]
('SC', 'MI', 'CC', 'WoT', 'EC')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..display.config import DisplayConfig
from ..maneuvers import Visit, is_oscillation, is_turn, is_uturn_wait, is_wait_on_turn
from ..types import Cell
from .robot import BACK, LEFT, RIGHT, STRAIGHT, Robot

FAILURE_CLASSES: tuple[str, ...] = ("SC", "MI", "CC", "WoT", "EC", "wrong_way", "orientation", "lost_line")


@dataclass(frozen=True)
class Failure:
    """Why a run failed: the class, which robot (0-based), on which tile and when (s)."""

    kind: str
    robot: int
    cell: Cell
    time: float
    why: str = ""

    def __str__(self) -> str:
        """As students read it (notebooks 07, 10 print it): robots counted from 1, like agents in
        every message, e.g. ``SC: robot 1 at (3, 1) after 7.62 s: robots 1 and 3 pushed into ...``."""
        return f"{self.kind}: robot {self.robot + 1} at {self.cell} after {self.time:.2f} s" + (f": {self.why}" if self.why else "")


def cell_of(x: float, y: float, tile: float) -> Cell:
    return (int(math.floor(x / tile)), int(math.floor(y / tile)))


class Route:
    """Follows a robot along its planned visits: which visit it is on, if it left its path, and
    since when it is *stranded* (:meth:`stranded`)."""

    def __init__(self, vs: tuple[Visit, ...], tile: float, step_s: float = 1.62, tail_s: float = 1.2):
        self.visits = vs
        self.tile, self.step_s, self.tail_s = tile, step_s, tail_s
        self.at = 0
        self.history = [(0.0, 0)]          # (time, visit index) whenever it changes
        self.off: tuple[float, Cell] | None = None
        self.cell = vs[0].cell
        self.stranded_at: float | None = None
        self.paused_s = 0.0          # how long the robot's clock stood (closed loop: its line waited)

    def update(self, robot: Robot, t: float) -> None:
        if self.stranded_at is None:
            leave = self.visits[self.at].leave
            if self.off is not None or (leave is not None and t - self.paused_s > (leave + 1) * self.step_s + self.tail_s):
                self.stranded_at = t
        cell = cell_of(robot.x, robot.y, self.tile)
        if cell == self.cell:
            return
        self.cell = cell
        if self.off is not None:
            return
        if self.at + 1 < len(self.visits) and cell == self.visits[self.at + 1].cell:
            self.at += 1
            self.history.append((t, self.at))
        elif cell != self.visits[self.at].cell:
            self.off = (t, cell)

    def stranded(self, t: float) -> bool:
        """Whether at ``t`` the robot had already failed by itself: it left its path, or it was
        still on a tile while its own line up to the next tile's middle (which the head passes at
        ``leave + 1`` steps) had gone ``tail_s`` before, so that no line of its own was under its
        sensors: it had lost its line. (What it did afterwards, e.g. follow another robot's
        line, does not undo that.)"""
        return self.stranded_at is not None and self.stranded_at <= t

    def visit_at(self, t: float) -> int:
        """The visit index the robot was on at time ``t``."""
        at = 0
        for when, i in self.history:
            if when > t:
                break
            at = i
        return at


def _relative_way(heading: float, goes: tuple[int, int] | None) -> str:
    if goes is None:
        return STRAIGHT
    d = math.atan2(goes[1], goes[0]) - heading
    d = (d + math.pi) % (2 * math.pi) - math.pi
    if abs(d) < math.pi / 4:
        return STRAIGHT
    if abs(d) > 3 * math.pi / 4:
        return BACK
    return LEFT if d < 0 else RIGHT       # y grows downwards: a left turn decreases the heading


def classify(agent: int, robot: Robot, route: Route, planned_heading: float, version: int,
              config: DisplayConfig, *, before: float = math.inf) -> Failure:
    """The thesis failure class of a robot that did not end on its goal tile (see module doc),
    from what it did ``before`` a time (default: the whole run)."""
    tile, step = config.tile_mm, config.step_time_s
    vs = route.visits
    ends = [e for e in robot.events if e.kind in ("line end", "lost") and e.t <= before]
    last = ends[-1] if ends else None
    t_fail = last.t if last else robot.t
    where = cell_of(last.x, last.y, tile) if last else cell_of(robot.x, robot.y, tile)
    drove = robot.odometer >= 1.0
    placed = vs[0].cell
    if route.visit_at(t_fail) == 0 and placed_off(robot, planned_heading) and len(vs) > 1:
        return Failure("orientation", agent, placed, t_fail if drove else 0.0,
                       "placed facing away from its first move")
    wrong = wrong_way(agent, robot, route, tile)
    if wrong is not None:
        return wrong
    # The last intersection before the loss went unnoticed (so the speed was not updated, thesis
    # 5.2: fatal before a turn), within three steps (a turn tile has no bars).
    crossings = [e for e in robot.events if e.kind in ("junction", "missed") and e.t <= t_fail]
    if crossings and crossings[-1].kind == "missed" and t_fail - crossings[-1].t <= 3 * step:
        e = crossings[-1]
        return Failure("MI", agent, cell_of(e.x, e.y, tile), e.t, "did not notice an intersection")
    i = route.visit_at(t_fail)
    codes = sum(e.kind == "uturn" and route.visit_at(e.t) == i for e in robot.events)
    return by_plan(agent, vs, i, where, t_fail, version, drove=drove, uturn=f"turned {codes} times")


def by_plan(agent: int, vs: tuple[Visit, ...], i: int, where: Cell, t_fail: float, version: int, *, drove: bool,
            uturn: str = "") -> Failure:
    """The class of a robot that lost its line at ``where`` at ``t_fail`` on visit ``i`` of its
    plan, told by what the plan asked of it there (the rules :func:`classify` ends with, shared
    with the camera's classifier, :mod:`ozonav.sim.observed`); ``uturn`` adds what it did at a U-turn."""
    v = vs[i]
    if is_oscillation(v) or (i + 1 < len(vs) and is_oscillation(vs[i + 1])):
        cell = v.cell if is_oscillation(v) else vs[i + 1].cell
        return Failure("lost_line", agent, cell, t_fail, "the plan turns back here without a wait (an oscillation: "
                       "remove it first)")
    if is_uturn_wait(v):
        return Failure("CC", agent, v.cell, t_fail, "had to turn back here" + (f" and {uturn}" if uturn else ""))
    if is_wait_on_turn(v):
        return Failure("WoT", agent, v.cell, t_fail, "lost the line waiting on a turn")
    if version >= 2 and (is_turn(v) or (i > 0 and is_turn(vs[i - 1]))):
        return Failure("EC", agent, where, t_fail, "lost the line on or after a curve")
    if not drove:
        return Failure("lost_line", agent, vs[0].cell, 0.0, "never moved off its start (saw no line to follow)")
    return Failure("lost_line", agent, where, t_fail, "lost the line")


def wrong_way(agent: int, robot: Robot, route: Route, tile: float) -> Failure | None:
    """The intersection where the robot took another way than its path, if that made it leave the path."""
    if route.off is None:
        return None
    t_off = route.off[0]
    for e in reversed([e for e in robot.events if e.kind == "junction" and e.t <= t_off]):
        chosen = dict(e.info).get("chosen")
        v = route.visits[route.visit_at(e.t)]
        mx, my = (v.cell[0] + 0.5) * tile, (v.cell[1] + 0.5) * tile
        # A crossing at the tile middle is where the path may turn; bars elsewhere are passed straight.
        planned = _relative_way(e.heading, v.goes) if math.hypot(e.x - mx, e.y - my) < tile / 4 else STRAIGHT
        if chosen != planned:
            return Failure("wrong_way", agent, v.cell, e.t, f"went {chosen} at an intersection, its path goes {planned}")
        return None
    return None


def placed_off(robot: Robot | float, planned_heading: float) -> bool:
    """Whether the robot (or a heading, radians) was put down turned more than 45 degrees away from its first move."""
    placed = robot if isinstance(robot, (int, float)) else robot.placed[2]
    d = abs((placed - planned_heading + math.pi) % (2 * math.pi) - math.pi)
    return d > math.pi / 4


__all__ = ["FAILURE_CLASSES", "Failure", "Route", "classify", "by_plan", "wrong_way", "cell_of", "placed_off"]
