"""Grade a folder of handed-in release notebooks with the autograder :mod:`.assignments` built.

Each student's notebooks are graded in a fresh Python process (a student's code cannot change
another's grade, nor the grader), one after the other in a cleared namespace: an IPython shell runs the notebook's setup cell *as the course wrote it*
(from ``autograder.json``, not the student's copy), then, per exercise, the import statements of
the course's cells before it, the student's exercise cell (found by nbgrader's ``grade_id``, else
by ``def <function>(``) in notebook order, and the exercise's test
(the course's checker call, again from ``autograder.json``). An exercise scores its points when
its checker says right, 0 otherwise; the feedback is the checker's verdict line. The checkers'
own budgets stop a search that never ends (:mod:`._guard`); a process that outlives ``timeout``
a notebook anyway (a loop in C code) is killed, and the exercises it had not graded score 0.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..files import read_json, read_text, write_text
from .assignments import AssignmentError

#: The columns of the grades table.
COLUMNS = ("student", "assignment", "exercise", "points", "max_points", "feedback", "file")


def load_autograder(folder: str | Path) -> dict[str, dict]:
    """``{assignment: entry}`` of the ``autograder.json`` that ``build`` wrote into ``folder``."""
    file = Path(folder) / "autograder.json"
    if not file.is_file():
        raise AssignmentError("no autograder.json: build the assignments first (make assignments)", path=folder)
    data = read_json(file, AssignmentError, "autograder")
    try:
        return {entry["assignment"]: entry for entry in data["assignments"]}
    except (TypeError, KeyError) as e:
        raise AssignmentError(f"not an autograder file ({e})", path=file) from None


def submissions(folder: str | Path) -> list[Path]:
    """The notebooks under ``folder`` (nbgrader's ``submitted/<student>/<assignment>/`` or flat)."""
    root = Path(folder)
    if not root.is_dir():
        raise AssignmentError("not a folder of submissions", path=folder)
    found = sorted(p for p in root.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    if not found:
        raise AssignmentError("no .ipynb notebooks in this folder", path=folder)
    return found


def student_of(notebook: Path, root: Path) -> str:
    """The folder right under ``root`` that holds the notebook (nbgrader's layout), else its name."""
    parts = notebook.relative_to(root).parts
    return parts[0] if len(parts) > 1 else notebook.stem


def assignment_of(notebook: Path, graders: dict[str, dict]) -> str | None:
    """The assignment a handed-in notebook is: its release metadata, else its file name."""
    try:
        meta = json.loads(read_text(notebook, AssignmentError, "notebook")).get("metadata", {})
        name = (meta.get("ozonav") or {}).get("assignment")
    except (AssignmentError, ValueError, AttributeError):
        name = None
    if name in graders:
        return name
    return notebook.stem if notebook.stem in graders else None


def grade(folder: str | Path, autograder: str | Path, *, jobs: int = 1, timeout: float = 300) -> list[dict]:
    """The grades table's rows (:data:`COLUMNS`) for every notebook under ``folder``."""
    root = Path(folder)
    graders = load_autograder(autograder)
    students: dict[str, list[tuple[Path, str | None]]] = {}
    for notebook in submissions(root):
        students.setdefault(student_of(notebook, root), []).append((notebook, assignment_of(notebook, graders)))

    def one(student: str) -> list[dict]:
        work = students[student]
        known = [(nb, name) for nb, name in work if name is not None]
        done = _run_child(known, Path(autograder), timeout * max(1, len(known))) if known else {}
        rows = []
        for notebook, name in work:
            base = {"student": student, "file": notebook.relative_to(root).as_posix(), "assignment": name or ""}
            if name is None:
                rows.append({**base, "exercise": "", "points": 0, "max_points": 0,
                             "feedback": "not a notebook of any assignment (its metadata and its name say none)"})
                continue
            got = done.get(str(notebook)) or [
                {"exercise": e["function"], "points": 0, "max_points": e["points"], "feedback": done.get("", "")}
                for e in graders[name]["exercises"]]
            rows += [{**base, **row} for row in got]
        return rows

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        return [row for rows in pool.map(one, sorted(students)) for row in rows]


def _run_child(work: list[tuple[Path, str]], autograder: Path, timeout: float) -> dict:
    """``{notebook: rows}`` from one process that grades one student's notebooks in turn; ``""``
    holds why the notebooks missing from it were not graded."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    command = [sys.executable, "-m", "ozonav.exercises", "grade-one", str(autograder),
               *[f"{name}={notebook}" for notebook, name in work]]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env)
        out, why = done.stdout, "grading stopped: " + ((done.stderr.strip().splitlines() or ["no output"])[-1])
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        why = f"the notebooks' code did not finish within {timeout:g} s (killed)"
    found: dict = {"": why}
    for line in out.splitlines():
        if line.startswith(RESULT):
            item = json.loads(line[len(RESULT):])
            found[item["file"]] = item["rows"]
    return found


#: The prefix of the child's result lines (one per notebook) on its stdout.
RESULT = "ozonav-grade: "


def grade_notebook(notebook: str | Path, entry: dict) -> list[dict]:
    """Run one handed-in notebook's exercises and tests in this process (the child's work: it
    grades one student's notebooks in turn, each in a cleared namespace)."""
    import nbformat
    from IPython.core.interactiveshell import InteractiveShell
    try:
        nb = nbformat.read(str(notebook), as_version=4)
    except Exception as e:  # a damaged file: every exercise scores 0, the batch goes on
        return [_row(x, False, f"the notebook cannot be read: {type(e).__name__}: {e}") for x in entry["exercises"]]
    shell = InteractiveShell.instance()
    shell.reset(new_session=False)              # the student's previous notebook is gone
    out = io.StringIO()
    rows = []
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        setup = shell.run_cell(entry["setup"], store_history=False)
        for exercise in entry["exercises"]:
            if not setup.success:
                rows.append(_row(exercise, False, "the course's setup cell failed in the grader"))
                continue
            rows.append(_grade_exercise(shell, nb, exercise, out))
    return rows


def _grade_exercise(shell, nb, exercise: dict, out: io.StringIO) -> dict:
    import re
    function = exercise["function"]
    cells = [c for c in nb.cells if c.cell_type == "code"
             and (c.metadata.get("nbgrader", {}).get("grade_id") == function
                  or re.search(rf"^def {re.escape(function)}\(", c.source, re.M))]
    if not cells:
        return _row(exercise, False, f"no cell defines {function}")
    if exercise.get("imports") and not shell.run_cell(exercise["imports"], store_history=False).success:
        return _row(exercise, False, "the imports of the course's cells before the exercise failed in the grader")
    ran = shell.run_cell(cells[0].source, store_history=False)
    if not ran.success:
        error = ran.error_in_exec or ran.error_before_exec
        return _row(exercise, False, f"your cell raised {type(error).__name__}: {error}")
    before = out.tell()
    test, verdict = exercise["test"], exercise["verdict"]
    setup = test[:test.rindex(verdict)] if verdict in test else ""
    if setup.strip() and not shell.run_cell(setup, store_history=False).success:
        return _row(exercise, False, "the test's setup failed")
    try:
        ok = bool(shell.ev(verdict))
    except BaseException as e:  # noqa: B036 - a checker never raises; a student's trick may: score 0
        return _row(exercise, False, f"the test raised {type(e).__name__}: {e}")
    said = " ".join(line.strip() for line in out.getvalue()[before:].strip().splitlines())
    return _row(exercise, ok, said or "(the checker printed nothing)")


def _row(exercise: dict, ok: bool, feedback: str) -> dict:
    return {"exercise": exercise["function"], "points": exercise["points"] if ok else 0,
            "max_points": exercise["points"], "feedback": feedback[:500]}


def write_grades(rows: list[dict], file: str | Path) -> None:
    """The rows as a CSV table (atomic: a failed run leaves the old table)."""
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text(file, text.getvalue(), AssignmentError, "grades")


__all__ = ["COLUMNS", "RESULT", "grade", "grade_notebook", "load_autograder", "submissions", "write_grades"]
