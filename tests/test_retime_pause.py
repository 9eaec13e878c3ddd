"""Per-robot clocks in the live scene: a paused robot's line stops where it is and stays (closed loop only)."""

from __future__ import annotations

import numpy as np
import pytest

from ozonav import maps
from ozonav.display.config import DisplayConfig
from ozonav.display.retime import LiveScene
from ozonav.display.scene import scene_at, timeline
from ozonav.errors import ArgumentValueError, RetimeError


def visible(groups, t):
    return [it.shape for g in groups for it in g if it.t_on <= t < it.t_off]


@pytest.mark.parametrize("version", [1, 2, 3, 4])
def test_a_paused_robot_shows_its_own_time_and_nothing_shown_changes(version):
    instance, plan = maps.experiment("ordering")
    live = LiveScene(instance, plan, DisplayConfig(), version)
    before = LiveScene(instance, plan, DisplayConfig(), version)
    assert live.timeline.items == timeline(instance, plan, DisplayConfig(), version).items
    old = live.timeline
    rng = np.random.default_rng(version)
    pauses = sorted(rng.uniform(0.5, 6.0, size=3))
    t_end, total = 0.0, 0.0
    for t in pauses:                     # pause robot 1 three times (0.3-1.5 s), one after another
        t = max(t, t_end) + total
        d = float(rng.uniform(0.3, 1.5))
        shown = live.timeline
        live.pause(0, t, d)
        for probe in np.linspace(-0.5, t, 7)[:-1]:
            assert scene_at(live.timeline, probe) == scene_at(shown, probe)
        t_end, total = t + d, total + d
        for probe in np.linspace(t, t + d, 5)[:-1]:            # frozen at its own time
            assert live.clock(0, probe) == pytest.approx(live.clock(0, t))
    for probe in np.linspace(0, old.duration + total, 40)[:-1] + 1e-4:   # not on an item's exact end
        own = live.clock(0, probe)
        assert visible(live.groups[0], probe) == visible(before.groups[0], own), probe
        for agent in (1, 2):                                   # the others as they were
            assert visible(live.groups[agent], probe) == visible(before.groups[agent], probe)
    assert live.paused_s(0) == pytest.approx(total)


def test_a_pause_after_a_retime_and_a_retime_after_a_pause_agree():
    instance, plan = maps.experiment("rotation")
    live = LiveScene(instance, plan, DisplayConfig(), 3)
    live.pause(1, 2.0, 1.0)
    same = live.retime(live.plan, 3.5)            # the same plan again: nothing changes
    assert same.agents == ()
    path = list(live.plan[1])
    held = path[:4] + [path[3]] + path[4:]        # hold robot 2 at boundary 3 (decided in time)
    live.retime([p if i != 1 else held for i, p in enumerate(live.plan)], 3.0)
    fresh = LiveScene(instance, [p if i != 1 else held for i, p in enumerate(plan)], DisplayConfig(), 3)
    for probe in np.linspace(0, 12, 30):
        assert visible(live.groups[1], probe) == visible(fresh.groups[1], live.clock(1, probe))


def test_pauses_come_in_time_order_and_last_a_while():
    instance, plan = maps.experiment("ordering")
    live = LiveScene(instance, plan, DisplayConfig(), 3)
    live.pause(0, 2.0, 1.0)
    with pytest.raises(RetimeError, match="before its last one ends"):
        live.pause(0, 2.5, 1.0)
    with pytest.raises(ArgumentValueError, match="positive number of seconds"):
        live.pause(0, 4.0, 0.0)
    live.pause(0, 3.0, 0.5)                        # right after: one longer pause
    assert live.pauses[0] == [(2.0, 1.5)]


@pytest.mark.parametrize("name", ["ordering", "rotation_robust", "swap"])
def test_open_loop_scene_is_the_versions_timeline(name):     # version 3 on all twelve: test_retime
    instance, plan = maps.experiment(name)
    for version in (0, 1, 2, 3, 4):
        assert LiveScene(instance, plan, DisplayConfig(), version).timeline == timeline(instance, plan, DisplayConfig(), version)
