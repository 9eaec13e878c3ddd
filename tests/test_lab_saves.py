"""A class leaves the checkout clean (issue 24, section 1): the course's JupyterLab in Chromium.

A git checkout with notebook 08 as shipped (two live displays, a calibration and a plan) is
served with the configuration ``make lab`` writes (``ozonav/widgets/lab.py``, applied by the
harness) and a 2-second autosave. Run All, an autosave: ``git status`` is clean. The lecturer
then edits the plan's display cell and runs it: the next save changes that cell alone, with no
widget view. With the kernel shut down the notebook re-opens with no "Error displaying widget", and its link to
the robot guide opens it in the lab. Kernels start in the lab's root, where the terminals start.
"""

import json
import shutil
import subprocess
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = "notebooks/08-robot-display.ipynb"
MODEL = "window.jupyterapp.shell.currentWidget.context.model"
SAVED = f"() => !{MODEL}.dirty"
EDITED = "view = live.show(snake, plan, version=3)\nprint(view.state)\nview\n"


def git(root: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, check=True).stdout


def checkout(root: Path) -> Path:
    (root / "notebooks").mkdir(parents=True)
    shutil.copy(ROOT / NOTEBOOK, root / NOTEBOOK)
    shutil.copy(ROOT / ".gitignore", root / ".gitignore")     # checkpoints are ignored
    shutil.copytree(ROOT / "lessons", root / "lessons")       # what the notebook links to
    git(root, "init", "-q")
    git(root, "add", ".")
    git(root, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "course")
    return root


def cell_index(page, text: str) -> int:
    return page.evaluate("""(t) => window.jupyterapp.shell.currentWidget.content.widgets
                              .findIndex((c) => c.model.sharedModel.getSource().includes(t))""", text)


def test_run_all_autosave_edit_and_reopen_leave_git_clean_but_the_edit_and_no_broken_widget(lab, tmp_path):
    root = checkout(tmp_path / "course")
    committed = json.loads((root / NOTEBOOK).read_text())
    settings = {"@jupyterlab/docmanager-extension/plugin": {"autosaveInterval": 2}}
    with lab.jupyter_lab(root, settings=settings) as url, \
            lab.chromium(width=1920, height=1080) as (page, problems):
        lab.open_notebook(page, url, f"{NOTEBOOK}?reset")
        assert lab.kernel_execute(page, "import os; print(os.getcwd())")["stdout"] == f"{root}\n"
        lab.run_all_cells(page, timeout=120)
        page.wait_for_selector(":nth-match(.ozonav-stage, 2)", timeout=60_000)
        page.wait_for_function(SAVED, timeout=20_000)
        # Saved after the run: what was committed, to the byte.
        assert git(root, "status", "--porcelain") == ""

        # The lecturer edits the plan's display cell and runs it: the save changes that cell only.
        index = cell_index(page, "live.show(snake")
        page.evaluate("""([i, text]) => { const nb = window.jupyterapp.shell.currentWidget.content;
                          nb.widgets[i].model.sharedModel.setSource(text); nb.activeCellIndex = i; }""",
                      [index, EDITED])
        page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-cell')")
        page.wait_for_function(lab.KERNEL_READY, timeout=30_000)
        page.wait_for_timeout(500)
        page.wait_for_function(SAVED, timeout=20_000)
        saved = json.loads((root / NOTEBOOK).read_text())
        changed = [i for i, (a, b) in enumerate(zip(committed["cells"], saved["cells"])) if a != b]
        assert changed == [index] and saved["metadata"] == committed["metadata"]
        outputs = saved["cells"][index]["outputs"]
        assert "".join(outputs[0]["text"]) == "preview\n"                   # its printed result stays ...
        assert all("application/vnd.jupyter.widget-view+json" not in o.get("data", {}) for o in outputs)
        assert "".join(outputs[1]["data"]["text/plain"]).startswith("RobotDisplay: a 500x100 mm live display")

        # Closed (the kernel shut down) and opened again: no widget refers to a model that is gone.
        for kernel in json.loads(urllib.request.urlopen(f"{url}/api/kernels", timeout=10).read()):
            urllib.request.urlopen(urllib.request.Request(f"{url}/api/kernels/{kernel['id']}", method="DELETE"),
                                   timeout=10)
        lab.open_notebook(page, url, f"{NOTEBOOK}?reset")
        page.wait_for_timeout(1500)
        assert page.locator("text=Error displaying widget").count() == 0
        assert page.evaluate(f"() => {MODEL}.dirty") is False
        assert [p for p in problems if "model not found" in p] == []

        # Its link to the lecturers' guide opens the guide in the lab (the lab's root is the checkout).
        link = page.locator(".jp-RenderedMarkdown a", has_text="lessons/robot-setup.md").first
        link.scroll_into_view_if_needed()
        link.click()
        page.wait_for_function("() => window.jupyterapp.shell.currentWidget.context.path === 'lessons/robot-setup.md'",
                               timeout=10_000)
