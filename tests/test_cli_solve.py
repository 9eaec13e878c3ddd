"""``ozonav solve``: exit codes 0/1/2, JSON shape, plan file, solver and objective options."""

from __future__ import annotations

import json

import pytest

from conftest import under_two_hash_seeds
from ozonav.cli import main
from ozonav.formats import load_instance
from ozonav.plan import read_plan, sum_of_costs
from ozonav.solvers.joint import joint_optimum
from ozonav.validate import is_valid

# Two agents swap ends of a corridor with a pocket above its middle (solvable).
POCKET = """name: pocket
+-------+-------+-------+-------+
|#######|       |#######|#######|
+-------+       +-------+-------+
| s1 g2                   s2 g1 |
+-------+-------+-------+-------+
"""
# The same corridor without the pocket: they can never pass each other.
CORRIDOR = """name: corridor
+-------+-------+-------+-------+
| s1 g2                   s2 g1 |
+-------+-------+-------+-------+
"""
# Four agents on an open 4x4 grid whose shortest paths cross: CBS needs a few nodes.
CROSS = """name: cross
+-------+-------+-------+-------+
| s1              s3            |
+       +       +       +       +
|         s2              s4    |
+       +       +       +       +
| g2      g4              g3    |
+       +       +       +       +
|         g1                    |
+-------+-------+-------+-------+
"""


@pytest.fixture
def maps(tmp_path):
    for name, text in (("pocket", POCKET), ("corridor", CORRIDOR), ("cross", CROSS)):
        (tmp_path / f"{name}.txt").write_text(text)
    return tmp_path


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_fixture_maps_read_as_intended(maps):
    inst = load_instance(maps / "pocket.txt")
    assert inst.starts == ((0, 1), (3, 1)) and inst.goals == ((3, 1), (0, 1))
    assert inst.grid.is_free((1, 0)) and not inst.grid.is_free((0, 0))


def test_solved_human_output_and_plan_file(maps, capsys, tmp_path):
    out_file = tmp_path / "plan.json"
    code, out, err = run(capsys, "solve", maps / "pocket.txt", "--solver", "cbs", "--out", out_file)
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == "status: solved (cbs, 2 agents)"
    assert lines[1].startswith("sum of costs: 8, makespan: ")
    assert lines[-1] == f"plan written to {out_file}"
    inst = load_instance(maps / "pocket.txt")
    plan = read_plan(out_file)
    assert is_valid(inst, plan) and sum_of_costs(plan) == 8


@pytest.mark.parametrize("flags", [["--solver", "cbs_fast", "--no-oscillations"], ["--solver", "sat"]],
                         ids=["cbs_fast-no-oscillations", "sat"])
def test_same_plan_file_under_two_hash_seeds(maps, flags):
    # Each interpreter writes its own file (named by its hash seed) and prints the file's bytes.
    argv = ["solve", str(maps / "cross.txt"), *flags]
    text = under_two_hash_seeds(
        "import contextlib, io, os, pathlib; from ozonav.cli import main\n"
        f"out = pathlib.Path({str(maps)!r}) / ('plan-' + os.environ['PYTHONHASHSEED'] + '.json')\n"
        f"with contextlib.redirect_stdout(io.StringIO()): code = main({argv!r} + ['--out', str(out)])\n"
        "assert code == 0, code\n"
        "print(out.read_text(encoding='utf-8'), end='')")
    assert text == (maps / "plan-0.json").read_text(encoding="utf-8")
    assert is_valid(load_instance(maps / "cross.txt"), read_plan(maps / "plan-0.json"))


@pytest.mark.parametrize("solver", ["cbs_fast", "cbs"])
def test_json_output(maps, capsys, solver):
    code, out, _ = run(capsys, "solve", maps / "cross.txt", "--solver", solver, "--json")
    data = json.loads(out)
    assert code == 0
    assert {"status", "solver", "objective", "sum_of_costs", "makespan", "runtime_s", "paths",
            "stats"} <= set(data)
    assert data["status"] == "solved" and data["solver"] == solver and data["objective"] == "soc"
    plan = [[tuple(c) for c in p] for p in data["paths"]]
    assert is_valid(load_instance(maps / "cross.txt"), plan)
    assert data["sum_of_costs"] == sum_of_costs(plan)


def test_solvers_agree_on_the_sum_of_costs(maps, capsys):
    results = {}
    for solver in ("cbs_fast", "cbs", "sat"):
        code, out, _ = run(capsys, "solve", maps / "cross.txt", "--solver", solver, "--json")
        assert code == 0
        results[solver] = json.loads(out)["sum_of_costs"]
    assert len(set(results.values())) == 1, results


def test_robust_plan_is_robust(maps, capsys, tmp_path):
    out_file = tmp_path / "robust.json"
    code, out, _ = run(capsys, "solve", maps / "cross.txt", "--solver", "cbs", "--robust", "1",
                       "--out", out_file, "--json")
    assert code == 0 and json.loads(out)["robust"] == 1
    assert is_valid(load_instance(maps / "cross.txt"), read_plan(out_file), robust=1)


def test_unsolvable_exits_1_with_a_reason(maps, capsys):
    code, out, _ = run(capsys, "solve", maps / "corridor.txt", "--json")
    data = json.loads(out)
    assert code == 1 and data["status"] == "unsolvable" and data["paths"] is None
    assert "corridor" in data["reason"]
    code, out, _ = run(capsys, "solve", maps / "corridor.txt", "--solver", "cbs", "--out", "x.json")
    assert code == 1 and out.splitlines()[0].startswith("status: unsolvable (cbs, 2 agents): ")
    assert out.splitlines()[-1] == "no plan written"


def test_time_limit_exits_1_with_status_limit(maps, capsys):
    code, out, _ = run(capsys, "solve", maps / "cross.txt", "--solver", "cbs", "--time-limit", "0",
                       "--json")
    assert code == 1 and json.loads(out)["status"] == "limit"


def test_no_oscillations_keeps_the_cost(capsys):
    code, out, _ = run(capsys, "solve", "evacuation", "--solver", "cbs", "--json")
    plain = json.loads(out)
    code2, out2, _ = run(capsys, "solve", "evacuation", "--solver", "cbs", "--no-oscillations", "--json")
    clean = json.loads(out2)
    assert code == code2 == 0
    assert plain["oscillations"] >= 1    # on the thesis evacuation map plain CBS leaves one to remove
    assert clean["oscillations"] == 0 and clean["sum_of_costs"] == plain["sum_of_costs"]
    assert clean["fuel"] <= plain["fuel"] and "oscillations_removed" in clean["stats"]


@pytest.mark.parametrize("argv, message", [
    (["--solver", "cbs_fast", "--objective", "makespan"], "objective 'makespan' needs solver 'sat'"),
    (["--solver", "astar"], "unknown solver 'astar'"),
    (["--robust", "-1"], "robust must be a whole number from 0 to 100"),
    (["--time-limit", "-3"], "--time-limit must be 0 or more"),
    (["--anytime"], "anytime: a switch of lacam, not of solver 'portfolio'"),
])
def test_unusable_options_exit_2(maps, capsys, argv, message):
    code, out, err = run(capsys, "solve", maps / "pocket.txt", *argv)
    assert code == 2 and out == ""
    assert err.startswith("ozonav: error: ") and message in err and len(err.splitlines()) == 1


def test_missing_map_exits_2(tmp_path, capsys):
    code, out, err = run(capsys, "solve", tmp_path / "nope.txt")
    assert code == 2 and out == "" and "nope.txt" in err


def test_makespan_objective_with_sat(maps, capsys):
    code, out, _ = run(capsys, "solve", maps / "pocket.txt", "--solver", "sat", "--objective", "makespan",
                       "--json")
    data = json.loads(out)
    best = joint_optimum(load_instance(maps / "pocket.txt"), "makespan").makespan
    assert code == 0 and data["objective"] == "makespan" and data["makespan"] == best


def test_the_default_solver_is_the_portfolio_and_names_its_winner(maps, capsys):
    code, out, _ = run(capsys, "solve", maps / "cross.txt", "--json")
    data = json.loads(out)
    assert code == 0 and data["solver"] == "portfolio" and data["engine"] in ("cbs_fast", "sat")
    assert data["stats"]["winner"] == data["engine"]
    code, out, _ = run(capsys, "solve", maps / "cross.txt")
    assert code == 0 and out.startswith(f"status: solved (portfolio: {data['engine']}, ")
    code, out, _ = run(capsys, "solve", maps / "cross.txt", "--objective", "makespan", "--json")
    assert code == 0 and json.loads(out)["engine"] == "sat"
