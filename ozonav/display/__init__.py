"""The ESO-Nav display: configuration in mm, the scene timeline, PNG renders and the maneuver report.

``scene.timeline`` is the one source of truth; ``raster`` (Pillow, matplotlib) and the live player
draw its items, the simulator senses them::

    from ozonav.display import DisplayConfig, timeline, scene_at, color_at
"""

from .config import DisplayConfig, Screen, load_config, preset, robot_speeds, save_config
from .scene import Item, Timeline, Version4, cell_center, classify_color, color_at, scene_at, timeline
from .version4 import RECOMMENDED_PROGRAM, RECOMMENDED_VERSION

__all__ = ["DisplayConfig", "Screen", "load_config", "save_config", "preset", "robot_speeds",
           "Item", "Timeline", "Version4", "timeline", "scene_at", "color_at", "classify_color", "cell_center",
           "RECOMMENDED_VERSION", "RECOMMENDED_PROGRAM"]
