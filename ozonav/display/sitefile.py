"""Site configuration files: a JSON object of the :class:`~ozonav.display.config.DisplayConfig`
fields that differ from the defaults, optionally on a named profile (``{"profile": "prototype"}``).

>>> config_from_json({"screen": "laptop-14", "tile_mm": 52}).tile_mm
52
"""

from __future__ import annotations

import json
import re
from dataclasses import fields
from pathlib import Path as FilePath

from ..errors import ConfigError
from ..files import read_json, write_text
from .config import PRESETS, PROFILES, RGB, DisplayConfig, Screen, _check_color


def config_from_json(data: object, *, source: object = "<config>") -> DisplayConfig:
    """A configuration from a site-file object; missing fields keep their defaults.

    >>> config_from_json({"screen": "laptop-14", "tile_mm": 52}).tile_mm
    52
    >>> config_from_json({"tile": 52}, source="site.json")
    Traceback (most recent call last):
    ozonav.errors.ConfigError: site.json: unknown key 'tile'
    """
    if not isinstance(data, dict):
        raise ConfigError("expected a JSON object of configuration fields", path=source)
    known = {f.name for f in fields(DisplayConfig) if f.init}
    values = {}
    if "profile" in data:    # a named profile's fields first, the file's own after them
        if data["profile"] not in PROFILES:
            raise ConfigError(f"profile: unknown profile {data['profile']!r}; known: {', '.join(PROFILES)}",
                              path=source)
        values.update(PROFILES[data["profile"]])
        data = {k: v for k, v in data.items() if k != "profile"}
    for key, value in data.items():
        if key not in known:
            raise ConfigError(f"unknown key {key!r}", path=source)
        if key == "screen":
            value = _screen_from_json(value, source)
        elif key.endswith(("_color", "_tint")):
            value = _color_from_json(key, value, source)
        elif key == "code_colors":
            if not isinstance(value, list):
                raise ConfigError("code_colors: expected a list of colors", path=source)
            value = tuple(_color_from_json(key, c, source) for c in value)
        values[key] = value
    try:
        return DisplayConfig(**values)
    except ConfigError as e:
        raise e.at(source) from None


def load_config(file: str | FilePath) -> DisplayConfig:
    """Read a site configuration file (JSON)."""
    return config_from_json(read_json(file, ConfigError, "configuration"), source=file)


def save_config(config: DisplayConfig, file: str | FilePath) -> None:
    """Write every field of ``config`` as a site file that :func:`load_config` reads back."""
    write_text(file, json.dumps(config.to_json(), indent=2) + "\n", ConfigError, "configuration")


def _screen_from_json(value: object, source: object) -> Screen:
    if isinstance(value, str):
        if value not in PRESETS:
            raise ConfigError(f"screen: unknown preset {value!r}; known: {', '.join(PRESETS)}", path=source)
        return PRESETS[value]
    if not isinstance(value, dict):
        raise ConfigError("screen: expected a preset name or an object", path=source)
    known = {f.name for f in fields(Screen)} | {"px_per_mm"}
    for key in value:
        if key not in known:
            raise ConfigError(f"screen: unknown key {key!r}", path=source)
    try:
        if "px_per_mm" in value:
            if "width_mm" in value or "height_mm" in value:
                raise ConfigError("screen: give px_per_mm or width_mm/height_mm, not both")
            rest = {k: v for k, v in value.items() if k in ("width_px", "height_px")}
            return Screen.from_density(value["px_per_mm"], **rest,
                                       device_pixel_ratio=value.get("device_pixel_ratio", 1.0))
        return Screen(**value)
    except ConfigError as e:
        raise ConfigError(f"screen: {e.message}", path=source) from None


def _color_from_json(key: str, value: object, source: object) -> RGB:
    if isinstance(value, str) and re.fullmatch(r"#[0-9a-fA-F]{6}", value):   # not "#+1+2+3"
        return (int(value[1:3], 16), int(value[3:5], 16), int(value[5:7], 16))
    try:
        return _check_color(key, tuple(value) if isinstance(value, list) else value)
    except ConfigError as e:
        raise e.at(source) from None
