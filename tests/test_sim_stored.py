"""The stored simulation tables the notebooks read (ozonav/sim/stored.py) and issue 24's notebook edits."""

import json
import sys
from pathlib import Path

from ozonav.records import Record
from ozonav.sim.experiments import EXPERIMENT_MAPS, compare_versions, results
from ozonav.sim.stored import RECOMPUTE, VERSIONS_FILE, seeds_and_models, stored_comparison, stored_runs, version_tables

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).parent))
import course_edits  # noqa: E402  (a script of this folder)


def test_the_stored_file_has_every_thesis_plan_on_versions_3_and_4_with_equal_runs_and_seeds():
    records = stored_runs()
    plans = [p for name in EXPERIMENT_MAPS for p in (name, name + "_robust")]
    tables = version_tables(records)
    assert [name for name, _ in tables[3]] == plans == [name for name, _ in tables[4]]
    for (name, v3), (_, v4) in zip(tables[3], tables[4]):
        assert v3.runs == v4.runs > 0, name                      # the same runs on both versions
    assert all(r.source.startswith("sim seed=") for r in records)
    by_version = {v: sorted((r.plan, r.source) for r in records if r.version == v) for v in (3, 4)}
    assert by_version[3] == by_version[4]                        # ... with the same seeds
    assert f"--records maps/records/{VERSIONS_FILE}" in RECOMPUTE


def test_the_comparison_is_the_one_of_its_records():
    records = stored_runs()
    table = compare_versions({v: list(results(records, version=v).items()) for v in (3, 4)})
    assert stored_comparison().startswith(table + "\nsimulated, stored in maps/records/versions-3-4.csv: seeds ")


def test_seeds_are_the_first_plans_and_models_each_once():
    rows = [Record("a", "a", 3, 1, "ok", source="sim seed=5 model=m1"),
            Record("a", "a", 3, 1, "ok", source="sim seed=9 model=m1"),
            Record("b", "b", 3, 1, "ok", source="sim seed=6 model=m2")]
    assert seeds_and_models(rows) == ([5, 9], ["m1", "m2"])


def test_the_notebook_edits_are_applied_and_applying_them_again_changes_nothing(tmp_path, monkeypatch):
    names = {e[0] for e in course_edits.EDITS}
    for name in names:
        (tmp_path / name).write_text((ROOT / "notebooks" / name).read_text(encoding="utf-8"), encoding="utf-8")
    monkeypatch.setattr(course_edits, "NOTEBOOKS", tmp_path)
    assert course_edits.apply() == []
    # A cell someone else changed is reported, never overwritten.
    nb = json.loads((tmp_path / "09-experiments.ipynb").read_text(encoding="utf-8"))
    edits = [("09-experiments.ipynb", "f1394c6d", "no such text", "print('x')")]
    assert course_edits.apply(edits) == ["09-experiments.ipynb: cell f1394c6d no longer has 'no such text': "
                                         "apply by hand"]
    assert json.loads((tmp_path / "09-experiments.ipynb").read_text(encoding="utf-8")) == nb
