"""Start-up: a command-line solve loads no plotting, graph-library, array or Jupyter code.

Checked in a fresh interpreter (a subprocess), by the modules loaded, not by a timing: the
import cost of ``networkx`` (~0.16 s) and ``numpy`` (~0.06 s) was most of a trivial solve.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("matplotlib", "networkx", "numpy", "IPython", "ipywidgets", "PIL", "cv2")
MAPS = Path(__file__).resolve().parents[1] / "maps"


def loaded_after(code: str) -> set[str]:
    probe = code + "\nimport sys, json; print(json.dumps(sorted(m.split('.')[0] for m in sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True,
                         timeout=120).stdout
    return set(json.loads(out.splitlines()[-1]))


def test_importing_the_command_line_loads_nothing_heavy():
    assert loaded_after("import ozonav.cli").isdisjoint(HEAVY)


def test_a_command_line_solve_loads_nothing_heavy():
    code = ("import contextlib, io\nfrom ozonav.cli import main\n"
            f"with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    assert main(['solve', {str(MAPS / 'narrow_corridor.txt')!r}]) == 0\n")
    loaded = loaded_after(code)
    assert "ozonav" in loaded and loaded.isdisjoint(HEAVY), loaded & set(HEAVY)


def test_the_graph_view_still_loads_networkx_on_demand():
    assert "networkx" in loaded_after("from ozonav import maps\nmaps.load('example').grid.graph()")


def test_help_loads_no_map_model_nor_solver():
    # `ozonav --help` builds the parsers only: the package's core names load on first use
    # (issue 25: the grid model's dataclasses and pathlib were most of its start-up).
    probe = ("import sys, json, contextlib, io\nfrom ozonav.cli import main\n"
             "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
             "    main(['--help'])\n")
    out = subprocess.run([sys.executable, "-c", probe + "print(json.dumps(sorted(sys.modules)))"],
                         capture_output=True, text=True, timeout=120).stdout
    loaded = set(json.loads(out.splitlines()[-1]))
    assert not loaded & {"ozonav.grid", "ozonav.plan", "ozonav.solvers", "ozonav.formats", "dataclasses"}
    import ozonav
    assert ozonav.Grid.__module__ == "ozonav.grid" and "Instance" in dir(ozonav)


def test_a_command_line_solve_loads_no_archive_nor_json_module():
    # Issue 25: argparse's formatters import shutil (and with it zlib, bz2 and lzma) for the
    # terminal's width, and a solve without a plan file reads no JSON; both were start-up cost.
    code = ("import contextlib, io\nfrom ozonav.cli import main\n"
            f"with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    assert main(['solve', {str(MAPS / 'narrow_corridor.txt')!r}]) == 0\n")
    probe = code + "import sys\nprint(sorted({'shutil', 'lzma', 'bz2', 'json'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True,
                         timeout=120).stdout                  # loaded_after() itself uses json
    assert out.splitlines()[-1] == "[]"


@pytest.mark.parametrize("columns", [None, "50", "0", "x"])
def test_the_help_is_as_wide_as_argparse_makes_it(monkeypatch, columns):
    import shutil

    from ozonav.cli._common import terminal_columns
    if columns is None:
        monkeypatch.delenv("COLUMNS", raising=False)
    else:
        monkeypatch.setenv("COLUMNS", columns)
    assert terminal_columns() == shutil.get_terminal_size().columns


def test_a_command_builds_only_its_own_parser():
    from ozonav.cli import build_parser
    only = build_parser("solve")._subparsers._group_actions[0].choices
    every = build_parser()._subparsers._group_actions[0].choices
    assert list(only) == ["solve"] and {"check", "solve", "worksheet", "records"} <= set(every)
