"""Wrong arguments at the library's public entry points: an OzonavError that is also the matching
built-in (TypeError for a wrong type, ValueError for a wrong value), raised at the call with a
message that names the argument, never an error from deep inside (difflib, numpy, pysat)."""

from __future__ import annotations

import math

import pytest

from ozonav import maps
from ozonav.display.scene import timeline
from ozonav.errors import OzonavError
from ozonav.formats import load_instance, save_instance
from ozonav.grid import Grid, Instance
from ozonav.plan import read_plan, write_plan
from ozonav.sim import run_once, simulate
from ozonav.solvers.cbs import cbs
from ozonav.solvers.cbs_fast import cbs_fast
from ozonav.solvers.joint import joint_optimum, prove_unsolvable
from ozonav.solvers.sat import sat
from ozonav.solvers import solve
from ozonav.validate import check_plan, is_valid, plan_findings, plan_fits

INST = Instance(Grid(3, 1), [(0, 0)], [(2, 0)])
PLAN = [[(0, 0), (1, 0), (2, 0)]]
NAN = math.nan

TABLE = [
    # call, built-in, words in the message
    ("maps.load(None)", lambda: maps.load(None), TypeError, "name must be a file name"),
    ("maps.load(3)", lambda: maps.load(3), TypeError, "name must be a file name"),
    ("load_instance(None)", lambda: load_instance(None), TypeError, "path_or_name must be a file name"),
    ("load_instance(width=1.5)", lambda: load_instance("snake", width=1.5), TypeError, "width must be a whole"),
    ("save_instance(None)", lambda: save_instance(None, "x.txt"), TypeError, "instance must be an ozonav.grid.Instance"),
    ("Instance(None, [], [])", lambda: Instance(None, [], []), TypeError, "grid must be an ozonav.grid.Grid"),
    ("Instance(starts=None)", lambda: Instance(Grid(3, 1), None, None), TypeError, "expected a list or set of cells"),
    ("Instance(float start)", lambda: Instance(Grid(3, 1), [(0.5, 0)], [(2, 0)]), TypeError,
     "agent 1: start: expected an [x, y] cell of two whole numbers, got [0.5, 0]"),
    ("Instance(bool goal)", lambda: Instance(Grid(3, 1), [(0, 0)], [(True, 0)]), TypeError, "agent 1: goal"),
    ("Instance(name=None)", lambda: Instance(Grid(3, 1), [], [], None), TypeError, "name must be a str"),
    ("Grid(float blocked)", lambda: Grid(3, 1, blocked={(0.5, 0)}), TypeError, "a blocked cell: expected an [x, y]"),
    ("Grid(width=1.5)", lambda: Grid(1.5, 1), ValueError, "grid width must be a positive whole number"),
    ("Grid(1, 5_000_000)", lambda: Grid(1, 5_000_000), ValueError, "more than 4,194,304 tiles"),
    ("cbs(None)", lambda: cbs(None), TypeError, "instance must be an ozonav.grid.Instance"),
    ("cbs(robust=1.5)", lambda: cbs(INST, robust=1.5), TypeError, "robust must be a whole number, not 1.5 (float)"),
    ("cbs(robust=-1)", lambda: cbs(INST, robust=-1), ValueError, "robust must be a whole number from 0 to 100"),
    ("cbs(time_limit=nan)", lambda: cbs(INST, time_limit=NAN), ValueError, "time_limit must be None or 0 or more"),
    ("cbs(time_limit='10')", lambda: cbs(INST, time_limit="10"), TypeError, "time_limit must be None or a number"),
    ("cbs(node_limit=0.5)", lambda: cbs(INST, node_limit=0.5), TypeError, "node_limit must be a whole number"),
    ("cbs_fast(None)", lambda: cbs_fast(None), TypeError, "instance must be an ozonav.grid.Instance"),
    ("cbs_fast(robust=1.5)", lambda: cbs_fast(INST, robust=1.5), TypeError, "robust must be a whole number"),
    ("cbs_fast(time_limit=nan)", lambda: cbs_fast(INST, time_limit=NAN), ValueError, "time_limit must be"),
    ("sat(None)", lambda: sat(None), TypeError, "instance must be an ozonav.grid.Instance"),
    ("sat(robust=1.5)", lambda: sat(INST, robust=1.5), TypeError, "robust must be a whole number"),
    ("sat(time_limit=nan)", lambda: sat(INST, time_limit=NAN), ValueError, "time_limit must be"),
    ("sat(solver_name='nope')", lambda: sat(INST, solver_name="nope"), ValueError,
     "solver_name must be a python-sat solver"),
    ("sat(objective='x')", lambda: sat(INST, objective="x"), ValueError, "objective must be one of 'makespan', 'soc'"),
    ("joint_optimum(None)", lambda: joint_optimum(None), TypeError, "instance must be"),
    ("prove_unsolvable(None)", lambda: prove_unsolvable(None), TypeError, "instance must be"),
    ("solve(None)", lambda: solve(None), TypeError, "instance must be"),
    ("solve(robust=101)", lambda: solve(INST, robust=101), ValueError, "robust must be a whole number from 0 to 100"),
    ("solve(robust=1.5)", lambda: solve(INST, robust=1.5), TypeError, "robust must be a whole number"),
    ("solve(solver='x')", lambda: solve(INST, solver="x"), ValueError, "unknown solver 'x'"),
    ("solve(time_limit=nan)", lambda: solve(INST, time_limit=NAN), ValueError, "time_limit must be"),
    ("check_plan(None, plan)", lambda: check_plan(None, PLAN), TypeError, "instance must be"),
    ("check_plan(instance, None)", lambda: check_plan(INST, None), TypeError, "a plan must be a list of paths"),
    ("check_plan(float cell)", lambda: check_plan(INST, [[(0, 0), (0.5, 0)]]), TypeError,
     "agent 1, time 1: expected an [x, y] cell of two whole numbers, got [0.5, 0]"),
    ("check_plan(robust=1.5)", lambda: check_plan(INST, PLAN, robust=1.5), TypeError, "robust must be a whole"),
    ("plan_findings(None, plan)", lambda: plan_findings(None, PLAN), TypeError, "instance must be"),
    ("is_valid(instance, 3)", lambda: is_valid(INST, 3), TypeError, "a plan must be a list of paths"),
    ("plan_fits(None, plan)", lambda: plan_fits(None, PLAN), TypeError, "instance must be"),
    ("timeline(None, plan)", lambda: timeline(None, PLAN), TypeError, "instance must be"),
    ("timeline(instance, 'x')", lambda: timeline(INST, "x"), TypeError, "a plan must be a list of paths"),
    ("timeline(config='x')", lambda: timeline(INST, PLAN, "x"), TypeError, "config must be a DisplayConfig"),
    ("simulate(None, plan)", lambda: simulate(None, PLAN), TypeError, "instance must be"),
    ("simulate(instance, None)", lambda: simulate(INST, None), TypeError, "a plan must be a list of paths"),
    ("simulate(seed=-1)", lambda: simulate(INST, PLAN, seed=-1), ValueError, "seed must be a whole number >= 0"),
    ("simulate(runs=1.5)", lambda: simulate(INST, PLAN, runs=1.5), TypeError, "runs must be a whole number"),
    ("simulate(runs=0)", lambda: simulate(INST, PLAN, runs=0), ValueError, "runs must be a whole number from 1"),
    ("run_once(seed=-1)", lambda: run_once(INST, PLAN, seed=-1), ValueError, "seed must be a whole number >= 0"),
    ("read_plan(None)", lambda: read_plan(None), TypeError, "file must be a file name"),
    ("write_plan(None, file)", lambda: write_plan(None, "never.json"), TypeError, "a plan must be a list of paths"),
    ("write_plan(float cell)", lambda: write_plan([[(0.5, 0)]], "never.json"), TypeError,
     "agent 1, time 0: expected an [x, y] cell"),
    ("write_plan(empty path)", lambda: write_plan([[]], "never.json"), TypeError, "agent 1: the path must be a non-empty"),
    ("write_plan(plan, None)", lambda: write_plan(PLAN, None), TypeError, "file must be a file name"),
]


@pytest.mark.parametrize("call, builtin, words", [pytest.param(f, b, w, id=name) for name, f, b, w in TABLE])
def test_wrong_arguments_raise_a_located_ozonav_error(call, builtin, words, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(builtin) as caught:
        call()
    assert isinstance(caught.value, OzonavError), type(caught.value).__mro__
    assert words in str(caught.value)
    assert not (tmp_path / "never.json").exists()      # write_plan never writes what read_plan rejects
