"""OzoNav: multi-agent path finding for teaching, displayed to Ozobot Evo robots (ESO-Nav).

The core names are here; the rest lives in its module::

    from ozonav import Instance, read_plan, sum_of_costs
    from ozonav import maps
    from ozonav.solvers.cbs import cbs
    from ozonav.validate import check_plan
"""

from .errors import (ConfigError, InstanceError, InvalidPlanError, MapFormatError, OzonavError,
                     PlanError)
from .grid import Grid, Instance
from .plan import fuel, makespan, read_plan, sum_of_costs, write_plan
from .types import Cell, Path, Plan

__all__ = [
    "Cell", "ConfigError", "Grid", "Instance", "InstanceError", "InvalidPlanError", "MapFormatError",
    "OzonavError", "Path", "Plan", "PlanError", "fuel", "makespan", "read_plan", "sum_of_costs",
    "write_plan",
]
__version__ = "0.1.0"
