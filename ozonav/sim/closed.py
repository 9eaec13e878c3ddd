"""The virtual Ozobots on the closed-loop display (simulated; issue #22, ``docs/CLOSEDLOOP.md``).

:func:`run_virtual` drives the real virtual Ozobots of :mod:`ozonav.sim.run` (sensing the scene
through :mod:`ozonav.sim.sensing`, the calibrated noise with its missed bars) on the display of a
plan, open loop (the plan's own timeline) or closed loop: each step boundary ``T`` is decided
:func:`~ozonav.display.retime.lookahead_steps` steps before it by the
:class:`~ozonav.closedloop.Controller`, from the robots' poses as a camera sees them
(:data:`CAMERA`), and the display becomes the re-timed plan's (:class:`~ozonav.display.retime.LiveScene`:
nothing shown changes). :class:`~ozonav.sim.loop.Perturbation` makes the robots differ the way real
ones do: a speed spread (the noise model's ``speed_sd``), stalls of 1-3 s (the body stands, its
firmware runs on), late starts; the missed bars are the noise model's ``miss_p``.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> run_virtual(inst, [[(0, 0), (1, 0), (2, 0)]], closed=True, perturbation=CALM, seed=0).outcome
'ok'
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from ..closedloop import Controller
from ..display.config import DisplayConfig
from ..display.retime import LiveScene
from ..grid import Instance
from ..maneuvers import visits
from ..pacing import Pacer
from ..types import Plan
from .loop import CALM, LoopRun, Perturbation
from .noise import noise_level
from .robot import STILL
from .run import RunOptions, _Run
from .sensing import SceneIndex
from .sensors import sense_all


@dataclass(frozen=True)
class CameraModel:
    """How the controller sees a robot: Gaussian position error ``sigma_mm`` (per axis), poses
    ``latency_s`` old, a pose missing with probability ``dropout``. Measured with the virtual
    camera (``docs/CAMERA.md``, ``python -m bench camera --runs 9 --fps 3``): position error p50
    0.25 mm, p95 0.63 mm (sigma 0.26 mm gives a p95 of 0.63 mm for the distance), 3594 of 3594
    robot-frames detected, frame to pose p95 225 ms. The heading (p95 1.15 degrees) is not used."""

    sigma_mm: float = 0.26
    latency_s: float = 0.225
    dropout: float = 0.0


CAMERA = CameraModel()

#: How far (moves) a virtual Ozobot on time is seen behind its line head: it drives 0.41-0.49
#: moves behind it (p50; p95 0.56-0.66; calm runs of ordering, rotation, evacuation_robust, snake),
#: and the camera's latency adds 0.14 moves (225 ms of a 1.62 s step).
LAG = 0.8

#: How often the camera's poses reach the pacer (:class:`~ozonav.pacing.Pacer`): 10 frames a second.
FRAME_S = 0.1

#: How far (moves) a virtual Ozobot's schedule may run ahead of where it is seen: on time it is seen
#: :data:`LAG` behind less its 0.14 moves of latency... (p50 0.59); a stalled one loses its line at 0.74 + its sensor reach.
DISTANCE = 0.7

#: A paced run ends when every robot has stood this long (s) without all being home (a dead end).
STUCK_S = 10.0

#: A U-turn code starts when its robot is seen this close (moves) to the wait: where a robot on time
#: is seen then (:data:`LAG` less latency), so it reads the code's end and turns once, as calibrated.
ARRIVE = 0.6


def run_virtual(instance: Instance, plan: Plan, *, closed: bool, perturbation: Perturbation | None = None,
                seed: int = 0, run: int = 0, options: RunOptions | None = None, camera: CameraModel = CAMERA,
                lead: float = 0.25, keep: int | None = None, lag: float = LAG, pace: Pacer | None = None,
                frame_s: float = FRAME_S) -> LoopRun:
    """One run of ``plan`` by virtual Ozobots, open or closed loop; ``outcome`` ``ok`` or the
    failure's thesis class (``SC`` a collision; the others: the robot lost its line or its way).

    ``options`` are :func:`~ozonav.sim.run.run_once`'s (version, noise, ...); run ``run`` of
    ``seed`` draws the robots from ``[seed, run]`` as :func:`~ozonav.sim.run.simulate` does, the
    perturbations and the camera from ``[seed, run, 3000]``. The controller decides
    ``lookahead + lag`` moves early (``lag``: how far a robot on time is seen behind its line
    head, :data:`LAG`). A run ends at the first robot that lost its line or its way.

    ``pace`` (a :class:`~ozonav.pacing.Pacer` of the plan) runs closed loop on per-robot clocks
    instead (``closed`` then unused): every camera frame (``frame_s``) each robot's clock runs on
    for a frame unless the pacer holds it, and then its part of the scene pauses for that frame
    (:meth:`~ozonav.display.retime.LiveScene.pause`: its line stops and stays).
    """
    o = RunOptions.of(options)
    p = Perturbation() if perturbation is None else perturbation
    base = noise_level(o.noise)
    if p.speed_spread:
        o = replace(o, noise=replace(base, speed_sd=max(base.speed_sd, p.speed_spread)))
    live = LiveScene(instance, plan, o.config, o.version, o.v4)
    index = SceneIndex.from_timeline(live.timeline)
    state = _Run(instance, live.plan, o, seed, run, live.timeline, index)
    rng = np.random.default_rng([seed, run, 3000])
    n, step, tile, dt = len(plan), o.config.step_time_s, o.config.tile_mm, o.dt
    late = [rng.uniform(*p.late_s) if rng.random() < p.late_p else 0.0 for _ in range(n)]
    stalled_until = list(late)
    control = Controller(live.plan, lead=lead, keep=keep, early=live.lookahead + lag) if closed and pace is None else None
    held, pauses, next_frame, still_since = [False] * n, 0, 0.0, None
    poses: deque = deque()
    goals = [visits(path)[-1].cell for path in live.plan]
    limit = state.end * 3 + 60.0
    t, arrived = 0.0, None
    while t < limit:
        if control is not None and not control.finished:
            poses.append((t, [(r.x, r.y) for r in state.robots]))
            while len(poses) > 1 and poses[1][0] <= t - camera.latency_s:
                poses.popleft()
            # decide every boundary due before the next time step, from what the camera shows now
            while not control.finished and (control.boundary - live.lookahead) * step < t + dt - 1e-9:
                seen = []
                for i, (x, y) in enumerate(poses[0][1]):
                    if camera.dropout and rng.random() < camera.dropout:
                        seen.append(None)
                        continue
                    x, y = x + rng.normal(0, camera.sigma_mm), y + rng.normal(0, camera.sigma_mm)
                    s = control.progress_of(i, x / tile, y / tile)
                    seen.append("off" if s is None else s)
                control.step(seen)
                change = live.retime(control.plan, min(t, (control.boundary - 1 - live.lookahead) * step))
                if change.agents:
                    index = SceneIndex.from_timeline(live.timeline)
                    for i in change.agents:
                        state.routes[i].visits = visits(live.plan[i])
                    state.end = max(state.end, live.timeline.duration + o.config.tail_s + 3.0)
        if pace is not None and t >= next_frame - 1e-9:
            poses.append((t, [(r.x, r.y) for r in state.robots]))
            while len(poses) > 1 and poses[1][0] <= t - camera.latency_s:
                poses.popleft()
            pace.observe([None if camera.dropout and rng.random() < camera.dropout else
                          ((x + rng.normal(0, camera.sigma_mm)) / tile, (y + rng.normal(0, camera.sigma_mm)) / tile)
                          for x, y in poses[0][1]])
            for i in range(n):
                stop = pace.hold(i, (live.clock(i, t) + frame_s) / step) is not None
                pauses += stop and not held[i]
                held[i] = stop
                if stop:
                    live.pause(i, t, frame_s)
                    state.routes[i].paused_s += frame_s
            pace.ran([live.clock(i, t + frame_s) / step for i in range(n)])
            if any(held):
                index = index.retimed(live.timeline.items)
                state.end = max(state.end, live.timeline.duration + o.config.tail_s + 3.0)

            next_frame = t + frame_s
        sense_all(state.robots, index, t)
        frozen = []
        for i, robot in enumerate(state.robots):
            if t < stalled_until[i]:
                frozen.append((robot, robot.x, robot.y, robot.heading))
            elif p.stall_per_s and robot.mode not in STILL and rng.random() < p.stall_per_s * dt:
                stalled_until[i] = t + rng.uniform(*p.stall_s)
        state.advance(t)
        for robot, x, y, heading in frozen:        # the body stands; its firmware runs on
            robot.x, robot.y, robot.heading = x, y, heading
        on_goal = all((int(r.x // tile), int(r.y // tile)) == g and r.mode in STILL
                      for r, g in zip(state.robots, goals))
        arrived = (arrived if arrived is not None else t + dt) if on_goal else None
        if state.over or any(route.stranded(t) for route in state.routes):
            break
        # paced: every robot standing for STUCK_S while not all home is a dead end (nothing moves again)
        standing = all(r.mode in STILL for r in state.robots) and not on_goal
        still_since = (t if still_since is None else still_since) if standing else None
        if pace is not None and still_since is not None and t - still_since > STUCK_S:
            break
        t += dt
    result = state.result()
    holds = sum(len(d.held) for d in control.decisions) if control is not None else pauses
    if result.failure is not None:
        f = result.failure
        return LoopRun(f.kind, result.duration, f.robot, f.time, holds)
    return LoopRun("ok", arrived if arrived is not None else result.duration, holds=holds)


def pacer(plan: Plan, config: DisplayConfig | None = None, **settings) -> Pacer:
    """The :class:`~ozonav.pacing.Pacer` for virtual Ozobots on ``config``'s display: no stop in a
    curve, a U-turn code shown once the robot is there (``code_s``, :data:`ARRIVE`), ``distance``
    :data:`DISTANCE`."""
    config = config or DisplayConfig()
    settings = {"distance": DISTANCE, "code_steps": config.code_s / config.step_time_s, "arrive": ARRIVE, **settings}
    return Pacer(plan, curved=True, **settings)


@dataclass(frozen=True)
class LoopRow:
    """One stored run of ``python -m bench closedloop`` (a row of :data:`LOOP_FILE`)."""

    model: str
    plan: str
    mode: str
    perturbed: str
    seed: int
    run: int
    outcome: str
    makespan_s: float
    planned_s: float
    holds: int


#: The stored closed-loop runs the course reads, in ``maps/records/``, and the command that wrote them.
LOOP_FILE = "sim-closed-loop.csv"
RECOMPUTE = ("nice -n 10 python -m bench closedloop --model virtual --runs 6 --calm-runs 2 --seeds 0 1 2 "
             "--out maps/records/sim-closed-loop.csv")
_FIELDS = tuple(LoopRow.__dataclass_fields__)


def write_rows(rows, file) -> None:
    """Store ``rows`` as CSV (atomically)."""
    import csv
    import io

    from ..files import atomic_file
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(_FIELDS)
    for r in rows:
        writer.writerow([getattr(r, f) for f in _FIELDS])
    with atomic_file(file, what="closed-loop runs") as f:
        f.write(text.getvalue().encode())


def read_rows(file=None) -> list[LoopRow]:
    """The stored runs (default: :data:`LOOP_FILE`); a malformed row is a ``RecordError`` naming its line."""
    import csv

    from .. import maps
    from ..files import read_text
    from ..records import RecordError
    file = maps.records_folder() / LOOP_FILE if file is None else file
    lines = read_text(file, RecordError, "closed-loop runs").splitlines()
    reader = csv.reader(lines)
    if next(reader, None) != list(_FIELDS):
        raise RecordError(f"the header must be {','.join(_FIELDS)}", path=file, line=1)
    rows = []
    for number, cells in enumerate(reader, start=2):
        try:
            m, pl, mo, pe, seed, run, out, ms, ps, holds = cells
            rows.append(LoopRow(m, pl, mo, pe, int(seed), int(run), out, float(ms), float(ps), int(holds)))
        except ValueError as error:
            raise RecordError(f"bad row {cells!r}: {error}", path=file, line=number) from None
    return rows


def loop_table(rows, *, header: bool = True) -> str:
    """Successes, failure classes and the extra makespan (mean / worst, s) per plan, mode and perturbation."""
    groups: dict[tuple, list[LoopRow]] = {}
    for r in rows:
        groups.setdefault((r.perturbed, r.plan, r.mode), []).append(r)
    out = [f"{'perturbed':9} {'plan':18} {'mode':14} {'ok':>7}  {'failures':24} {'extra s mean':>12} {'worst':>6}"] if header else []
    for (perturbed, plan, mode), runs in groups.items():
        ok = [r for r in runs if r.outcome == "ok"]
        fails: dict[str, int] = {}
        for r in runs:
            if r.outcome != "ok":
                fails[r.outcome] = fails.get(r.outcome, 0) + 1
        extra = [r.makespan_s - r.planned_s for r in ok]
        mean = f"{sum(extra) / len(extra):12.1f}" if extra else f"{'-':>12}"
        worst = f"{max(extra):6.1f}" if extra else f"{'-':>6}"
        failures = " ".join(f"{k} {v}" for k, v in sorted(fails.items())) or "-"
        out.append(f"{perturbed:9} {plan:18} {mode:14} {len(ok):3}/{len(runs):<3}  {failures:24} {mean} {worst}")
    return "\n".join(out)


__all__ = ["run_virtual", "CameraModel", "CAMERA", "CALM", "LAG", "LoopRow", "LOOP_FILE", "RECOMPUTE",
           "write_rows", "read_rows", "loop_table"]
