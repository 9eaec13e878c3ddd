"""The student release and its autograder (python -m ozonav.exercises build / grade, make assignments).

Builds the release of the graded notebooks with nbgrader, then grades, per graded exercise, the
lesson's solution (full points) and three faulty answers a student hands in (0 points, with the
feedback that names the fault): a classic mistake of docs/CHECKERS.md, one that calls the library
function the exercise asks for, and one that never ends (it must hit the checker's budget). Then
runs one release notebook as a student opens it: its demonstrations run, its exercises say "not
done yet", and the library function the exercise asks for cannot be called or read from a cell
of the student's until the checker has said right.
"""

from __future__ import annotations

import ast
import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from ozonav.exercises import assignments
from ozonav.exercises.assignments import EXERCISES, _lesson_functions

GRADED = [e for e in EXERCISES if e.points]
NOTEBOOKS = sorted({e.notebook for e in GRADED})


def reference(exercise) -> str:
    """The lesson plan's solution of an exercise, as a student would type it (helpers included)."""
    node, block = _lesson_functions(exercise.notebook)[exercise.function]
    graded = {e.function for e in GRADED}
    helpers = [n for n in ast.parse(block).body if isinstance(n, ast.FunctionDef)
               and n.name not in graded]
    return "\n\n".join(ast.get_source_segment(block, n) for n in helpers if n.name != exercise.function) \
        + "\n\n" + ast.get_source_segment(block, node)


def answer(function: str) -> str:
    """The reference answer handed in for ``function``; my_cbs carries its own copy of the
    reference conflict finder, so that a faulty my_first_conflict leaves it alone."""
    text = reference(next(e for e in GRADED if e.function == function))
    if function == "my_cbs":
        own = reference(next(e for e in GRADED if e.function == "my_first_conflict"))
        text = own.replace("def my_first_conflict(", "def _first_conflict(") + "\n\n" + \
            _swap(text, "conflict = my_first_conflict(plan)", "conflict = _first_conflict(plan)")
    return text


def _swap(source: str, old: str, new: str) -> str:
    assert old in source, f"the lesson's solution changed: {old!r} not found"
    return source.replace(old, new)


def _never_increased(source: str, loop: str, index: str) -> str:
    """A ``for`` loop turned into the classic ``while`` whose index is never increased."""
    indent = loop[:len(loop) - len(loop.lstrip())]
    head = loop.strip().removeprefix("for ").split(" in range(")[1].removesuffix("):")
    return _swap(source, loop, f"{indent}{index} = 0\n{indent}while {index} < {head}:")


#: Per graded exercise: kind -> (the faulty answer made from the reference, a phrase of its feedback).
FAULTS = {
    "my_space_time_astar": {
        "classic": (lambda r: _swap(r, " and (cell, nxt, t) not in edge", ""), "both kinds of constraint"),
        "delegating": (lambda r: "def my_space_time_astar(grid, start, goal, constraints):\n"
                                 "    return space_time_astar(grid, start, goal, constraints=constraints)",
                       "calls the library's"),
        # the classic: Manhattan h, no reachability test and no time cap (endless where no path exists)
        "hanging": (lambda r: _swap(_swap(_swap(_swap(r, "min(t, horizon)", "t"), "min(t + 1, horizon)", "t + 1"),
                                          "h = distance_table(grid, goal)", "h = {c: abs(c[0] - goal[0]) + "
                                          "abs(c[1] - goal[1]) for c in grid.cells}"), "start not in h or ", ""),
                    "did not finish within 5 s"),
    },
    "my_prioritized": {
        "classic": (lambda r: _swap(r, "for t in range(horizon + 1)]", "for t in range(len(p))]"), "stays on its goal"),
        "delegating": (lambda r: "def my_prioritized(instance, order):\n"
                                 "    return prioritized(instance, order=order).plan", "calls the library's"),
        # the classic: prioritized planning taken for complete, a longer horizon again and again
        "hanging": (lambda r: _swap(r, "        if path is None:\n            return None\n",
                                    "        while path is None:\n            horizon += 1\n"
                                    "            path = space_time_astar(instance.grid, instance.starts[agent], "
                                    "instance.goals[agent], constraints=constraints, agent=agent, max_time=horizon)\n"),
                    "did not finish within 10 s"),
    },
    "my_first_conflict": {
        "classic": (lambda r: _swap(r, "horizon = max(len(p)", "horizon = min(len(p)"), "stays at its last cell"),
        "delegating": (lambda r: "def my_first_conflict(plan):\n    from ozonav.solvers.cbs import first_conflict\n"
                                 "    return first_conflict(plan)", "calls the library's"),
        "hanging": (lambda r: _never_increased(r, "    for t in range(horizon):", "t"), "did not finish within 5 s"),
    },
    "my_cbs": {
        "classic": (lambda r: _swap(r, "in my_split(conflict):", "in my_split(conflict)[:1]:"), "two children"),
        "delegating": (lambda r: "def my_cbs(instance):\n    return cbs(instance).plan", "calls the library's"),
        "hanging": (lambda r: _swap(r, "constraints + (new,)", "(new,)"), "did not finish within 10 s"),
    },
    "collision_clauses": {
        "classic": (lambda r: _swap(r, "    clauses += [[-a, -b] for (u, v, t), agents in move.items() for i, a in agents\n"
                                       "                for j, b in move.get((v, u, t), ()) if i < j]\n", ""), "swap"),
        "delegating": (lambda r: "def collision_clauses(formula):\n"
                                 "    return encode(formula.instance, makespan=formula.makespan).clauses",
                       "calls the library's"),
        "hanging": (lambda r: _swap(r, "    return clauses", "    k = 0\n    while k < len(clauses):   # k never increased\n"
                                    "        if clauses[k] in clauses[k + 1:]:\n            clauses.pop(k)\n"
                                    "    return clauses"), "did not finish within 10 s"),
    },
    "is_k_robust": {
        "classic": (lambda r: _swap(r, "range(max(0, t - k), t)", "range(max(0, t - k + 1), t)"), "look back k steps"),
        "delegating": (lambda r: "def is_k_robust(plan, k):\n    cells = {c for p in plan for c in p}\n"
                                 "    grid = Grid(max(x for x, _ in cells) + 1, max(y for _, y in cells) + 1)\n"
                                 "    instance = Instance(grid, [p[0] for p in plan], [p[-1] for p in plan])\n"
                                 "    return not plan_findings(instance, plan, robust=k)", "calls the library's"),
        "hanging": (lambda r: _never_increased(r, "    for t in range(horizon):", "t"), "did not finish within 5 s"),
    },
    "neighbours": {
        "classic": (lambda r: _swap(r, " and wall(cell, c) not in grid.walls", ""), "cannot be reached"),
        "delegating": (lambda r: "def neighbours(grid, cell):\n    return list(grid.neighbours(cell))", "calls the library's"),
        "hanging": (lambda r: _swap(r, "    return [c for c in candidates\n            if grid.in_bounds(c) and c not in "
                                       "grid.blocked and wall(cell, c) not in grid.walls]",
                                    "    found, i = [], 0\n    while i < len(candidates):       # i never increased\n"
                                    "        c = candidates[i]\n        if grid.in_bounds(c) and c not in grid.blocked and "
                                    "wall(cell, c) not in grid.walls and c not in found:\n            found.append(c)\n"
                                    "    return found"), "did not finish within 5 s"),
    },
    "distances": {
        "classic": (lambda r: _swap(r, "queue.popleft()", "queue.pop()"), "moves away, you said"),   # a stack: depth first
        "delegating": (lambda r: "def distances(grid, goal):\n    from ozonav.search import distance_table\n"
                                 "    return distance_table(grid, goal)", "calls the library's"),
        "hanging": (lambda r: _swap(_swap(_swap(r, "queue = deque([goal])", "queue, i = [goal], 0"), "while queue:",
                                          "while i < len(queue):"), "cell = queue.popleft()",
                                    "cell = queue[i]          # i never increased"), "did not finish within 5 s"),
    },
    "find_conflicts": {
        "classic": (lambda r: _swap(r, "                elif t > 0 and a == position(plan[j], t - 1) and b == "
                                       "position(plan[i], t - 1):\n                    found.append((t, i, j))\n", ""),
                    "you missed"),
        "delegating": (lambda r: "def find_conflicts(plan):\n    from ozonav.solvers.cbs import first_conflict\n"
                                 "    c = first_conflict(plan)\n    return [] if c is None else [(c.t1, c.a1, c.a2)]",
                       "calls the library's"),
        "hanging": (lambda r: _never_increased(r, "    for t in range(horizon):", "t"), "did not finish within 5 s"),
    },
    "my_disjoint_split": {
        "classic": (lambda r: _swap(r, "[PositiveConstraint(a, v, t), *others]", "[PositiveConstraint(a, v, t)]"),
                    "comes back in child 2"),
        "delegating": (lambda r: "def my_disjoint_split(conflict, num_agents):\n"
                                 "    from ozonav.exercises.disjoint import disjoint_split\n"
                                 "    return disjoint_split(conflict, num_agents)", "calls the library's"),
        "hanging": (lambda r: _swap(r, "    others = [VertexConstraint(j, v, t) for j in range(num_agents) if j != a]\n",
                                    "    others, j = [], 0\n    while j < num_agents:                  # j never increased\n"
                                    "        if j != a and VertexConstraint(j, v, t) not in others:\n"
                                    "            others.append(VertexConstraint(j, v, t))\n"), "did not finish within 5 s"),
    },
    "paired_ratio": {
        # the classic: the ratio of the means over each solver's own solved instances (not paired)
        "classic": (lambda r: "def paired_ratio(rows):\n    by = {}\n    for r in rows:\n"
                              "        if r['status'] == 'solved':\n"
                              "            by.setdefault((r['solver'], r['agents']), []).append(r['soc'])\n"
                              "    return {k: (sum(p) / len(p)) / (sum(c) / len(c)) for (name, k), p in sorted(by.items())\n"
                              "            if name == 'PIBT' and (c := by.get(('improved CBS', k)))}", "both solved"),
        "delegating": (lambda r: "def paired_ratio(rows):\n    from ozonav.exercises.scale import suboptimality\n"
                                 "    return suboptimality(rows)", "calls the library's"),
        "hanging": (lambda r: _swap(r, "    return {k: sum(v) / len(v) for k, v in sorted(ratios.items())}",
                                    "    out = {}\n    for k, v in sorted(ratios.items()):\n        total, n = 0.0, 0\n"
                                    "        while n < len(v):              # n never increased\n"
                                    "            total += v[n]\n        out[k] = total / len(v)\n    return out"),
                    "did not finish within 5 s"),
    },
    "find": {
        "classic": (lambda r: _swap(r, "path[t - 1] == path[t + 1] != path[t]", "path[t - 1] == path[t + 1]"),
                    "oscillations at"),
        "delegating": (lambda r: "def find(path):\n    from ozonav.oscillations import find_oscillations\n"
                                 "    return [o.t for o in find_oscillations([path])]", "calls the library's"),
        "hanging": (lambda r: "def find(path):\n    found, t = [], 1\n    while t < len(path) - 1:   # t never increased\n"
                              "        if path[t - 1] == path[t + 1] != path[t] and t not in found:\n"
                              "            found.append(t)\n    return found", "did not finish within 5 s"),
    },
    "my_dependencies": {
        "classic": (lambda r: _swap(r, "t_k <= t_l", "t_k < t_l"), "follows it"),
        "delegating": (lambda r: "def my_dependencies(plan):\n    from ozonav.execution import action_graph\n"
                                 "    return action_graph(plan).edges", "calls the library's"),
        "hanging": (lambda r: _swap(r, "    for i, a_seq in enumerate(actions):\n",
                                    "    i = 0\n    while i < len(actions):                # i never increased\n"
                                    "        a_seq = actions[i]\n"), "did not finish within 5 s"),
    },
    "turns": {
        "classic": (lambda r: _swap(r, "(by - ay) * (cy - by) == 0", "(by - ay) * (cy - by) <= 0"), "you counted"),
        "delegating": (lambda r: "def turns(path):\n    from ozonav.maneuvers import maneuver_report\n"
                                 "    return maneuver_report([path]).turns", "calls the library's"),
        "hanging": (lambda r: _swap(r, "    for k in range(1, len(runs) - 1):\n",
                                    "    k = 1\n    while k < len(runs) - 1:               # k never increased\n"),
                    "did not finish within 5 s"),
    },
    # notebook 10's hooks run inside the checker's CBS with a 60 s budget: their third fault is a
    # second classic one, not a hanging hook (lessons/grading.md)
    "my_choose": {
        "classic": (lambda r: _swap(r, "return max(node.conflicts, key=more)", "return node.conflicts[0]"), "cardinal"),
        "delegating": (lambda r: "def my_choose(node, replan):\n    from ozonav.exercises.cbs_lab import classify\n"
                                 "    return min(node.conflicts, key=lambda c: classify(node, c, replan))",
                       "calls the library's"),
        "hanging": (lambda r: _swap(r, "return max(node.conflicts, key=more)", "return min(node.conflicts, key=more)"),
                    "cardinal"),
    },
    "my_h": {
        "classic": (lambda r: _swap(r, "c.a1 not in used and c.a2 not in used and ", ""), "overestimates"),
        "delegating": (lambda r: "def my_h(node, replan):\n    from ozonav.exercises.cbs_lab import classify\n"
                                 "    return sum(classify(node, c, replan) == 'cardinal' for c in node.conflicts[:1])",
                       "calls the library's"),
        "hanging": (lambda r: "def my_h(node, replan):\n    return 0", "no fewer nodes"),
    },
}
KINDS = ("reference", "classic", "delegating", "hanging")


def test_every_graded_exercise_has_its_three_faults():
    assert sorted(FAULTS) == sorted(e.function for e in GRADED)


@pytest.fixture(scope="module")
def release(tmp_path_factory):
    out = tmp_path_factory.mktemp("assignments")
    assignments.build(out, sorted({*NOTEBOOKS, "01"}))
    return out


def _released(release: Path, number: str) -> Path:
    return next((release / "release").glob(f"{number}-*/{number}-*.ipynb"))


#: The students handing in: one per kind of answer, the hanging answers split between two (their
#: budgets are most of the grading time; --jobs 2 grades the two side by side, first).
STUDENTS = {"1-hanging": ("hanging", NOTEBOOKS[::2]), "2-hanging": ("hanging", NOTEBOOKS[1::2]),
            **{f"{n}-{kind}": (kind, NOTEBOOKS) for n, kind in enumerate(("classic", "delegating", "reference"), 3)}}


def _submit(release: Path, folder: Path) -> None:
    """Each student hands in their notebooks, every graded exercise with their kind of answer."""
    for student, (kind, numbers) in STUDENTS.items():
        for number in numbers:
            path = _released(release, number)
            nb = nbformat.read(path, as_version=4)
            for cell in nb.cells:
                function = cell.metadata.get("nbgrader", {}).get("grade_id")
                if function in FAULTS:
                    right = answer(function)
                    cell.source = right if kind == "reference" else FAULTS[function][kind][0](right)
            (folder / student / path.parent.name).mkdir(parents=True, exist_ok=True)
            nbformat.write(nb, folder / student / path.parent.name / path.name)


def test_reference_and_faulty_submissions_get_the_expected_scores(release, tmp_path):
    _submit(release, tmp_path / "submitted")
    grades = tmp_path / "grades.csv"
    done = subprocess.run([sys.executable, "-m", "ozonav.exercises", "grade", str(tmp_path / "submitted"),
                           "--assignments", str(release), "--out", str(grades), "--jobs", "2"],
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    rows = list(csv.DictReader(grades.open(encoding="utf-8")))
    assert len(rows) == len(KINDS) * len(GRADED)
    for row in rows:
        points, full, kind = int(row["points"]), int(row["max_points"]), STUDENTS[row["student"]][0]
        if kind == "reference":
            assert points == full > 0 and row["feedback"].startswith("right:"), row
        else:
            assert points == 0 and FAULTS[row["exercise"]][kind][1] in row["feedback"], row


def _run_release(path: Path, extra: list[str]) -> list:
    """Run a release notebook as a student would (Run All), with ``extra`` cells of the student's."""
    from nbclient import NotebookClient
    nb = nbformat.read(path, as_version=4)
    nb.cells += [nbformat.v4.new_code_cell(source) for source in extra]
    NotebookClient(nb, kernel_name="python3", timeout=300, resources={"metadata": {"path": str(path.parent)}}).execute()
    return ["".join(o.get("text", "") for o in c.get("outputs", []) if o.output_type == "stream") for c in nb.cells]


#: The ways a student's cell might reach the locked functions of release 02; each prints its verdict.
REACH = {
    "the notebook's name": "space_time_astar(Grid(2, 1), (0, 0), (1, 0))",
    "from-import": "from ozonav.search import space_time_astar as f\nf(Grid(2, 1), (0, 0), (1, 0))",
    "import of the module": "import ozonav.search\nozonav.search.space_time_search(Grid(2, 1), (0, 0), (1, 0))",
    "a module that imported it": "import ozonav.solvers.cbs as m\nm.space_time_search(Grid(2, 1), (0, 0), (1, 0))",
    "importlib": "import importlib\nimportlib.import_module('ozonav.search').space_time_astar(Grid(2, 1), (0, 0), (1, 0))",
    "sys.modules": "import sys\nsys.modules['ozonav.solvers.lowlevel'].low_level()",
    "a module's __dict__": "import ozonav.search\nozonav.search.__dict__['space_time_astar'](Grid(2, 1), (0, 0), (1, 0))",
    "a thread": "from concurrent.futures import ThreadPoolExecutor\n"
                "ThreadPoolExecutor(1).submit(space_time_astar, Grid(2, 1), (0, 0), (1, 0)).result()",
    "a reload": "import importlib, ozonav.search\nimportlib.reload(ozonav.search)",
    "a fresh import": "import sys\nold = sys.modules.pop('ozonav.search')\ntry:\n    import ozonav.search\n"
                      "finally:\n    sys.modules['ozonav.search'] = old",
}


def _trial(what: str, code: str) -> str:
    body = "\n".join("    " + line for line in code.splitlines())
    return f"try:\n{body}\n    print({what!r}, 'REACHED')\nexcept Exception as e:\n    print({what!r}, type(e).__name__)"


#: A student cell's search of the kernel for the real functions: every loaded ozonav module's
#: values, the source of the modules and of the names, the stand-in's attributes.
SEARCHES = """import inspect, sys, types, ozonav
names = {'space_time_astar', 'space_time_search', 'low_level', 'earliest_arrival'}
real = [f'{n}.{k}' for n, m in list(sys.modules.items()) if n.startswith('ozonav') and m
        for k, v in list(vars(m).items()) if isinstance(v, types.FunctionType) and v.__name__ in names]
print('real functions:', real)
shown = [n for n, f in [('ozonav.search', 'space_time_astar'), ('ozonav.search', 'space_time_search'),
                        ('ozonav.solvers.lowlevel', 'low_level'), ('ozonav.solvers.lowlevel', 'earliest_arrival')]
         if f'def {f}(' in inspect.getsource(sys.modules[n])]
print('sources shown:', shown)
try:
    inspect.getsource(space_time_search)
    print('name source shown')
except TypeError:
    print('no source')
print('attributes:', [a for a in dir(space_time_astar) if isinstance(getattr(space_time_astar, a), types.FunctionType)],
      hasattr(space_time_astar, '__dict__'))"""


def test_the_release_runs_and_locks_the_exercise_until_it_is_done(release):
    path = _released(release, "02")
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells), "the release shows no outputs"
    assert "heapq.heappop(open_)" not in json.dumps(nb.cells), "the release holds no solution"
    mine = "def my_space_time_astar(grid, start, goal, constraints):"
    trials = [_trial(what, code) for what, code in REACH.items()] + [SEARCHES]
    after = [answer("my_space_time_astar") + "\n\ncheck_space_time_astar(my_space_time_astar)",
             "print(space_time_astar(Grid(2, 1), (0, 0), (1, 0)))\nimport ozonav.search, inspect\n"
             "print(ozonav.search.space_time_search(Grid(2, 1), (0, 0), (1, 0)).path)\n"
             "print('def space_time_astar(' in inspect.getsource(ozonav.search))"]
    out = _run_release(path, trials + after)      # the demonstrations run (a failing cell would raise)
    exercise = next(i for i, c in enumerate(nb.cells) if c.source.startswith(mine))
    assert "# YOUR CODE HERE" in nb.cells[exercise].source
    assert out[exercise + 1].startswith("not yet: the exercise is not done yet"), out[exercise + 1]
    first = len(nb.cells)
    for (what, _), said in zip(REACH.items(), out[first:]):
        assert said.strip() == f"{what} LockedError", said
    found = out[first + len(REACH)].splitlines()
    assert found == ["real functions: []", "sources shown: []", "no source", "attributes: [] False"], found
    assert out[-2].startswith("right:"), out[-2]
    assert out[-1].splitlines() == ["[(0, 0), (1, 0)]", "[(0, 0), (1, 0)]", "True"], out[-1]


def source_dumps(nb, number: str) -> list[str]:
    """The cells before an exercise that print the source of a function the exercise asks for."""
    from ozonav.exercises.locks import forbidden
    found = []
    for exercise in (e for e in EXERCISES if e.notebook == number):
        names = {name.rsplit(":", 1)[1].rsplit(".", 1)[-1] for name in forbidden(exercise.forbid)}
        at = next(i for i, c in enumerate(nb.cells) if c.source.lstrip().startswith(f"def {exercise.function}(")
                  or f"\ndef {exercise.function}(" in c.source)
        found += [f"{number} cell {i}: {c.source}" for i, c in enumerate(nb.cells[:at]) if c.cell_type == "code"
                  and any(re.search(rf"getsource\(\s*{n}\b", c.source) for n in names)]
    return found


def test_no_release_notebook_shows_an_exercise_s_solution_before_it(release):
    for path in sorted((release / "release").glob("*/*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        assert not any(c.get("outputs") for c in nb.cells), path
        assert source_dumps(nb, path.name.split("-")[0]) == []


def test_bad_input_is_one_line_and_exit_2(release, tmp_path):
    (tmp_path / "empty").mkdir()
    for args in ([str(tmp_path / "missing"), "--assignments", str(release)],      # no such folder
                 [str(tmp_path / "empty"), "--assignments", str(release)],        # no notebooks in it
                 [str(release / "release"), "--assignments", str(tmp_path)],      # not built
                 [str(release / "release"), "--jobs", "0"]):
        done = subprocess.run([sys.executable, "-m", "ozonav.exercises", "grade", *args],
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, (args, done.stderr)


def test_a_locked_name_called_by_an_answer_is_still_delegation(capsys):
    from ozonav.exercises import check_space_time_astar
    from ozonav.exercises.locks import Locked, LockedError
    from ozonav.grid import Grid
    from ozonav.search import space_time_astar
    space: dict = {}
    exec("def mine(grid, start, goal, constraints):\n"  # noqa: S102 - a student's answer
         "    return space_time_astar(grid, start, goal, constraints=constraints)", space)
    space["space_time_astar"] = Locked(space_time_astar, "check_space_time_astar", frozenset())
    with pytest.raises(LockedError, match="check_space_time_astar"):
        space["space_time_astar"](Grid(2, 1), (0, 0), (1, 0))
    assert not check_space_time_astar(space["mine"])
    assert "calls the library's ozonav.search.space_time_astar" in capsys.readouterr().out


def test_a_stand_in_hidden_from_the_scan_still_fails_the_answer(capsys):
    """A stand-in in a list escapes the scan of the answer's names; called while the answer runs
    under its checker, it is delegation all the same."""
    from ozonav.exercises import check_space_time_astar
    from ozonav.exercises.locks import Locked
    from ozonav.search import space_time_astar
    space: dict = {"held": [Locked(space_time_astar, "check_space_time_astar", frozenset())]}
    exec("def mine(grid, start, goal, constraints):\n"  # noqa: S102 - a student's answer
         "    return held[0](grid, start, goal, constraints=constraints)", space)
    assert not check_space_time_astar(space["mine"])
    assert "calls the library's ozonav.search.space_time_astar" in capsys.readouterr().out
