"""The thesis failure classes told from trajectories alone: what a camera (or a watcher) sees.

:func:`observed_failure` classifies a run from the robots' poses over time and the plan, with no
access to a robot's sensors or firmware: the simulator's own :func:`~ozonav.sim.failures.classify`
reads its robots' internal events (a bar not noticed, a line end, a U-turn read). Both end with
the same plan rules (:func:`~ozonav.sim.failures.by_plan`) and follow the robot along its plan the
same way (:class:`~ozonav.sim.failures.Route` reads only positions); what differs is how the
moment and the cause of a loss are found:

- the loss is the start of the robot's last stop before it was stranded (it left its path, or its
  line had gone under it; the firmware stops a robot at a line end), put between two poses at
  the speed it drove up to it and back by the firmware's coast after a line end (time and
  place: it decides the tile whose plan classes the loss); or, if it turned round on the spot where its plan does not turn
  back (a line end it did not recognise), the start of its last such turn, put back from the
  first pose turned 30 degrees at the pivot's rate: the robot is lost there, whatever it did
  facing the wrong way afterwards;
- a severe collision (SC) is two robots touching (centres nearer than twice the radius and
  :data:`TOUCH_MM`) after which one of them made no more progress and failed, while neither had
  failed before: a robot stranded before the touch, or one that began such a turn before it
  (it turns on the spot and drives back into the robot behind it), failed first;
- a missed intersection (MI) is a robot lost on or after a curve of version 3 or later that came
  to the curve faster than the blue speed the last bar before it asks for (it did not notice the
  bar), its speed taken from a second before its tile to 0.4 s into it; placed the wrong way round (``orientation``) and a wrong way at a crossing
  (``wrong_way``: another way out than the plan's, not back the way it came) are read from the
  headings and cells.

Poses may have gaps (NaN, e.g. a cap not seen in a frame): the last pose seen stands in.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from ..display.config import DisplayConfig
from ..display.version4 import program_speeds
from ..grid import Instance
from ..maneuvers import is_oscillation, is_reverse, is_turn, is_uturn_wait, visits
from ..types import Plan
from .body import RobotSpec
from .failures import Failure, Route, by_plan, cell_of, placed_off

#: Slower than this (mm/s) over :data:`STOP_WINDOW_S` counts as standing.
STOP_MM_S = 4.0
STOP_WINDOW_S = 0.4
#: Two robot centres nearer than twice the radius and this (mm) touch.
TOUCH_MM = 1.0


def observed_failure(instance: Instance, plan: Plan, times, poses, *, version: int = 3,
                     config: DisplayConfig | None = None, spec: RobotSpec | None = None) -> Failure | None:
    """The first failure of a run seen as ``poses[k, robot] = (x_mm, y_mm, heading)`` (radians,
    NaN where unseen) at ``times[k]`` (s after Start), or None when every robot ended on its goal."""
    config = config or DisplayConfig()
    spec = spec or RobotSpec()
    times = np.asarray(times, dtype=float)
    poses = _filled(np.asarray(poses, dtype=float))
    tile, step = config.tile_mm, config.step_time_s
    robots = len(plan)
    routes = [Route(visits(path), tile, step, config.tail_s) for path in plan]
    at = SimpleNamespace(x=0.0, y=0.0)
    for k, t in enumerate(times):
        for route, (x, y, _) in zip(routes, poses[k]):
            at.x, at.y = x, y
            route.update(at, t)
    end = float(times[-1])
    moving = [_moving(times, poses[:, a, :2]) for a in range(robots)]
    on_goal = [cell_of(*poses[-1, a, :2], tile) == routes[a].visits[-1].cell and not moving[a][-1]
               for a in range(robots)]
    if all(on_goal):
        return None
    failed_at = [routes[a].stranded_at if routes[a].stranded_at is not None else (None if on_goal[a] else end)
                 for a in range(robots)]
    speeds = program_speeds(config, version)
    turns = [_turn_rounds(times, poses[:, a], moving[a], routes[a], spec.turn_rate) for a in range(robots)]
    collision = _collision(times, poses, moving, routes, failed_at, 2 * spec.radius_mm + TOUCH_MM, tile, spec)
    if collision is not None:
        # As the simulator judges a severe collision: robots that had failed by themselves before
        # it (stranded, or turned round where their plan does not) failed first, classified by
        # what they did before it; otherwise the collision is the failure.
        t_c, pair, cell = collision
        first = [a for a in range(robots) if failed_at[a] is not None and (
            (routes[a].stranded_at is not None and routes[a].stranded_at < t_c)
            or any(t < t_c for t in turns[a]))]
        failures = [_failure(a, routes[a], times, poses[:, a], moving[a], failed_at[a], turns[a], version, config,
                             speeds, spec, before=t_c) for a in first]
        failures = failures or [Failure("SC", pair[0], cell, t_c, f"robots {pair[0] + 1} and {pair[1] + 1} met and "
                                        f"one of them stopped there for good")]
    else:
        failures = [_failure(a, routes[a], times, poses[:, a], moving[a], failed_at[a], turns[a], version, config,
                             speeds, spec) for a in range(robots) if failed_at[a] is not None]
    failures.sort(key=lambda f: (f.time, f.robot))
    return failures[0]


def _turn_rounds(times, pose, moving, route, turn_rate: float) -> list[float]:
    """When the robot began to turn round (its heading 135 degrees or more from a second before,
    having driven) on a tile where its plan does not turn back: the firmware's turn at a line end
    it did not recognise. The start is put back from the first pose turned 30 degrees or more at
    the pivot's rate (a pivot of half a second falls between two frames at 3 per second)."""
    starts: list[float] = []
    for k in range(len(times)):
        j = int(np.searchsorted(times, times[k] - 1.0))
        if j == k or not moving[j:k + 1].any():
            continue
        turned = np.abs((pose[j:k + 1, 2] - pose[j, 2] + math.pi) % (2 * math.pi) - math.pi)
        if turned[-1] < math.radians(135):
            continue
        m = j + int(np.argmax(turned >= math.radians(30)))
        start = max(float(times[m]) - float(turned[m - j]) / turn_rate, float(times[max(m - 1, 0)]))
        i = route.visit_at(start)
        v = route.visits[i]
        if is_uturn_wait(v) or is_oscillation(v) or (i + 1 < len(route.visits) and is_oscillation(route.visits[i + 1])):
            continue
        if not starts or start > starts[-1] + 0.5:
            starts.append(start)
    return starts


def _stop_time(times, pose, k: int) -> tuple[float, float]:
    """When a robot standing from pose ``k`` on came to a stop, and how fast it drove up to it
    (0 if not seen): the last pose more than a millimetre away, plus that distance at that speed."""
    m = k - 1
    while m > 0 and math.hypot(*(pose[m, :2] - pose[k, :2])) <= 1.0:
        m -= 1
    if m <= 0:
        return float(times[k]) - STOP_WINDOW_S / 2, 0.0
    v = math.hypot(*(pose[m, :2] - pose[m - 1, :2])) / max(float(times[m] - times[m - 1]), 1e-9)
    gap = math.hypot(*(pose[k, :2] - pose[m, :2]))
    return float(times[m]) + min(gap / v if v > STOP_MM_S else math.inf, float(times[m + 1] - times[m])), v


def _failure(agent, route, times, pose, moving, failed_at, turns, version, config, speeds, spec, *,
             before=math.inf) -> Failure:
    tile, step = config.tile_mm, config.step_time_s
    vs = route.visits
    before = min(before, failed_at + step if route.stranded_at is not None else math.inf)
    stops = [k for k in range(1, len(times)) if moving[k - 1] and not moving[k] and times[k] <= before]
    k = stops[-1] if stops else int(np.searchsorted(times, min(before, times[-1]), side="right")) - 1
    t_fail, xy = float(times[k]), pose[k, :2]
    if stops:
        t_fail, v = _stop_time(times, pose, k)
        if v > STOP_MM_S:
            # It coasted on past where its line ended (the firmware's overshoot): lost that far back.
            back = spec.overshoot_mm(v)
            t_fail -= back / v
            xy = xy - back * np.array([math.cos(pose[k, 2]), math.sin(pose[k, 2])])
    turned = [t for t in turns if t <= before]
    if turned:
        # Turned round by itself: lost there (what it did afterwards, facing the wrong way, follows).
        t_fail = turned[-1]
        k = int(np.searchsorted(times, t_fail))
        xy = pose[k, :2]
    where = cell_of(xy[0], xy[1], tile)
    drove = bool(np.nansum(np.hypot(*np.diff(pose[:, :2], axis=0).T)) >= 3.0) and any(moving)
    first = vs[0].goes
    planned = math.atan2(first[1], first[0]) if first is not None else 0.0
    if route.visit_at(t_fail) == 0 and placed_off(float(pose[0, 2]), planned) and len(vs) > 1:
        return Failure("orientation", agent, vs[0].cell, t_fail if drove else 0.0, "placed facing away from its first move")
    if route.off is not None:
        # Leaving the path another way than the plan's from a tile it drives straight through
        # (off a turn's tile, it is a robot that lost its line on the curve and ran on). Back the
        # way it came is no way taken at an intersection but a turn round (a line end read where
        # none was, as at a wait on a turn's guiding line): its class is the plan's there.
        t_off, cell = route.off
        v = vs[route.visit_at(t_off)]
        way = (cell[0] - v.cell[0], cell[1] - v.cell[1])
        back = is_reverse(tuple(v.came) if v.came is not None else None, way)
        if v.goes is not None and way != tuple(v.goes) and abs(way[0]) + abs(way[1]) == 1 and not is_turn(v) \
                and not back:
            return Failure("wrong_way", agent, v.cell, round(t_off - tile / 2 / speeds["black"], 2),
                           "left its path at an intersection")
    i = route.visit_at(t_fail)
    failure = by_plan(agent, vs, i, where, t_fail, version, drove=drove)
    if failure.kind == "EC" and version >= 3:
        turn = i if is_turn(vs[i]) else i - 1
        entered = next((t for t, j in route.history if j == turn), None)
        if entered is not None and turn > 0:
            # From a second before it came onto the curve's tile into the curve's first part: the
            # blue bar may lie just before the tile, and a robot that missed it enters at speed.
            lo = int(np.searchsorted(times, entered - 1.0))
            hi = int(np.searchsorted(times, entered + 0.4))
            if hi - lo >= 1 and times[hi - 1] > times[lo]:
                dist = float(np.sum(np.hypot(*np.diff(pose[lo:hi, :2], axis=0).T)))
                speed = dist / (times[hi - 1] - times[lo])
                if speed > (speeds["blue"] + speeds["black"]) / 2:
                    return Failure("MI", agent, vs[turn - 1].cell, round(entered - 1.0, 2),
                                   f"came to the curve at {speed:.0f} mm/s, not slowed by the blue bar before it")
    return failure


def _filled(poses: np.ndarray) -> np.ndarray:
    """NaN poses replaced by the robot's last pose seen (the first pose seen before that)."""
    out = poses.copy()
    for a in range(out.shape[1]):
        seen = ~np.isnan(out[:, a, 0])
        if not seen.any():
            continue
        idx = np.where(seen, np.arange(len(out)), 0)
        np.maximum.accumulate(idx, out=idx)
        idx[: int(np.argmax(seen))] = int(np.argmax(seen))
        out[:, a] = out[idx, a]
    return out


def _moving(times: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Per time: whether the robot moved faster than :data:`STOP_MM_S` since the last pose at
    least :data:`STOP_WINDOW_S` before (False for the poses less than that after the first)."""
    out = np.zeros(len(times), dtype=bool)
    back = np.searchsorted(times, times - STOP_WINDOW_S + 1e-9, side="right") - 1
    for k, j in enumerate(back):
        if j >= 0:
            out[k] = math.hypot(*(xy[k] - xy[j])) > STOP_MM_S * (times[k] - times[j])
    return out


def _collision(times, poses, moving, routes, failed_at, reach, tile, spec):
    """The first severe touch ``(t, (i, j), cell)``: robots i and j met head on (both driving,
    closing at 15 mm/s or more) or touched for :attr:`RobotSpec.push_s`, and one of them failed,
    stopping within a second of the touch and making no more progress (or the poses end there);
    None if there is none. (A robot stalled against another stands still in its poses: how hard
    it pushed is not seen, so these are the signs.)"""
    robots, found = poses.shape[1], []
    for i in range(robots):
        for j in range(i + 1, robots):
            d = np.hypot(poses[:, i, 0] - poses[:, j, 0], poses[:, i, 1] - poses[:, j, 1])
            touch = d < reach
            # A robot knocked off its line makes no more progress: its last new tile came before
            # the touch (or while driving into it, within half a tile at the black speed).
            last = [routes[a].history[-1][0] for a in (i, j) if failed_at[a] is not None]
            if not last or not touch.any():
                continue
            for k in np.flatnonzero(touch & ~np.r_[False, touch[:-1]]):
                if times[k] < min(last) - 0.5 * tile / 30.0:
                    continue
                stop = k
                while stop + 1 < len(times) and touch[stop + 1]:
                    stop += 1
                b = max(0, int(np.searchsorted(times, times[k] - 0.3)) - 1)
                dt = max(times[k] - times[b], 1e-9)
                moved = [math.hypot(*(poses[k, a, :2] - poses[b, a, :2])) / dt > STOP_MM_S for a in (i, j)]
                closing = (d[b] - d[k]) / dt
                ended = stop == len(times) - 1
                soon = int(np.searchsorted(times, times[k] + 1.0, side="right"))
                knocked = ended or any(failed_at[a] is not None and not moving[a][k:soon].all()
                                       and routes[a].history[-1][0] <= times[k] + 0.5 for a in (i, j))
                if knocked and ((all(moved) and closing >= 15.0) or times[stop] - times[k] >= spec.push_s
                                or (ended and any(moved))):
                    mid = (poses[k, i, :2] + poses[k, j, :2]) / 2
                    found.append((not ended, float(times[k]), (i, j), cell_of(mid[0], mid[1], tile)))
                    break
    # Robots knocked off their lines stay where they met: a touch that lasts to the end of the
    # poses comes first (a simulated run even ends at it: an earlier touch was harmless).
    return min(found)[1:] if found else None


__all__ = ["observed_failure"]
