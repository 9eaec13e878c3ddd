"""Open and closed loop compared on a kinematic model of line-following robots (simulated).

This is *not* the virtual Ozobots of :mod:`ozonav.sim.run` (which sense a rendered scene): each
robot is a point that drives its plan's cell-centre polyline at its own speed and never passes its
line head (the end of its line on the display). The head runs on the plan's timetable (open loop)
or on the :class:`~ozonav.closedloop.Controller`'s re-timed plan (closed loop), which at every step
boundary sees the robots through a pose-noise model of the camera. Rules of the model:

* a robot *loses its line* when its head is more than ``tail_s / step_time_s + 0.5`` moves ahead of
  it (the line stays visible ``tail_s`` behind the head; half a tile of sensor reach); a held or
  waiting head keeps the line under the robot, as a planned wait does;
* two robots *collide* when their centres come closer than a body diameter
  (:attr:`~ozonav.sim.robot.RobotSpec.radius_mm` twice);
* :class:`Perturbation`: speed spread between robots, random stalls of 1-3 s, late starts, and the
  camera's position error (Gaussian, sigma from ``docs/CAMERA.md``: p95 0.63 mm of the virtual
  camera gives sigma 0.26 mm). Missed bars (version 3's speed codes) are not modelled.

>>> from ozonav.grid import Grid, Instance
>>> plan = [[(0, 0), (1, 0), (2, 0)]]
>>> run_loop(plan, closed=True, perturbation=CALM, seed=0).outcome
'ok'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..closedloop import Controller
from ..display.config import DisplayConfig
from ..display.retime import lookahead_steps
from ..pacing import Pacer, timetable
from ..plan import makespan, trimmed
from ..types import Plan
from .robot import RobotSpec


@dataclass(frozen=True)
class Perturbation:
    """How the simulated robots differ from the plan (times in seconds, ``pose_mm`` a camera sigma)."""

    speed_spread: float = 0.06            # each robot's speed: normal(1, spread) of the head's
    stall_per_s: float = 0.02             # stalls per second of driving, each uniform(1, 3) s
    stall_s: tuple[float, float] = (1.0, 3.0)
    late_p: float = 0.3                   # probability a robot starts late, by uniform(0.5, 2) s
    late_s: tuple[float, float] = (0.5, 2.0)
    pose_mm: float = 0.26


#: No robot perturbation; the camera's pose noise stays.
CALM = Perturbation(speed_spread=0.0, stall_per_s=0.0, late_p=0.0)


@dataclass(frozen=True)
class LoopRun:
    """One run: ``outcome`` ``ok``, ``collision``, ``lost line`` or ``stuck``; the failing ``robot``."""

    outcome: str
    makespan_s: float
    robot: int | None = None
    time_s: float | None = None
    holds: int = 0


def _point(points, q: float) -> tuple[float, float]:
    k = min(int(q), len(points) - 2) if len(points) > 1 else 0
    if len(points) == 1:
        return points[0]
    f = q - k
    (ax, ay), (bx, by) = points[k], points[k + 1]
    return ax + f * (bx - ax), ay + f * (by - ay)


def run_loop(plan: Plan, *, closed: bool, perturbation: Perturbation = Perturbation(), seed: int | list[int] = 0,
             config: DisplayConfig | None = None, spec: RobotSpec | None = None, dt: float = 0.05,
             lead: float = 0.25, keep: int | None = None, version: int = 3, pace: Pacer | None = None) -> LoopRun:
    """One simulated run of ``plan``, open loop (the plan's timetable) or closed loop.

    ``pace`` (a :class:`~ozonav.pacing.Pacer` of ``plan``) runs closed loop on per-robot clocks
    instead of step boundaries (``closed`` then unused): every time step each robot's clock runs on
    unless the pacer holds it, from the robots seen through the camera's pose noise.

    ``lead`` and ``keep`` are the controller's (``keep=1``: no robot follows another into the cell
    it leaves in the same step, which a stall within that step would turn into a collision). Each
    boundary is decided as early as display ``version`` needs
    (:func:`~ozonav.display.retime.lookahead_steps`: 1.226 steps on version 3).
    """
    config, spec, p = config or DisplayConfig(), spec or RobotSpec(), perturbation
    rng = np.random.default_rng(seed)
    n, step, tile = len(plan), config.step_time_s, config.tile_mm
    paths = [trimmed([tuple(c) for c in path]) for path in plan]
    moves = [[t for t in range(len(path) - 1) if path[t] != path[t + 1]] for path in paths]
    early = lookahead_steps(version, config)
    control = Controller(paths, lead=lead, keep=keep, early=early) if closed and pace is None else None
    own, held = [0.0] * n, [False] * n             # per-robot clocks (steps) and who is held now
    points = [[(c[0] + 0.5, c[1] + 0.5) for c in [path[0]] + [path[t + 1] for t in ts]]
              for path, ts in zip(paths, moves)]
    ends = [len(pts) - 1 for pts in points]
    speed = [max(0.3, 1 + p.speed_spread * rng.standard_normal()) if p.speed_spread else 1.0 for _ in range(n)]
    late = [rng.uniform(*p.late_s) if rng.random() < p.late_p else 0.0 for _ in range(n)]
    stalled_until = [late[i] for i in range(n)]
    q = [0.0] * n
    lose = config.tail_s / step + 0.5
    touch = 2 * spec.radius_mm / tile
    limit = (makespan(plan) * 3 + 10) * step + 30.0
    arrived = [0.0 if ends[i] == 0 else None for i in range(n)]
    t, pauses = 0.0, 0
    while t < limit:
        # the boundaries due before the next time step: the controller decides
        while control is not None and not control.finished and (control.boundary - early) * step < t + dt - 1e-9:
            seen = []
            for i in range(n):
                x, y = _point(points[i], q[i])
                seen.append(control.progress_of(i, x + rng.normal(0, p.pose_mm) / tile,
                                                y + rng.normal(0, p.pose_mm) / tile))
            control.step(["off" if s is None else s for s in seen])
        u = t / step
        if pace is not None:
            pace.observe([(x + rng.normal(0, p.pose_mm) / tile, y + rng.normal(0, p.pose_mm) / tile)
                          for x, y in (_point(points[i], q[i]) for i in range(n))])
            for i in range(n):
                stop = pace.hold(i, own[i] + dt / step) is not None
                pauses += stop and not held[i]
                held[i] = stop
                own[i] += 0.0 if stop else dt / step
            pace.ran(own)
        for i in range(n):
            # open loop: the plan's timetable, whoever is late
            head = (pace.head(i, own[i]) if pace is not None else control.head(i, min(u, control.boundary))
                    if control is not None else timetable(moves[i], u))
            if t >= stalled_until[i] and q[i] < head:
                if p.stall_per_s and rng.random() < p.stall_per_s * dt:
                    stalled_until[i] = t + rng.uniform(*p.stall_s)
                else:
                    q[i] = min(q[i] + speed[i] * dt / step, head)
            if head - q[i] > lose:
                return LoopRun("lost line", t, i, t, _holds(control, pauses))
            if arrived[i] is None and q[i] >= ends[i] - 1e-9:
                arrived[i] = t + dt
        xy = [_point(points[i], q[i]) for i in range(n)]
        for i in range(n):
            for j in range(i + 1, n):
                if math.dist(xy[i], xy[j]) < touch:
                    return LoopRun("collision", t, i, t, _holds(control, pauses))
        if all(a is not None for a in arrived):
            return LoopRun("ok", max(arrived), holds=_holds(control, pauses))
        t += dt
    return LoopRun("stuck", t, None, t, _holds(control, pauses))


def _holds(control: Controller | None, pauses: int = 0) -> int:
    return sum(len(d.held) for d in control.decisions) if control is not None else pauses


__all__ = ["Perturbation", "CALM", "LoopRun", "run_loop"]
