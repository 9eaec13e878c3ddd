"""The classic mistakes of each exercise, run through its checker: each is rejected with the
feedback that names it. The table in docs/CHECKERS.md is this list's output, checked here so it
cannot go stale; after changing a checker, rewrite it with

    OZONAV_WRITE_CHECKERS=1 PYTHONPATH=$PWD .venv/bin/python -m pytest -q tests/test_checker_table.py
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from ozonav import exercises as ex
from ozonav.exercises import _common, cbs_lab, spacetime
from ozonav.exercises.cbs import check_cbs, check_first_conflict
from ozonav.exercises.disjoint import PositiveConstraint, check_disjoint_split, disjoint_split
from ozonav.exercises.execution import check_dependencies
from ozonav.exercises.scale import check_suboptimality
from ozonav.plan import cost, position
from ozonav.search import VertexConstraint, manhattan, space_time_astar
from ozonav.solvers.cbs import Conflict, split
from test_checker_mistakes import (cardinal, endless_cbs, k_robust, one_child_cbs,
                                   uncapped_space_time_astar)
from test_exercises import bfs_distances, neighbours_ignoring_walls
from test_exercises_cbs import my_cbs, my_first_conflict
from test_exercises_course import make_collision_clauses, make_prioritized, make_space_time_astar
from test_exercises_execution import my_dependencies
from test_sweep import paired_ratio

DOC = Path(__file__).resolve().parent.parent / "docs" / "CHECKERS.md"
BEGIN, END = "<!-- table: tests/test_checker_table.py -->", "<!-- end of table -->"


def _choose_latest(node, replan):
    return node.conflicts[-1]


def _choose_without_node_constraints(node, replan):
    def more(c):
        return sum((p := replan(a, new)) is None or cost(p) > cost(node.paths[a]) for a, new in split(c))
    return max(node.conflicts, key=more)


def _vertex_only_first_conflict(plan):
    c = my_first_conflict(plan)
    return c if c is None or c.kind == "vertex" else None


def _arrival_timed_first_conflict(plan):
    c = my_first_conflict(plan)
    return c if c is None or c.kind == "vertex" else Conflict("swap", c.a1, c.a2, c.cell, c.t1 + 1, c.t2 + 1, c.to_cell)


def _while_moving_first_conflict(plan):
    return my_first_conflict([p[:min(len(q) for q in plan)] for p in plan])


def _fifo_cbs(instance):
    return my_cbs(instance, pop=lambda q: q.pop(0), push=lambda q, x: q.append(x))


def _root_only(instance):
    return [space_time_astar(instance.grid, s, g) for s, g in zip(instance.starts, instance.goals)]


def _vertex_only_conflicts(plan):
    horizon = max(len(p) for p in plan)
    return [(t, i, j) for t in range(horizon) for i in range(len(plan)) for j in range(i + 1, len(plan))
            if position(plan[i], t) == position(plan[j], t)]


def _vanishing_conflicts(plan):
    horizon = max(len(p) for p in plan)
    return [(t, i, j) for t in range(horizon) for i in range(len(plan)) for j in range(i + 1, len(plan))
            if t < len(plan[i]) and t < len(plan[j]) and plan[i][t] == plan[j][t]]


def _unpaired_ratio(rows):
    def mean(solver, k):
        socs = [r["soc"] for r in rows if r["solver"] == solver and r["agents"] == k and r["status"] == "solved"]
        return sum(socs) / len(socs)
    return {k: mean("PIBT", k) / mean("improved CBS", k) for k in sorted({r["agents"] for r in rows})}


def _counting_waits_too(path):
    runs = [c for i, c in enumerate(path) if i == 0 or c != path[i - 1]]
    return sum(1 for k in range(1, len(runs) - 1) if (runs[k][0] - runs[k - 1][0]) * (runs[k + 1][0] - runs[k][0])
               + (runs[k][1] - runs[k - 1][1]) * (runs[k + 1][1] - runs[k][1]) == 0)


def _library(name):
    """The library's own function, as a student would call it."""
    from ozonav.execution import action_graph
    from ozonav.solvers.cbs import cbs, first_conflict
    from ozonav.solvers.prioritized import prioritized
    from ozonav.validate import plan_findings
    from ozonav.grid import Instance
    return {
        "space_time_astar": lambda grid, s, g, c: space_time_astar(grid, s, g, constraints=c),
        "prioritized": lambda inst, order: prioritized(inst, order=order).plan,
        "first_conflict": first_conflict,
        "cbs": lambda inst: cbs(inst).plan,
        "plan_findings": lambda plan, k: not plan_findings(Instance(_grid_of(plan), [p[0] for p in plan],
                                                                    [p[-1] for p in plan]), plan, robust=k),
        "action_graph": lambda plan: action_graph(plan).edges,
    }[name]


def _grid_of(plan):
    from ozonav.grid import Grid
    cells = [c for p in plan for c in p]
    return Grid(max(x for x, _ in cells) + 1, max(y for _, y in cells) + 1)


#: (checker, mistake, run -> Verdict, a phrase the feedback must contain)
MISTAKES = [
    ("check_neighbours (01)", "ignores walls", lambda: ex.check_neighbours(neighbours_ignoring_walls), "cannot be reached"),
    ("check_neighbours (01)", "calls the library's Grid.neighbours", lambda: ex.check_neighbours(
        lambda grid, cell: grid.neighbours(cell)), "calls the library's ozonav.grid.Grid.neighbours"),
    ("check_neighbours (01)", "out-of-bounds cells kept", lambda: ex.check_neighbours(
        lambda grid, cell: [(cell[0] + dx, cell[1] + dy) for dx, dy in ((1, 0), (0, 1), (-1, 0), (0, -1))
                            if (cell[0] + dx, cell[1] + dy) not in grid.blocked]), "cannot be reached"),
    ("check_distances (01)", "Manhattan distance instead of BFS", lambda: ex.check_distances(
        lambda grid, goal: {c: manhattan(c, goal) for c in bfs_distances(grid, goal)}), "breadth-first"),
    ("check_distances (01)", "calls the library's distance_table", lambda: ex.check_distances(
        lambda grid, goal: dict(__import__("ozonav.search").search.distance_table(grid, goal))), "calls the library's"),
    ("check_heuristic (02)", "h = 0 everywhere", lambda: ex.check_heuristic(lambda c, g: 0), "Dijkstra"),
    ("check_heuristic (02)", "h = |dx| (0 on the goal's whole column)", lambda: ex.check_heuristic(
        lambda c, g: abs(c[0] - g[0])), "whole column"),
    ("check_heuristic (02)", "2 x Manhattan (overestimates)", lambda: ex.check_heuristic(
        lambda c, g: 2 * manhattan(c, g)), "overestimates"),
    ("check_heuristic (02)", "Manhattan + 1 (not 0 at the goal)", lambda: ex.check_heuristic(
        lambda c, g: manhattan(c, g) + 1), "must be 0"),
    ("check_heuristic (02)", "admissible but inconsistent", lambda: ex.check_heuristic(
        lambda c, g: manhattan(c, g) if c[0] == c[1] else manhattan(c, g) // 2), "not consistent"),
    ("check_space_time_astar (02)", "ignores edge constraints", lambda: ex.check_space_time_astar(
        make_space_time_astar(edges=False)), "edge constraint forbids"),
    ("check_space_time_astar (02)", "accepts the goal before a later constraint on it",
     lambda: ex.check_space_time_astar(make_space_time_astar(goal_rule=False)), "stays on its goal"),
    ("check_space_time_astar (02)", "no wait action", lambda: ex.check_space_time_astar(
        make_space_time_astar(waits=False)), "a wait is often shorter"),
    ("check_space_time_astar (02)", "no time cap: never ends when no path exists",
     lambda: ex.check_space_time_astar(uncapped_space_time_astar), "the states (cell, t) never run out"),
    ("check_space_time_astar (02)", "always None", lambda: ex.check_space_time_astar(
        lambda grid, start, goal, constraints: None), "you found no path"),
    ("check_space_time_astar (02)", "calls the library's space_time_astar", lambda: ex.check_space_time_astar(
        _library("space_time_astar")), "calls the library's ozonav.search.space_time_astar"),
    ("check_conflict_finder (03)", "vertex conflicts only (no swaps)", lambda: ex.check_conflict_finder(
        _vertex_only_conflicts), "you missed"),
    ("check_conflict_finder (03)", "an agent vanishes after its path ends", lambda: ex.check_conflict_finder(
        _vanishing_conflicts), "stays at its last cell"),
    ("check_prioritized (03b)", "no edge constraints (swaps)", lambda: ex.check_prioritized(
        make_prioritized(swaps=False)), "reverse"),
    ("check_prioritized (03b)", "earlier agents vanish at their goals", lambda: ex.check_prioritized(
        make_prioritized(parked=False)), "stays on its goal"),
    ("check_prioritized (03b)", "plans in instance order, not `order`", lambda: ex.check_prioritized(
        make_prioritized(in_order=False)), "in the given order"),
    ("check_prioritized (03b)", "calls the library's prioritized", lambda: ex.check_prioritized(
        _library("prioritized")), "calls the library's ozonav.solvers.prioritized.prioritized"),
    ("check_first_conflict (04)", "vertex conflicts only", lambda: check_first_conflict(
        _vertex_only_first_conflict), "check swaps"),
    ("check_first_conflict (04)", "a swap timed by its arrival", lambda: check_first_conflict(
        _arrival_timed_first_conflict), "t1 of a swap is the time the agents leave"),
    ("check_first_conflict (04)", "agents at their goals forgotten", lambda: check_first_conflict(
        _while_moving_first_conflict), "an agent stays at its last cell"),
    ("check_first_conflict (04)", "calls the library's first_conflict", lambda: check_first_conflict(
        _library("first_conflict")), "calls the library's ozonav.solvers.cbs.first_conflict"),
    ("check_cbs (04)", "returns the root (conflicts unresolved)", lambda: check_cbs(_root_only),
     "your plan is invalid"),
    ("check_cbs (04)", "breadth-first instead of best-first", lambda: check_cbs(_fifo_cbs), "pop the node of least cost"),
    ("check_cbs (04)", "children drop their parent's constraints (never ends)", lambda: check_cbs(endless_cbs),
     "drop their parent's constraints"),
    ("check_cbs (04)", "one child per conflict", lambda: check_cbs(one_child_cbs), "two children"),
    ("check_cbs (04)", "calls the library's cbs", lambda: check_cbs(_library("cbs")),
     "calls the library's ozonav.solvers.cbs.cbs"),
    ("check_disjoint_split (04)", "the standard split (children overlap)", lambda: check_disjoint_split(
        lambda c, n: [list(new) for _, new in split(c)]), "satisfies 2 of your children"),
    ("check_disjoint_split (04)", "negative for one agent, positive for the other", lambda: check_disjoint_split(
        lambda c, n: [[VertexConstraint(c.a2, c.cell, c.t1)], [PositiveConstraint(c.a1, c.cell, c.t1)]]
        if c.kind == "vertex" else [list(new) for _, new in split(c)]), "satisfies 2 of your children"),
    ("check_disjoint_split (04)", "positive constraint without the others' negatives", lambda: check_disjoint_split(
        lambda c, n: [[VertexConstraint(c.a1, c.cell, c.t1)], [PositiveConstraint(c.a1, c.cell, c.t1)]]
        if c.kind == "vertex" else [list(new) for _, new in split(c)]), "the same conflict comes back"),
    ("check_disjoint_split (04)", "calls the library's disjoint_split", lambda: check_disjoint_split(
        lambda c, n: disjoint_split(c, n)), "calls the library's ozonav.exercises.disjoint.disjoint_split"),
    ("check_collision_clauses (05)", "no swap clauses", lambda: ex.check_collision_clauses(
        make_collision_clauses(swaps=False)), "swap"),
    ("check_collision_clauses (05)", "forbids following too (1-robust)", lambda: ex.check_collision_clauses(
        make_collision_clauses(following=True)), "they forbid e.g."),
    ("check_suboptimality (05b)", "means of unpaired runs", lambda: check_suboptimality(_unpaired_ratio),
     "leave it out for both solvers"),
    ("check_suboptimality (05b)", "optimal / PIBT (inverted)", lambda: check_suboptimality(
        lambda rows: {k: 1 / v for k, v in paired_ratio(rows).items()}), "that is optimal / PIBT"),
    ("check_k_robust (06)", "window of k - 1 steps", lambda: ex.check_k_robust(k_robust(window=-1)), "look back k steps"),
    ("check_k_robust (06)", "two agents arriving together forgotten", lambda: ex.check_k_robust(
        k_robust(vertex=False)), "a (vertex) conflict too"),
    ("check_k_robust (06)", "an agent vanishes after its path ends", lambda: ex.check_k_robust(
        k_robust(vanish=True)), "it does not vanish"),
    ("check_k_robust (06)", "path[t - k] with a negative index", lambda: ex.check_k_robust(
        k_robust(wrap=True)), "path[-1] is the path's end"),
    ("check_k_robust (06)", "only the lower agent checked as the one entering", lambda: ex.check_k_robust(
        k_robust(one_way=True)), "you said it is"),
    ("check_k_robust (06)", "calls the library's plan_findings", lambda: ex.check_k_robust(
        _library("plan_findings")), "calls the library's ozonav.validate.plan_findings"),
    ("check_oscillation_finder (06)", "counts a wait on B", lambda: ex.check_oscillation_finder(
        lambda path: [t for t in range(1, len(path) - 1) if path[t - 1] == path[t + 1]]), "is not one"),
    ("check_oscillation_finder (06)", "every move counted", lambda: ex.check_oscillation_finder(
        lambda path: [t for t in range(1, len(path) - 1) if path[t] != path[t + 1]]), "oscillations at"),
    ("check_dependencies (08b)", "edges backwards", lambda: check_dependencies(
        lambda plan: [(b, a) for a, b in my_dependencies(plan)]), "point backwards"),
    ("check_dependencies (08b)", "t_k < t_l (misses the follower)", lambda: check_dependencies(
        lambda plan: my_dependencies(plan, strict=True)), "t_k <= t_l"),
    ("check_dependencies (08b)", "calls the library's action_graph", lambda: check_dependencies(
        _library("action_graph")), "calls the library's ozonav.execution.action_graph"),
    ("check_turn_counter (09)", "counts a wait on a turn", lambda: ex.check_turn_counter(_counting_waits_too),
     "wait on a turn"),
    ("check_improvement choose (10)", "the latest conflict", lambda: cbs_lab.check_improvement(
        choose=_choose_latest), "a conflict is cardinal"),
    ("check_improvement choose (10)", "children replanned without the node's constraints",
     lambda: cbs_lab.check_improvement(choose=_choose_without_node_constraints), "a conflict is cardinal"),
    ("check_improvement choose (10)", "calls the library's classify", lambda: cbs_lab.check_improvement(
        choose=lambda node, replan: min(node.conflicts, key=lambda c: cbs_lab.RANK[cbs_lab.classify(node, c, replan)])),
     "calls the library's ozonav.exercises.cbs_lab.classify"),
    ("check_improvement h (10)", "every conflict counted", lambda: cbs_lab.check_improvement(
        h=lambda node, replan: len(node.conflicts)), "h overestimates"),
    ("check_improvement h (10)", "every cardinal conflict counted (no matching)", lambda: cbs_lab.check_improvement(
        h=lambda node, replan: sum(cardinal(node, replan, c) for c in node.conflicts)), "one wait can resolve two"),
    ("check_improvement h (10)", "h = 0", lambda: cbs_lab.check_improvement(h=lambda node, replan: 0),
     "no fewer nodes"),
]

# The right answers of the lessons pass (tests/test_exercises*.py, test_lesson_solutions.py); the
# faulty ones made here from a right one by a flag are checked right without it.
RIGHT = [lambda: ex.check_k_robust(k_robust())]


def _row(run, capsys) -> tuple[bool, str]:
    capsys.readouterr()
    ok = bool(run())
    out = capsys.readouterr().out
    return ok, out


def _feedback(out: str) -> str:
    """The hint a student reads (or the verdict line's gist, without the map it names)."""
    hint = re.search(r"^  hint: (.*)$", out, re.M)
    text = hint.group(1) if hint else out.splitlines()[0].removeprefix("not yet: ")
    return text.replace("|", "\\|")


def table(capsys, budget) -> str:
    rows = ["| checker | mistake | rejected? | feedback (the hint shown) |", "|---|---|---|---|"]
    for checker, mistake, run, phrase in MISTAKES:
        ok, out = _row(run, capsys)
        assert not ok and phrase in out, (checker, mistake, out)
        rows.append(f"| `{checker}` | {mistake} | yes | {_feedback(out)} |")
    return "\n".join(rows)


@pytest.fixture
def budget(monkeypatch):
    """Budgets of 1 s (the class gets 5-10 s): the never-ending mistakes cost the suite little."""
    monkeypatch.setattr(_common, "CALL_SECONDS", 1.0)
    monkeypatch.setattr(spacetime, "SECONDS", 1.0)


def test_right_answers_pass(capsys, budget):
    for run in RIGHT:
        assert run(), capsys.readouterr().out


def test_every_classic_mistake_is_rejected_and_the_table_is_current(capsys, budget):
    text = table(capsys, budget)
    doc = DOC.read_text(encoding="utf-8")
    start, end = doc.index(BEGIN) + len(BEGIN), doc.index(END)
    if os.environ.get("OZONAV_WRITE_CHECKERS"):
        DOC.write_text(doc[:start] + "\n" + text + "\n" + doc[end:], encoding="utf-8")
        return
    assert doc[start:end].strip() == text, "docs/CHECKERS.md is stale: rewrite it (module doc)"

