"""A class leaves the checkout clean (issue 24, section 1): the course's JupyterLab in Chromium.

The course's lab (the configuration ``make lab`` writes, ``ozonav/widgets/lab.py``, applied by
the harness) serves a temporary git checkout with a 2-second autosave; nothing is written to this
tree. Every notebook, one after the other in one lab and one page: open, Run All, an autosave,
Ctrl+S, close; ``git status`` stays clean, and each re-opens with no error output and no "Error
displaying widget". Notebook 08 (two live displays, a calibration and a plan) further: the
lecturer edits the plan's display cell and runs it, and the next save changes that cell alone,
with no widget view; with the kernel shut down it re-opens with no broken widget, and its link to
the robot guide opens it in the lab. Kernels start in the lab's root, where the terminals start.
"""

import json
import os
import shutil
import subprocess
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = "notebooks/08-robot-display.ipynb"
MODEL = "window.jupyterapp.shell.currentWidget.context.model"
#: JavaScript: saved. JupyterLab's next autosave comes 10 times the last save's duration later (at
#: least the interval): on a loaded machine some 20 s, so the waits for it are a minute.
SAVED = f"() => !{MODEL}.dirty"
EDITED = "view = live.show(snake, plan, version=3)\nprint(view.state)\nview\n"


def git(root: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, check=True).stdout


def checkout(root: Path, notebooks: tuple[str, ...] = (NOTEBOOK,)) -> Path:
    """A git checkout in ``root`` of ``notebooks`` as they are in this tree, and what they link to."""
    (root / "notebooks").mkdir(parents=True)
    for notebook in notebooks:
        shutil.copy(ROOT / notebook, root / notebook)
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
        lab.open_notebook(page, url, f"{NOTEBOOK}?reset", timeout=120)
        assert lab.kernel_execute(page, "import os; print(os.getcwd())")["stdout"] == f"{root}\n"
        lab.run_all_cells(page, timeout=120)
        page.wait_for_selector(":nth-match(.ozonav-stage, 2)", timeout=60_000)
        page.wait_for_function(SAVED, timeout=60_000)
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
        page.wait_for_function(SAVED, timeout=60_000)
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
        lab.open_notebook(page, url, f"{NOTEBOOK}?reset", timeout=120)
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


# ---- every notebook: Run All, saves, close; git status clean; re-open with no broken widget ----

NOTEBOOKS = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "notebooks").glob("*.ipynb"))
#: JavaScript: what the expression ``code`` (a promise) resolves to, or 'timeout' after ``seconds``
#: (a lab dialog would otherwise keep a save or a close waiting for ever).
WITHIN = """async ([code, seconds]) => Promise.race([
  eval(code), new Promise((done) => setTimeout(() => done('timeout'), seconds * 1000))])"""
#: JavaScript: open a notebook in the running lab (the page is reused); its path once its kernel is there.
OPEN = """(async () => {
  const w = await window.jupyterapp.commands.execute('docmanager:open', {path: %r});
  await w.context.ready; await w.sessionContext.ready;
  return w.context.path;
})()"""
#: JavaScript: Run All, resolved when every cell has run (false when one failed).
RUN_ALL = "window.jupyterapp.commands.execute('notebook:run-all-cells')"
#: JavaScript: what the open notebook shows: error outputs (by cell), broken widget views, dirty.
SHOWN = """() => {
  const w = window.jupyterapp.shell.currentWidget;
  const errors = [];
  w.content.widgets.forEach((c, i) => {
    if (c.model.type !== 'code') return;
    for (const o of c.model.outputs.toJSON())
      if (o.output_type === 'error') errors.push(`cell ${i}: ${o.ename}: ${o.evalue}`);
  });
  const broken = [...w.node.querySelectorAll('.jp-OutputArea-output')]
    .map((n) => n.textContent).filter((t) => t.includes('Error displaying widget') || t.includes('model not found'));
  const dialog = document.querySelector('.jp-Dialog');
  return {path: w.context.path, errors, broken, dirty: w.context.model.dirty, dialog: dialog && dialog.textContent};
}"""
#: JavaScript: close the open notebook (it is saved: no dialog) and shut its kernel down.
CLOSE = """(async () => {
  window.jupyterapp.shell.currentWidget.close();
  await window.jupyterapp.serviceManager.sessions.shutdownAll();
  return 'closed';
})()"""


WIDGET_PROBLEMS = ("model not found", "Error displaying widget")


def open_notebook(page, lab, name: str) -> None:
    """Open ``name`` in the lab on ``page`` and wait until its new kernel is idle."""
    assert page.evaluate(WITHIN, [OPEN % name, 60]) == name
    page.wait_for_function(lab.KERNEL_READY, timeout=120_000)


def close(page) -> None:
    """Close the open notebook (saved: no dialog) and shut its kernel down, as a class ends."""
    assert page.evaluate(WITHIN, [CLOSE, 60]) == "closed", page.evaluate(SHOWN)


def test_every_notebook_run_all_saved_and_closed_leaves_git_clean_and_reopens_with_no_broken_widget(lab, tmp_path):
    """What a class does with each of the 16 notebooks, in one lab and one browser page (issue 24, section 1).

    Each notebook: open, Run All (its kernel idle again; autosaves every 2 s meanwhile), the
    autosave after it, Ctrl+S, close with its kernel shut down; ``git status`` is then as
    committed. Then each is opened again in a new kernel: no error output, no broken widget view,
    nothing to save. Everything found is listed at the end (and the seconds each step took).
    """
    root = checkout(tmp_path / "course", NOTEBOOKS)
    settings = {"@jupyterlab/docmanager-extension/plugin": {"autosaveInterval": 2}}
    found, seconds, dirty = [], {name: [] for name in NOTEBOOKS}, set()
    start = last = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal last
        now = time.perf_counter()
        seconds[name].append(now - last)
        last = now

    with lab.jupyter_lab(root, settings=settings) as url, \
            lab.chromium(width=1920, height=1080) as (page, problems):
        page.goto(f"{url}/lab?reset")
        page.wait_for_selector(".jp-DirListing", timeout=120_000)
        last = time.perf_counter()
        started = last - start
        for name in NOTEBOOKS:
            open_notebook(page, lab, name)
            lap(name)
            ran = page.evaluate(WITHIN, [RUN_ALL, 60])
            page.wait_for_function(lab.KERNEL_READY, timeout=60_000)
            lap(name)
            page.wait_for_function(SAVED, timeout=60_000)          # the autosave timer saved it
            saved = page.evaluate(WITHIN, ["window.jupyterapp.commands.execute('docmanager:save')", 30])  # Ctrl+S
            shown = page.evaluate(SHOWN)
            close(page)
            lap(name)
            status = git(root, "status", "--porcelain").splitlines()
            found += [f"{name}: Run All {ran}"] * (ran is not True) + [f"{name}: Ctrl+S {saved}"] * (saved == "timeout")
            found += [f"{name}: a dialog: {shown['dialog']}"] * bool(shown["dialog"])
            found += [f"{name} after Run All: {e}" for e in shown["errors"] + shown["broken"]]
            found += [f"{name} saved, git status: {line}" for line in status if line not in dirty]
            dirty.update(status)
        # Closed, kernels shut down, opened again: every widget view is one that can be shown.
        for name in NOTEBOOKS:
            problems.clear()
            open_notebook(page, lab, name)
            page.wait_for_timeout(1000)                     # a view's model lookup fails within this
            shown = page.evaluate(SHOWN)
            found += [f"{name} re-opened: {e}" for e in shown["errors"] + shown["broken"]]
            found += [f"{name} re-opened: not as saved (dirty)"] * shown["dirty"]
            found += [f"{name} re-opened: a dialog: {shown['dialog']}"] * bool(shown["dialog"])
            found += [f"{name} re-opened: {p}" for p in problems if any(w in p for w in WIDGET_PROBLEMS)]
            close(page)
            lap(name)
        found += [f"at the end, git status: {line}" for line in git(root, "status", "--porcelain").splitlines()
                  if line not in dirty]
    print(f"\n{time.perf_counter() - start:.0f} s in all, {started:.0f} s to a lab page (load average {os.getloadavg()[0]:.1f}); seconds per step:")
    print("notebook | open until idle | Run All | autosave, save, close | re-open, close")
    for name, steps in seconds.items():
        print(f"{name} | " + " | ".join(f"{s:.1f}" for s in steps))
    assert not found, "\n".join(found)
