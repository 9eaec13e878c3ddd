"""Closed loop on per-robot clocks: a robot's line waits for it, and for the robots it depends on.

:class:`ozonav.closedloop.Controller` holds robots at step boundaries, decided as early as the
display's look-ahead needs (1.226 steps on version 3); a robot that stalls after such a decision
loses its line. The :class:`Pacer` works finer: each robot's part of the scene runs on its own
clock (its plan's timetable at its own time, :meth:`ozonav.display.retime.LiveScene.pause`), and
every camera frame it decides, per robot, whether that clock may run on to ``u`` (steps of its
plan). It may not (the clock stops: its line head stops where it is, mid-step too, and its line
stays alive under the robot) when

* *pacing*: its line head would be more than ``distance`` moves ahead of where the robot is seen
  (the schedule's position, in moves of its path: :meth:`head`);
* *lost*: the robot is not seen, or seen off its path (the instructor sees which robot and where:
  :attr:`lost`); everything waiting for it waits on;
* *dependencies*: for a type-2 edge ``(j, m) -> (i, k)`` of the action dependency graph
  (:mod:`ozonav.execution`, Hönig et al. 2019: robot ``j``'s move ``m`` leaves the cell robot
  ``i``'s move ``k`` enters), while ``i``'s head is in move ``k`` and ``j`` is not seen in its
  next cell yet (``leave`` of the way there): ``i``'s head stays ``clearance`` tiles short of
  that cell's middle until ``j`` has arrived there (is seen at progress ``m``), and always
  ``clearance`` tiles from where ``j`` is seen. The head is never behind the robot on its path, so neither is the robot
  (up to the few millimetres a robot runs on past a line end: in ``clearance``).

Two rules are for line-following robots on curved versions (2-4; ``curved``, ``code_steps``): a
dependency stops a head ``before`` moves before a curve, not in it (a robot that reaches a line
end on an arc runs on straight, off it; the check is then for the curve's end, counting the robots
ahead on by ``predict`` of the head's way there); and a U-turn code (a wait, then back the way it came) starts only when the
robot is seen there (within ``arrive`` moves) and is never stopped half way (it flashes once).

Moves of robots that rotate along a cycle in one step (``swap``) depend on each other; those edges
are not gated: their heads turn in step (none ahead of another's), and a robot seen more than
``sync`` moves ahead of another in the cycle waits for it. The graph is acyclic otherwise, so the clocks never
wait for each other in a circle: every robot seen on its path finishes. This module is algorithms
level (positions in tiles, cell ``(0, 0)`` centred on ``(0.5, 0.5)``; no display).

>>> plan = [[(0, 0), (1, 0), (2, 0)], [(1, 1), (1, 1), (1, 0), (1, 1)]]
>>> p = Pacer(plan)
>>> p.observe([(0.5, 0.5), (1.5, 1.5)])
>>> p.hold(0, 0.5), p.hold(0, 1.0)           # robot 1 seen at its start: its head waits 0.6 ahead
(None, 'pacing')
>>> p.hold(1, 1.5)                           # robot 2 may not near (1, 0) before robot 1 is there
'waits for robot 1 to leave (1, 0)'
"""

from __future__ import annotations

import math

from . import arguments
from .errors import ArgumentValueError, PlanShapeError
from .execution import ActionGraph, action_graph
from .plan import trimmed
from .types import Cell, Plan


#: How far (moves) a seen progress may fall behind the last one (the camera's noise, not a robot going back).
BACK = 0.1


def progress_along(points: list[Cell], last: float, x: float, y: float, *, off_path: float = 0.45) -> float | None:
    """Progress (moves) of a robot seen at ``(x, y)`` (tiles) along the cell centres ``points``,
    searched near its ``last`` progress and not more than :data:`BACK` behind it (a path that goes
    back the way it came is not read backwards); ``None`` when further than ``off_path`` tiles from its path."""
    if len(points) == 1:
        return 0.0 if math.dist((x, y), (points[0][0] + 0.5, points[0][1] + 0.5)) <= off_path else None
    best = None
    for k in range(max(0, int(last) - 1), min(len(points) - 1, int(last) + 2)):
        (ax, ay), (bx, by) = points[k], points[k + 1]
        dx, dy = bx - ax, by - ay
        # never behind ``last`` by more than noise: a path that turns back on itself is not read backwards
        f = min(max(((x - ax - 0.5) * dx + (y - ay - 0.5) * dy) / (dx * dx + dy * dy), last - BACK - k, 0.0), 1.0)
        d = math.dist((x, y), (ax + 0.5 + f * dx, ay + 0.5 + f * dy))
        if best is None or d < best[0] - 1e-9:
            best = (d, k + f)
    return best[1] if best[0] <= off_path else None


def timetable(moves: list[int], u: float) -> float:
    """The head's progress (moves) at ``u`` steps when the moves start at the steps ``moves``."""
    T = math.floor(u)
    done = sum(m < T for m in moves)
    return done + min(u - T, 1.0) if T in moves else float(done)


class Pacer:
    """Per-robot clocks of ``plan`` gated by what the camera sees (see the module doc).

    ``distance`` (moves): how far a line head may run ahead of its robot; ``clearance`` (tiles):
    how close a head may come to a robot it depends on; ``lost_after``: frames unseen before a
    robot counts as lost.
    """

    def __init__(self, plan: Plan, *, distance: float = 0.6, clearance: float = 0.85, lost_after: int = 3,
                 leave: float = 0.75, sync: float = 0.02, curved: bool = True, code_steps: float = 0.0,
                 arrive: float = 0.3, before: float = 0.3, predict: float = 0.5, graph: ActionGraph | None = None):
        if not 0 < distance <= 2 or not 0 < clearance < 1:
            raise ArgumentValueError(f"distance must be in (0, 2] moves and clearance in (0, 1) tiles, "
                                     f"not {distance} and {clearance}")
        if lost_after < 1:
            raise ArgumentValueError(f"lost_after must be at least 1 frame, not {lost_after}")
        self.paths = [trimmed(p) for p in arguments.plan(plan, PlanShapeError)]
        self.graph = graph if graph is not None else action_graph(self.paths, cycles=True)
        self.distance, self.clearance, self.lost_after, self.sync = distance, clearance, lost_after, sync
        self.leave, self.before, self.predict = leave, before, predict
        import networkx as nx
        cycle = {a: frozenset(g) for g in nx.strongly_connected_components(self.graph.graph()) if len(g) > 1 for a in g}
        self.cycle = cycle
        self.waits: dict[tuple[int, int], list[tuple[int, int]]] = {}
        for before, after in self.graph.edges:
            if before not in cycle.get(after, ()):
                self.waits.setdefault(after, []).append(before)
        self.heads = [0.0] * len(self.paths)     # each head now (moves), as the caller last ran the clocks
        self.moves = [[t for t in range(len(p) - 1) if p[t] != p[t + 1]] for p in self.paths]
        self.points = [[self.graph.starts[i]] + [a.target for a in self.graph.actions[i]] for i in range(len(self.paths))]
        # the heads' curves (moves): from the edge of a tile turned on to the edge it leaves by
        self.curves = [[(k + 0.5, k + 1.5) for k in range(len(pts) - 2)
                        if curved and _turns(pts[k], pts[k + 1], pts[k + 2])] for pts in self.points]
        # U-turn waits (steps: arrival, end of the code; the move count there), when a code shows
        self.codes = [[(t, t + code_steps, timetable(self.moves[i], t)) for t in _uturns(path)] if code_steps else []
                      for i, path in enumerate(self.paths)]
        self.arrive = arrive
        n = len(self.paths)
        self.clocks = [0.0] * n
        self.progress = [0.0] * n
        self.unseen = [0] * n
        self.off = [False] * n

    def head(self, i: int, u: float) -> float:
        """Where robot ``i``'s line head is (moves of its path) at ``u`` steps of its own clock."""
        return timetable(self.moves[i], u)

    def ran(self, clocks) -> None:
        """The clocks (steps) of every robot after a frame's decisions (for cycles turning in step)."""
        self.clocks = list(clocks)
        self.heads = [self.head(i, u) for i, u in enumerate(clocks)]

    def observe(self, seen) -> None:
        """One camera frame: ``seen[i]`` robot ``i``'s position ``(x, y)`` in tiles, or ``None``."""
        if len(seen) != len(self.paths):
            raise ArgumentValueError(f"seen has {len(seen)} entries for {len(self.paths)} robots")
        for i, xy in enumerate(seen):
            if xy is None:
                self.unseen[i] += 1
                continue
            s = progress_along(self.points[i], self.progress[i], *xy)
            self.off[i] = s is None
            if s is not None:
                self.unseen[i] = 0
                self.progress[i] = min(max(self.progress[i], s), len(self.points[i]) - 1)

    @property
    def lost(self) -> tuple[tuple[int, Cell, str], ...]:
        """The robots lost now: (robot, the cell where it was last seen on its path, why)."""
        return tuple((i, self.points[i][int(round(self.progress[i]))],
                      "seen off its line" if self.off[i] else f"not seen for {self.unseen[i]} frames")
                     for i in range(len(self.paths)) if self.off[i] or self.unseen[i] >= self.lost_after)

    def _at(self, i: int, h: float) -> tuple[float, float]:
        pts = self.points[i]
        k = min(int(h), len(pts) - 2)
        (ax, ay), (bx, by) = pts[k], pts[k + 1]
        f = h - k
        return ax + 0.5 + f * (bx - ax), ay + 0.5 + f * (by - ay)

    def hold(self, i: int, u: float) -> str | None:
        """Why robot ``i``'s clock may not run on to ``u`` steps (None: it may)."""
        h = self.head(i, u)
        for ua, ue, m in self.codes[i]:          # a U-turn code flashes once: when the robot is there
            if self.clocks[i] < ue - 1e-9 and u > ua + 1e-9:
                if self.clocks[i] >= ua - 1e-9:
                    return None                   # flashing: not stopped half way
                if self.progress[i] < m - self.arrive:
                    return "waits to arrive for its U-turn code"
        if self.off[i] or self.unseen[i] >= self.lost_after:
            return "lost"
        if h - self.progress[i] > self.distance + 1e-9:
            return "pacing"
        for lo, hi in self.curves[i]:          # a robot waits before a curve, not in it (it ran on off the arc)
            if lo - self.before < h < hi and self.heads[i] <= lo - self.before + 1e-9:
                # the head goes through: what it will meet there, the robots ahead driving on meanwhile
                return self._waits(i, hi, ahead=self.predict * (hi - self.heads[i]))
        return self._waits(i, h)

    def _waits(self, i: int, h: float, ahead: float = 0.0) -> str | None:
        k = math.ceil(h - 1e-9) - 1                     # the move the head is in
        if k < 0:
            return None
        for j, m in self.cycle.get((i, k), ()):        # a cycle turns in step: no head ahead of another's
            if j != i and (self.heads[i] - k > max(self.heads[j] - m, 0.0) + 1e-9
                           or self.progress[i] - k > max(self.progress[j] - m, 0.0) + self.sync):
                return f"turns with robot {j + 1}"
        for j, m in self.waits.get((i, k), ()):
            pj = self.progress[j] + (ahead if self.progress[j] >= m - 1e-9 else 0.0)
            if pj >= m + self.leave - 1e-9:
                continue                                 # j is (nearly) in its next cell: gone
            near = ((pj < m - 1e-9 and h > k + 1 - self.clearance + 1e-9)      # not there yet, or
                    or math.dist(self._at(i, h), self._at(j, pj)) < self.clearance)  # too close
            if near:
                return f"waits for robot {j + 1} to leave {self.graph.actions[j][m].source}"
        return None


def _uturns(path) -> list[int]:
    """The steps at which ``path`` arrives at a cell where it waits and then goes back the way it came."""
    out = []
    for t in range(1, len(path) - 1):
        if path[t - 1] != path[t] == path[t + 1]:
            nxt = next((c for c in path[t + 1:] if c != path[t]), None)
            if nxt == path[t - 1]:
                out.append(t)
    return out


def _turns(a: Cell, b: Cell, c: Cell) -> bool:
    """Whether a path a -> b -> c turns a quarter at b."""
    return (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]) == 0


__all__ = ["Pacer", "progress_along", "timetable"]
