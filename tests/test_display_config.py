"""Display configuration: defaults, screens and presets, site files and their errors, robot speeds."""

import json

import pytest

from ozonav.display.config import (PRESETS, TILE_RELATIVE, DisplayConfig, Screen, config_from_json, load_config, preset,
                                   robot_speeds, save_config)
from ozonav.errors import ConfigError


def test_defaults_are_the_prototype_numbers():
    c = DisplayConfig()
    assert (c.tile_mm, c.line_mm, c.wall_mm, c.bar_length_mm, c.code_radius_mm) == (50, 5, 2, 29.4, 6.5)
    assert (c.step_time_s, c.tail_s, c.code_color_s, c.code_s) == (1.62, 1.2, 0.042, 1.2)
    assert (c.stop_offset_mm, c.bar_zone_mm, c.guide_end_mm) == (10.3, 6.3, 12.5)
    assert (c.guide_bend_mm, c.guide_side_mm) == (50 / 3, 50 / 3.5)
    assert c.start_tint == (235, 255, 235) and c.goal_tint == (255, 235, 235)
    assert c.code_colors == ((255, 0, 0), (255, 255, 0), (0, 255, 255), (255, 255, 0))


def test_px_per_mm_is_the_mean_of_both_densities():
    assert PRESETS["monitor-24"].px_per_mm == pytest.approx((1920 / 527 + 1080 / 296) / 2)
    assert PRESETS["laptop-14"].px_per_mm == pytest.approx((1920 / 310 + 1080 / 174) / 2)
    assert preset("laptop-14").screen == PRESETS["laptop-14"]


def test_device_pixel_ratio_gives_css_pixels():
    s = Screen(3840, 2160, 600, 340, device_pixel_ratio=2.0)
    assert s.css_px_per_mm == pytest.approx(s.px_per_mm / 2)
    d = Screen.from_density(5.0, 1000, 500)
    assert (d.width_mm, d.height_mm, d.px_per_mm) == (200.0, 100.0, 5.0)


def test_screen_fits():
    s = Screen(1920, 1080, 527, 296)
    assert s.fits((500, 250)) and not s.fits((550, 100)) and not s.fits((100, 300))


@pytest.mark.parametrize("kwargs, word", [
    ({"tile_mm": 0}, "tile_mm"),
    ({"line_mm": "5"}, "line_mm"),
    ({"step_time_s": float("nan")}, "step_time_s"),
    ({"tile_borders": 1}, "tile_borders"),
    ({"start_tint": (235, 255)}, "start_tint"),
    ({"goal_tint": (255, 300, 0)}, "goal_tint"),
    ({"curve_radius_mm": 30}, "curve_radius_mm"),
    ({"stop_offset_mm": 25}, "stop_offset_mm"),
    ({"code_colors": ((255, 0, 0), (255, 0, 0))}, "code_colors"),
    ({"code_colors": ((255, 0, 0), (0, 255, 0), (255, 0, 0))}, "code_colors"),  # repeats around the loop
])
def test_bad_values_raise_config_error_naming_the_field(kwargs, word):
    with pytest.raises(ConfigError, match=word):
        DisplayConfig(**kwargs)


def test_bad_screen_values():
    with pytest.raises(ConfigError, match="width_px"):
        Screen(1920.5, 1080, 527, 296)
    with pytest.raises(ConfigError, match="height_mm"):
        Screen(1920, 1080, 527, 0)


def test_robot_speeds_follow_the_display():
    c = DisplayConfig()
    speeds = robot_speeds(c)
    assert speeds["black"] == pytest.approx(50 / 1.62, abs=0.01)
    assert speeds["red"] > speeds["black"] > speeds["blue"] > speeds["white"]
    assert speeds["blue"] / speeds["black"] == pytest.approx(23 / 30, abs=1e-3)
    # A slower display makes a slower robot program.
    slow = robot_speeds(DisplayConfig(step_time_s=3.24))
    assert slow["black"] == pytest.approx(speeds["black"] / 2, abs=0.01)
    assert robot_speeds(DisplayConfig(tile_mm=52))["black"] == pytest.approx(52 / 1.62, abs=0.01)


def test_site_file_round_trip(tmp_path):
    c = DisplayConfig(tile_mm=52, tile_borders=True, screen=PRESETS["laptop-14"], fast_color=(255, 0, 255))
    path = tmp_path / "site.json"
    save_config(c, path)
    assert load_config(path) == c


def test_site_file_with_few_keys_preset_and_hex_colors(tmp_path):
    path = tmp_path / "site.json"
    path.write_text(json.dumps({"screen": "laptop-14", "tile_mm": 52, "slow_color": "#0000ff",
                                "code_colors": ["#ff0000", [255, 255, 0], "#00ffff", [255, 255, 0]]}))
    c = load_config(path)
    assert c.tile_mm == 52 and c.screen == PRESETS["laptop-14"] and c.slow_color == (0, 0, 255)
    assert c.line_mm == 5.0  # untouched fields keep their defaults
    d = config_from_json({"screen": {"px_per_mm": 4, "width_px": 800, "height_px": 600}})
    assert d.screen.px_per_mm == 4 and d.screen.width_mm == 200


@pytest.mark.parametrize("data, words", [
    ({"tile": 50}, ["site.json", "'tile'"]),
    ({"tile_mm": "big"}, ["site.json", "tile_mm"]),
    ({"screen": "tv-99"}, ["site.json", "tv-99"]),
    ({"screen": {"width_px": 1920, "diagonal": 24}}, ["site.json", "diagonal"]),
    ({"screen": {"width_px": -3}}, ["site.json", "width_px"]),
    ({"screen": {"px_per_mm": 4, "width_mm": 300}}, ["site.json", "px_per_mm"]),
    ({"wall_color": "#12345"}, ["site.json", "wall_color"]),
    ({"code_colors": "red"}, ["site.json", "code_colors"]),
    ([1, 2], ["site.json", "object"]),
])
def test_site_file_errors_name_file_and_key(tmp_path, data, words):
    path = tmp_path / "site.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ConfigError) as info:
        load_config(path)
    for word in words:
        assert word in str(info.value)


def test_site_file_not_json_names_the_line(tmp_path):
    path = tmp_path / "site.json"
    path.write_text('{\n  "tile_mm": 50,\n  oops\n}')
    with pytest.raises(ConfigError, match=r"site.json:3: not valid JSON"):
        load_config(path)
    with pytest.raises(ConfigError, match="no such configuration file"):
        load_config(tmp_path / "missing.json")


def test_unknown_preset():
    with pytest.raises(ConfigError, match="monitor-24"):
        preset("cinema")


def test_the_prototype_profile_is_its_own_screen():
    c = preset("monitor-24", "prototype")
    assert (c.tile_mm, c.tile_borders, c.border_mm, c.border_color, c.preview_mm) == (52, True, 0.5, (150, 150, 150), 1.6)
    assert c.guide_bend_mm == pytest.approx(52 / 3) and c.stop_offset_mm == pytest.approx(10.3 * 52 / 50)
    assert preset("monitor-24") == DisplayConfig()
    assert config_from_json({"profile": "prototype", "tile_borders": False}) == c.replace(tile_borders=False)
    with pytest.raises(ConfigError, match="site.json: profile: unknown profile 'proto'; known: thesis, prototype"):
        config_from_json({"profile": "proto"}, source="site.json")
    with pytest.raises(ConfigError, match="guide_end_mm=20 < guide_bend_mm"):
        DisplayConfig(guide_end_mm=20)


def test_sizes_follow_the_tile_unless_set():
    c = DisplayConfig(tile_mm=40)
    assert (c.curve_radius_mm, c.bar_length_mm) == (20.0, 23.52) and c.code_radius_mm == pytest.approx(5.2)
    for name, at_50 in TILE_RELATIVE.items():             # every tile-relative size, 40/50 of its own
        assert getattr(c, name) == pytest.approx(at_50 * 40 / 50), name
        assert getattr(DisplayConfig(), name) == at_50, name
    assert c.bar_width_mm == c.line_mm == 5.0
    assert DisplayConfig(tile_mm=40, line_mm=4).bar_width_mm == 4
    # Explicit sizes stay as given; on the prototype's tile the derived ones are its numbers.
    assert DisplayConfig(tile_mm=40, curve_radius_mm=15).curve_radius_mm == 15
    assert DisplayConfig() == DisplayConfig(curve_radius_mm=25.0, code_radius_mm=6.5)
    assert DisplayConfig(tile_mm=80).replace(tile_mm=40) == c
    assert DisplayConfig(tile_mm=80, guide_side_mm=9).replace(tile_mm=40).guide_side_mm == 9


def test_a_bad_combination_names_the_field_and_the_fix_in_one_line():
    with pytest.raises(ConfigError) as info:
        DisplayConfig(tile_mm=30, curve_radius_mm=25)
    message = str(info.value)
    assert "\n" not in message and "curve_radius_mm=25" in message and "half a tile (15 mm)" in message
    assert "leave curve_radius_mm unset" in message
    with pytest.raises(ConfigError, match="tile_mm=8 is less than twice line_mm=5: use tile_mm >= 10"):
        DisplayConfig(tile_mm=8)


def test_a_site_file_keeps_derived_sizes_following_the_tile(tmp_path):
    path = tmp_path / "site.json"
    path.write_text(json.dumps({"tile_mm": 40}))
    assert load_config(path).curve_radius_mm == 20
    c = DisplayConfig(tile_mm=40, guide_side_mm=7)
    short = c.to_json(derived=False)
    assert "curve_radius_mm" not in short and short["guide_side_mm"] == 7
    assert config_from_json(short) == c and config_from_json(c.to_json()) == c
