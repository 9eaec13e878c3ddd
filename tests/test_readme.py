"""The README's examples stay true: its Python block runs and its CLI lines exit as it says."""

import re
import shlex
from pathlib import Path

from ozonav.cli import main

README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")


def test_the_python_example_runs(tmp_path, monkeypatch, capsys):
    block = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    assert capsys.readouterr().out.startswith("solved ")
    assert (tmp_path / "snake.json").exists()


def test_the_solve_check_report_and_render_lines_exit_0(tmp_path, monkeypatch, capsys):
    block = re.search(r"```sh\nozonav solve(.*?)```", README, re.S).group(0)
    lines = [line.split("#")[0].split() for line in block.splitlines() if line.startswith("ozonav ")]
    monkeypatch.chdir(tmp_path)
    for argv in lines:
        if argv[1] != "simulate":  # the simulation has its own tests; here it would only be slow
            assert main(argv[1:]) == 0, shlex.join(argv)
    assert (tmp_path / "snake.png").exists()
