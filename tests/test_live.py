"""The live display without a browser: what the player receives, and the Start/Pause/Restart state.

The drawing itself runs in the browser; tests/test_browser.py checks it there.
"""

import json
import math

import numpy as np
import pytest
import traitlets
from ipywidgets.widgets.widget import _remove_buffers

from ozonav.display.config import DisplayConfig, Screen
from ozonav.display.geometry import Circle, Polygon, Polyline
from ozonav.display.live import CALIBRATION_NOTE, KINDS, RobotDisplay, calibration, encode_timeline, is_code, plan_warnings, show
from ozonav.display.scene import scene_at, timeline
from ozonav.grid import Grid, Instance, wall

# A 3x2 map with a wall; agent 1 waits on (1, 0) and goes back the way it came (a U-turn code);
# agent 2 waits for it to leave, then drives round the wall (two turns: curves, bars).
INSTANCE = Instance(Grid(3, 2, walls={wall((1, 1), (2, 1))}), starts=[(0, 0), (2, 1)], goals=[(0, 0), (1, 1)])
PLAN = [[(0, 0), (1, 0), (1, 0), (1, 0), (0, 0)], [(2, 1), (2, 1), (2, 1), (2, 1), (2, 0), (1, 0), (1, 1)]]


def decode(data):
    """The player's view of the payload, item by item (what live.js reads from the arrays)."""
    arrays = {key: np.frombuffer(data[key], dtype) for key, dtype in [
        ("kind", np.uint8), ("color", np.uint16), ("layer", np.uint16), ("width", np.float32), ("caps", np.uint8),
        ("t_on", np.float64), ("t_off", np.float64), ("code", np.uint8), ("start", np.uint32),
        ("coords", np.float32)]}
    n = len(arrays["kind"])
    assert len(arrays["start"]) == n + 1
    for name in ("color", "layer", "width", "caps", "t_on", "t_off", "code"):
        assert len(arrays[name]) == n, name
    for i in range(n):
        yield {"kind": KINDS[arrays["kind"][i]].__name__, "color": data["palette"][arrays["color"][i]],
               "layer": data["layers"][arrays["layer"][i]], "width": float(arrays["width"][i]),
               "caps": bool(arrays["caps"][i]),
               "t_on": float(arrays["t_on"][i]), "t_off": float(arrays["t_off"][i]),
               "code": bool(arrays["code"][i]),
               "coords": arrays["coords"][arrays["start"][i]:arrays["start"][i + 1]].tolist()}


def numbers(shape):
    if isinstance(shape, Circle):
        return [*shape.center, shape.radius]
    return [v for point in shape.points for v in point]


@pytest.fixture(scope="module")
def tl():
    return timeline(INSTANCE, PLAN, DisplayConfig(), version=3)


def test_every_item_arrives_in_draw_order_with_its_shape_color_and_window(tl):
    received = list(decode(encode_timeline(tl)))
    assert len(received) == len(tl.items)
    for got, item in zip(received, tl.items):
        assert got["kind"] == type(item.shape).__name__
        assert got["color"] == "#%02x%02x%02x" % item.shape.color
        assert got["layer"] == item.layer
        assert (got["t_on"], got["t_off"]) == (item.t_on, item.t_off)   # float64: exact, inf kept
        assert got["coords"] == pytest.approx(numbers(item.shape), abs=1e-4)
        if isinstance(item.shape, Polyline):
            assert got["width"] == pytest.approx(item.shape.width)
            assert got["caps"] == item.shape.round_caps


def test_curve_pieces_arrive_with_their_round_caps(tl):
    received = list(decode(encode_timeline(tl)))
    assert any(r["caps"] for r in received) and not all(r["caps"] for r in received if r["kind"] == "Polyline")


def test_the_map_layer_stays_visible_forever_and_the_preview_ends_at_start(tl):
    received = list(decode(encode_timeline(tl)))
    assert all(r["t_on"] == -math.inf and r["t_off"] == math.inf for r in received if r["layer"] == "map")
    previews = [r for r in received if r["layer"] == "preview"]
    assert len(previews) == 2 and all(r["t_off"] == 0.0 for r in previews)


def test_selecting_items_by_window_on_the_received_data_gives_scene_at(tl):
    # The player's whole rule, replayed on what it receives: visible when t_on <= t < t_off.
    received = list(decode(encode_timeline(tl)))
    for t in (-1.0, 0.0, 0.8, 1.62, 3.5, 4.0, tl.duration + 1):
        shown = [i for i, r in enumerate(received) if r["t_on"] <= t < r["t_off"]]
        assert [tl.items[i].shape for i in shown] == scene_at(tl, t)


def test_only_the_u_turn_code_circles_are_flagged_for_timing(tl):
    received = list(decode(encode_timeline(tl)))
    flagged = [r for r in received if r["code"]]
    # Agent 1 waits on (1, 0) from step 1 to step 3 and then goes back the way it came: the code
    # flashes on that tile's middle, inside the wait, in the color loop, 50 ms per color.
    step, loop = tl.config.step_time_s, ["#%02x%02x%02x" % c for c in tl.config.code_colors]
    assert flagged and all(r["kind"] == "Circle" for r in flagged)
    code = sorted(flagged, key=lambda r: r["t_on"])
    assert {tuple(r["coords"][:2]) for r in code} == {(75.0, 25.0)} and len(code) > len(loop)
    assert step <= code[0]["t_on"] and code[-1]["t_off"] <= 3 * step + 1e-9
    assert [r["color"] for r in code] == [loop[k % len(loop)] for k in range(len(code))]
    assert all(r["t_off"] - r["t_on"] == pytest.approx(tl.config.code_color_s) for r in code[:-1])
    # A start/goal dot or a round cap is never mistaken for the code.
    assert not any(is_code(item, tl.config) for item in tl.items if item.layer != "plan")


def test_the_payload_travels_as_binary_buffers_not_json_lists(tl):
    view = RobotDisplay(timeline=tl)
    _, paths, buffers = _remove_buffers(view.get_state())
    assert ["scene", "coords"] in paths and ["scene", "t_on"] in paths
    assert sum(len(b) for b in buffers) == sum(len(view.scene[p[1]]) for p in paths if p[0] == "scene")


def test_the_scale_is_the_configured_screen_density_until_the_browser_reports_its_screen(tmp_path):
    config = DisplayConfig(screen=Screen(3840, 2160, 527, 296, 2.0))
    view = RobotDisplay(INSTANCE, PLAN, config=config, site=tmp_path / "site.json")
    assert view.scale["px_per_mm"] == pytest.approx(config.screen.px_per_mm)
    assert view.scale["source"] == "configured" and view.scale["calibrated"]
    assert view.scene["size_mm"] == [150.0, 100.0]
    # The same screen reported by the browser (CSS px times dpr): still the configured scale.
    view.measured = {"screen": [1920, 1080], "dpr": 2.0}
    assert view.scale["source"] == "configured" and view.scale["fit"]["fits"]
    # Another screen: the configuration does not describe it, so the display guesses and says so.
    view.measured = {"screen": [1920, 1080], "dpr": 1.0}
    assert view.scale["source"] == "guess" and not view.scale["calibrated"]
    assert view.scale["note"].startswith("not calibrated: robots will not follow at this scale")
    assert "3840x2160" in view.scale["note"]


def test_the_default_screen_is_no_measurement_and_a_site_file_comes_first(tmp_path):
    site = tmp_path / "site.json"
    view = RobotDisplay(INSTANCE, PLAN, site=site)
    view.measured = {"screen": [1920, 1080], "dpr": 1.0}
    assert view.scale["source"] == "guess" and view.scale["px_per_mm"] == pytest.approx(96 / 25.4)
    view.calibrate(4.0)                                # what the widget's Save button sends
    assert view.calibration_status == f"saved {site}"
    assert view.scale == {**view.scale, "source": "site file", "calibrated": True, "px_per_mm": 4.0}
    saved = json.loads(site.read_text())
    assert saved["screen"] == {"width_px": 1920, "height_px": 1080, "width_mm": 480.0, "height_mm": 270.0,
                               "device_pixel_ratio": 1.0}
    # Reused: a new display on this screen reads it, even over a configured screen.
    again = RobotDisplay(INSTANCE, PLAN, site=site, config=DisplayConfig(screen=Screen.from_density(7.0)))
    again.measured = {"screen": [1920, 1080], "dpr": 1.0}
    assert again.scale["px_per_mm"] == 4.0 and again.scale["source"] == "site file"
    # Other settings in the site file survive a new calibration.
    site.write_text(json.dumps({**saved, "tile_mm": 52}))
    view.calibrate(4.2)
    assert json.loads(site.read_text())["tile_mm"] == 52


def test_a_calibration_rescales_the_other_displays_on_screen_at_once(tmp_path):
    site = tmp_path / "site.json"
    views = [RobotDisplay(INSTANCE, PLAN, site=site) for _ in range(3)] + [calibration(site=site)]
    elsewhere = RobotDisplay(INSTANCE, PLAN, site=tmp_path / "other.json")
    closed = RobotDisplay(INSTANCE, PLAN, site=site)
    for view in views + [elsewhere, closed]:
        view.measured = {"screen": [1920, 1080], "dpr": 1.0}
    closed.close()
    views[0].calibrate(4.0)
    # Every display still shown on this site file now draws at the saved scale, without re-measuring;
    # the calibration view is redrawn at it.
    assert [v.scale["source"] for v in views] == ["site file"] * 4
    assert all(v.scale["px_per_mm"] == 4.0 and v.scale["calibrated"] for v in views)
    assert views[3].config.screen.px_per_mm == pytest.approx(4.0)
    assert elsewhere.scale["source"] == "guess" and closed.scale["source"] == "guess"


def test_a_bad_calibration_or_a_broken_site_file_is_said_not_raised(tmp_path):
    site = tmp_path / "site.json"
    view = RobotDisplay(INSTANCE, PLAN, site=site)
    view.calibrate(4.0)
    assert view.calibration_status.startswith("not saved: ") and "screen" in view.calibration_status
    view.measured = {"screen": [1920, 1080], "dpr": 1.0}
    view.calibrate(-1)
    assert "positive" in view.calibration_status and not site.exists()
    site.write_text("{oops")
    view.measured = {"screen": [1920, 1081], "dpr": 1.0}
    assert view.scale["source"] == "guess" and "site file not used" in view.scale["note"]


def test_a_map_too_large_for_the_screen_gets_advice():
    snake = Instance(Grid(10, 2), starts=[], goals=[])
    view = RobotDisplay(snake, [], site="/nonexistent/site.json")
    view.measured = {"screen": [1280, 800], "dpr": 2.0}
    assert view.scale["px_per_mm"] == pytest.approx(2 * 96 / 25.4)
    fit = view.scale["fit"]
    assert not fit["fits"] and "this 10x2-tile map is 500x100 mm, the screen 339x212 mm" in fit["message"]
    assert "fits 6x4 tiles of 50 mm" in fit["message"] and "tiles of at most 33 mm" in fit["message"]


def test_the_display_warns_of_a_turn_back_without_a_wait():
    corridor_like = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(0, 0)])
    view = RobotDisplay(corridor_like, [[(0, 0), (1, 0), (0, 0)]])
    assert view.warnings == [plan_warnings([[(0, 0), (1, 0), (0, 0)]])[0]]
    assert "agent 1 turns back at (1, 0) at step 1 without a wait" in view.warnings[0]
    assert RobotDisplay(corridor_like, [[(0, 0), (1, 0), (1, 0), (0, 0)]]).warnings == []


def test_start_pause_restart_and_seek_follow_the_states():
    view = show(INSTANCE, PLAN)
    assert (view.state, view.time) == ("preview", 0.0)
    view.start()
    assert (view.state, view.time) == ("running", 0.0)
    with pytest.raises(RuntimeError, match="pause"):
        view.seek(1.0)
    view.pause()
    assert view.state == "paused"
    view.seek(2.5)
    assert (view.state, view.time) == ("paused", 2.5)
    view.start()                      # resumes where it was paused
    assert (view.state, view.time) == ("running", 2.5)
    view.restart()
    assert (view.state, view.time) == ("preview", 0.0)
    view.seek(0.5)                    # scrubbing from the preview pauses there
    assert (view.state, view.time) == ("paused", 0.5)


def test_seek_outside_the_plan_and_unknown_states_are_refused():
    view = show(INSTANCE, PLAN)
    with pytest.raises(ValueError, match="outside the plan"):
        view.seek(view.duration + 1)
    with pytest.raises(ValueError, match="outside the plan"):
        view.seek(float("nan"))
    with pytest.raises(traitlets.TraitError, match="state must be one of"):
        view.state = "stopped"


def test_a_timeline_carries_its_config_and_the_calibration_view_is_still():
    tl = timeline(INSTANCE, PLAN, DisplayConfig(), version=2)
    assert RobotDisplay(timeline=tl).config is tl.config
    with pytest.raises(ValueError, match="either timeline= or config="):
        RobotDisplay(timeline=tl, config=DisplayConfig(step_time_s=2.0))
    with pytest.raises(TypeError, match="instance and a plan"):
        RobotDisplay()
    view = calibration()
    received = list(decode(view.scene))
    assert view.duration == 0.0 and all(r["layer"] == "map" for r in received)
    # The picture has no text: the caption above it names what to measure and the red dot.
    assert view.notes == [CALIBRATION_NOTE] and RobotDisplay(timeline=tl).notes == []
    assert all(w in CALIBRATION_NOTE for w in ("100 mm", "85.60 mm", "150 mm", "red dot", "U-turn code"))
    # The 100 mm square is there, as drawn by the calibration shapes (not by the player).
    square = received[0]["coords"]
    assert max(square[0::2]) - min(square[0::2]) == pytest.approx(100.0, abs=1 / view.scale["px_per_mm"])
    # Reported at another scale, the view is redrawn with its lines on that screen's pixels.
    view.measured = {"screen": [1920, 1080], "dpr": 1.0}
    assert view.config.screen.px_per_mm == pytest.approx(96 / 25.4)


def test_every_scene_shape_kind_can_be_sent():
    assert set(KINDS) == {Polyline, Circle, Polygon}
    for version in (0, 1, 2, 3):
        kinds = {r["kind"] for r in decode(RobotDisplay(INSTANCE, PLAN, version=version).scene)}
        assert "Polygon" in kinds and "Polyline" in kinds
