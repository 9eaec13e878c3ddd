"""Virtual Ozobots: robots that sense the display scene, drive on it, and fail as real ones do.

- :mod:`ozonav.sim.sensing`: the display timeline as a fast color query (no geometry of its own).
- :mod:`ozonav.sim.robot`: a differential-drive Ozobot, its sensors and line-following firmware.
- :mod:`ozonav.sim.noise`: its seeded imperfections (:data:`NOISE_LEVELS`).
- :mod:`ozonav.sim.behaviours`: the default behaviour and programs from OzoBlockly primitives,
  among them the thesis program (Algorithms 4-5).
- :mod:`ozonav.sim.run`: runs of a plan (:class:`RunOptions`, :func:`run_once`, :func:`simulate`).
- :mod:`ozonav.sim.failures`: the thesis failure classes; :mod:`ozonav.sim.contacts`: touches and
  severe collisions.
- :mod:`ozonav.sim.experiments`: thesis Table 5.3 (its plans run many times, side by side).
- :mod:`ozonav.sim.view`: the robots on the display (ipycanvas, matplotlib, GIF).

>>> from ozonav.grid import Grid, Instance
>>> from ozonav.sim import simulate
>>> corridor = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
>>> simulate(corridor, [[(0, 0), (1, 0), (2, 0)]], version=3, runs=2, noise="none").successes
2
"""

from .behaviours import Bot, ProgramError, default_behaviour, run_program, thesis_program
from .experiments import thesis_experiment, thesis_table
from .failures import FAILURE_CLASSES
from .noise import NOISE_LEVELS, Noise
from .robot import Robot, RobotSpec
from .run import Experiment, RunOptions, RunResult, run_once, simulate
from .sensing import COLORS, SceneIndex

__all__ = ["simulate", "run_once", "RunOptions", "thesis_experiment", "thesis_table", "Experiment", "RunResult", "FAILURE_CLASSES", "Robot",
           "RobotSpec", "Noise", "NOISE_LEVELS", "Bot", "ProgramError", "default_behaviour", "thesis_program",
           "run_program", "COLORS", "SceneIndex"]


def __getattr__(name: str):
    """``THESIS_TABLE_5_3``: :func:`thesis_table`, read when asked (the name used before it was a file)."""
    if name == "THESIS_TABLE_5_3":
        return thesis_table()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
