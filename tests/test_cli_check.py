"""``ozonav check MAP PLAN``: exit 0 valid, 1 invalid (one finding a line), 2 unusable input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from ozonav.cli import main
from ozonav.plan import write_plan

MAP = "name: line\n+---+---+---+\n| s1      s2|\n+   +---+   +\n| g2      g1|\n+---+---+---+\n"
GOOD = [[(0, 0), (0, 1), (1, 1), (2, 1)], [(2, 0), (1, 0), (0, 0), (0, 0), (0, 1)]]
CONFLICT = [[(0, 0), (1, 0), (2, 0), (2, 1)], [(2, 0), (1, 0), (0, 0), (0, 1)]]


@pytest.fixture
def files(tmp_path):
    (tmp_path / "line.txt").write_text(MAP)
    write_plan(GOOD, tmp_path / "good.json")
    write_plan(CONFLICT, tmp_path / "bad.json")
    return tmp_path


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_valid_plan_exits_0(files, capsys):
    code, out, err = run(capsys, "check", files / "line.txt", files / "good.json")
    assert (code, out, err) == (0, "valid: 2 agents\n", "")


def test_invalid_plan_exits_1_with_one_finding_a_line(files, capsys):
    code, out, _ = run(capsys, "check", files / "line.txt", files / "bad.json")
    assert code == 1
    assert out.splitlines() == ["vertex conflict: agents 1 and 2 at (1, 0) at t=1"]


def test_robust_flag(files, capsys):
    follow = [[(0, 0), (0, 1), (1, 1), (2, 1)], [(2, 0), (1, 0), (0, 0), (0, 1)]]
    write_plan(follow, files / "follow.json")
    assert run(capsys, "check", files / "line.txt", files / "follow.json", "--robust", "1")[:2] == (
        0, "valid: 2 agents, 1-robust\n")
    code, out, _ = run(capsys, "check", files / "line.txt", files / "follow.json", "--robust", "2")
    assert code == 1 and out.splitlines() == ["2-robustness: agent 2 enters (0, 0) at t=2, agent 1 was there at t=0",
                                              "2-robustness: agent 2 enters (0, 1) at t=3, agent 1 was there at t=1"]


def test_json_output(files, capsys):
    code, out, _ = run(capsys, "check", files / "line.txt", files / "bad.json", "--json")
    data = json.loads(out)
    assert code == 1 and data["valid"] is False
    assert data["findings"] == [{"kind": "vertex", "agents": [1, 2], "cells": [[1, 0]], "time": 1,
                                 "message": "vertex conflict: agents 1 and 2 at (1, 0) at t=1"}]
    code, out, _ = run(capsys, "check", files / "line.txt", files / "good.json", "--json")
    assert code == 0 and json.loads(out) == {"valid": True, "findings": [], "truncated": False}


def test_bundled_map_by_name(files, capsys):
    write_plan([[(0, 1), (1, 1), (2, 1), (2, 0), (2, 1), (3, 1), (4, 1)],
                [(4, 1), (3, 1), (3, 1), (2, 1), (1, 1), (0, 1)]], files / "corridor.json")
    assert run(capsys, "check", "narrow_corridor", files / "corridor.json")[0] == 0


def test_ozomap_width_flag(files, capsys):
    (files / "tiny.ozomap").write_text("V =\n(0,1,0)\n(1,0,1)\nE =\n{0,1}\n")
    write_plan([[(0, 0), (1, 0)]], files / "tiny.json")
    code, _, err = run(capsys, "check", files / "tiny.ozomap", files / "tiny.json")
    assert code == 2 and "the grid width is unknown" in err and "--width" in err
    assert run(capsys, "check", files / "tiny.ozomap", files / "tiny.json", "--width", "2")[0] == 0


@pytest.mark.parametrize("make, words", [
    (lambda d: (d / "line.txt", d / "missing.json"), "missing.json: no such plan file"),
    (lambda d: (d / "nope.txt", d / "good.json"), "nope.txt: no such map file"),
    (lambda d: (d / "line.txt", d / "broken.json"), "broken.json:3: not valid JSON"),
    (lambda d: (d / "line.txt", d / "cells.json"), 'agent 1, time 1: expected an [x, y] cell of two whole numbers, got [1.5, 0]'),
    (lambda d: (d / "malformed.txt", d / "good.json"), "malformed.txt:3: tile (1, 0): cannot read 'q'"),
])
def test_unusable_input_exits_2_with_one_line(files, capsys, make, words):
    (files / "broken.json").write_text('{"paths":\n [[[0, 0]]\n')
    (files / "cells.json").write_text('{"paths": [[[0, 0], [1.5, 0]], [[2, 0]]]}')
    (files / "malformed.txt").write_text("name: m\n+---+---+\n| s1| q |\n+---+---+\n")
    code, out, err = run(capsys, "check", *make(files))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("ozonav: error: ") and words in err and "Traceback" not in err


def test_wrong_agent_count_is_unusable_input(files, capsys):
    # Issue 2 lists a plan with the wrong number of agents among the inputs that exit 2.
    write_plan(GOOD[:1], files / "one.json")
    code, out, err = run(capsys, "check", files / "line.txt", files / "one.json")
    assert code == 2 and out == ""
    assert err.endswith("one.json: the plan has 1 paths, the instance has 2 agents\n")


def test_negative_robust_exits_2(files, capsys):
    code, _, err = run(capsys, "check", files / "line.txt", files / "good.json", "--robust", "-1")
    assert code == 2 and "robust must be a whole number from 0 to 100, not -1" in err


def test_python_dash_m_ozonav(files):
    result = subprocess.run([sys.executable, "-m", "ozonav", "check", str(files / "line.txt"), str(files / "bad.json")],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert result.stdout == "vertex conflict: agents 1 and 2 at (1, 0) at t=1\n" and result.stderr == ""
    result = subprocess.run([sys.executable, "-m", "ozonav", "check", str(files / "nope.txt"), str(files / "bad.json")],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "Traceback" not in result.stderr and "no such map file" in result.stderr


def test_movingai_map_with_scenario_and_agents(files, capsys):
    (files / "m.map").write_text("type octile\nheight 1\nwidth 4\nmap\n....\n")
    (files / "m.scen").write_text("version 1\n0\tm.map\t4\t1\t0\t0\t1\t0\t1\n0\tm.map\t4\t1\t3\t0\t2\t0\t1\n")
    write_plan([[(0, 0), (1, 0)]], files / "one.json")
    args = ["check", files / "m.map", files / "one.json", "--scen", files / "m.scen"]
    assert run(capsys, *args, "--agents", "1")[:2] == (0, "valid: 1 agent\n")
    code, _, err = run(capsys, *args)
    assert code == 2 and err.endswith("one.json: the plan has 1 paths, the instance has 2 agents\n")
    code, _, err = run(capsys, *args, "--agents", "3")
    assert code == 2 and "m.scen: asked for 3 agents, the scenario has 2" in err
