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

from ..display.config import DisplayConfig
from ..display.version4 import Version4, set_speeds
from ..display.scene import Timeline, timeline
from ..grid import Instance
from ..maneuvers import visits
from ..plan import makespan
from ..types import Plan
from .behaviours import Behaviour, Bot, Driver, behaviour_for
from .contacts import Contact, Contacts
from .failures import FAILURE_CLASSES, Failure, Route, cell_of, classify
from .inject import Fault, arm
from .noise import Noise, noise_level
from .robot import STILL, Event, Robot, RobotSpec, sense_all
from .sensing import SceneIndex


@dataclass(frozen=True)
class RunOptions:
    """How a plan is run: the display ``version``, ``config`` (and ``v4``: version 4's switches),
    the robots' ``noise`` (a name of :data:`~ozonav.sim.noise.NOISE_LEVELS` or a :class:`~ozonav.sim.noise.Noise`), whether the
    preview ``arrows`` place them, their ``behaviour`` (default: the thesis's for the version),
    body ``spec``, the time step ``dt`` (s) and ``faults`` forced on robots (:class:`~ozonav.sim.inject.Fault`)."""

    version: int = 3
    config: DisplayConfig = field(default_factory=DisplayConfig)
    v4: Version4 | None = None             # version 4's switches (None: all on)
    noise: str | Noise = "default"
    arrows: bool = True
    behaviour: Behaviour | None = None
    spec: RobotSpec = field(default_factory=RobotSpec)
    dt: float = 0.02
    faults: tuple[Fault, ...] = ()         # failures forced on robots (ozonav.sim.inject)

    @classmethod
    def of(cls, options: "RunOptions | None" = None, **changes) -> "RunOptions":
        """``options`` (default: the defaults) with ``changes``; ``None`` values keep the default."""
        changes = {k: v for k, v in changes.items() if v is not None}
        return replace(options or cls(), **changes)

    @property
    def display_options(self) -> dict:
        """Keywords for :func:`~ozonav.display.scene.timeline` beyond the version."""
        return {"v4": self.v4} if self.version == 4 and self.v4 is not None else {}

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
    options = RunOptions.of(options, **changes)
    runs, seed = check_simulation(instance, plan, runs=runs, seed=seed, config=options.config,
                                  version=options.version, noise=options.noise)
    tl = timeline(instance, plan, options.config, options.version, **options.display_options)
    index = SceneIndex.from_timeline(tl)
    # All runs step in lock-step, so that one scene query per time step senses every robot of
    # every run (the query's cost is mostly per call); each run keeps its own state and generators.
    pending = [_Run(instance, plan, options, seed, k, tl, index) for k in range(runs)]
    results: list[RunResult | None] = [None] * runs
    done = 0
    for step in range(pending[0].steps):
        t = step * options.dt
        sense_all([r for run in pending for r in run.robots], index, t)
        for run in pending:
            run.advance(t)
        finished = [run for run in pending if run.over]
        for run in finished:
            results[run.run] = run.result()
            done += 1
            if progress is not None:
                progress(done, runs)
        pending = [run for run in pending if not run.over]
        if not pending:
            break
    for run in pending:
        results[run.run] = run.result()
        done += 1
        if progress is not None:
            progress(done, runs)
    return Experiment(options.version, options.noise_name, seed, tuple(results))


def check_simulation(instance: Instance, plan: Plan, *, runs: int, seed: int, config: DisplayConfig | None,
                     version: int, noise: str | Noise = "default") -> tuple[int, int]:
    """``runs`` and ``seed`` checked, and the whole simulation within the bounds of :mod:`ozonav.limits`."""
    from .. import arguments, limits
    from ..validate import plan_fits
    arguments.instance(instance)
    runs = arguments.whole(runs, "runs", 1, limits.MAX_RUNS)
    seed = arguments.whole(seed, "seed", 0)               # numpy seeds are whole numbers >= 0
    if config is not None and not isinstance(config, DisplayConfig):
        raise arguments.ArgumentTypeError(f"config must be a DisplayConfig or None, not {type(config).__name__}")
    if not isinstance(plan, (list, tuple)) or not all(isinstance(p, (list, tuple)) for p in plan):
        plan = plan_fits(instance, plan, drawable=True)      # not a plan: its error
    # The bounds first (plain lengths), the plan's cells and moves after.
    limits.check_sim_work(runs, instance.num_agents, max((len(p) for p in plan), default=0))
    noise_level(noise)
    limits.check_timeline(instance, plan, config or DisplayConfig(), version, factor=limits.SIM_FACTOR,
                          what="the simulation", extra=runs * instance.num_agents * limits.BYTES_PER_ROBOT_RUN)
    plan_fits(instance, plan, drawable=True)
    return runs, seed


def run_once(instance: Instance, plan: Plan, options: RunOptions | None = None, *, seed: int = 0, run: int = 0,
             record: bool = False, scene: tuple[Timeline, SceneIndex] | None = None, **changes) -> RunResult:
    """One run of the plan (see the module doc); ``record=True`` keeps every pose for a view.

    ``changes`` are :class:`RunOptions` fields; ``scene`` a timeline and its index built before.
    """
    from .. import arguments
    arguments.instance(instance)
    seed, run = arguments.whole(seed, "seed", 0), arguments.whole(run, "run", 0)
    o = RunOptions.of(options, **changes)
    tl, index = scene if scene is not None else (None, None)
    if tl is None:
        tl = timeline(instance, plan, o.config, o.version, **o.display_options)
        index = SceneIndex.from_timeline(tl)
    state = _Run(instance, plan, o, seed, run, tl, index, record=record)
    for step in range(state.steps):
        t = step * o.dt
        sense_all(state.robots, index, t)
        state.advance(t)
        if state.over:
            break
    return state.result()


def _turned_round(robot: Robot, t: float) -> bool:
    """Whether the robot turned round at a line end it did not recognise as one before ``t``."""
    return any(e.kind == "line end" and dict(e.info).get("seen") for e in robot.events if e.t <= t)


class _Run:
    """The state of one run between time steps: robots, their programs, routes and contacts."""

    def __init__(self, instance: Instance, plan: Plan, o: RunOptions, seed: int, run: int, tl: Timeline,
                 index: SceneIndex, *, record: bool = False):
        self.o, self.run, self.record = o, run, record
        config = o.config
        noise_model = noise_level(o.noise)
        behaviour = behaviour_for(o.version) if o.behaviour is None else o.behaviour
        rng = np.random.default_rng([seed, run])
        # The program sets whole numbers, the display's speeds divided by the body's gain: the
        # ozoblockly/*.ozocode programs (version 3: the thesis's 37/30/23/21, RobotSpec.speed_gain).
        speeds = dict(set_speeds(config, o.version, o.v4, gain=o.spec.speed_gain))
        tile = config.tile_mm
        # The run's light and calibration level: one draw of its own, whatever the noise.
        light = noise_model.light(float(np.random.default_rng([seed, run, 1000]).standard_normal()))
        self.robots, self.drivers, self.routes, self.planned_heading = [], [], [], []
        for agent, path in enumerate(plan):
            vs = visits(path)
            goes = vs[0].goes
            heading = math.atan2(goes[1], goes[0]) if goes is not None else 0.0
            self.planned_heading.append(heading)
            if not o.arrows:                      # no preview: the robot is put down any way round
                heading = float(rng.integers(4)) * math.pi / 2
            cx, cy = (vs[0].cell[0] + 0.5) * tile, (vs[0].cell[1] + 0.5) * tile
            if noise_model.place_mm:
                cx, cy = cx + rng.normal(0, noise_model.place_mm), cy + rng.normal(0, noise_model.place_mm)
            if noise_model.place_deg:
                heading += math.radians(rng.normal(0, noise_model.place_deg))
            robot = Robot(o.spec, cx, cy, heading, noise=noise_model,
                          rng=np.random.default_rng([seed, run, agent + 1]), light=light)
            self.robots.append(robot)
            self.drivers.append(Driver(behaviour, Bot(robot, speeds=speeds, index=agent)))
            self.routes.append(Route(vs, tile, config.step_time_s, config.tail_s))
        arm(self.robots, tuple(o.faults))
        self.end = max(tl.duration, makespan(plan) * config.step_time_s + config.tail_s) + 3.0
        # Allow robots lagging behind to finish.
        self.steps = int(math.ceil(self.end / o.dt)) + int(round(30.0 / o.dt))
        self.contacts = Contacts(o.spec, tile, lift_p=noise_model.lift_p,
                                 rng=np.random.default_rng([seed, run, 2000]))
        self.severe: Contact | None = None
        self.times: list[float] = []
        self.poses: list[list[tuple[float, float, float]]] = []
        self.t = 0.0
        self.over = False

    def advance(self, t: float) -> None:
        """One time step from ``t``, the robots' sensors read at ``t`` already."""
        dt, robots = self.o.dt, self.robots
        self.t = t
        for driver in self.drivers:
            driver.resume()
        before = [(r.x, r.y) for r in robots]
        for robot in robots:
            robot.step(t, dt)
        if len(robots) > 1:
            self.severe = self.contacts.resolve(robots, before, t + dt, dt)
        for robot, route in zip(robots, self.routes):
            route.update(robot, t + dt)
        if self.record:
            self.times.append(t + dt)
            self.poses.append([(r.x, r.y, r.heading) for r in robots])
        if self.severe is not None:
            for i in self.severe.robots:
                robots[i].knock_off()
            self.over = True
        elif t + dt >= self.end and all(r.mode in STILL for r in robots):
            self.over = True

    def result(self) -> RunResult:
        o, robots, routes, severe = self.o, self.robots, self.routes, self.severe
        config, tile = o.config, o.config.tile_mm
        failures = []
        if severe is not None:
            # Robots that had already failed by themselves (took a wrong way, lost their line on a
            # curve and stood there) failed first: a collision with one of them is its failure.
            # So had one that turned round at a line end it did not recognise (it drove back into
            # the robot behind it: the observer sees why it turned).
            failures = [classify(i, robots[i], routes[i], self.planned_heading[i], o.version, config, before=severe.t)
                        for i in range(len(robots)) if routes[i].stranded(severe.t) or _turned_round(robots[i], severe.t)]
            if not failures:
                how = ("a wheel lifted touching while both drove" if severe.lifted else
                       "head on" if severe.head_on_s >= o.spec.head_on_s else "one pushing the other")
                failures.append(Failure("SC", severe.robots[0], severe.cell, severe.t,
                                        f"robots {severe.robots[0] + 1} and {severe.robots[1] + 1} pushed into each "
                                        f"other ({how})"))
        else:
            for agent, (robot, route) in enumerate(zip(robots, routes)):
                if cell_of(robot.x, robot.y, tile) == route.visits[-1].cell and robot.mode in STILL:
                    continue
                # A robot that lost its line and later drove on (on another robot's line) failed
                # where it lost it (found stranded, it loses its line within a step).
                before = route.stranded_at + config.step_time_s if route.stranded_at is not None else math.inf
                failures.append(classify(agent, robot, route, self.planned_heading[agent], o.version, config,
                                         before=before))
        failures.sort(key=lambda f: (f.time, f.robot))
        return RunResult(self.run, "failure" if failures else "success", failures[0] if failures else None,
                         self.contacts.all(), tuple((r.x, r.y, r.heading) for r in robots),
                         tuple(tuple(r.events) for r in robots), self.t + o.dt,
                         np.asarray(self.times) if self.record else None,
                         np.asarray(self.poses) if self.record else None)


__all__ = ["simulate", "run_once", "RunOptions", "Experiment", "RunResult", "Failure", "Contact", "FAILURE_CLASSES"]
