"""The live display in a real browser: JupyterLab in headless Chromium, driven by Playwright.

One test, one server, one browser (starting them is most of its time): it runs a generated
notebook that shows a small plan, then checks that the view renders what the scene says, that
Start animates on a clock running at real speed, that Pause and seeking show the scene at the
chosen time, that Full screen enters, and that the browser logged no error.

Needs the system's Chromium (``/usr/bin/chromium``, Debian package ``chromium``; never a
downloaded browser). Without it the test skips, unless ``OZONAV_REQUIRE_BROWSER=1`` (CI) makes
that a failure.
"""

import base64
import io
import time

import pytest

from pixels import measure_calibration


# A 3x2 map with a wall; agent 1 waits on (1, 0) and comes back (U-turn code); agent 2 waits,
# then drives round the wall (two turns).
# The notebook runs this; the test runs it too, to know what each pixel must show.
SCENE = """\
from ozonav.grid import Grid, Instance, wall
from ozonav.display.config import DisplayConfig, Screen
instance = Instance(Grid(3, 2, walls={wall((1, 1), (2, 1))}), starts=[(0, 0), (2, 1)], goals=[(0, 0), (1, 1)])
plan = [[(0, 0), (1, 0), (1, 0), (1, 0), (0, 0)], [(2, 1), (2, 1), (2, 1), (2, 1), (2, 0), (1, 0), (1, 1)]]
config = DisplayConfig(screen=Screen.from_density(4.0, 1920, 1080))   # the test browser's screen
"""
CELL = SCENE + """\
from ozonav.display.live import RobotDisplay
view = RobotDisplay(instance, plan, config=config, version=3)
view
"""


CALIBRATION = """\
from ozonav.display.live import calibration
calibration(config)
"""

# The pixels of a player's canvas, as a PNG.
SNAPSHOT = "(i) => document.querySelectorAll('.ozonav-canvas')[i].toDataURL('image/png')"


def snapshot(page, index: int = 0):
    from PIL import Image

    data = page.evaluate(SNAPSHOT, index).split(",", 1)[1]
    return Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB")


def agreement(image, t: float) -> float:
    """The fraction of the canvas's pixels that have the color of the PNG render of the scene at t.

    Both paint a pixel when its centre is inside a shape (``covers``, which the simulated robots
    use too), so they must agree; a hair of tolerance is left for float32 coordinates.
    """
    import numpy as np
    from ozonav.display.raster import render_image

    ns = {}
    exec(SCENE, ns)
    got, want = np.asarray(image), np.asarray(render_image(timeline(ns), t))
    assert got.shape == want.shape, (got.shape, want.shape)
    return float((got == want).all(axis=2).mean())


def only_scene_colors(image) -> bool:
    """Whether every pixel has a color of some scene item or the white background: no
    anti-aliased blend a robot could misread."""
    ns = {}
    exec(SCENE, ns)
    colors = {item.shape.color for item in timeline(ns).items} | {(255, 255, 255)}
    return {color for _, color in image.getcolors(maxcolors=1 << 16)} <= colors


def timeline(ns):
    from ozonav.display.scene import timeline as make

    return make(ns["instance"], ns["plan"], ns["config"], 3)


def test_the_live_display_in_jupyterlab(tmp_path, lab):
    import os
    from pathlib import Path
    Path(os.environ["OZONAV_SITE"]).unlink(missing_ok=True)   # the configured screen, not a site file
    lab.write_notebook(tmp_path / "live.ipynb", [CELL, CALIBRATION])
    with lab.jupyter_lab(tmp_path) as url, lab.chromium(width=1920, height=1080) as (page, problems):
        lab.open_notebook(page, url, "live.ipynb")
        lab.run_all_cells(page)
        page.wait_for_selector(":nth-match(.ozonav-stage canvas, 2)", timeout=30_000)
        page.wait_for_timeout(300)

        # Renders: the preview is the scene at t < 0 (map and arrows), pixel for pixel.
        size = page.evaluate("() => [document.querySelector('.ozonav-canvas').width, document.querySelector('.ozonav-canvas').height]")
        assert size == [600, 400]                       # 150 x 100 mm at 4 px/mm
        preview = snapshot(page)
        assert len(preview.getcolors()) > 3             # not blank: tints, walls, arrows
        assert only_scene_colors(preview)
        assert agreement(preview, -1.0) > 0.9999

        # Start animates, on the wall clock.
        page.click(".ozonav-live button[data-act=start]")
        page.wait_for_timeout(700)
        first = snapshot(page)
        t1, w1 = lab.player_stats(page)["t"], time.monotonic()
        page.wait_for_timeout(1500)
        t2, w2 = lab.player_stats(page)["t"], time.monotonic()
        second = snapshot(page)
        assert first.tobytes() != second.tobytes()     # the lines moved
        assert only_scene_colors(first) and only_scene_colors(second)
        assert abs((t2 - t1) - (w2 - w1)) < 0.25, (t2 - t1, w2 - w1)
        stats = lab.player_stats(page)
        assert stats["frames"] > 10 and stats["errors"] == []

        # The kernel hears the state and the player's figures.
        reply = lab.kernel_execute(page, "import time; time.sleep(1.2); print(view.state, view.stats.get('frames', 0) > 0)")
        assert reply == {"status": "ok", "stdout": "running True\n"}

        # Pause freezes the clock; seeking from Python shows the scene at that time.
        page.click(".ozonav-live button[data-act=pause]")
        page.wait_for_timeout(300)
        frozen = lab.player_stats(page)["t"]
        page.wait_for_timeout(400)
        assert lab.player_stats(page)["t"] == frozen
        for t in (1.0, 4.5, 8.6):                       # a moving head; the U-turn code; a curve
            lab.kernel_execute(page, f"view.seek({t})")
            page.wait_for_timeout(300)
            assert agreement(snapshot(page), t) > 0.9999, t

        # The slider scrubs while paused; Restart goes back to the preview.
        page.evaluate("""() => { const s = document.querySelector('.ozonav-slider');
                                 s.value = '2.5'; s.dispatchEvent(new Event('input')); }""")
        page.wait_for_timeout(300)
        assert lab.player_stats(page)["t"] == 2.5
        assert lab.kernel_execute(page, "print(view.state, view.time)")["stdout"] == "paused 2.5\n"
        page.click(".ozonav-live button[data-act=restart]")
        page.wait_for_timeout(300)
        assert lab.player_stats(page)["state"] == "preview"
        assert snapshot(page).tobytes() == preview.tobytes()
        lab.kernel_execute(page, "view.request_stats()")     # figures on demand, not only while running
        page.wait_for_timeout(500)
        assert lab.kernel_execute(page, "print(view.stats['state'])")["stdout"] == "preview\n"

        # The calibration view: the 100 mm square measures 100 mm at the configured 4 px/mm
        # (centre to centre of its sides), the card outline 85.60 mm, the ruler 150 mm in 151 ticks.
        square = snapshot(page, 1)
        assert square.size == (880, 600)                # 220 x 150 mm
        m = measure_calibration(square, 4.0)
        assert m["square_mm"] == pytest.approx(100.0, abs=0.3) and m["card_mm"] == pytest.approx(85.6, abs=0.3)
        assert m["ticks"] == 151 and m["ruler_mm"] == pytest.approx(150.0, abs=0.3)
        # The configured screen is this one: calibrated, so no warning over the map; the calibration
        # view names its shapes.
        from ozonav.display.live import CALIBRATION_NOTE
        assert lab.player_stats(page, 1)["banners"] == [CALIBRATION_NOTE] and lab.player_stats(page)["banners"] == []

        # Full screen: the stage alone, sized to the screen, map centred at the same scale.
        page.click(".ozonav-live button[data-act=fullscreen]")
        page.wait_for_function("() => document.fullscreenElement === document.querySelector('.ozonav-stage')",
                               timeout=5_000)
        page.wait_for_timeout(300)
        full = page.evaluate("() => [document.querySelector('.ozonav-canvas').width, innerWidth * devicePixelRatio]")
        assert full[0] == full[1]
        assert lab.player_stats(page)["fullscreen"] is True

        assert problems == []
