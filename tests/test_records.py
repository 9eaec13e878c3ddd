"""Run records (issue #20): the loader names every bad row, the writer round-trips, the worksheet,
and thesis Table 5.3 as the shipped record file the simulator's calibration reads."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ozonav import maps
from ozonav.errors import OzonavError
from ozonav.records import COLUMNS, Record, RecordError, parse_records, read_records, records_csv, write_records
from ozonav.worksheet import worksheet, write_worksheet
from ozonav.sim.experiments import results, thesis_table

ROOT = Path(__file__).resolve().parents[1]

#: A hand-kept sheet with one deliberate mistake on each of the lines named in BAD.
HAND = """\
map,plan,version,run,outcome,class,robot,tile,time_s,source,notes
swap,swap,3,1,ok,,,,,hand,
swap,swap,3,2,fail,MI,2,3 1,12.5,hand,robot 2 drove on
swap,swap,3,3,okay,,,,,hand,
swap,swap,5,4,ok,,,,,hand,
swap,swap,3,5,fail,XX,,,,hand,
swap,swap,3,6,fail,SC,0,,,hand,
swap,swap,3,7,fail,SC,1,3,,hand,
swap,swap,3,8,fail,SC,1,,-2,hand,
swap,swap,3,2,ok,,,,,hand,
swap,swap,3,10,ok,MI,,,,hand,
swap,swap,3,11,ok,,,,,lab,
swap,,3,12,ok,,,,,hand,
swap,swap,3,13,ok,,,,hand
swap,swap,3,14,fail,,,,,camera,not classified yet
"""
BAD = {4: (5, "outcome"), 5: (3, "version"), 6: (6, "class"), 7: (7, "robot"), 8: (8, "tile"),
       9: (9, "time_s"), 10: (4, "already on line 3"), 11: (6, "must be empty when the outcome is ok"),
       12: (10, "source"), 13: (2, "give the plan name"), 14: (0, "9 cells, the header has 11")}


def test_a_hand_made_file_with_mistakes_gets_one_clear_error_per_bad_row(tmp_path):
    file = tmp_path / "runs.csv"
    file.write_text(HAND, encoding="utf-8")
    with pytest.raises(RecordError) as caught:
        read_records(file)
    error = caught.value
    assert isinstance(error, OzonavError)
    assert [line for line, _, _ in error.problems] == sorted(BAD)      # each bad row once, none of the good
    lines = str(error).splitlines()
    assert lines[0] == f"{file}: 11 bad rows:"
    for (line, column, message), text in zip(error.problems, lines[1:]):
        want_column, words = BAD[line]
        assert column == want_column and words in message
        assert text.startswith(f"{file}:{line}:{column}: " if column else f"{file}:{line}: ")
    assert "'okay' is not ok or fail" in lines[1] and "'XX' is not a failure class" in lines[3]


def test_a_bad_header_is_named_column_by_column():
    with pytest.raises(RecordError) as caught:
        parse_records("map,plan,versoin,run,outcome,source,map\n", "h.csv")
    assert [(line, col) for line, col, _ in caught.value.problems] == [(1, 3), (1, 7), (1, 0)]
    assert "unknown column 'versoin'" in str(caught.value) and "missing column version" in str(caught.value)
    with pytest.raises(RecordError, match="e.csv: empty: the first row names the columns"):
        parse_records("", "e.csv")


def test_records_round_trip_through_the_atomic_writer(tmp_path):
    records = [Record("swap", "swap", 3, 1, "ok"),
               Record("swap", "swap", 3, 2, "fail", kind="WoT", robot=4, tile=(0, 2), time_s=1 / 3,
                      source="camera", trajectory="poses/run2.csv", notes='comma, "quote"\nand a new line'),
               Record("swap", "swap", 4, 1, "fail", kind="lost_line", time_s=1e-7, source="sim seed=3 model=default")]
    file = tmp_path / "out.csv"
    write_records(file, records)
    assert read_records(file) == records
    assert file.read_text(encoding="utf-8").splitlines()[0] == ",".join(COLUMNS)
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]                 # no temporary left


def test_a_record_that_breaks_the_format_cannot_be_made():
    with pytest.raises(RecordError, match="class: 'MI': must be empty when the outcome is ok"):
        Record("swap", "swap", 3, 1, "ok", kind="MI")
    with pytest.raises(RecordError, match="version"):
        Record("swap", "swap", "3", 1, "ok")


def test_a_worksheet_is_bounded_before_any_row_is_built():
    # `ozonav worksheet --runs 99999999999999999999` built rows until it was killed.
    from ozonav.limits import MAX_RUNS
    with pytest.raises(RecordError, match="from 1 to 100,000"):
        worksheet(["swap"], runs=MAX_RUNS + 1)
    with pytest.raises(RecordError, match="plans x versions x runs"):
        worksheet(["swap", "swap_robust"], runs=MAX_RUNS // 2 + 1)
    assert len(worksheet(["swap"], runs=3, versions=(3, 4))) == 6


def test_the_blank_worksheet_is_filled_in_and_read_back(tmp_path):
    rows = worksheet(["snake", ("swap", "swap_robust")], runs=3, versions=(3, 4))
    assert [(r["map"], r["plan"], r["version"], r["run"]) for r in rows[:4]] == [
        ("snake", "snake", "3", "1"), ("snake", "snake", "3", "2"), ("snake", "snake", "3", "3"),
        ("snake", "snake", "4", "1")]
    sheet = tmp_path / "class.csv"
    printable = write_worksheet(sheet, ["snake_robust"], runs=2)
    assert printable.read_text(encoding="utf-8").count("| snake_robust | 3 |") == 2
    with pytest.raises(RecordError) as caught:                 # nothing filled in: every row is named
        read_records(sheet)
    assert [line for line, _, _ in caught.value.problems] == [2, 3]
    assert read_records(sheet, unfilled=True) == []
    text = sheet.read_text(encoding="utf-8").replace("snake_robust,3,1,,", "snake_robust,3,1,fail,MI")
    sheet.write_text(text, encoding="utf-8")
    assert read_records(sheet, unfilled=True) == [Record("snake", "snake_robust", 3, 1, "fail", kind="MI")]
    with pytest.raises(OzonavError, match="no bundled plan named 'snak'"):
        worksheet(["snak"])


def test_table_5_3_is_the_shipped_record_file():
    records = read_records(maps.records_folder() / "thesis-table-5.3.csv")
    assert len(records) == 11 * 32 and {r.source for r in records} == {"thesis"} and {r.version for r in records} == {3}
    assert all(r.robot is None and r.tile is None and r.time_s is None for r in records)
    table = {plan: (row.successes, {k: v for k, v in row.classes.items() if v}) for plan, row in results(records).items()}
    assert table == {                                          # thesis Table 5.3, typed in again from the thesis
        "snake": (32, {}), "snake_robust": (32, {}), "rotation": (29, {"MI": 3}),
        "swap": (30, {"MI": 1, "WoT": 1}), "swap_robust": (30, {"SC": 1, "CC": 1}),
        "ordering": (30, {"SC": 1, "CC": 1}), "ordering_robust": (24, {"CC": 4, "WoT": 3, "EC": 1}),
        "evacuation": (28, {"SC": 2, "WoT": 2}), "evacuation_robust": (30, {"MI": 2}),
        "roundabout": (23, {"MI": 9}), "roundabout_robust": (19, {"MI": 8, "WoT": 3, "EC": 2})}
    assert thesis_table() == results(records)
    assert records_csv(records) == (maps.records_folder() / "thesis-table-5.3.csv").read_text(encoding="utf-8")


def test_the_record_file_is_found_in_a_wheel_layout(tmp_path):
    """A wheel holds ``maps/`` as ``ozonav/_maps`` (pyproject's force-include): the table is found there."""
    assert '"maps" = "ozonav/_maps"' in (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    site = tmp_path / "site"
    shutil.copytree(ROOT / "ozonav", site / "ozonav", ignore=shutil.ignore_patterns("__pycache__", "_maps"))
    shutil.copytree(ROOT / "maps", site / "ozonav" / "_maps")
    code = ("import ozonav.maps as m; from ozonav.sim.experiments import thesis_table; "
            "print(m.records_folder()); print(thesis_table()['roundabout'].successes)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
                         env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"}, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == [str(site / "ozonav" / "_maps" / "records"), "23"]


def test_the_worksheet_and_records_commands(tmp_path, capsys):
    from ozonav.cli import main
    sheet = tmp_path / "class.csv"
    assert main(["worksheet", "swap", "swap_robust", "--runs", "2", "--versions", "3,4", "--out", str(sheet)]) == 0
    assert capsys.readouterr().out.split() == [str(sheet), str(tmp_path / "class.md")]
    assert main(["records", str(sheet)]) == 2                   # nothing filled in: each row named
    err = capsys.readouterr().err
    assert f"ozonav: error: {sheet}: 8 bad rows:" in err and f"{sheet}:9:5: outcome: empty" in err
    sheet.write_text(sheet.read_text(encoding="utf-8").replace("swap,swap,3,1,,", "swap,swap,3,1,fail,WoT"),
                     encoding="utf-8")
    assert main(["records", str(sheet), "--unfilled"]) == 0
    assert capsys.readouterr().out.splitlines()[-1].split() == ["3", "swap", "1", "0", "1", "0", "0", "0", "1", "0", "0"]
    assert main(["worksheet", "snak", "--out", str(tmp_path / "x.csv")]) == 2
    assert "no bundled plan named 'snak'" in capsys.readouterr().err and not (tmp_path / "x.csv").exists()
