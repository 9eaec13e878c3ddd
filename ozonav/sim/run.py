"""Runs of virtual Ozobots on a display, their outcome and the thesis failure classes (Table 5.3).

A *run* places one robot per agent on its start tile, turned as the preview arrow shows (or at
random: ``arrows=False``), plays the display timeline of the chosen version and drives every robot
with its behaviour, sensing only the scene. It ends when the display is over and every robot
stands still (or at the first severe collision). It succeeds when every robot stands on its
goal tile; otherwise the first failing robot is classified, as the thesis author did by
watching, from what the robot did and where it was in its plan:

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

Touches (robots in contact without pushing each other off) are recorded but do not fail a run.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> r = run_once(inst, [[(0, 0), (1, 0), (2, 0)]], version=3, noise="none")
>>> r.outcome, r.failure
('success', None)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..display.config import DisplayConfig, robot_speeds
from ..display.scene import Timeline, timeline
from ..errors import ConfigError
from ..grid import Instance
from ..maneuvers import Visit, is_oscillation, is_turn, is_uturn_wait, is_wait_on_turn, visits
from ..plan import makespan
from ..types import Cell, Plan
from .behaviours import Behaviour, Bot, Driver, behaviour_for
from .robot import BACK, LEFT, RIGHT, STRAIGHT, Event, Noise, Robot, RobotSpec, noise_level, sense_all
from .sensing import SceneIndex

FAILURE_CLASSES: tuple[str, ...] = ("SC", "MI", "CC", "WoT", "EC", "wrong_way", "orientation", "lost_line")
_STILL = ("idle", "await", "wait", "junction", "off")


@dataclass(frozen=True)
class Contact:
    """Two robots (0-based) touching from ``t`` on for ``seconds``, and how hard.

    ``pushed_s`` is the longest time one robot drove into the other, ``head_on_s`` the longest
    time both did at once. A contact is *severe* (thesis SC) when they pushed head on for
    :attr:`RobotSpec.head_on_s` or one pushed the other for :attr:`RobotSpec.push_s`.
    """

    robots: tuple[int, int]
    t: float
    cell: Cell
    seconds: float
    pushed_s: float
    head_on_s: float
    severe: bool


@dataclass(frozen=True)
class Failure:
    """Why a run failed: the class, which robot (0-based), on which tile and when (s)."""

    kind: str
    robot: int
    cell: Cell
    time: float
    why: str = ""


@dataclass(frozen=True)
class RunResult:
    """One run. ``trace`` (only when recorded) holds ``times`` and ``poses[k, robot] = (x, y, heading)``."""

    run: int
    outcome: str                       # "success" or "failure"
    failure: Failure | None
    contacts: tuple[Contact, ...]
    final: tuple[tuple[float, float, float], ...]
    events: tuple[tuple[Event, ...], ...]
    duration: float
    times: np.ndarray | None = field(default=None, repr=False, compare=False)
    poses: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def touches(self) -> int:
        return sum(not c.severe for c in self.contacts)

    def to_json(self) -> dict:
        f = self.failure
        return {"run": self.run, "outcome": self.outcome, "class": f.kind if f else None,
                "robot": f.robot + 1 if f else None, "cell": list(f.cell) if f else None,
                "time": round(f.time, 2) if f else None, "why": f.why if f else "", "touches": self.touches}


@dataclass(frozen=True)
class Experiment:
    """Several runs of one plan on one display version (a row of thesis Table 5.3)."""

    version: int
    noise: str
    seed: int
    results: tuple[RunResult, ...]

    @property
    def runs(self) -> int:
        return len(self.results)

    @property
    def successes(self) -> int:
        return sum(r.outcome == "success" for r in self.results)

    @property
    def failures(self) -> int:
        return self.runs - self.successes

    @property
    def classes(self) -> dict[str, int]:
        """Failure class -> number of failed runs (every class listed, zeros included)."""
        counts = dict.fromkeys(FAILURE_CLASSES, 0)
        for r in self.results:
            if r.failure is not None:
                counts[r.failure.kind] += 1
        return counts

    def to_json(self) -> dict:
        return {"runs": self.runs, "successes": self.successes, "failures": self.failures,
                "classes": self.classes, "details": [r.to_json() for r in self.results],
                "version": self.version, "noise": self.noise, "seed": self.seed}


def simulate(instance: Instance, plan: Plan, *, version: int = 3, runs: int = 1, seed: int = 0,
             noise: str | Noise = "default", config: DisplayConfig | None = None, arrows: bool = True,
             behaviour: Behaviour | None = None, spec: RobotSpec | None = None, dt: float = 0.02,
             progress: Callable[[int, int], None] | None = None) -> Experiment:
    """Run the plan ``runs`` times; run ``k`` draws from ``default_rng([seed, k])`` (same seed, same result).

    >>> from ozonav.grid import Grid, Instance
    >>> inst = Instance(Grid(2, 1), starts=[(0, 0)], goals=[(1, 0)])
    >>> simulate(inst, [[(0, 0), (1, 0)]], runs=2, noise="none").successes
    2
    """
    if runs < 1:
        raise ConfigError(f"runs must be at least 1, not {runs}")
    config = DisplayConfig() if config is None else config
    tl = timeline(instance, plan, config, version)
    index = SceneIndex.from_timeline(tl)
    results = []
    for k in range(runs):
        results.append(run_once(instance, plan, version=version, config=config, seed=seed, run=k, noise=noise,
                                arrows=arrows, behaviour=behaviour, spec=spec, dt=dt, scene=(tl, index)))
        if progress is not None:
            progress(k + 1, runs)
    name = noise if isinstance(noise, str) else "custom"
    return Experiment(version, name, seed, tuple(results))


def run_once(instance: Instance, plan: Plan, *, version: int = 3, config: DisplayConfig | None = None,
             seed: int = 0, run: int = 0, noise: str | Noise = "default", arrows: bool = True,
             behaviour: Behaviour | None = None, spec: RobotSpec | None = None, dt: float = 0.02,
             record: bool = False, scene: tuple[Timeline, SceneIndex] | None = None) -> RunResult:
    """One run of the plan (see the module doc); ``record=True`` keeps every pose for a view."""
    config = DisplayConfig() if config is None else config
    spec = RobotSpec(code_color_s=config.code_color_s) if spec is None else spec
    tl, index = scene if scene is not None else (None, None)
    if tl is None:
        tl = timeline(instance, plan, config, version)
        index = SceneIndex.from_timeline(tl)
    noise_model = noise_level(noise)
    behaviour = behaviour_for(version) if behaviour is None else behaviour
    rng = np.random.default_rng([seed, run])
    speeds = robot_speeds(config)
    tile = config.tile_mm

    robots, drivers, routes, planned_heading = [], [], [], []
    for agent, path in enumerate(plan):
        vs = visits(path)
        goes = vs[0].goes
        heading = math.atan2(goes[1], goes[0]) if goes is not None else 0.0
        planned_heading.append(heading)
        if not arrows:                      # no preview: the robot is put down any way round
            heading = float(rng.integers(4)) * math.pi / 2
        cx, cy = (vs[0].cell[0] + 0.5) * tile, (vs[0].cell[1] + 0.5) * tile
        if noise_model.place_mm:
            cx, cy = cx + rng.normal(0, noise_model.place_mm), cy + rng.normal(0, noise_model.place_mm)
        if noise_model.place_deg:
            heading += math.radians(rng.normal(0, noise_model.place_deg))
        robot = Robot(spec, cx, cy, heading, noise=noise_model, rng=np.random.default_rng([seed, run, agent + 1]))
        robots.append(robot)
        drivers.append(Driver(behaviour, Bot(robot, speeds=speeds, index=agent)))
        routes.append(_Route(vs, tile))

    end = max(tl.duration, makespan(plan) * config.step_time_s + config.tail_s) + 3.0
    steps = int(math.ceil(end / dt)) + int(round(30.0 / dt))   # allow robots lagging behind to finish
    contacts = _Contacts(spec, tile)
    severe: Contact | None = None
    times, poses = [], []
    t = 0.0
    for k in range(steps):
        t = k * dt
        sense_all(robots, index, t)
        for driver in drivers:
            driver.resume()
        before = np.array([(r.x, r.y) for r in robots])
        for robot in robots:
            robot.step(t, dt)
        if len(robots) > 1:
            severe = contacts.resolve(robots, before, t + dt, dt)
        for robot, route in zip(robots, routes):
            route.update(robot, t + dt)
        if record:
            times.append(t + dt)
            poses.append([(r.x, r.y, r.heading) for r in robots])
        if severe is not None:
            for i in severe.robots:
                robots[i].knock_off()
            break
        if t + dt >= end and all(r.mode in _STILL for r in robots):
            break

    failures = []
    if severe is not None:
        # A collision after a wrong way at an intersection is that wrong way's fault.
        failures += [f for f in (_wrong_way(i, robots[i], routes[i], tile) for i in severe.robots) if f is not None]
    if severe is not None and not failures:
        failures.append(Failure("SC", severe.robots[0], severe.cell, severe.t,
                                f"robots {severe.robots[0] + 1} and {severe.robots[1] + 1} pushed into each other "
                                f"({'head on' if severe.head_on_s >= spec.head_on_s else 'one pushing the other'})"))
    else:
        for agent, (robot, route) in enumerate(zip(robots, routes)):
            goal = route.visits[-1].cell
            if _cell(robot.x, robot.y, tile) == goal and robot.mode in _STILL:
                continue
            failures.append(_classify(agent, robot, route, planned_heading[agent], version, config))
    failures.sort(key=lambda f: (f.time, f.robot))
    return RunResult(run, "failure" if failures else "success", failures[0] if failures else None,
                     contacts.all(), tuple((r.x, r.y, r.heading) for r in robots),
                     tuple(tuple(r.events) for r in robots), t + dt,
                     np.asarray(times) if record else None, np.asarray(poses) if record else None)


# -- where a robot is in its plan ------------------------------------------------------------

def _cell(x: float, y: float, tile: float) -> Cell:
    return (int(math.floor(x / tile)), int(math.floor(y / tile)))


class _Route:
    """Follows a robot along its planned visits: which visit it is on, and if it left its path."""

    def __init__(self, vs: tuple[Visit, ...], tile: float):
        self.visits = vs
        self.tile = tile
        self.at = 0
        self.history = [(0.0, 0)]          # (time, visit index) whenever it changes
        self.off: tuple[float, Cell] | None = None
        self.cell = vs[0].cell

    def update(self, robot: Robot, t: float) -> None:
        cell = _cell(robot.x, robot.y, self.tile)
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


def _classify(agent: int, robot: Robot, route: _Route, planned_heading: float, version: int,
              config: DisplayConfig) -> Failure:
    """The thesis failure class of a robot that did not end on its goal tile (see module doc)."""
    tile, step = config.tile_mm, config.step_time_s
    vs = route.visits
    ends = [e for e in robot.events if e.kind in ("line end", "lost")]
    last = ends[-1] if ends else None
    t_fail = last.t if last else robot.t
    where = _cell(last.x, last.y, tile) if last else _cell(robot.x, robot.y, tile)
    started = [e for e in robot.events if e.kind == "start"]
    placed = vs[0].cell
    if route.visit_at(t_fail) == 0 and _placed_off(robot, planned_heading) and len(vs) > 1:
        return Failure("orientation", agent, placed, t_fail if started else 0.0,
                       "placed facing away from its first move")
    wrong = _wrong_way(agent, robot, route, tile)
    if wrong is not None:
        return wrong
    missed = [e for e in robot.events if e.kind == "missed" and t_fail - 1.5 * step <= e.t <= t_fail]
    if missed:
        e = missed[-1]
        return Failure("MI", agent, _cell(e.x, e.y, tile), e.t, "did not notice an intersection")
    i = route.visit_at(t_fail)
    v = vs[i]
    if is_oscillation(v) or (i + 1 < len(vs) and is_oscillation(vs[i + 1])):
        cell = v.cell if is_oscillation(v) else vs[i + 1].cell
        return Failure("lost_line", agent, cell, t_fail, "the plan turns back here without a wait (an oscillation: "
                       "remove it first)")
    if is_uturn_wait(v):
        codes = sum(e.kind == "uturn" and route.visit_at(e.t) == i for e in robot.events)
        return Failure("CC", agent, v.cell, t_fail, f"had to turn back here and turned {codes} times")
    if is_wait_on_turn(v):
        return Failure("WoT", agent, v.cell, t_fail, "lost the line waiting on a turn")
    if version >= 2 and (is_turn(v) or (i > 0 and is_turn(vs[i - 1]))):
        return Failure("EC", agent, where, t_fail, "lost the line on or after a curve")
    if not started:
        return Failure("lost_line", agent, placed, 0.0, "never saw a line")
    return Failure("lost_line", agent, where, t_fail, "lost the line")


def _wrong_way(agent: int, robot: Robot, route: _Route, tile: float) -> Failure | None:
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


def _placed_off(robot: Robot, planned_heading: float) -> bool:
    """Whether the robot was put down turned more than 45 degrees away from its first move."""
    d = abs((robot.placed[2] - planned_heading + math.pi) % (2 * math.pi) - math.pi)
    return d > math.pi / 4


# -- contacts ----------------------------------------------------------------------------------

class _Contacts:
    """Robot-robot contact: a robot cannot drive into another, and contact episodes are kept.

    A robot that moved into another loses the part of its move towards the other's centre: it
    slides along a robot it grazes and stalls against one in front of it (its wheels slip). It
    *presses* the other when that stall is most of its move (the other lies within 45 degrees of
    its heading); pressing long, or head on, is a severe collision.
    """

    def __init__(self, spec: RobotSpec, tile: float):
        self.spec, self.tile = spec, tile
        self.open: dict[tuple[int, int], dict] = {}
        self.closed: list[Contact] = []

    def resolve(self, robots: list[Robot], before: np.ndarray, t: float, dt: float) -> Contact | None:
        """Take back the moves into other robots; returns the first severe contact, if any."""
        xy = np.array([(r.x, r.y) for r in robots])
        d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
        close = np.triu(d < 2 * self.spec.radius_mm, 1)
        pairs = set(zip(*map(lambda a: a.tolist(), np.nonzero(close))))
        for pair in list(self.open):
            if pair not in pairs:
                self.closed.append(self._finish(pair, self.open.pop(pair)))
        severe = None
        for i, j in sorted(pairs):
            ep = self.open.setdefault((i, j), {"t": t, "cell": _cell((xy[i, 0] + xy[j, 0]) / 2,
                                                                      (xy[i, 1] + xy[j, 1]) / 2, self.tile),
                                               "end": t, "push": 0.0, "push_max": 0.0, "both": 0.0,
                                               "both_max": 0.0})
            ep["end"] = t + dt
            presses = [self._push_back(robots[a], before[a], robots[b]) for a, b in ((i, j), (j, i))]
            ep["push"] = ep["push"] + dt if any(presses) else 0.0
            ep["both"] = ep["both"] + dt if all(presses) else 0.0
            ep["push_max"] = max(ep["push_max"], ep["push"])
            ep["both_max"] = max(ep["both_max"], ep["both"])
            if severe is None and (ep["both_max"] >= self.spec.head_on_s or ep["push_max"] >= self.spec.push_s):
                severe = self._finish((i, j), self.open.pop((i, j)))
                self.closed.append(severe)
        return severe

    def _push_back(self, robot: Robot, before: np.ndarray, other: Robot) -> bool:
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

    def _finish(self, pair: tuple[int, int], ep: dict) -> Contact:
        severe = ep["both_max"] >= self.spec.head_on_s or ep["push_max"] >= self.spec.push_s
        return Contact(pair, round(ep["t"], 2), ep["cell"], round(ep["end"] - ep["t"], 2),
                       round(ep["push_max"], 2), round(ep["both_max"], 2), severe)

    def all(self) -> tuple[Contact, ...]:
        done = self.closed + [self._finish(p, ep) for p, ep in self.open.items()]
        return tuple(sorted(done, key=lambda c: (c.t, c.robots)))


# -- the thesis experiments (chapter 5) ---------------------------------------------------------

#: The six experiment maps of thesis Table 5.1, in its order.
EXPERIMENT_MAPS: tuple[str, ...] = ("snake", "rotation", "swap", "ordering", "evacuation", "roundabout")


def experiment_plans(names: tuple[str, ...] = EXPERIMENT_MAPS):
    """The plans of thesis Table 5.2: per map the classic and the 1-robust plan (``name_robust``).

    They are the bundled experiment plans (:func:`ozonav.maps.experiment`: the prototype's stored
    plans and our optimal ones, oscillations removed). Returns ``[(plan_name, instance, plan), ...]``.
    """
    from .. import maps
    return [(plan_name, *maps.experiment(plan_name))
            for name in names for plan_name in (name, name + "_robust")]


def thesis_experiment(*, runs: int = 32, seed: int = 0, noise: str | Noise = "default", version: int = 3,
                      names: tuple[str, ...] = EXPERIMENT_MAPS, config: DisplayConfig | None = None,
                      progress: Callable[[str, int, int], None] | None = None) -> list[tuple[str, Experiment]]:
    """Thesis Table 5.3: every plan of :func:`experiment_plans` run ``runs`` times.

    Plan ``p`` uses seed ``seed + p``, so one command reproduces the whole table.
    """
    rows = []
    for p, (name, instance, plan) in enumerate(experiment_plans(names)):
        report = (lambda done, total, name=name: progress(name, done, total)) if progress else None
        rows.append((name, simulate(instance, plan, version=version, runs=runs, seed=seed + p, noise=noise,
                                    config=config, progress=report)))
    return rows


__all__ = ["simulate", "run_once", "Experiment", "RunResult", "Failure", "Contact", "FAILURE_CLASSES",
           "EXPERIMENT_MAPS", "experiment_plans", "thesis_experiment"]
