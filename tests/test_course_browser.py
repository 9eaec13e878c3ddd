"""The robot display as a lecturer meets it: JupyterLab in headless Chromium on an ordinary
1920x1080 screen, at devicePixelRatio 1 and 2.

- Notebook 08 as shipped runs, and both of its live views (calibration, snake plan) show the
  whole map inside the canvas and inside the browser window, in the page and in full screen.
- A map too large for the screen shows the warning with what would fit, and still nothing is
  off screen.
- The in-widget calibration changes the scale, writes the site file, and the calibration square
  then measures 100 mm at that scale, by its pixels.
- A calibration saved in another notebook rescales a display already on screen (the channel), and
  one saved in another browser, which no channel reaches, when the display's window gets focus.

Uses the ``lab`` fixture of ``conftest.py`` (the harness of ``bench/display.py``), which skips
without the system Chromium unless ``OZONAV_REQUIRE_BROWSER=1``. One JupyterLab server serves
every test of this module; each test opens its own browser page. With ``OZONAV_SCREENSHOTS=DIR``
the tests save what they saw there.
"""

import base64
import io
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from pixels import measure_calibration

ROOT = Path(__file__).resolve().parents[1]
BLACK = (0, 0, 0)

TOO_LARGE = """\
from ozonav.grid import Grid, Instance
from ozonav.display import live
wide = Instance(Grid(12, 3), starts=[(0, 0)], goals=[(11, 2)])
big = live.show(wide, [[(0, 0), (1, 0), (0, 0)] + [(x, 0) for x in range(1, 12)] + [(11, 1), (11, 2)]])
big
"""
CALIBRATION = "calib = live.calibration()\ncalib\n"
OTHER = "from ozonav.display import live\nlive.calibration()\n"      # another notebook, its own kernel
SMALL = """\
from ozonav.grid import Grid, Instance
from ozonav.display import live
small = Instance(Grid(4, 2), starts=[(0, 0)], goals=[(3, 1)])
live.show(small, [[(0, 0), (1, 0), (2, 0), (3, 0), (3, 1)]])
"""

#: JavaScript: the figures of the first player in the notebook open from ``path`` (shown or not).
STATS_IN = """(path) => {
  const panel = [...window.jupyterapp.shell.widgets('main')].find((w) => w.context && w.context.path === path);
  return panel.node.querySelector('.ozonav-stage').ozonavStats();
}"""


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """One JupyterLab over a folder with notebook 08 as shipped and a generated notebook."""
    import importlib.util

    from conftest import CHROMIUM
    if not CHROMIUM.exists() and os.environ.get("OZONAV_REQUIRE_BROWSER") != "1":
        pytest.skip(f"no browser: {CHROMIUM} is missing (apt-get install chromium)")
    spec = importlib.util.spec_from_file_location("ozonav_bench_display", ROOT / "bench" / "display.py")
    lab = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(lab)
    root = tmp_path_factory.mktemp("lab")
    shutil.copy(ROOT / "notebooks" / "08-robot-display.ipynb", root / "display.ipynb")
    lab.write_notebook(root / "screen.ipynb", [TOO_LARGE, CALIBRATION])
    lab.write_notebook(root / "other.ipynb", [OTHER])
    lab.write_notebook(root / "small.ipynb", [SMALL, "live.calibration()\n"])
    with lab.jupyter_lab(root) as url:
        yield lab, url, root


@pytest.fixture
def site():
    """The site file (``OZONAV_SITE``): absent when the test starts, removed after it, pass or fail."""
    path = Path(os.environ["OZONAV_SITE"])
    path.unlink(missing_ok=True)
    yield path
    path.unlink(missing_ok=True)


def snapshot(page, index):
    from PIL import Image
    data = page.evaluate("(i) => document.querySelectorAll('.ozonav-canvas')[i].toDataURL('image/png')", index)
    return Image.open(io.BytesIO(base64.b64decode(data.split(",", 1)[1]))).convert("RGB")


def press(page, act, index):
    """Click the ``act`` button of the ``index``-th display, scrolled into view first (JupyterLab
    does not render cells far out of view, so a button there is not visible)."""
    page.evaluate("([a, i]) => document.querySelectorAll(`.ozonav-live button[data-act=${a}]`)[i]"
                  ".scrollIntoView({block: 'center'})", [act, index])
    page.wait_for_timeout(300)
    page.locator(f".ozonav-live button[data-act={act}]").nth(index).click()


def open_and_run(lab, page, url, name, displays):
    """Open notebook ``name`` in a fresh workspace, run it, and wait for its ``displays`` live displays."""
    lab.open_notebook(page, url, f"{name}?reset")
    lab.run_all_cells(page)
    page.wait_for_selector(f":nth-match(.ozonav-stage, {displays})", state="attached", timeout=60_000)
    page.wait_for_timeout(800)


def shoot(page, name):
    folder = os.environ.get("OZONAV_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(folder) / f"{name}.png"))


def assert_whole_map_on_screen(page, lab, index, *, full=False, calibration=False):
    """The map's box lies inside the canvas, its border pixels are drawn, nothing outside it is;
    and the canvas lies inside the browser window."""
    if not full:
        page.evaluate("(i) => document.querySelectorAll('.ozonav-canvas')[i].scrollIntoView({block: 'center'})", index)
        page.wait_for_timeout(400)
    s = lab.player_stats(page, index)
    x, y, w, h = s["map_px"]
    W, H = s["canvas_px"]
    assert x >= 0 and y >= 0 and x + w <= W and y + h <= H, (s["map_px"], s["canvas_px"])
    image = snapshot(page, index)
    assert image.size == (W, H)
    # Nothing is drawn outside the map's box ...
    drawn = (np.asarray(image) != 255).any(axis=2)
    rows, cols = np.nonzero(drawn)
    assert cols.min() >= x and cols.max() < x + w and rows.min() >= y and rows.max() < y + h
    if calibration:   # ... and the calibration picture is whole: square, card and all 151 ticks
        m = measure_calibration(image, s["px_per_mm"], origin=(x, y))
        assert m["ticks"] == 151 and m["square_mm"] == pytest.approx(100, abs=1.5 / s["px_per_mm"])
    else:             # ... and a map's black outer wall is there on all four sides
        for px in [(x + w // 2, y), (x + w // 2, y + h - 1), (x, y + h // 2), (x + w - 1, y + h // 2)]:
            assert image.getpixel(px) == BLACK, (px, s["map_px"])
    left, top, cw, ch = s["canvas_css"]
    vw, vh = s["viewport_css"]
    assert left >= 0 and top >= 0 and left + cw <= vw + 0.5 and top + ch <= vh + 0.5, (s["canvas_css"], vw, vh)
    return s


@pytest.mark.parametrize("dpr", [1, 2])
def test_notebook_08_as_shipped_fits_a_1920x1080_screen_in_the_page_and_in_full_screen(served, dpr):
    lab, url, _ = served
    with lab.chromium(width=1920, height=1080, device_scale_factor=dpr) as (page, problems):
        lab.open_notebook(page, url, "display.ipynb?reset")   # a fresh workspace: only this notebook
        # The kernel the notebook names is the one JupyterLab started, and what it reports is what
        # the notebook stores: it opens unmodified (no "save?" on closing, nothing autosaved).
        model = "window.jupyterapp.shell.currentWidget.context.model"
        kernelspec = page.evaluate(f"() => {model}.getMetadata('kernelspec')")
        assert kernelspec == {"display_name": "Python 3", "language": "python", "name": "python3"}
        page.wait_for_timeout(1000)
        assert page.evaluate(f"() => {model}.getMetadata('language_info').version") == "3"
        assert page.evaluate(f"() => {model}.dirty") is False
        lab.run_all_cells(page, timeout=120)
        page.wait_for_selector(":nth-match(.ozonav-stage, 2)", timeout=60_000)
        page.wait_for_timeout(1000)
        assert lab.kernel_execute(page, "print(view.state, len(plan))")["stdout"] == "preview 6\n"
        for index, name in ((0, "calibration"), (1, "snake")):
            s = assert_whole_map_on_screen(page, lab, index, calibration=index == 0)
            assert s["device_pixel_ratio"] == dpr
            # No site file: a guess, and the banner says so.
            assert any(b.startswith("not calibrated: robots will not follow at this scale") for b in s["banners"])
            shoot(page, f"page-{name}-dpr{dpr}")
        # The snake (500 mm) is wider than the page: a labelled page preview, not silently cut.
        s = lab.player_stats(page, 1)
        assert not s["physical"] and any("Page preview at" in b for b in s["banners"])

        # Full screen: physical scale (the guess makes this screen 508 mm wide), centred.
        press(page, "fullscreen", 1)
        page.wait_for_function("() => document.fullscreenElement === document.querySelectorAll('.ozonav-stage')[1]",
                               timeout=5_000)
        page.wait_for_timeout(500)
        s = assert_whole_map_on_screen(page, lab, 1, full=True)
        assert s["fullscreen"] and s["physical"] and s["canvas_px"][0] == 1920 * dpr
        assert s["px_per_mm"] == pytest.approx(dpr * 96 / 25.4)
        x, y, w, h = s["map_px"]
        assert w == round(500 * s["px_per_mm"]) and abs((s["canvas_px"][0] - w) / 2 - x) <= 1
        assert abs((s["canvas_px"][1] - h) / 2 - y) <= 1
        # The buttons are hidden: the keys are said below the map, clear of it.
        assert s["keys"] == "Space: start / pause · R: restart · C: calibrate · Esc: leave full screen"
        hint = page.locator(".ozonav-keys").nth(1).bounding_box()
        assert hint["y"] >= s["canvas_css"][1] + (y + h) / dpr and hint["y"] + hint["height"] <= 1080
        shoot(page, f"full-snake-dpr{dpr}")
        page.keyboard.press(" ")                       # Start, from full screen
        page.wait_for_timeout(1200)
        s = lab.player_stats(page, 1)
        assert s["state"] == "running" and s["frames"] > 5 and s["errors"] == []
        assert s["keys"] is None                        # nothing but the plan while it runs
        page.evaluate("() => document.exitFullscreen()")
        page.wait_for_timeout(300)
        assert lab.player_stats(page, 1)["keys"] is None
        assert problems == []


def test_a_too_large_map_warns_and_the_in_widget_calibration_writes_the_site_file(served, site):
    lab, url, root = served
    with lab.chromium(width=1920, height=1080) as (page, problems):
        open_and_run(lab, page, url, "screen.ipynb", 2)

        # 600 mm on a screen the guess makes 508 mm wide: the warning says what would fit.
        press(page, "fullscreen", 0)
        page.wait_for_function("() => document.fullscreenElement === document.querySelectorAll('.ozonav-stage')[0]",
                               timeout=5_000)
        page.wait_for_timeout(500)
        s = assert_whole_map_on_screen(page, lab, 0, full=True)
        warning = next(b for b in s["banners"] if b.startswith("does not fit at physical scale"))
        assert "this 12x3-tile map is 600x150 mm, the screen 508x286 mm" in warning
        assert "It fits 10x5 tiles of 50 mm" in warning and "tiles of at most 42 mm" in warning
        assert not s["physical"] and page.locator(".ozonav-banner:visible", has_text="does not fit").count() == 1
        # The plan turns back at (1, 0) without a wait: the display says so (issue 12, item 4).
        assert any(b.startswith("agent 1 turns back at (1, 0) at step 1 without a wait") for b in s["banners"])
        shoot(page, "full-too-large-dpr1")
        # C, in full screen where the buttons are hidden: back on the page with the calibration panel open.
        assert page.locator(".ozonav-calib").nth(0).is_hidden()
        page.keyboard.press("c")
        page.wait_for_function("() => document.fullscreenElement === null", timeout=5_000)
        page.wait_for_timeout(300)
        assert page.locator(".ozonav-calib").nth(0).is_visible()
        assert page.locator(".ozonav-calib").nth(0).locator(".ozonav-shape-label").all_inner_texts() == [
            "credit card: 85.60 mm wide", "100 mm"]
        press(page, "calib-cancel", 0)

        # Calibrate: drag the handle until the card box is 36 CSS px wider, then Save.
        press(page, "calibrate", 1)
        card = page.locator(".ozonav-card").nth(1)
        handle = page.locator(".ozonav-handle").nth(1)
        handle.scroll_into_view_if_needed()
        before = card.bounding_box()["width"]
        box = handle.bounding_box()
        page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
        page.mouse.down()
        page.mouse.move(box["x"] + box["width"] / 2 + 36, box["y"] + box["height"] / 2, steps=6)
        page.mouse.up()
        assert card.bounding_box()["width"] == pytest.approx(before + 36, abs=0.5)
        shoot(page, "calibration-panel-dpr1")
        press(page, "calib-save", 1)
        page.wait_for_function("() => document.querySelectorAll('.ozonav-stage')[1].ozonavStats().banners"
                               ".every((b) => !b.startsWith('not calibrated'))", timeout=10_000)
        page.wait_for_timeout(500)
        expected = (before + 36) / 85.60
        reply = lab.kernel_execute(page, "import json; print(json.dumps([calib.scale, calib.calibration_status]))")
        scale, status = json.loads(reply["stdout"])
        assert scale["source"] == "site file" and scale["calibrated"]
        assert scale["px_per_mm"] == pytest.approx(expected, rel=1e-3)
        assert status == f"saved {site}"
        saved = json.loads(site.read_text())["screen"]
        assert saved["width_px"] == 1920 and saved["width_mm"] == pytest.approx(1920 / expected, abs=0.01)

        # The calibration square now measures 100 mm at the calibrated scale, by its pixels.
        s = assert_whole_map_on_screen(page, lab, 1, calibration=True)
        assert s["physical"] and s["px_per_mm"] == pytest.approx(scale["px_per_mm"])
        m = measure_calibration(snapshot(page, 1), s["px_per_mm"], origin=s["map_px"][:2])
        assert m["square_mm"] == pytest.approx(100.0, abs=1.0 / s["px_per_mm"])
        assert m["card_mm"] == pytest.approx(85.60, abs=1.0 / s["px_per_mm"])
        assert m["ticks"] == 151 and m["ruler_mm"] == pytest.approx(150.0, abs=1.0 / s["px_per_mm"])
        shoot(page, "page-calibrated-dpr1")
        # Reused: a new display on this screen reads the site file.
        reply = lab.kernel_execute(page, "again = live.calibration(); again.measured = calib.measured; "
                                         "print(again.scale['source'])")
        assert reply["stdout"] == "site file\n"
        assert problems == []


def test_fit_to_screen_scales_the_map_to_the_page_says_so_and_toggles_back(served, site):
    lab, url, _ = served
    with lab.chromium(width=1920, height=1080) as (page, problems):
        open_and_run(lab, page, url, "small.ipynb", 2)
        fit = page.locator(".ozonav-live button[data-act=fit]").nth(0)
        # A 200 mm map fits the page at physical scale ...
        before = assert_whole_map_on_screen(page, lab, 0)
        assert before["physical"] and fit.get_attribute("aria-pressed") == "false"
        assert not any(b.startswith("Fit to screen") for b in before["banners"])
        # ... Fit to screen enlarges it to the page's width, whole, and the banner says it is a preview.
        press(page, "fit", 0)
        page.wait_for_timeout(400)
        s = assert_whole_map_on_screen(page, lab, 0)
        x, y, w, h = s["map_px"]
        assert not s["physical"] and fit.get_attribute("aria-pressed") == "true"
        assert w > before["map_px"][2] * 1.3 and (w >= s["canvas_px"][0] - 2 or h >= s["canvas_px"][1] - 2)
        pct = round(100 * w / before["map_px"][2])
        banner = next(b for b in s["banners"] if b.startswith("Fit to screen"))
        assert banner == (f"Fit to screen: shown at {pct} % of physical size, for a preview only "
                          "(robots will not follow).")
        shoot(page, "page-fit-dpr1")
        # In full screen it fills the screen; pressed again (Esc first), back to physical.
        press(page, "fullscreen", 0)
        page.wait_for_function("() => document.fullscreenElement === document.querySelectorAll('.ozonav-stage')[0]",
                               timeout=5_000)
        page.wait_for_timeout(500)
        s = assert_whole_map_on_screen(page, lab, 0, full=True)
        x, y, w, h = s["map_px"]
        assert w >= s["canvas_px"][0] - 2 or h >= s["canvas_px"][1] - 2
        shoot(page, "full-fit-dpr1")
        page.evaluate("() => document.exitFullscreen()")
        page.wait_for_timeout(400)
        press(page, "fit", 0)
        page.wait_for_timeout(400)
        s = assert_whole_map_on_screen(page, lab, 0)
        assert s["physical"] and s["map_px"] == before["map_px"] and fit.get_attribute("aria-pressed") == "false"
        # The calibration view is measured at physical scale: it has no Fit to screen.
        assert not page.locator(".ozonav-live button[data-act=fit]").nth(1).is_visible()
        assert problems == []


def test_a_calibration_saved_in_one_notebook_rescales_a_display_in_another_already_on_screen(served, site):
    lab, url, _ = served
    with lab.chromium(width=1920, height=1080) as (page, problems):
        open_and_run(lab, page, url, "other.ipynb", 1)
        assert any(b.startswith("not calibrated") for b in page.evaluate(STATS_IN, "other.ipynb")["banners"])
        # The other notebook, its own kernel, in the same browser: calibrate there.
        page.evaluate("() => window.jupyterapp.commands.execute('docmanager:open', {path: 'screen.ipynb'})")
        page.wait_for_function("() => window.jupyterapp.shell.currentWidget.context.path === 'screen.ipynb'")
        page.wait_for_function(lab.KERNEL_READY, timeout=60_000)
        lab.run_all_cells(page)
        page.wait_for_function("() => document.querySelectorAll('.ozonav-stage').length === 3", timeout=60_000)
        page.wait_for_timeout(800)
        reply = lab.kernel_execute(page, "calib.calibrate(4.2); print(calib.calibration_status)")
        assert reply["stdout"] == f"saved {site}\n" and site.is_file()
        # The first notebook's display, not re-run and not focused, now draws at the saved scale.
        page.wait_for_function("""() => { const s = (%s)('other.ipynb');
                                          return s.banners.every((b) => !b.startsWith('not calibrated')); }"""
                               % STATS_IN, timeout=10_000)
        # Back on its tab (hidden, it had no width to lay out in), the calibration view is physical
        # at the saved scale.
        page.evaluate("""() => window.jupyterapp.shell.activateById([...window.jupyterapp.shell.widgets('main')]
                            .find((w) => w.context && w.context.path === 'other.ipynb').id)""")
        page.wait_for_timeout(800)
        s = page.evaluate(STATS_IN, "other.ipynb")
        assert s["px_per_mm"] == pytest.approx(4.2, rel=1e-4) and s["physical"]   # the site file keeps 0.01 mm
        assert problems == []


def test_a_calibration_no_channel_reaches_rescales_a_display_when_its_window_gets_focus(served, site):
    """Another browser (its own profile: the robot screen's browser, a colleague's laptop) saves a
    calibration: no BroadcastChannel message and no kernel of this page hears of it. The display
    here keeps its guess until its window gets focus, then re-measures and reads the site file."""
    lab, url, _ = served
    with lab.chromium(width=1920, height=1080) as (page, problems):
        open_and_run(lab, page, url, "other.ipynb", 1)
        assert any(b.startswith("not calibrated") for b in page.evaluate(STATS_IN, "other.ipynb")["banners"])
        # The other browser: a separate context shares no channel (nor storage) with this page.
        elsewhere = page.context.browser.new_context(viewport={"width": 1920, "height": 1080})
        try:
            there = elsewhere.new_page()
            open_and_run(lab, there, url, "screen.ipynb", 2)
            reply = lab.kernel_execute(there, "calib.calibrate(4.2); print(calib.calibration_status)")
            assert reply["stdout"] == f"saved {site}\n" and site.is_file()
        finally:
            elsewhere.close()
        # Nothing told this page: after a while it still shows its guess ...
        page.wait_for_timeout(1500)
        s = page.evaluate(STATS_IN, "other.ipynb")
        assert any(b.startswith("not calibrated") for b in s["banners"]) and s["px_per_mm"] != pytest.approx(4.2)
        # ... until its window gets focus (what the browser sends when the lecturer clicks into it).
        page.evaluate("() => window.dispatchEvent(new FocusEvent('focus'))")
        page.wait_for_function("""() => { const s = (%s)('other.ipynb');
                                          return s.banners.every((b) => !b.startsWith('not calibrated')); }"""
                               % STATS_IN, timeout=10_000)
        page.wait_for_timeout(500)
        s = page.evaluate(STATS_IN, "other.ipynb")
        assert s["px_per_mm"] == pytest.approx(4.2, rel=1e-4) and s["physical"]
        assert problems == []
