"""The robot-display notebook itself in a real browser: JupyterLab in headless Chromium opens
``notebooks/08-robot-display.ipynb``, runs every cell (the live ones too) and clicks Start.

Uses the ``lab`` fixture of ``conftest.py`` (the harness of ``bench/display.py``), which skips
without the system Chromium unless ``OZONAV_REQUIRE_BROWSER=1``.
"""

import shutil
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]


def test_the_display_notebook_runs_and_starts(tmp_path, lab):
    shutil.copy(ROOT / "notebooks" / "08-robot-display.ipynb", tmp_path / "display.ipynb")
    with lab.jupyter_lab(tmp_path) as url, lab.chromium() as (page, problems):
        lab.open_notebook(page, url, "display.ipynb")
        lab.run_all_cells(page, timeout=120)
        # Two live views: the calibration, then the snake plan.
        page.wait_for_selector(":nth-match(.ozonav-stage, 2)", timeout=60_000)
        errors = lab.kernel_execute(page, "print(view.state, len(plan))")
        assert errors == {"status": "ok", "stdout": "preview 6\n"}
        page.locator(".ozonav-live button[data-act=start]").nth(1).click()
        page.wait_for_timeout(1500)
        assert lab.kernel_execute(page, "import time; time.sleep(0.5); print(view.state)")["stdout"] == "running\n"
        stats = lab.player_stats(page, 1)
        assert stats["frames"] > 5 and stats["errors"] == []
        assert stats["t"] > 0.5
        assert problems == []
