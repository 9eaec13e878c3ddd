"""The virtual Ozobots on the closed-loop display: on time nothing is held; stored runs read back."""

from __future__ import annotations

import pytest

from ozonav.grid import Grid, Instance
from ozonav.records import RecordError
from ozonav.sim.closed import LoopRow, loop_table, pacer, read_rows, run_virtual, write_rows
from ozonav.sim.loop import CALM, Perturbation

# robot 2 follows robot 1 into the cells it leaves (gap 0): the controller's dependencies apply
INSTANCE = Instance(Grid(5, 2), starts=[(1, 0), (0, 0)], goals=[(4, 0), (3, 1)])
PLAN = [[(1, 0), (2, 0), (3, 0), (4, 0)], [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1)]]


def test_on_time_robots_are_not_held_and_keep_the_plans_time():
    open_ = run_virtual(INSTANCE, PLAN, closed=False, perturbation=CALM, seed=1)
    closed = run_virtual(INSTANCE, PLAN, closed=True, perturbation=CALM, seed=1)
    assert open_.outcome == closed.outcome == "ok"
    assert closed.holds == 0 and closed.makespan_s == pytest.approx(open_.makespan_s, abs=0.1)


def test_stored_runs_read_back_and_a_bad_row_is_one_error(tmp_path):
    rows = [LoopRow("virtual", "snake", "open", "calm", 0, k, "ok" if k else "SC", 40.0 + k, 38.9, 0) for k in range(3)]
    write_rows(rows, tmp_path / "runs.csv")
    assert read_rows(tmp_path / "runs.csv") == rows
    assert "  2/3    SC 1" in loop_table(rows)
    (tmp_path / "bad.csv").write_text((tmp_path / "runs.csv").read_text().replace("40.0", "forty"))
    with pytest.raises(RecordError, match=r"bad.csv:2: bad row"):
        read_rows(tmp_path / "bad.csv")


def test_a_late_robots_line_waits_for_it_on_its_own_clock():
    """Robot 1 starts 2.5 s late (longer than the 1.2 s tail): open loop its line is gone; paced,
    its clock (and robot 2's, which follows it) waits, and both finish."""
    late = Perturbation(speed_spread=0.0, stall_per_s=0.0, late_p=1.0, late_s=(2.5, 2.5))
    open_ = run_virtual(INSTANCE, PLAN, closed=False, perturbation=late, seed=1)
    paced = run_virtual(INSTANCE, PLAN, closed=True, perturbation=late, seed=1, pace=pacer(PLAN))
    assert open_.outcome != "ok"
    assert paced.outcome == "ok" and paced.holds >= 2
