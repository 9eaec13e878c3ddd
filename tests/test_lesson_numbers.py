"""The numbers the lesson plans quote are the ones the notebooks' stored outputs show (or the
library computes), so a lecturer reads what the class sees: each test names the lesson, the
notebook cell output it is checked against, and fails when either moves."""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LESSONS, NOTEBOOKS = ROOT / "lessons", ROOT / "notebooks"


def lesson(name: str) -> str:
    return " ".join((LESSONS / name).read_text(encoding="utf-8").split())   # one line: wrapping ignored


def output(notebook: str, marker: str) -> str:
    """The stored text output of the code cell whose source contains ``marker``."""
    cells = json.loads((NOTEBOOKS / notebook).read_text(encoding="utf-8"))["cells"]
    cell = next(c for c in cells if c["cell_type"] == "code" and marker in "".join(c["source"]))
    return "".join("".join(o.get("text", "")) for o in cell.get("outputs", []))


def test_lesson_05_first_bound_is_the_longest_shortest_distance_on_ordering():
    from ozonav import maps
    from ozonav.search import distance_table
    ordering = maps.load("ordering")
    d = [distance_table(ordering.grid, g)[s] for s, g in zip(ordering.starts, ordering.goals)]
    text = lesson("05-sat-encoding.md")
    assert f"*ordering* are {d[0]}, {d[1]} and {d[2]}, so the loop starts at **{max(d)}**" in text


def test_lesson_04_numbers_are_notebook_04s():
    text = lesson("04-conflict-based-search.md")
    table = dict(re.findall(r"^(.+?)\s{2,}(\d+) nodes expanded$", output("04-conflict-based-search.ipynb",
                                                                          'alone = {"prioritise"'), re.M))
    n = {k.strip(): v for k, v in table.items()}
    more = " (more!)" if int(n["only symmetry"]) > int(n["all off"]) else ""   # the lesson says so only where true
    assert (f"all off {n['all off']} nodes; alone: prioritise {n['only prioritise']}, bypass {n['only bypass']}, "
            f"CG {n['only CG']}, DG {n['only DG']}, WDG {n['only WDG']}, symmetry {n['only symmetry']}{more}; "
            f"cumulative: +prioritise {n['only prioritise']}, +bypass {n['prioritise ... + bypass']}, "
            f"+WDG {n['prioritise ... + WDG']}, +symmetry {n['prioritise ... + symmetry']}") in text
    assert f"WDG ({n['all off']} -> {n['only WDG']} alone)" in text
    tree = output("04-conflict-based-search.ipynb", "nodes; solution cost")
    size, optimum = re.search(r"(\d+) nodes; solution cost (\d+)", tree).groups()
    assert f"constraint tree ({size} nodes): costs grow from 8 to the optimum {optimum}" in text
    chain = re.search(r"their costs: \[([\d, ]+)\]", output("04-conflict-based-search.ipynb", "constraints_of")).group(1)
    assert f"costs {chain}." in text
    g, cg, dg, wdg, best = re.search(r"root g = (\d+) \| h: \{'cg': (\d+), 'dg': (\d+), 'wdg': (\d+)\} \| "
                                     r"optimal sum of costs = (\d+)", output("04-conflict-based-search.ipynb",
                                                                             "pair_graphs(five)")).groups()
    assert f"(h = {cg}, {dg}, {wdg} against g = {g} and the optimum {best})" in text
    plain, target = re.search(r"plain (\d+) \| target reasoning (\d+)", output(
        "04-conflict-based-search.ipynb", "target = Instance")).groups()
    assert f"target ({plain} nodes -> {target})" in text
    plain, corridor = re.search(r"plain (\d+) \| corridor reasoning (\d+)", output(
        "04-conflict-based-search.ipynb", "hall = Instance")).groups()
    assert f"corridor ({plain} -> {corridor};" in text
    before, after = re.search(r"prioritised (\d+) \| \+ rectangle reasoning (\d+)", output(
        "04-conflict-based-search.ipynb", "rectangle_barriers(square)")).groups()
    assert f"rectangle ({before} -> {after} with prioritisation)" in text


def test_lesson_08b_numbers_are_notebook_08bs():
    text = lesson("08b-from-plan-to-execution.md")
    nb = "08b-from-plan-to-execution.ipynb"
    ideal, uneven = re.search(r"ideal robots: (\d+ of \d+) \| uneven speeds: (\d+ of \d+)", output(nb, "ideal = ")).groups()
    assert f"ideal virtual robots succeed {ideal};" in text and f"{uneven} (" in text
    failures = re.findall(r"^  failure (.+)$", output(nb, "ideal = "), re.M)
    assert sorted(failures) == ["lost the line on or after a curve"] * 2 + ["lost the line waiting on a turn"]
    assert f"{uneven} (twice a line lost on or after a curve, once while waiting on a turn)" in text
    edges = output(nb, "graph = action_graph(small)").count("must precede")
    assert {6: "six"}[edges] + " type-2 edges" in text
    parked, follower = re.search(r"agent (\d): \(2, 1\)->\(2, 0\) at t=(\d+)  must precede  agent (\d): "
                                 r"\(\d, 1\)->\(2, 1\) at t=\2\n", output(nb, "graph = action_graph(small)")).group(1, 3)
    assert f"agent {parked}'s move into the pocket must precede agent {follower}'s move onto (2, 1)" in text
    clock, adg = re.search(r"'by the clock': (\d+), 'by the ADG': (\d+)", output(nb, "collisions = ")).groups()
    assert f"by the clock {clock} of 50 executions collide, by the ADG {'none' if adg == '0' else adg}" in text
    planned, executed = re.search(r"'planned_makespan': (\d+), 'executed_makespan': (\d+)",
                                  output(nb, "execute_timed(plan, delays)")).groups()
    assert f"makespan {planned} -> {executed} in the shown run" in text
    runs = re.search(r"(\d+ of \d+) runs succeed", output(nb, "retimed = ")).group(1)
    assert f"The re-timed plan runs on the virtual robots {runs}" in text
    held = output(nb, "control = Controller(plan)")
    assert "robot 3 waits for robot 2" in held and not re.search(r"robot [14-9] ", held)
    assert "re-timed plan: valid | same order on every cell: True" in held
    loops = re.findall(r"(\d+ of 20) succeed", output(nb, "run_loop(plan"))
    assert f"the open loop succeeds in {loops[0]} runs, the closed loop without following in {loops[1]}" in text


def test_lesson_07_says_which_thesis_problems_the_virtual_robot_does_not_show():
    """Lesson 07 tells the lecturer that the kiss and curve following do not happen on the virtual
    robot and desynchronization only on version 1: true of notebook 07's stored problem table."""
    from ozonav.sim.problems import problem_table, stored_tables
    table = problem_table(stored_tables())
    rows = {line[:18].strip(): line[27:].split() for line in table.splitlines()[1:] if line.strip()}
    assert all("touch" not in cell for cell in rows["kiss"])
    assert all("EC" not in cell for cell in rows["curve following"])
    assert [cell != "ok" for cell in rows["desynchronization"]] == [False, True, False, False]
    text = lesson("07-from-plan-to-screen.md")
    assert ("it reproduces neither the kiss (no touch on any version) nor curve following (no EC on any version), "
            "and desynchronization loses the line on version 1 only") in text


def test_lessons_readme_minutes_are_the_lessons_durations():
    readme = (LESSONS / "README.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| (\w+) \| \[.*?\]\((.+?\.md)\) \| (\d+) \|", readme, re.M)
    assert len(rows) == len(list(LESSONS.glob("[0-9]*.md")))
    for number, name, minutes in rows:
        duration = re.search(r"\*\*Duration\*\* (\d+) min", (LESSONS / name).read_text(encoding="utf-8")).group(1)
        assert minutes == duration, (number, minutes, duration)
    total = sum(int(m) for _, _, m in rows)
    assert f"In all about {total} minutes of class ({total / 60:.1f} hours)" in " ".join(readme.split())


def test_lesson_04_disjoint_splitting_node_counts_are_the_checkers(capsys, monkeypatch):
    from ozonav.exercises import disjoint
    monkeypatch.setattr(disjoint, "DISJOINT", ())            # the library's split, the guard off
    assert disjoint.check_disjoint_split(disjoint.disjoint_split)
    mine, base = re.search(r"(\d+) nodes expanded against (\d+) with the standard split", capsys.readouterr().out).groups()
    assert f"4x4 maps against `cbs_fast`: {mine} nodes against {base} with the standard split" in lesson(
        "04-conflict-based-search.md")
