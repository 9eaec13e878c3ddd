"""Statements the course makes, checked (issue 12, "wrong or misleading"): each test names the
notebook or lesson sentence it backs."""

from __future__ import annotations

from itertools import product

from pysat.solvers import Solver

from ozonav.grid import Grid, Instance
from ozonav.plan import makespan, sum_of_costs
from ozonav.search import astar, manhattan
from ozonav.solvers.joint import joint_optimum
from ozonav.solvers.sat import sat
from ozonav.solvers.sat_encode import encode
from ozonav.validate import is_valid

#: Notebook 05: every makespan-optimal plan has a higher sum of costs than the optimum.
DISAGREE = Instance(Grid(4, 2), starts=[(3, 1), (1, 1)], goals=[(0, 1), (1, 1)], name="step aside")


def test_05_objectives_disagree_on_every_makespan_optimal_plan():
    m, s = sat(DISAGREE, objective="makespan"), sat(DISAGREE, objective="soc")
    assert (m.makespan, s.sum_of_costs, s.makespan) == (3, 5, 5)
    assert joint_optimum(DISAGREE, "soc").sum_of_costs == 5
    # brute force, independent of SAT: every pair of walks of 3 steps
    grid = DISAGREE.grid
    steps = {c: [c, *grid.neighbours(c)] for c in grid.cells}

    def walks(start, goal):
        out = [[start]]
        for _ in range(3):
            out = [w + [n] for w in out for n in steps[w[-1]]]
        return [w for w in out if w[-1] == goal]
    best = min(sum_of_costs(list(p)) for p in product(*map(walks, DISAGREE.starts, DISAGREE.goals))
               if is_valid(DISAGREE, list(p)))
    assert best == 6 > s.sum_of_costs


def test_05_proof_cell_with_late_variables():
    """The notebook's proof: SoC <= 5 and every agent on its goal for good by t = 3 is unsatisfiable."""
    f = encode(DISAGREE, delta=5 - 3)
    by_3 = [[-f.pool.obj2id[("late", i, 3)]] for i in range(2) if ("late", i, 3) in f.pool.obj2id]
    with Solver(name="cadical195", bootstrap_with=f.clauses + by_3) as solver:
        assert not solver.solve()
    f6 = encode(DISAGREE, delta=6 - 3)
    by_3 = [[-f6.pool.obj2id[("late", i, 3)]] for i in range(2) if ("late", i, 3) in f6.pool.obj2id]
    with Solver(name="cadical195", bootstrap_with=f6.clauses + by_3) as solver:
        assert solver.solve()


def test_02_an_overestimating_heuristic_returns_a_longer_path():
    grid, start, goal = Grid(3, 2), (0, 0), (2, 0)
    h = lambda cell: 10 if cell == (1, 0) else manhattan(cell, goal)  # noqa: E731
    assert len(astar(grid, start, goal)) - 1 == 2
    assert astar(grid, start, goal, heuristic=h) == [(0, 0), (0, 1), (1, 1), (2, 1), (2, 0)]
    # on one row there is one simple path, so no heuristic can make it longer
    row = Grid(3, 1)
    assert astar(row, start, goal, heuristic=lambda c: 10 if c == (1, 0) else 0) == [(0, 0), (1, 0), (2, 0)]


def test_06_fewer_moves_keeps_the_needed_oscillation():
    from ozonav import maps
    from ozonav.oscillations import find_oscillations
    from ozonav.solvers.cbs import cbs
    corridor = maps.load("narrow_corridor")
    plan = cbs(corridor, prefer_fewer_moves=True).plan
    assert find_oscillations(plan) and makespan(plan) == 6
