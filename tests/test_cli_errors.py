"""Bad input on every ``ozonav`` command: one located line on stderr, exit 2, no traceback, no damage.

Each row of :data:`CASES` runs ``ozonav.cli.main(argv)`` in a fresh folder holding the files the
row names, then checks the project standard (issue 2, "Bad input"): exit 2, the last stderr line
``ozonav: error: <file>[:<line>]: <what>`` (argparse may print its usage above it), nothing on
stdout, no file written or changed. Exit 1 is kept for negative answers; a few rows pin that too.
The last tests run ``python -m ozonav`` to show that no traceback reaches the process.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from ozonav.cli import main

# Two agents swap ends of a U: s1 top left to the bottom right, s2 top right to the bottom left.
LINE = "name: line\n+---+---+---+\n| s1      s2|\n+   +---+   +\n| g2      g1|\n+---+---+---+\n"
GOOD = {"paths": [[[0, 0], [0, 1], [1, 1], [2, 1]], [[2, 0], [1, 0], [0, 0], [0, 0], [0, 1]]]}
CONFLICT = {"paths": [[[0, 0], [1, 0], [2, 0], [2, 1]], [[2, 0], [1, 0], [0, 0], [0, 1]]]}
ONE_PATH = {"paths": GOOD["paths"][:1]}
OFF_MAP = {"paths": [GOOD["paths"][0], [[2, 0], [1, 0], [0, 0], [0, 1], [0, 99]]]}
MOVINGAI = "type octile\nheight 1\nwidth 3\nmap\n...\n"
SCEN = "version 1\n0\tm.map\t3\t1\t0\t0\t2\t0\t2\n"
ONE_AGENT = {"paths": [[[0, 0], [1, 0], [2, 0]]]}

# Files a row can ask for, by name: text is written as UTF-8, bytes as they are, None is a folder.
FILES: dict[str, str | bytes | None] = {
    "line.txt": LINE,
    "good.json": json.dumps(GOOD),
    "conflict.json": json.dumps(CONFLICT),
    "one.json": json.dumps(ONE_PATH),
    "off.json": json.dumps(OFF_MAP),
    "list.json": "[]",
    "empty.json": "",
    "empty.txt": "",
    "floats.json": '{"paths": [[[0, 0], [0.5, 1]], [[2, 0]]]}',
    "binary.json": b"\x89PNG\r\n\x1a\n\x00\xff\xfe",
    "binary.txt": b"\x89PNG\r\n\x1a\n\x00\xff\xfe",
    "utf16.json": json.dumps(GOOD).encode("utf-16"),
    "huge.json": '{"paths": [[[0, 0], [%s, 0]]]}' % ("9" * 5000),
    "deep.json": "[" * 100_000 + "]" * 100_000,
    "snowman.txt": "name: \u2603\n+---+\n| \u2603 |\n+---+\n",
    "dir": None,
    "3x1_m.ozomap": "V =\n(0,1,0)\n(1,0,0)\n(2,0,1)\nE =\n{0,1}\n{1,2}\n",
    "m.ozomap": "V =\n(0,1,0)\n(1,0,0)\n(2,0,1)\nE =\n{0,1}\n{1,2}\n",
    "far.ozomap": "V =\n(0,1,0)\n(1,0,0)\n(2,0,1)\n(99999999999,0,0)\nE =\n{0,1}\n{1,2}\n",
    "100000x100000_m.ozomap": "V =\n(0,1,0)\n(1,0,0)\n(2,0,1)\nE =\n{0,1}\n{1,2}\n",
    "3x1_huge.ozomap": "V =\n(%s,1,0)\nE =\n" % ("9" * 5000),
    "huge.map": "type octile\nheight 1\nwidth %s\nmap\n...\n" % ("9" * 5000),
    "huge.scen": "version 1\n0\tm.map\t3\t1\t%s\t0\t2\t0\t2\n" % ("9" * 5000),
    "huge.txt": "+%s+\n| s%s |\n+%s+\n" % ("-" * 5003, "9" * 5000, "-" * 5003),
    "m.map": MOVINGAI,
    "m.scen": SCEN,
    "p1.json": json.dumps(ONE_AGENT),
    "malformed.cfg": '{"tile_mm": 40,\n "line_mm": }',
    "unknown.cfg": '{"tile": 40}',
    "negative.cfg": '{"tile_mm": -40}',
    "list.cfg": "[40]",
    "binary.cfg": b"\x00\xff\xfe",
    "huge.cfg": '{"tile_mm": %s}' % ("9" * 5000),
    "overflow.cfg": '{"tile_mm": 1%s}' % ("0" * 400),
    "giant.cfg": '{"tile_mm": 1e6}',
    "tiny.cfg": '{"tile_mm": 1e-300, "curve_radius_mm": 1e-301, "stop_offset_mm": 1e-302}',
}


def case(argv: str, files: str, code: int, words: str, *, marks=()):
    """A row: the command line, the files to create (space separated), exit code, message words."""
    return pytest.param(argv.split(), files.split(), code, words, id=argv, marks=marks)



CASES = [
    # ---------------------------------------------------------------- maps (every command loads one)
    case("check nope.txt good.json", "good.json", 2, "nope.txt: no such map file"),
    case("check dir good.json", "dir good.json", 2, "dir: the map file name has no extension"),
    case("check line.json good.json", "good.json", 2, "line.json: no such file, and no bundled map"),
    case("check empty.txt good.json", "empty.txt good.json", 2, "empty.txt: no drawing"),
    case("check binary.txt good.json", "binary.txt good.json", 2, "binary.txt: the map file is not UTF-8 text"),
    case("check snowman.txt good.json", "snowman.txt good.json", 2, "snowman.txt:3: tile (0, 0): cannot read"),
    case("check good.json line.txt", "good.json line.txt", 2, "good.json: unknown map extension"),
    case("check line.txt line.txt", "line.txt", 2, "line.txt:1: not valid JSON"),
    case("check nosuchmap good.json", "good.json", 2, "nosuchmap: no such file, and no bundled map"),
    case("check snak good.json", "good.json", 2, "snak: no such file, and no bundled map of that name; "
                                                  "did you mean 'snake'?"),
    case("check m.ozomap p1.json", "m.ozomap p1.json", 2, "m.ozomap: the grid width is unknown"),
    case("check m.ozomap p1.json --width 0", "m.ozomap p1.json", 2, "must be a positive whole number, not 0"),
    case("check m.ozomap p1.json --width -3", "m.ozomap p1.json", 2, "must be a positive whole number, not -3"),
    # A huge width or vertex index once built every tile of a 10^10-tile grid (a hang, then MemoryError).
    case("check m.ozomap p1.json --width 1000000000", "m.ozomap p1.json", 2, "1000000000x1 grid has more than"),
    case("check far.ozomap p1.json --width 3", "far.ozomap p1.json", 2, "largest vertex (99999999999) a typo?"),
    case("check 100000x100000_m.ozomap p1.json", "100000x100000_m.ozomap p1.json", 2, "100000x100000 grid has"),
    # A 5000-digit number made int() raise ValueError (Python's 4300-digit limit) in every format.
    case("check 3x1_huge.ozomap p1.json", "3x1_huge.ozomap p1.json", 2, "3x1_huge.ozomap:2: expected a vertex"),
    case("render huge.map --out x.png", "huge.map", 2, "huge.map:3: expected 'width N'"),
    case("check m.map p1.json --scen huge.scen", "m.map p1.json huge.scen", 2, "huge.scen:2: width, height and"),
    case("check huge.txt p1.json", "huge.txt p1.json", 2, "huge.txt:2: tile (0, 0): cannot read"),
    case("check 3x1_m.ozomap p1.json --width 4", "3x1_m.ozomap p1.json", 2, "the width 4 contradicts the 3x1"),
    case("check line.txt good.json --width 3", "line.txt good.json", 2, "a width only applies to .ozomap/.mpf"),
    case("check line.txt good.json --scen m.scen", "line.txt good.json m.scen", 2, "(--scen) only applies to"),
    case("check m.map p1.json", "m.map p1.json", 2, "m.map: a MovingAI .map holds no agents: give its scenario"),
    case("solve m.map", "m.map", 2, "m.map: a MovingAI .map holds no agents"),
    case("check m.map p1.json --scen nope.scen", "m.map p1.json", 2, "nope.scen: no such scenario file"),
    case("check m.map p1.json --scen dir", "m.map p1.json dir", 2, "dir: cannot read the scenario file"),
    case("check m.map p1.json --scen line.txt", "m.map p1.json line.txt", 2, "line.txt:1: expected 'version 1'"),
    case("check m.map p1.json --scen m.scen --agents 5", "m.map p1.json m.scen", 2,
         "m.scen: asked for 5 agents, the scenario has 1"),
    case("check m.map p1.json --scen m.scen --agents -1", "m.map p1.json m.scen", 2,
         "the number of agents must be a whole number >= 0, not -1"),
    case("check line.txt good.json --agents 3", "line.txt good.json", 2, "asked for 3 agents, the instance has 2"),
    case("check line.txt good.json --agents 99999999999999999999999", "line.txt good.json", 2, "asked for 9999"),
    # ---------------------------------------------------------------- plan files
    case("check line.txt nope.json", "line.txt", 2, "nope.json: no such plan file"),
    case("check line.txt dir", "line.txt dir", 2, "dir: cannot read the plan file: Is a directory"),
    case("check line.txt empty.json", "line.txt empty.json", 2, "empty.json:1: not valid JSON"),
    case("check line.txt list.json", "line.txt list.json", 2, 'list.json: expected an object {"paths"'),
    case("check line.txt floats.json", "line.txt floats.json", 2, "floats.json: agent 1, time 1: expected an [x, y] cell of two whole numbers, got [0.5, 1]"),
    case("check line.txt binary.json", "line.txt binary.json", 2, "binary.json: the plan file is not UTF-8 text"),
    case("check line.txt utf16.json", "line.txt utf16.json", 2, "utf16.json: the plan file is not UTF-8 text"),
    case("check line.txt huge.json", "line.txt huge.json", 2, "huge.json: not a plan: a number in it is too long"),
    case("check line.txt deep.json", "line.txt deep.json", 2, "deep.json: not a plan: the JSON is nested too deeply"),
    case("check line.txt good.json --robust -1", "line.txt good.json", 2, "robust must be a whole number from 0 to 100"),
    case("check line.txt binary.json --json", "line.txt binary.json", 2, "binary.json: the plan file is not UTF-8"),
    # ---------------------------------------------------------------- solve options and --out
    case("solve line.txt --solver astar", "line.txt", 2, "unknown solver 'astar': use one of portfolio, cbs_fast, cbs, sat"),
    case("solve line.txt --solver astar --json", "line.txt", 2, "unknown solver 'astar'"),
    case("solve line.txt --solver cbs --objective makespan", "line.txt", 2, "objective 'makespan' needs solver 'sat'"),
    # cbs_fast's switches with an engine that has none: an error, never silently ignored.
    case("solve line.txt --solver sat --no-bypass", "line.txt", 2,
         "bypass: a switch of improved CBS (cbs_fast), which solver 'sat' does not run"),
    case("solve line.txt --solver cbs --heuristic cg --no-symmetry", "line.txt", 2,
         "heuristic, symmetry: switches of improved CBS (cbs_fast), which solver 'cbs' does not run"),
    case("solve line.txt --objective makespan --no-prioritize", "line.txt", 2,
         "which solver 'sat' (the makespan objective) does not run"),
    case("solve line.txt --objective fastest", "line.txt", 2, "argument --objective: invalid choice"),
    case("solve line.txt --robust -1", "line.txt", 2, "robust must be a whole number from 0 to 100, not -1"),
    case("solve line.txt --robust 1000000", "line.txt", 2, "robust must be a whole number from 0 to 100, not 1000000"),
    case("solve line.txt --time-limit -1", "line.txt", 2, "--time-limit must be 0 or more seconds, not -1"),
    case("solve line.txt --time-limit nan", "line.txt", 2, "--time-limit must be 0 or more seconds, not nan"),
    case("solve line.txt --time-limit soon", "line.txt", 2, "argument --time-limit: expected a number, not 'soon'"),
    case("solve line.txt --agents -1", "line.txt", 2, "the number of agents must be a whole number >= 0"),
    case("solve line.txt --agents 3", "line.txt", 2, "line.txt: asked for 3 agents, the instance has 2"),
    case("solve line.txt --out line.txt", "line.txt", 2, "line.txt: --out would overwrite the input map file"),
    case("solve m.map --scen m.scen --out m.scen", "m.map m.scen", 2, "m.scen: --out would overwrite the input scen"),
    case("solve line.txt --out dir", "line.txt dir", 2, "dir: --out names a directory"),
    case("solve line.txt --out nodir/plan.json", "line.txt", 2, "nodir/plan.json: --out: there is no directory nodir"),
    # ---------------------------------------------------------------- render: plan, --out, --config
    case("render line.txt good.json --out x.png --version 5", "line.txt good.json", 2,
         "argument --version: invalid choice: 5"),
    case("render line.txt one.json --out x.png", "line.txt one.json", 2, "one.json: the plan has 1 paths"),
    case("render line.txt off.json --out x.png", "line.txt off.json", 2, "off.json: bad move: agent 2 moves (0, 1) -> (0, 99) at t=4"),
    case("render line.txt list.json --out x.png", "line.txt list.json", 2, 'list.json: expected an object'),
    case("render line.txt binary.json --out x.png", "line.txt binary.json", 2, "binary.json: the plan file is not"),
    case("render m.map p1.json --out x.png", "m.map p1.json", 2, "m.map: a MovingAI .map holds no agents"),
    case("render line.txt good.json --out line.txt", "line.txt good.json", 2, "line.txt: --out would overwrite"),
    case("render line.txt good.json --out good.json", "line.txt good.json", 2, "the input plan file"),
    case("render line.txt --out unknown.cfg --config unknown.cfg", "line.txt unknown.cfg", 2, "the input config"),
    case("render line.txt good.json --out dir", "line.txt good.json dir", 2, "dir: --out names a directory"),
    case("render line.txt good.json --out nodir/x.png", "line.txt good.json", 2, "--out: there is no directory"),
    case("render line.txt --out x.png --time nan", "line.txt", 2, "--time must be a number of seconds, not nan"),
    case("render line.txt --out x.png --config nope.cfg", "line.txt", 2, "nope.cfg: no such configuration file"),
    case("render line.txt --out x.png --config dir", "line.txt dir", 2, "dir: cannot read the configuration file"),
    case("render line.txt --out x.png --config malformed.cfg", "line.txt malformed.cfg", 2,
         "malformed.cfg:2: not valid JSON"),
    case("render line.txt --out x.png --config unknown.cfg", "line.txt unknown.cfg", 2,
         "unknown.cfg: unknown key 'tile'"),
    case("render line.txt --out x.png --config negative.cfg", "line.txt negative.cfg", 2,
         "negative.cfg: tile_mm must be a positive number, not -40"),
    case("render line.txt --out x.png --config list.cfg", "line.txt list.cfg", 2, "list.cfg: expected a JSON object"),
    case("render line.txt --out x.png --config binary.cfg", "line.txt binary.cfg", 2,
         "binary.cfg: the configuration file is not UTF-8 text"),
    case("render line.txt --out x.png --config huge.cfg", "line.txt huge.cfg", 2, "huge.cfg: not a configuration"),
    case("render line.txt --out x.png --config overflow.cfg", "line.txt overflow.cfg", 2,
         "overflow.cfg: tile_mm must be a positive number"),
    case("render line.txt --out x.png --config giant.cfg", "line.txt giant.cfg", 2, "giant.cfg: the PNG would be"),
    case("render line.txt good.json --out x.png --config tiny.cfg", "line.txt good.json tiny.cfg", 2,
         "tiny.cfg: tile_mm=1e-300 is less than twice line_mm=5: use tile_mm >= 10"),
    # ---------------------------------------------------------------- report
    case("report line.txt one.json", "line.txt one.json", 2, "one.json: the plan has 1 paths, the instance has 2 agents"),
    case("report line.txt off.json --json", "line.txt off.json", 2, "off.json: bad move: agent 2 moves (0, 1) -> (0, 99) at t=4"),
    case("report line.txt deep.json", "line.txt deep.json", 2, "deep.json: not a plan"),
    case("report line.txt nope.json", "line.txt", 2, "nope.json: no such plan file"),
    case("report m.map p1.json", "m.map p1.json", 2, "m.map: a MovingAI .map holds no agents"),
    # ---------------------------------------------------------------- simulate (errors come before any run)
    case("simulate line.txt one.json", "line.txt one.json", 2, "one.json: the plan has 1 paths, the instance has 2 agents"),
    case("simulate line.txt off.json --json", "line.txt off.json", 2, "off.json: bad move: agent 2 moves (0, 1) -> (0, 99) at t=4"),
    case("simulate line.txt binary.json", "line.txt binary.json", 2, "binary.json: the plan file is not UTF-8"),
    case("simulate line.txt good.json --runs 0", "line.txt good.json", 2, "runs must be a whole number from 1 to 100,000, not 0"),
    case("simulate line.txt good.json --runs -3", "line.txt good.json", 2, "runs must be a whole number from 1 to 100,000, not -3"),
    case("simulate line.txt good.json --seed -1", "line.txt good.json", 2, "seed must be a whole number >= 0, not -1"),
    case("simulate line.txt good.json --noise loud", "line.txt good.json", 2, "unknown noise level 'loud'"),
    case("simulate line.txt good.json --version 5", "line.txt good.json", 2, "argument --version: invalid choice"),
    case("simulate line.txt good.json --runs many", "line.txt good.json", 2, "argument --runs: expected a whole number, not 'many'"),
    # ---------------------------------------------------------------- the command line itself
    case("", "", 2, "the following arguments are required: command"),
    case("fly line.txt", "line.txt", 2, "argument command: invalid choice: 'fly'"),
    case("check line.txt", "line.txt", 2, "the following arguments are required: plan"),
    # ---------------------------------------------------------------- negative answers exit 1, not 2
    case("check line.txt conflict.json", "line.txt conflict.json", 1, "vertex conflict: agents 1 and 2"),
    case("check line.txt off.json", "line.txt off.json", 1, "bad move: agent 2 moves (0, 1) -> (0, 99)"),
    case("solve m.map --scen m.scen --time-limit 0", "m.map m.scen", 1, "status: limit"),
]


def _make(folder: Path, names: list[str]) -> None:
    for name in names:
        content = FILES[name]
        if content is None:
            (folder / name).mkdir()
        elif isinstance(content, bytes):
            (folder / name).write_bytes(content)
        else:
            (folder / name).write_text(content, encoding="utf-8")


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(folder)): None if p.is_dir() else p.read_bytes() for p in folder.rglob("*")}


@pytest.mark.parametrize("argv, files, code, words", CASES)
def test_bad_input(argv, files, code, words, tmp_path, monkeypatch, capsys):
    _make(tmp_path, files)
    monkeypatch.chdir(tmp_path)                 # messages then name the files as the row wrote them
    before = _snapshot(tmp_path)
    try:
        got = main(argv)
    except SystemExit as stop:                  # argparse exits by itself
        got = stop.code
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    assert _snapshot(tmp_path) == before, "a file was written or changed"
    assert got == code, err
    if code == 1:
        assert words in out
        return
    lines = err.splitlines()
    assert lines and lines[-1].startswith("ozonav: error: "), err
    assert words in lines[-1]
    # Only argparse's usage may stand above the error line.
    assert all(line.startswith(("usage:", " ")) for line in lines[:-1]), err
    assert out == ""


def test_every_command_has_a_row():
    commands = {p.values[0][0] for p in CASES if p.values[0]}
    assert commands >= {"check", "solve", "render", "report", "simulate"}


def test_unsolvable_json_is_one_object_with_exit_1(tmp_path, monkeypatch, capsys):
    # The counterpart of the errors: a negative answer with --json still prints its object.
    _make(tmp_path, ["m.map", "m.scen"])
    monkeypatch.chdir(tmp_path)
    assert main(["solve", "m.map", "--scen", "m.scen", "--time-limit", "0", "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "limit" and data["paths"] is None


def test_render_out_next_to_its_inputs_still_works(tmp_path, monkeypatch, capsys):
    # The --out guard refuses only the inputs themselves, not another file in their folder.
    _make(tmp_path, ["line.txt", "good.json"])
    monkeypatch.chdir(tmp_path)
    assert main(["render", "line.txt", "good.json", "--out", "line.png"]) == 0
    assert (tmp_path / "line.png").read_bytes().startswith(b"\x89PNG")


def test_solve_out_of_a_bundled_map_file_is_refused(tmp_path, monkeypatch, capsys):
    from ozonav import maps
    folder = tmp_path / "maps"                  # a copy: a broken guard must not damage the real maps
    folder.mkdir()
    (folder / "line.txt").write_text(LINE)
    monkeypatch.setattr(maps, "folder", lambda: folder)
    bundled = maps.path("line")
    before = bundled.read_bytes()
    assert main(["solve", "line", "--out", str(bundled)]) == 2
    assert "--out would overwrite the input map file" in capsys.readouterr().err
    assert bundled.read_bytes() == before


def _python_m_ozonav(folder: Path, *argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "ozonav", *argv], cwd=folder, capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize("argv, files, words", [
    (["check", "line.txt", "binary.json"], ["line.txt", "binary.json"], "binary.json: the plan file is not UTF-8"),
    (["render", "line.txt", "--out", "x.png", "--config", "giant.cfg"], ["line.txt", "giant.cfg"], "the PNG would be"),
    (["solve", "line.txt", "--out", "line.txt"], ["line.txt"], "--out would overwrite the input map file"),
])
def test_python_dash_m_prints_one_line_and_exits_2(argv, files, words, tmp_path):
    _make(tmp_path, files)
    before = _snapshot(tmp_path)
    result = _python_m_ozonav(tmp_path, *argv)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("ozonav: error: ")
    assert words in result.stderr and "Traceback" not in result.stderr
    assert _snapshot(tmp_path) == before


def test_movingai_plan_renders_and_reports_with_its_scenario(tmp_path, monkeypatch, capsys):
    # The counterpart of "a .map holds no agents": with --scen the same plan is fine everywhere.
    _make(tmp_path, ["m.map", "m.scen", "p1.json"])
    monkeypatch.chdir(tmp_path)
    assert main(["report", "m.map", "p1.json", "--scen", "m.scen", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["total"]["sum_of_costs"] == 2
    assert main(["render", "m.map", "p1.json", "--scen", "m.scen", "--out", "m.png"]) == 0
    assert (tmp_path / "m.png").read_bytes().startswith(b"\x89PNG")
