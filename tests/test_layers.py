"""The dependency direction of docs/ARCHITECTURE.md: algorithms know nothing of displays, and
only the command line (``ozonav/cli/``) parses arguments or prints."""

import ast
import subprocess
import sys
from pathlib import Path

import ozonav

PACKAGE = Path(ozonav.__file__).parent
# Jupyter-only feedback printed into the student's cell: the exercise checkers ("right: ..." /
# "not yet: ...") and the map editor's "the map is not finished" (MapEditor.finished).
PRINTS_BY_DESIGN = {"exercises/_common.py", "widgets/editor.py"}

ALGORITHMS = ["ozonav", "ozonav.grid", "ozonav.plan", "ozonav.formats", "ozonav.maps", "ozonav.search",
              "ozonav.validate", "ozonav.maneuvers", "ozonav.oscillations", "ozonav.solvers.cbs",
              "ozonav.solvers.cbs_fast", "ozonav.solvers.sat", "ozonav.solvers.joint", "ozonav.solvers.by_name",
              "ozonav.cli"]
FORBIDDEN = ("ozonav.display", "ozonav.sim", "ozonav.widgets", "ozonav.exercises", "ozonav.camera", "IPython",
             "ipywidgets", "ipycanvas", "anywidget", "matplotlib", "cv2")


def test_algorithms_import_no_display_sim_or_jupyter_code():
    # A fresh interpreter, so modules that other tests imported do not hide a wrong import.
    code = (f"import sys\nfor m in {ALGORITHMS!r}: __import__(m)\n"
            f"print(sorted({{m.split('.')[0] if not m.startswith('ozonav') else '.'.join(m.split('.')[:2])"
            f" for m in sys.modules if m.startswith({FORBIDDEN!r})}}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_display_and_sim_import_no_camera_code():
    # The camera builds on the display and the simulator, never the other way round; cv2 is
    # loaded by ozonav.camera only.
    code = ("import sys, ozonav.display, ozonav.display.live, ozonav.sim, ozonav.sim.run, ozonav.sim.view\n"
            "print(sorted(m for m in sys.modules if m.startswith(('ozonav.camera', 'cv2'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_importing_ozonav_prints_nothing():
    out = subprocess.run([sys.executable, "-c", "import ozonav, ozonav.display, ozonav.sim, ozonav.widgets"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout == "" and out.stderr == ""


def _console_use(tree: ast.AST) -> list[str]:
    """Where a module imports argparse, calls print, or touches sys.stdout/stderr."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import) and any(a.name == "argparse" for a in node.names):
            found.append(f"{node.lineno}: import argparse")
        elif isinstance(node, ast.ImportFrom) and node.module == "argparse":
            found.append(f"{node.lineno}: from argparse")
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "print":
            found.append(f"{node.lineno}: print()")
        elif (isinstance(node, ast.Attribute) and node.attr in ("stdout", "stderr")
              and isinstance(node.value, ast.Name) and node.value.id == "sys"):
            found.append(f"{node.lineno}: sys.{node.attr}")
    return found


def test_only_the_command_line_parses_arguments_or_prints():
    offenders = {}
    for file in sorted(PACKAGE.rglob("*.py")):
        name = file.relative_to(PACKAGE).as_posix()
        if name.startswith("cli/") or file.name == "__main__.py" or name in PRINTS_BY_DESIGN:
            continue
        found = _console_use(ast.parse(file.read_text(encoding="utf-8")))
        if found:
            offenders[name] = found
    assert offenders == {}, "move argument parsing and printing to ozonav/cli/"


def test_main_modules_only_call_into_the_command_line():
    for file in PACKAGE.rglob("__main__.py"):
        imports = [n for n in ast.walk(ast.parse(file.read_text(encoding="utf-8")))
                   if isinstance(n, (ast.Import, ast.ImportFrom))]
        assert len(imports) == 1 and "cli" in (imports[0].module or ""), file
