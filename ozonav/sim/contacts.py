"""Robot-robot contacts: robots cannot drive through each other; touches and severe collisions.

A contact episode lasts while two robots' discs overlap. It is *severe* (thesis class SC) when
they pushed head on for :attr:`~ozonav.sim.robot.RobotSpec.head_on_s` or one pushed the other for
:attr:`~ozonav.sim.robot.RobotSpec.push_s`; any other contact is a *touch*, recorded but harmless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..types import Cell
from .failures import cell_of
from .inject import forced
from .robot import Robot, RobotSpec


def touching_pairs(robots: list[Robot], reach: float) -> set[tuple[int, int]]:
    """The pairs ``(i, j)``, ``i < j``, of robots whose centres are closer than ``reach``.

    Robots are put in square buckets ``reach`` wide, and only neighbouring buckets are compared:
    the cost grows with the robots and the close pairs, not with all pairs (10,000 robots on a
    map are 50 million pairs a time step).
    """
    buckets: dict[tuple[int, int], list[int]] = {}
    for i, r in enumerate(robots):
        buckets.setdefault((math.floor(r.x / reach), math.floor(r.y / reach)), []).append(i)
    pairs = set()
    for (bx, by), members in buckets.items():
        near = [j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for j in buckets.get((bx + dx, by + dy), ())]
        for i in members:
            for j in near:
                if i < j and math.hypot(robots[i].x - robots[j].x, robots[i].y - robots[j].y) < reach:
                    pairs.add((i, j))
    return pairs


@dataclass(frozen=True)
class Contact:
    """Two robots (0-based) touching from ``t`` on for ``seconds``, and how hard.

    ``pushed_s`` is the longest time one robot drove into the other, ``head_on_s`` the longest
    time both did at once. A contact is *severe* (thesis SC) when they pushed head on for
    :attr:`RobotSpec.head_on_s`, one pushed the other for :attr:`RobotSpec.push_s`, or one
    ``lifted`` a wheel touching the other while both drove (:attr:`Noise.lift_p`).
    """

    robots: tuple[int, int]
    t: float
    cell: Cell
    seconds: float
    pushed_s: float
    head_on_s: float
    severe: bool
    lifted: bool = False


@dataclass
class _Episode:
    """An open contact: since ``t`` on ``cell`` until ``end``; current and longest push times (s)."""

    t: float
    cell: Cell
    end: float = 0.0
    push: float = 0.0
    push_max: float = 0.0
    both: float = 0.0
    both_max: float = 0.0
    lifted: bool = False


class Contacts:
    """Robot-robot contact: a robot cannot drive into another, and contact episodes are kept.

    A robot that moved into another loses the part of its move towards the other's centre: it
    slides along a robot it grazes and stalls against one in front of it (its wheels slip). It
    *presses* the other when that stall is most of its move (the other lies within 45 degrees of
    its heading); pressing long, or head on, is a severe collision.
    """

    def __init__(self, spec: RobotSpec, tile: float, *, lift_p: float = 0.0, rng: np.random.Generator | None = None):
        self.spec, self.tile = spec, tile
        self.lift_p, self.rng = lift_p, rng
        self.lift_closing_mm_s = 15.0       # half the speed of one robot: robots meeting, not following
        self.open: dict[tuple[int, int], _Episode] = {}
        self.closed: list[Contact] = []

    def resolve(self, robots: list[Robot], before: list[tuple[float, float]], t: float, dt: float) -> Contact | None:
        """Take back the moves into other robots; returns the first severe contact, if any."""
        reach = 2 * self.spec.radius_mm
        pairs = touching_pairs(robots, reach)
        xy = [(r.x, r.y) for r in robots]
        for pair in list(self.open):
            if pair not in pairs:
                self.closed.append(self._finish(pair, self.open.pop(pair)))
        severe = None
        for i, j in sorted(pairs):
            if (i, j) not in self.open:
                self.open[(i, j)] = _Episode(t, cell_of((xy[i][0] + xy[j][0]) / 2, (xy[i][1] + xy[j][1]) / 2, self.tile))
                # Meeting while both drive towards each other (not one catching up with the other),
                # a robot may lift a wheel and leave its line.
                closing = (math.hypot(before[i][0] - before[j][0], before[i][1] - before[j][1])
                           - math.hypot(xy[i][0] - xy[j][0], xy[i][1] - xy[j][1])) / dt
                meeting = robots[i].velocity > 0 and robots[j].velocity > 0 and closing >= self.lift_closing_mm_s
                drawn = bool(self.lift_p and self.rng is not None and meeting and self.rng.random() < self.lift_p)
                self.open[(i, j)].lifted = drawn or (meeting and (forced(robots[i], "lift") or forced(robots[j], "lift")))
            ep = self.open[(i, j)]
            ep.end = t + dt
            presses = [self._push_back(robots[a], before[a], robots[b]) for a, b in ((i, j), (j, i))]
            ep.push = ep.push + dt if any(presses) else 0.0
            ep.both = ep.both + dt if all(presses) else 0.0
            ep.push_max = max(ep.push_max, ep.push)
            ep.both_max = max(ep.both_max, ep.both)
            if severe is None and self._severe(ep):
                severe = self._finish((i, j), self.open.pop((i, j)))
                self.closed.append(severe)
        return severe

    def _push_back(self, robot: Robot, before: tuple[float, float], other: Robot) -> bool:
        """Remove the part of ``robot``'s last move towards ``other``; whether it pressed it."""
        if robot.velocity <= 0:
            return False
        nx, ny = other.x - before[0], other.y - before[1]
        norm = math.hypot(nx, ny) or 1.0
        nx, ny = nx / norm, ny / norm
        dx, dy = robot.x - before[0], robot.y - before[1]
        into = dx * nx + dy * ny
        if into <= 0:
            return False
        robot.x, robot.y = before[0] + dx - into * nx, before[1] + dy - into * ny
        return into >= math.cos(math.radians(45)) * math.hypot(dx, dy)

    def _finish(self, pair: tuple[int, int], ep: _Episode) -> Contact:
        return Contact(pair, round(ep.t, 2), ep.cell, round(ep.end - ep.t, 2),
                       round(ep.push_max, 2), round(ep.both_max, 2), self._severe(ep), ep.lifted)

    def _severe(self, ep: _Episode) -> bool:
        return ep.lifted or ep.both_max >= self.spec.head_on_s or ep.push_max >= self.spec.push_s

    def all(self) -> tuple[Contact, ...]:
        done = self.closed + [self._finish(p, ep) for p, ep in self.open.items()]
        return tuple(sorted(done, key=lambda c: (c.t, c.robots)))


__all__ = ["Contact", "Contacts"]
