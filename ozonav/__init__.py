"""OzoNav: multi-agent path finding for teaching, displayed to Ozobot Evo robots (ESO-Nav).

Import what you need from here::

    from ozonav import maps, cbs, check_plan
"""

from .errors import (ConfigError, InstanceError, InvalidPlanError, MapFormatError, OzonavError,
                     PlanError)
from .grid import Grid, Instance
from .plan import fuel, makespan, read_plan, sum_of_costs, write_plan
from .types import Cell, Path, Plan

__version__ = "0.1.0"
