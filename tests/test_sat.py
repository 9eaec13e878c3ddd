"""The SAT solver: the encoding's models are exactly the plans, and the loops find the optima.

The encoding is checked by counting: the plans a formula allows (its models, projected onto the
position variables) must be exactly the conflict-free plans a brute-force enumeration finds.
The optimisation loops are checked against the exhaustive joint-state search and CBS.
"""

from __future__ import annotations

import itertools
import random

import pytest
from pysat.solvers import Solver

from ozonav.grid import Grid, Instance, wall
from ozonav.plan import cost, padded, sum_of_costs
from ozonav.search import distance_table
from ozonav.solvers.result import Status
from ozonav.solvers.sat import SAT_SOLVER, sat
from ozonav.solvers.sat_encode import decode, encode


# --- helpers written independently of the encoding -------------------------------------------

def walks(grid: Grid, start, goal, steps: int):
    """Every sequence of ``steps`` waits/moves from ``start`` that ends on ``goal``."""
    found = []

    def extend(path):
        if len(path) == steps + 1:
            if path[-1] == goal:
                found.append(tuple(path))
            return
        for nxt in [path[-1], *grid.neighbours(path[-1])]:
            extend(path + [nxt])

    extend([start])
    return found


def conflict_free(plan, robust: int) -> bool:
    """No two agents on one cell within ``robust`` steps of each other, and no swaps."""
    for p, q in itertools.combinations(plan, 2):
        for t in range(len(p)):
            for s in range(max(0, t - robust), min(len(q), t + robust + 1)):
                if p[t] == q[s]:
                    return False
            if t + 1 < len(p) and p[t] == q[t + 1] and p[t + 1] == q[t]:
                return False
    return True


def brute_force_plans(instance: Instance, makespan: int, robust: int = 0, soc_bound=None):
    """All plans of ``makespan + 1`` positions per agent (with sum of costs <= ``soc_bound``)."""
    per_agent = [walks(instance.grid, s, g, makespan) for s, g in zip(instance.starts, instance.goals)]
    return {plan for plan in itertools.product(*per_agent)
            if conflict_free(plan, robust)
            and (soc_bound is None or sum(cost(list(p)) for p in plan) <= soc_bound)}


def sat_plans(formula) -> set:
    """Every plan the formula allows: models enumerated, each blocked on its position variables."""
    found = set()
    with Solver(name=SAT_SOLVER, bootstrap_with=formula.cnf) as solver:
        while solver.solve():
            model = solver.get_model()
            plan = tuple(tuple(p) for p in padded(decode(formula, model), formula.makespan + 1))
            assert plan not in found
            found.add(plan)
            solver.add_clause([-formula.pool.id(("at", i, c, t))
                               for i, p in enumerate(plan) for t, c in enumerate(p)])
    return found


def random_instance(seed: int, width: int, height: int, agents: int, *, blocked: float = 0.0) -> Instance:
    """A seeded random instance (may be unsolvable: goals can be cut off by blocked cells)."""
    rng = random.Random(seed)
    cells = [(x, y) for y in range(height) for x in range(width)]
    grid = Grid(width, height, blocked={c for c in cells if rng.random() < blocked})
    free = list(grid.cells)
    starts = rng.sample(free, agents)
    goals = rng.sample(free, agents)
    return Instance(grid, starts, goals, name=f"random-{seed}")


CORRIDOR = Instance(Grid(3, 1), starts=[(0, 0)], goals=[(2, 0)])
# Two agents crossing a 3x2 room, a wall between the two top-left cells.
ROOM = Instance(Grid(3, 2, walls={wall((0, 0), (1, 0))}), starts=[(0, 0), (2, 0)], goals=[(2, 0), (0, 1)])
# Three agents in a 3x2 room with one blocked cell: dense.
CROWD = Instance(Grid(3, 2, blocked={(1, 1)}), starts=[(0, 0), (1, 0), (2, 1)],
                 goals=[(2, 0), (0, 1), (0, 0)])


# --- the encoding ----------------------------------------------------------------------------

@pytest.mark.parametrize("makespan, plans", [(1, 0), (2, 1), (3, 3), (4, 8)])
def test_counts_corridor_plans_by_hand(makespan, plans):
    # 0 -> 2 on a 1x3 corridor in T steps of -1/0/+1: T=3 puts one wait among two moves (3);
    # T=4 two waits among two moves (6) or a step back in the middle (+1-1+1+1, +1+1-1+1).
    assert len(sat_plans(encode(CORRIDOR, makespan=makespan))) == plans


@pytest.mark.parametrize("instance", [ROOM, CROWD], ids=["room", "crowd"])
@pytest.mark.parametrize("robust", [0, 1, 2])
def test_makespan_formula_allows_exactly_the_plans(instance, robust):
    for makespan in range(5):
        assert sat_plans(encode(instance, makespan=makespan, robust=robust)) == \
            brute_force_plans(instance, makespan, robust), makespan


@pytest.mark.parametrize("instance", [ROOM, CROWD], ids=["room", "crowd"])
@pytest.mark.parametrize("robust", [0, 1])
def test_cost_formula_allows_exactly_the_plans_within_the_budget(instance, robust):
    lower = sum(distance_table(instance.grid, g)[s] for s, g in zip(instance.starts, instance.goals))
    for delta in range(3):
        formula = encode(instance, delta=delta, robust=robust)
        assert sat_plans(formula) == brute_force_plans(instance, formula.makespan, robust,
                                                       soc_bound=lower + delta), delta


def count_models(formula) -> int:
    """Every model over all variables (moves and late steps included), blocked one by one."""
    models = 0
    with Solver(name=SAT_SOLVER, bootstrap_with=formula.cnf) as solver:
        while solver.solve():
            models += 1
            solver.add_clause([-lit for lit in solver.get_model()])
    return models


@pytest.mark.parametrize("bound", [dict(makespan=3), dict(makespan=4), dict(delta=1), dict(delta=2)])
def test_move_and_late_variables_are_functions_of_the_plan(bound):
    # One agent, so no cardinality helper variables appear: a model is a plan.
    formula = encode(CORRIDOR, **bound)
    assert count_models(formula) == len(sat_plans(formula)) > 0


def test_swap_on_one_edge_is_unsatisfiable_at_every_makespan():
    swap = Instance(Grid(2, 1), starts=[(0, 0), (1, 0)], goals=[(1, 0), (0, 0)])
    for makespan in range(6):
        assert sat_plans(encode(swap, makespan=makespan)) == set()


def test_formula_needs_exactly_one_bound():
    with pytest.raises(ValueError):
        encode(CORRIDOR)
    with pytest.raises(ValueError):
        encode(CORRIDOR, makespan=2, delta=0)
