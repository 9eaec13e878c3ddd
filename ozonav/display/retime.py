"""The display scene re-timed live: what the closed loop shows (issue #22, ``docs/CLOSEDLOOP.md``).

The closed loop (:class:`ozonav.closedloop.Controller`) holds a robot at a step boundary ``T`` by
inserting a wait into its plan there. The screen then shows the *re-timed plan* with the chosen
version's own rules, so a held robot is drawn exactly as a planned wait of that version (its line
stops before the middle, the wait-on-a-turn guide, the U-turn code, the blue bar before it).
:class:`LiveScene` keeps that scene: :meth:`LiveScene.retime` takes the re-timed plan and the time
``t`` (seconds since Start) the decision is taken, and guarantees that **nothing shown before**
``t`` **changes** (else :class:`~ozonav.errors.RetimeError`): the scene at every time before ``t``
is the previous one, shape for shape in draw order; an item on screen at ``t`` may only change
when it goes (a wait's guide stays until the robot leaves).

The display rules look ahead, so a hold at ``T`` must be decided :func:`lookahead_steps` steps
before ``T`` (the controller's ``early``):

* versions 0 and 1: 0 (version 0 draws cells, not times; version 1's line simply stops);
* version 2: half a step (the line of a stop ends ``stop_offset_mm`` before the middle, and a wait
  on a turn draws its guide, both from when the head enters the tile, half a step before ``T``);
* versions 3 and 4: ``1 + (bar_zone_mm + piece_mm) / tile_mm`` steps (1.226 on the default tile):
  the bars of the tile before a wait on a turn sit elsewhere (``BAR_OFFSETS_BEFORE_WOT``), and the
  first one's coloured zone reaches ``bar_zone_mm`` back before that tile's middle, into a piece
  that starts up to ``piece_mm`` earlier (the head's mark covers it ``line_end_mm`` ahead of the
  head: 2.2 + 1 mm; at least 5 mm, the pieces the closed loop was measured with). Measured over every single hold of the twelve thesis
  plans: 1.183 steps (versions 3 and 4), 0.5 (version 2), 0 (version 1); ``tests/test_retime.py``.

Agents are drawn independently, so a re-timed path changes only its own items:
:attr:`LiveScene.change` (a :class:`Change`) lists, per changed robot, its new items still to come
at ``t`` (``t_off > t``) in its three draw groups; a player that keeps each robot's groups and
replaces that robot's items with ``t_off > t`` by these shows :attr:`LiveScene.timeline` exactly
(draw order: map, preview, every robot's lines, every robot's bars, every robot's guides and codes).

>>> from ozonav.grid import Grid, Instance
>>> inst = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> live = LiveScene(inst, [[(0, 0), (1, 0), (2, 0)]], version=3)
>>> T = 1                                    # hold the robot at boundary 1, decided in time
>>> change = live.retime([[(0, 0), (1, 0), (1, 0), (2, 0)]], (T - live.lookahead) * live.config.step_time_s)
>>> change.agents, round(live.timeline.duration, 2)
((0,), 5.65)
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

from ..errors import ArgumentValueError, RetimeError
from ..grid import Instance
from ..plan import trimmed
from ..types import Plan
from .config import DisplayConfig
from .paths import Item, agent_items
from .scene import Timeline, timeline
from .version4 import Version4
from .waits import line_end_mm

#: The three draw groups of a robot's plan items (:func:`ozonav.display.paths.agent_items`).
GROUPS = ("lines", "bars", "marks")


def lookahead_steps(version: int, config: DisplayConfig | None = None) -> float:
    """How many steps before a boundary a hold there must be decided (see the module doc)."""
    config = config or DisplayConfig()
    if version in (0, 1):
        return 0.0
    if version == 2:
        return 0.5
    return 1.0 + (config.bar_zone_mm + max(line_end_mm(config) + config.piece_mm, 5.0)) / config.tile_mm


@dataclass(frozen=True)
class AgentChange:
    """Robot ``agent``'s items still to come at the change's time, by draw group."""

    agent: int
    lines: tuple[Item, ...]
    bars: tuple[Item, ...]
    marks: tuple[Item, ...]


@dataclass(frozen=True)
class Change:
    """What changed at time ``t``: for each robot in ``agents``, replace its items with ``t_off > t``."""

    t: float
    changes: tuple[AgentChange, ...] = ()

    @property
    def agents(self) -> tuple[int, ...]:
        return tuple(c.agent for c in self.changes)


class LiveScene:
    """The scene of a plan being re-timed (see the module doc); :attr:`timeline` is the current one."""

    def __init__(self, instance: Instance, plan: Plan, config: DisplayConfig | None = None, version: int = 3,
                 v4: Version4 | None = None):
        self.instance, self.version, self.v4 = instance, version, v4
        self.timeline: Timeline = timeline(instance, plan, config, version, v4)
        self.config = self.timeline.config
        self.plan = [trimmed([tuple(c) for c in path]) for path in plan]
        self.lookahead = lookahead_steps(version, self.config)
        self.groups = [self._groups(path) for path in self.plan]
        self.change = Change(-math.inf)

    def _groups(self, path) -> tuple[tuple[Item, ...], ...]:
        if self.version == 0:                 # full paths: the cells, whatever the times
            return ((), (), ())
        return tuple(tuple(g) for g in agent_items(path, self.config, self.version, self.v4))

    def retime(self, plan: Plan, t: float) -> Change:
        """Show ``plan`` (the re-timed plan) from time ``t`` on; nothing shown before ``t`` changes.

        Raises
        ------
        RetimeError
            If a robot's new path would change what was on the screen before ``t`` (decided too
            late: decide a hold at ``T`` by ``(T - lookahead) * step_time_s``), or changes its cells.
        """
        if len(plan) != len(self.plan):
            raise ArgumentValueError(f"the re-timed plan has {len(plan)} paths for {len(self.plan)} robots")
        paths = [trimmed([tuple(c) for c in path]) for path in plan]
        changes, groups = [], list(self.groups)
        for i, (old, new) in enumerate(zip(self.plan, paths)):
            if old == new:
                continue
            if _cells(old) != _cells(new):
                raise RetimeError(f"robot {i + 1}'s re-timed path visits other cells than its plan")
            groups[i] = self._groups(new)
            for name, before, after in zip(GROUPS, self.groups[i], groups[i]):
                if _shown(before, t) != _shown(after, t):
                    diff = (Counter(before) - Counter(after)) + (Counter(after) - Counter(before))
                    first = min((it.t_on for it in diff), default=t)
                    raise RetimeError(f"robot {i + 1}'s change at t={t:.3f} s would redraw its {name} shown from "
                                      f"{first:.3f} s: decide holds {self.lookahead:.3f} steps before their boundary")
            changes.append(AgentChange(i, *(tuple(it for it in g if it.t_off > t) for g in groups[i])))
        if changes:
            self.timeline = timeline(self.instance, paths, self.config, self.version, self.v4)
        self.plan, self.groups = paths, groups
        self.change = Change(t, tuple(changes))
        return self.change


def measured_lookahead(plan: Plan, config: DisplayConfig | None = None, version: int = 3,
                       v4: Version4 | None = None) -> float:
    """The largest look-ahead (steps) any single hold of ``plan`` needs: for each robot and boundary,
    how long before the boundary the scene with the hold first differs from the one without."""
    config, worst = config or DisplayConfig(), 0.0
    if version == 0:
        return 0.0
    for path in (trimmed([tuple(c) for c in p]) for p in plan):
        base = [Counter(g) for g in agent_items(path, config, version, v4)]
        for T in range(len(path) - 1):
            held = path[:T + 1] + [path[T]] + path[T + 1:]
            for old, new in zip(base, (Counter(g) for g in agent_items(held, config, version, v4))):
                gone, came = old - new, new - old
                # an item that only goes at another time differs from when it first goes
                ends = {(it.shape, it.t_on): it.t_off for it in came}
                first = min((min(it.t_off, ends[key]) if (key := (it.shape, it.t_on)) in ends else it.t_on
                             for it in gone), default=math.inf)
                first = min([first] + [it.t_on for it in came if (it.shape, it.t_on) not in
                                       {(g.shape, g.t_on) for g in gone}])
                worst = max(worst, T - first / config.step_time_s)
    return worst


def _cells(path) -> list:
    return [c for k, c in enumerate(path) if k == 0 or c != path[k - 1]]


def _shown(items, t: float) -> list[tuple]:
    """What ``items`` show before ``t``, in draw order: each item cut off at ``t``."""
    return [(it.shape, it.t_on, min(it.t_off, t)) for it in items if it.t_on < t]


__all__ = ["LiveScene", "Change", "AgentChange", "GROUPS", "lookahead_steps", "measured_lookahead"]
