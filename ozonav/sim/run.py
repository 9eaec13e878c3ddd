"""Runs of virtual Ozobots on a display and their outcome.

A *run* places one robot per agent on its start tile, turned as the preview arrow shows (or at
random: ``arrows=False``), plays the display timeline of the chosen version and drives every robot
with its behaviour, sensing only the scene. It ends when the display is over and every robot
stands still (or at the first severe collision). It succeeds when every robot stands on its
goal tile; otherwise the first failing robot is classified (:mod:`ozonav.sim.failures`). Touches
(robots in contact without pushing each other off, :mod:`ozonav.sim.contacts`) are recorded but do
not fail a run.

What :func:`run_once` and :func:`simulate` share is one :class:`RunOptions`; both also take its
fields as keywords.

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> r = run_once(inst, [[(0, 0), (1, 0), (2, 0)]], version=3, noise="none")
>>> r.outcome, r.failure
('success', None)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..display.config import DisplayConfig, robot_speeds
from ..display.scene import Timeline, timeline
from ..errors import ConfigError
from ..grid import Instance
from ..maneuvers import visits
from ..plan import makespan
from ..types import Plan
from .behaviours import Behaviour, Bot, Driver, behaviour_for
from .contacts import Contact, Contacts
from .failures import FAILURE_CLASSES, Failure, Route, cell_of, classify
from .noise import Noise, noise_level
from .robot import STILL, Event, Robot, RobotSpec, sense_all
from .sensing import SceneIndex


@dataclass(frozen=True)
class RunOptions:
    """How a plan is run: the display ``version`` and ``config``, the robots' ``noise`` (a name
    of :data:`~ozonav.sim.noise.NOISE_LEVELS` or a :class:`~ozonav.sim.noise.Noise`), whether the
    preview ``arrows`` place them, their ``behaviour`` (default: the thesis's for the version),
    body ``spec`` and the time step ``dt`` (s)."""

    version: int = 3
    config: DisplayConfig = field(default_factory=DisplayConfig)
    noise: str | Noise = "default"
    arrows: bool = True
    behaviour: Behaviour | None = None
    spec: RobotSpec = field(default_factory=RobotSpec)
    dt: float = 0.02

    @classmethod
    def of(cls, options: "RunOptions | None" = None, **changes) -> "RunOptions":
        """``options`` (default: the defaults) with ``changes``; ``None`` values keep the default."""
        changes = {k: v for k, v in changes.items() if v is not None}
        return replace(options or cls(), **changes)

    @property
    def noise_name(self) -> str:
        return self.noise if isinstance(self.noise, str) else "custom"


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


def simulate(instance: Instance, plan: Plan, options: RunOptions | None = None, *, runs: int = 1, seed: int = 0,
             progress: Callable[[int, int], None] | None = None, **changes) -> Experiment:
    """Run the plan ``runs`` times; run ``k`` draws from ``default_rng([seed, k])`` (same seed, same result).

    ``changes`` are :class:`RunOptions` fields (``version=``, ``noise=``, ...).

    >>> from ozonav.grid import Grid, Instance
    >>> inst = Instance(Grid(2, 1), starts=[(0, 0)], goals=[(1, 0)])
    >>> simulate(inst, [[(0, 0), (1, 0)]], runs=2, noise="none").successes
    2
    """
    if runs < 1:
        raise ConfigError(f"runs must be at least 1, not {runs}")
    options = RunOptions.of(options, **changes)
    tl = timeline(instance, plan, options.config, options.version)
    index = SceneIndex.from_timeline(tl)
    results = []
    for k in range(runs):
        results.append(run_once(instance, plan, options, seed=seed, run=k, scene=(tl, index)))
        if progress is not None:
            progress(k + 1, runs)
    return Experiment(options.version, options.noise_name, seed, tuple(results))


def run_once(instance: Instance, plan: Plan, options: RunOptions | None = None, *, seed: int = 0, run: int = 0,
             record: bool = False, scene: tuple[Timeline, SceneIndex] | None = None, **changes) -> RunResult:
    """One run of the plan (see the module doc); ``record=True`` keeps every pose for a view.

    ``changes`` are :class:`RunOptions` fields; ``scene`` a timeline and its index built before.
    """
    o = RunOptions.of(options, **changes)
    config, spec, dt, version = o.config, o.spec, o.dt, o.version
    tl, index = scene if scene is not None else (None, None)
    if tl is None:
        tl = timeline(instance, plan, config, version)
        index = SceneIndex.from_timeline(tl)
    noise_model = noise_level(o.noise)
    behaviour = behaviour_for(version) if o.behaviour is None else o.behaviour
    rng = np.random.default_rng([seed, run])
    speeds = robot_speeds(config)
    tile = config.tile_mm
    robots, drivers, routes, planned_heading = [], [], [], []
    for agent, path in enumerate(plan):
        vs = visits(path)
        goes = vs[0].goes
        heading = math.atan2(goes[1], goes[0]) if goes is not None else 0.0
        planned_heading.append(heading)
        if not o.arrows:                      # no preview: the robot is put down any way round
            heading = float(rng.integers(4)) * math.pi / 2
        cx, cy = (vs[0].cell[0] + 0.5) * tile, (vs[0].cell[1] + 0.5) * tile
        if noise_model.place_mm:
            cx, cy = cx + rng.normal(0, noise_model.place_mm), cy + rng.normal(0, noise_model.place_mm)
        if noise_model.place_deg:
            heading += math.radians(rng.normal(0, noise_model.place_deg))
        robot = Robot(spec, cx, cy, heading, noise=noise_model, rng=np.random.default_rng([seed, run, agent + 1]))
        robots.append(robot)
        drivers.append(Driver(behaviour, Bot(robot, speeds=speeds, index=agent)))
        routes.append(Route(vs, tile))

    end = max(tl.duration, makespan(plan) * config.step_time_s + config.tail_s) + 3.0
    steps = int(math.ceil(end / dt)) + int(round(30.0 / dt))   # allow robots lagging behind to finish
    contacts = Contacts(spec, tile)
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
        if t + dt >= end and all(r.mode in STILL for r in robots):
            break

    failures = []
    if severe is not None:
        # Robots that had already failed by themselves (took a wrong way, lost their line on a
        # curve and stood there) failed first: a collision with one of them is its failure.
        failures = [classify(i, robots[i], routes[i], planned_heading[i], version, config, before=severe.t)
                    for i in range(len(robots)) if routes[i].stranded(severe.t, config.step_time_s, config.tail_s)]
        if not failures:
            failures.append(Failure("SC", severe.robots[0], severe.cell, severe.t,
                                    f"robots {severe.robots[0] + 1} and {severe.robots[1] + 1} pushed into each "
                                    f"other ({'head on' if severe.head_on_s >= spec.head_on_s else 'one pushing the other'})"))
    else:
        for agent, (robot, route) in enumerate(zip(robots, routes)):
            goal = route.visits[-1].cell
            if cell_of(robot.x, robot.y, tile) == goal and robot.mode in STILL:
                continue
            failures.append(classify(agent, robot, route, planned_heading[agent], version, config))
    failures.sort(key=lambda f: (f.time, f.robot))
    return RunResult(run, "failure" if failures else "success", failures[0] if failures else None,
                     contacts.all(), tuple((r.x, r.y, r.heading) for r in robots),
                     tuple(tuple(r.events) for r in robots), t + dt,
                     np.asarray(times) if record else None, np.asarray(poses) if record else None)


__all__ = ["simulate", "run_once", "RunOptions", "Experiment", "RunResult", "Failure", "Contact", "FAILURE_CLASSES"]
