"""Issue 24's edits of notebook cells, re-appliable after a merge: ``python tests/course_edits.py``.

Each edit replaces a piece of one cell (found by its id) with its new text; it is applied only
where the old piece is still there, so a cell someone else changed meanwhile is reported, never
overwritten. Applying twice changes nothing. Re-execute the notebooks it names afterwards.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
N07, N08, N09 = "07-from-plan-to-screen.ipynb", "08-robot-display.ipynb", "09-experiments.ipynb"

#: (notebook, cell id or None for the first cell holding the old text, old text, new text)
EDITS: list[tuple[str, str | None, str, str]] = [
    # 09: the two simulation tables (minutes in class) read the stored runs instead.
    (N09, None, "from ozonav.sim import simulate\n"
     "from ozonav.sim.experiments import THESIS_TABLE_5_3, compare_versions, thesis_experiment\n",
     "from ozonav.sim.experiments import THESIS_TABLE_5_3\n"
     "from ozonav.sim.stored import stored_comparison, stored_runs, version_tables\n"),
    (N09, "72c127c8",
     "Here each plan runs once on virtual robots\nwith the default noise (a calibrated robot: sensor misses, "
     "placement and speed errors), seeded, next\nto the thesis's results. Set `runs = 32` to redo the whole table "
     "(a few minutes). The simulator's\noutput is not checked by the tests.",
     "Here every plan ran several times (`ok` + `fail`) on virtual robots\nwith the default noise (a calibrated robot: sensor misses, "
     "placement and speed errors), seeded, next\nto the thesis's results. Simulating that takes minutes, so the "
     "runs are stored ([`maps/records/versions-3-4.csv`](../maps/records/versions-3-4.csv),\nrun records as a class keeps them) and the cell reads "
     "them; `python -m ozonav.sim --versions 3,4 --runs 32 --seed 0\n--records maps/records/versions-3-4.csv` "
     "simulates them again."),
    (N09, "1a687d39",
     "runs = 1\nclasses = (\"SC\", \"MI\", \"CC\", \"WoT\", \"EC\")\n"
     "print(f\"{'plan':18s} {'ok':>3s} {'fail':>4s} \" + \" \".join(f\"{k:>3s}\" for k in classes) + \"  other   thesis ok/32\")\n"
     "for name, (inst, plan) in plans.items():\n"
     "    e = simulate(inst, plan, version=3, runs=runs, seed=2020)\n"
     "    other = e.failures - sum(e.classes[k] for k in classes)\n",
     "classes = (\"SC\", \"MI\", \"CC\", \"WoT\", \"EC\")\n"
     "simulated = dict(version_tables(stored_runs(), versions=(3,))[3])\n"
     "print(f\"{'plan':18s} {'ok':>3s} {'fail':>4s} \" + \" \".join(f\"{k:>3s}\" for k in classes) + \"  other   thesis ok/32\")\n"
     "for name, e in simulated.items():\n"
     "    other = e.other\n"),
    (N09, "8b641dd8", "In class with `runs = 1`; the measured table",
     "Read from the same stored runs; the measured table"),
    (N09, "f1394c6d",
     "runs = 1\nprint(compare_versions({v: thesis_experiment(runs=runs, version=v) for v in (3, 4)}))",
     "print(stored_comparison())"),
    (N09, None, "Why is a success rate from the one run per plan above almost meaningless?",
     "Why would a success rate from one run per plan be almost meaningless?"),
    # 08: one program file per display version, named for it (ozoblockly/README.md).
    (N08, None, "[`ozoblockly/eso-ozonav.ozocode`](../ozoblockly/eso-ozonav.ozocode)",
     "[`ozoblockly/eso-ozonav-v3.ozocode`](../ozoblockly/eso-ozonav-v3.ozocode) (for version 4:\n"
     "[`ozoblockly/eso-ozonav-v4.ozocode`](../ozoblockly/eso-ozonav-v4.ozocode))"),
    # 07: the evacuation runs are the stored ones; the problems table shows its progress.
    (N07, None, "from ozonav.sim import run_once, simulate\n",
     "from ozonav.sim import run_once, simulate\n"
     "from ozonav.sim.stored import stored_runs, version_tables\n"
     "from tqdm.auto import tqdm\n"),
    (N07, "915f6a9d", "for version in range(5):\n    r = run_once(",
     "for version in tqdm(range(5), desc=\"versions\"):\n    r = run_once("),
    (N07, "5924a5b6", "for name, (inst, steps, fixed, runs) in problems.items():",
     "for name, (inst, steps, fixed, runs) in tqdm(problems.items(), desc=\"problems\"):"),
    (N07, "62082681", "the\nsame eight seeded runs on both versions:",
     "the\nsame seeded runs on both versions, stored ([`maps/records/versions-3-4.csv`](../maps/records/versions-3-4.csv); simulating them takes\n"
     "minutes, [notebook 09](09-experiments.ipynb) says how):"),
    (N07, "d94ee8fd",
     "evacuation, evacuation_plan = maps.experiment(\"evacuation\")\nfor version in (3, 4):\n"
     "    e = simulate(evacuation, evacuation_plan, version=version, runs=8, seed=0)\n"
     "    failed = {k: n for k, n in e.classes.items() if n}\n"
     "    print(f\"version {version}: {e.successes}/8 succeed, failures {failed or 'none'}\")",
     "for version, rows in version_tables(stored_runs()).items():\n"
     "    e = dict(rows)[\"evacuation\"]\n"
     "    failed = {k: n for k, n in e.classes.items() if n}\n"
     "    print(f\"version {version}: {e.successes}/{e.runs} succeed, failures {failed or 'none'}\")"),
]


ACTIVITY = """## Classroom activity: with robots (20 min)

Each group takes one plan of the twelve above and runs it 5 times on real robots, writing down each
run's outcome and failure class; then all groups' runs go into one table next to the simulated one
(lesson plan: [`lessons/09-experiments.md`](../lessons/09-experiments.md); the robots' set-up:
[`lessons/robot-setup.md`](../lessons/robot-setup.md)). The cell below shows your plan on the robot
display, in the course's display version: **Full screen**, place the robots on the arrows,
**Start** (Space); **R** restarts for the next run."""
LAUNCH = """# (live: needs a browser)
group_plan = "swap"                 # your group's plan, one of the twelve above
inst, plan = plans[group_plan]
live.show(inst, plan, version=4)    # the course's display version (notebook 07)"""

#: (notebook, id of the cell they follow, the new cells): inserted once.
INSERTS: list[tuple[str, str, list[dict]]] = [
    (N09, "3da96837", [
        {"cell_type": "markdown", "id": "robots-activity", "metadata": {}, "source": ACTIVITY},
        {"cell_type": "code", "id": "robots-launch", "metadata": {"tags": ["nbval-skip"]}, "source": LAUNCH,
         "outputs": [], "execution_count": None}]),
]
EDITS.append((N09, None, "from ozonav.sim.stored import stored_comparison, stored_runs, version_tables\n",
              "from ozonav.sim.stored import stored_comparison, stored_runs, version_tables\n"
              "from ozonav.display import live\n"))


def insert(nb: dict, name: str, inserts=INSERTS) -> list[str]:
    """Insert the new cells of ``inserts`` for notebook ``name`` that it lacks; messages."""
    messages = []
    for _, after, new in (i for i in inserts if i[0] == name):
        ids = [c.get("id") for c in nb["cells"]]
        if all(c["id"] in ids for c in new):
            continue
        if after not in ids:
            messages.append(f"{name}: no cell {after} to insert {new[0]['id']} after: apply by hand")
            continue
        at = ids.index(after) + 1
        nb["cells"][at:at] = [{**c, "source": c["source"].splitlines(keepends=True)} for c in new if c["id"] not in ids]
        messages.append(f"{name}: cells {', '.join(c['id'] for c in new)} inserted")
    return messages


def _cells(nb: dict, cell_id: str | None) -> list[dict]:
    """The cell of that id, or every cell (``None``: the first cell holding the text)."""
    return [c for c in nb["cells"] if cell_id is None or c.get("id") == cell_id]


def apply(edits=EDITS) -> list[str]:
    """Apply ``edits`` in place; one message per edit that was applied or could not be."""
    messages = []
    for name in dict.fromkeys(e[0] for e in edits):
        path = NOTEBOOKS / name
        nb = json.loads(path.read_text(encoding="utf-8"))
        changed = False
        for _, cell_id, old, new in (e for e in edits if e[0] == name):
            cells = _cells(nb, cell_id)
            if any(new in "".join(c["source"]) for c in cells):
                continue
            target = next((c for c in cells if old in "".join(c["source"])), None)
            if target is None:
                messages.append(f"{name}: cell {cell_id or '(any)'} no longer has {old[:50]!r}: apply by hand")
                continue
            target["source"] = "".join(target["source"]).replace(old, new, 1).splitlines(keepends=True)
            messages.append(f"{name}: cell {target.get('id')} edited")
            changed = True
        inserted = insert(nb, name)
        messages += inserted
        changed = changed or any(m.endswith(" inserted") for m in inserted)
        if changed:
            path.write_text(json.dumps(nb, indent=1, sort_keys=True, ensure_ascii=False) + "\n", encoding="utf-8")
    return messages


if __name__ == "__main__":
    problems = [m for m in apply() if not m.endswith((" edited", " inserted")) or print(m)]
    for m in problems:
        print(m, file=sys.stderr)
    raise SystemExit(1 if problems else 0)
