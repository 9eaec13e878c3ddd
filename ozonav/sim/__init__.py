"""Virtual Ozobots: robots that sense the display scene, drive on it, and fail as real ones do.

>>> from ozonav.sim import simulate, thesis_program, default_behaviour
"""

from .behaviours import Bot, ProgramError, default_behaviour, run_program, thesis_program
from .robot import NOISE_LEVELS, Noise, Robot, RobotSpec
from .run import FAILURE_CLASSES, Experiment, RunResult, run_once, simulate
from .sensing import COLORS, SceneIndex

__all__ = ["simulate", "run_once", "Experiment", "RunResult", "FAILURE_CLASSES", "Robot", "RobotSpec", "Noise",
           "NOISE_LEVELS", "Bot", "ProgramError", "default_behaviour", "thesis_program", "run_program", "COLORS",
           "SceneIndex"]
