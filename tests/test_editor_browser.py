"""The map editor in a real browser: JupyterLab in headless Chromium, clicks on the ipycanvas.

Uses the ``lab`` fixture of ``conftest.py`` (the harness of ``bench/display.py``), which skips
without the system Chromium unless ``OZONAV_REQUIRE_BROWSER=1``.
"""


CELL = """from ozonav.widgets import MapEditor
editor = MapEditor(4, 3, agents=1, tile_px=40)
editor"""
# Notebook 01's fallback: an editor shown first, then filled from code by a later cell (Run All).
SHOWN = "filled = MapEditor(6, 4, agents=2, tile_px=40)\nfilled"
FILL = "filled.fill(blocked=[(2, 2)], starts=[(0, 1), (5, 1)], goals=[(5, 2), (0, 2)])"
PIXEL = """([i, x, y]) => { const c = document.querySelectorAll('canvas')[i];
  return Array.from(c.getContext('2d').getImageData(x, y, 1, 1).data.slice(0, 3)); }"""


def until(page, lab, code: str, expected: str, timeout: float = 15.0) -> str:
    """What ``code`` prints in the kernel, asked again until it prints ``expected`` or ``timeout``
    seconds have passed: a click reaches the kernel as a message, later on a busy machine."""
    import time
    deadline = time.monotonic() + timeout
    while True:
        out = lab.kernel_execute(page, code)["stdout"]
        if out == expected or time.monotonic() > deadline:
            return out
        page.wait_for_timeout(200)


def test_clicks_on_the_canvas_edit_the_map(tmp_path, lab):
    lab.write_notebook(tmp_path / "editor.ipynb", [CELL, SHOWN, FILL])
    with lab.jupyter_lab(tmp_path) as url, lab.chromium() as (page, problems):
        lab.open_notebook(page, url, "editor.ipynb")
        lab.run_all_cells(page)
        canvas = page.wait_for_selector("canvas", timeout=30_000)
        page.wait_for_timeout(500)
        box = canvas.bounding_box()
        scale = box["width"] / (4 * 40 + 24)           # CSS px per canvas px
        click = lambda x, y: page.mouse.click(box["x"] + x * scale, box["y"] + y * scale)  # noqa: E731
        click(12 + 40 + 1, 12 + 20)                     # wall mode: the border between (0, 0) and (1, 0)
        walls = "[[(0, 0), (1, 0)]]\n"
        assert until(page, lab, "print(sorted(sorted(w) for w in editor.model.grid.walls))", walls) == walls
        page.keyboard.press("s")                        # the thesis editor's keys work on the canvas
        assert until(page, lab, "print(editor.model.mode)", "start\n") == "start\n"
        click(12 + 20, 12 + 60)                         # the middle of tile (0, 1)
        assert until(page, lab, "print(editor.model.state.starts)", "((0, 1),)\n") == "((0, 1),)\n"
        page.click("button:has-text('finish (f)')")
        assert until(page, lab, "print(editor.model.mode)", "finish\n") == "finish\n"
        click(12 + 140, 12 + 100)                       # the middle of tile (3, 2)
        out = until(page, lab, "print(editor.instance.starts, editor.instance.goals)", "((0, 1),) ((3, 2),)\n")
        assert out == "((0, 1),) ((3, 2),)\n", out
        page.click("button:has-text('Undo')")
        out = until(page, lab, "print(editor.model.missing())", "['agent 1: goal']\n")
        assert out == "['agent 1: goal']\n", out
        # The editor filled from code shows the map: the blocked tile grey, the status "ready".
        page.wait_for_timeout(300)
        index = page.evaluate("() => document.querySelectorAll('canvas').length") - 1
        assert page.evaluate(PIXEL, [index, 12 + 2 * 40 + 20, 12 + 2 * 40 + 20]) == [0x9a, 0x9a, 0x9a]
        assert page.evaluate(PIXEL, [index, 12 + 3, 12 + 40 + 3]) == [0xb8, 0xf0, 0xb8]  # a start tile
        assert page.locator("text=ready: editor.instance is the map").count() >= 1
