"""The graded exercises, and the student release with its autograder (nbgrader), from one source.

Each exercise is written once: its starter and its checker call in the course notebook's cell, its
solution in the lesson plan (the ```python block that defines the function; tested by
``tests/test_lesson_solutions.py``). :func:`build` joins them into nbgrader's *source* notebooks,
one assignment per course notebook (``source/<notebook>/<notebook>.ipynb``):

- the exercise cell is split in two: the **solution cell** (the function, its body between
  ``### BEGIN SOLUTION`` / ``### END SOLUTION``, the course's starter after it, and the lesson's
  helpers in a region of their own) and the **test cell** (the course's checker call, then, as a
  hidden test, ``assert`` of it);
- a **lock cell** after the setup cell: :func:`ozonav.exercises.locks.lock`, which keeps the
  exercises' library functions from being called (but by the course's demonstration cells) until
  their checker has said right.

``nbgrader generate_assignment`` then makes ``release/``: solution regions become ``# YOUR CODE
HERE`` (the course's starter follows, so the release runs and says "not done yet"), hidden tests
and outputs go. ``autograder.json`` holds what :mod:`.grade` runs: per notebook the setup cell
and per exercise its test, its points and the import statements of the cells before it.
"""

from __future__ import annotations

import ast
import importlib
import json
import os
import re
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

from ..errors import OzonavError
from ..files import read_text, write_text

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS, LESSONS = ROOT / "notebooks", ROOT / "lessons"


class AssignmentError(OzonavError):
    """A notebook, lesson or folder the release cannot be built from (or graded with)."""


@dataclass(frozen=True)
class Exercise:
    notebook: str        # the course notebook's number, e.g. "02"
    function: str        # the function the student writes (its cell is found by ``def function(``)
    forbid: str          # module:constant of the guard's library functions (locked in the release)
    points: int = 1


#: The exercises, each graded: the semester's homework (lessons/README.md: A1 space-time A*, A2
#: prioritized planning, A3 the CBS high level and its conflict finder, A4 the collision clauses)
#: at 3 points, and every other function a notebook asks the student to write at 1 or 2. Each is
#: locked in the release until its checker says right. The functions the course does not grade
#: (and why): lessons/grading.md.
EXERCISES = (
    Exercise("01", "neighbours", "ozonav.exercises._guard:NEIGHBOURS", 1),   # a method: not lockable
    Exercise("01", "distances", "ozonav.exercises._guard:DISTANCES", 1),
    Exercise("02", "my_space_time_astar", "ozonav.exercises._guard:SEARCH", 3),
    Exercise("03", "find_conflicts", "ozonav.exercises._guard:CONFLICTS", 1),
    Exercise("03b", "my_prioritized", "ozonav.exercises._guard:PRIORITIZED", 3),
    Exercise("04", "my_first_conflict", "ozonav.exercises._guard:CONFLICTS", 1),
    Exercise("04", "my_cbs", "ozonav.exercises._guard:SOLVERS", 3),
    Exercise("04", "my_disjoint_split", "ozonav.exercises.disjoint:DISJOINT", 2),
    Exercise("05", "collision_clauses", "ozonav.exercises._guard:CLAUSES", 3),
    Exercise("05b", "paired_ratio", "ozonav.exercises._guard:RATIOS", 1),
    Exercise("06", "is_k_robust", "ozonav.exercises._guard:CONFLICTS", 2),
    Exercise("06", "find", "ozonav.exercises._guard:OSCILLATIONS", 1),
    Exercise("08b", "my_dependencies", "ozonav.exercises._guard:DEPENDENCIES", 2),
    Exercise("09", "turns", "ozonav.exercises._guard:TURNS", 1),
    Exercise("10", "my_choose", "ozonav.exercises.cbs_lab:HOOKS", 2),
    Exercise("10", "my_h", "ozonav.exercises.cbs_lab:HOOKS", 2),
)


def notebook_path(number: str, folder: Path = NOTEBOOKS) -> Path:
    found = sorted(folder.glob(f"{number}-*.ipynb"))
    if len(found) != 1:
        raise AssignmentError(f"no single notebook {number}-*.ipynb", path=folder)
    return found[0]


def _lesson_functions(number: str) -> dict[str, tuple[ast.FunctionDef, str]]:
    """The functions the lesson plan's ```python blocks define: name -> (node, block source)."""
    lesson = next(iter(sorted(LESSONS.glob(f"{number}-*.md"))), None)
    if lesson is None:
        return {}
    found = {}
    for block in re.findall(r"```python\n(.*?)```", read_text(lesson, AssignmentError, "lesson"), re.S):
        for node in ast.parse(block).body:
            if isinstance(node, ast.FunctionDef):
                found[node.name] = (node, block)
    return found


def _segment(source: str, first: int, last: int) -> str:
    return "".join(source.splitlines(keepends=True)[first - 1:last])


def _exercise_cell(cell_source: str, exercise: Exercise, lesson: dict, graded: set[str], where: str):
    """(solution cell, test expression, test cell) of one exercise, the solution from the lesson."""
    tree = ast.parse(cell_source)
    fn = next((n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == exercise.function), None)
    after = [n for n in tree.body if n.lineno > (fn.end_lineno if fn else 0)]
    if fn is None or not after or not isinstance(after[-1], ast.Expr):
        raise AssignmentError(f"the cell of {exercise.function} needs the function, then its checker call", path=where)
    if exercise.function not in lesson:
        raise AssignmentError(f"the lesson plan has no solution of {exercise.function}", path=where)
    mine, block = lesson[exercise.function]
    if ast.dump(mine.args) != ast.dump(fn.args) or not isinstance(mine.body[-1], ast.Return):
        raise AssignmentError(f"the lesson's {exercise.function} must take the notebook's arguments and end "
                              "with a return (the starter follows it)", path=where)
    lines = cell_source.splitlines(keepends=True)
    docstring = isinstance(fn.body[0], ast.Expr) and isinstance(getattr(fn.body[0], "value", None), ast.Constant)
    split_at = fn.body[0].end_lineno if docstring else fn.body[0].lineno - 1
    indent = " " * fn.body[0].col_offset
    body = textwrap.indent(textwrap.dedent(_segment(block, mine.body[0].lineno, mine.body[-1].end_lineno)), indent)
    helpers = "".join(_segment(block, n.lineno, n.end_lineno) + "\n" for n in ast.parse(block).body
                      if isinstance(n, ast.FunctionDef) and n.name not in graded and n.name != exercise.function)
    top = f"### BEGIN SOLUTION\n{helpers}### END SOLUTION\n" if helpers else ""
    solution = (top + "".join(lines[:split_at]) + f"{indent}### BEGIN SOLUTION\n{body.rstrip()}\n"
                f"{indent}### END SOLUTION\n" + "".join(lines[split_at:fn.end_lineno]))
    test = "".join(lines[fn.end_lineno:]).strip()
    expression = ast.get_source_segment(cell_source, after[-1])
    hidden = (f"{test}\n### BEGIN HIDDEN TESTS\nassert {expression}, "
              f"\"{exercise.function}: the checker did not say right\"\n### END HIDDEN TESTS")
    return solution.rstrip(), expression, test, hidden


def _meta(grade_id: str, *, solution: bool, points: int = 0) -> dict:
    meta = {"grade": points > 0, "grade_id": grade_id, "locked": not solution, "schema_version": 3,
            "solution": solution, "task": False}
    if points:
        meta["points"] = points
    return meta


def source_notebook(number: str):
    """(nbgrader source notebook, its autograder entry) of course notebook ``number``."""
    import nbformat

    from .locks import cell_hash
    path = notebook_path(number)
    nb = nbformat.read(path, as_version=4)
    exercises = [e for e in EXERCISES if e.notebook == number]
    graded = {e.function for e in exercises if e.points}
    lesson = _lesson_functions(number) if graded else {}
    cells, tests, demos, imports = [], [], [], []
    setup = next((c.source for c in nb.cells if c.cell_type == "code"), "")
    for cell in nb.cells:
        mine = next((e for e in exercises if cell.cell_type == "code"
                     and re.search(rf"^def {e.function}\(", cell.source, re.M)), None)
        if cell.cell_type == "code" and cell.source != setup and (mine is None or not mine.points):
            imports += _imports(cell.source)
        if mine is not None and not mine.points:
            _no_late_import(nb, cell, [mine], path)
        if mine is None or not mine.points:
            cells.append(cell)
            if cell.cell_type == "code" and mine is None:
                demos.append(cell_hash(cell.source))
            if cell.cell_type == "code" and cell.source == setup and exercises:
                cells.append(nbformat.v4.new_code_cell(_lock_source(exercises)))
            continue
        _no_late_import(nb, cell, [mine], path)
        solution, expression, test, hidden = _exercise_cell(cell.source, mine, lesson, graded, f"{path.name}")
        cells.append(nbformat.v4.new_code_cell(solution, metadata={"nbgrader": _meta(mine.function, solution=True)}))
        cells.append(nbformat.v4.new_code_cell(hidden, metadata={
            "nbgrader": _meta(f"{mine.function}-test", solution=False, points=mine.points)}))
        tests.append({"function": mine.function, "test": test, "verdict": expression, "points": mine.points,
                      "imports": "\n".join(imports + _imports(cell.source))})
    missing = graded - {t["function"] for t in tests}
    if missing:
        raise AssignmentError(f"no exercise cell defines {sorted(missing)}", path=path)
    for cell in cells:
        if "# LOCK: demos" in cell.source:
            cell.source = cell.source.replace("# LOCK: demos", repr(demos))
    nb.cells = cells
    nb.metadata["ozonav"] = {"assignment": path.stem}
    return nb, {"assignment": path.stem, "setup": setup, "exercises": tests}


def _imports(source: str) -> list[str]:
    """The top-level import statements of a cell (the grader runs those of the course's cells before
    an exercise and of its own cell: they may import what the exercise's test or starter needs)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:                     # a cell with IPython syntax imports nothing the grader needs
        return []
    return [ast.get_source_segment(source, n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]


def _no_late_import(nb, exercise_cell, exercises, path: Path) -> None:
    """Refuse a cell between the setup and an exercise that imports a function to be locked (the
    lock runs right after the setup cell: such an import would undo it)."""
    from .locks import forbidden
    from ._guard import _resolve
    bad = {}
    for e in exercises:
        bad.update(_resolve(forbidden(e.forbid)))
    code = [c for c in nb.cells if c.cell_type == "code"]
    for cell in code[1:code.index(exercise_cell) + 1]:
        for node in ast.walk(ast.parse(cell.source)):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("ozonav"):
                module = importlib.import_module(node.module)
                for alias in node.names:
                    if id(getattr(module, alias.name, None)) in bad:
                        raise AssignmentError(f"a cell before an exercise imports {alias.name}, which the release "
                                              "locks: import it in the setup cell or after the exercise", path=path)


def _lock_source(exercises) -> str:
    table = {}
    for e in exercises:
        table.setdefault(_checker(e), e.forbid)
    return ("# The student release: the library functions the exercises below ask for are locked until their\n"
            "# checker says right (lessons/grading.md); the course's demonstrations still call them.\n"
            "from ozonav.exercises.locks import lock\n"
            f"lock(globals(), {table!r},\n     demos=# LOCK: demos)")


def _checker(exercise: Exercise) -> str:
    cell = next(c for c in _cells(exercise.notebook) if re.search(rf"^def {exercise.function}\(", c, re.M))
    call = ast.parse(cell).body[-1].value
    return call.func.id if isinstance(call.func, ast.Name) else call.func.attr


def _cells(number: str) -> list[str]:
    import nbformat
    return [c.source for c in nbformat.read(notebook_path(number), as_version=4).cells if c.cell_type == "code"]


CONFIG = """# nbgrader's configuration of the OzoNav course (written by python -m ozonav.exercises build).
c = get_config()  # noqa: F821
c.CourseDirectory.root = {root!r}
c.CourseDirectory.course_id = "ozonav"
# The solution region is removed; the course's starter right after it stays (it says "not done yet").
c.ClearSolutions.code_stub = {{"python": "# YOUR CODE HERE"}}
c.ExecutePreprocessor.timeout = 600
"""


def build(out: str | Path, only: list[str] | None = None) -> list[Path]:
    """Write the nbgrader course folder ``out`` (source, release, autograder.json); the release notebooks."""
    import nbformat
    out = Path(out).resolve()
    numbers = only or sorted({p.name.split("-", 1)[0] for p in NOTEBOOKS.glob("[0-9]*-*.ipynb")})
    entries = []
    for number in numbers:
        nb, entry = source_notebook(number)
        (out / "source" / entry["assignment"]).mkdir(parents=True, exist_ok=True)
        write_text(out / "source" / entry["assignment"] / f"{entry['assignment']}.ipynb", nbformat.writes(nb),
                   AssignmentError, "source notebook")
        entries.append(entry)
    write_text(out / "nbgrader_config.py", CONFIG.format(root=str(out)), AssignmentError, "nbgrader config")
    write_text(out / "autograder.json", json.dumps({"assignments": entries}, indent=1), AssignmentError,
               "autograder")
    # nbgrader runs ``alembic`` from PATH when it creates its gradebook: the venv's bin first.
    env = {**os.environ, "PATH": os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])}
    done = subprocess.run([sys.executable, "-m", "nbgrader", "generate_assignment", "*", "--force",
                           "--log-level=ERROR"], cwd=out, capture_output=True, text=True, env=env)
    if done.returncode:
        last = (done.stderr.strip().splitlines() or ["nbgrader failed"])[-1]
        raise AssignmentError(f"nbgrader generate_assignment: {last}", path=out)
    return [out / "release" / e["assignment"] / f"{e['assignment']}.ipynb" for e in entries]


__all__ = ["Exercise", "EXERCISES", "AssignmentError", "build", "source_notebook", "notebook_path"]
