"""The conflict taxonomy of Stern et al. (SoCS 2019) as lesson 06 states it for OzoNav's checks:
classic validity forbids vertex and swapping conflicts and allows following and cycles; 1-robust
validity forbids all four."""

from __future__ import annotations

import pytest

from ozonav.grid import Grid, Instance
from ozonav.validate import plan_findings

PLANS = {   # name: (plan on a 3x3 map, a classic conflict?, a 1-robust violation?)
    "vertex": ([[(0, 0), (1, 0), (2, 0)], [(1, 1), (1, 0), (1, 1)]], True, True),
    "swapping": ([[(0, 0), (1, 0)], [(1, 0), (0, 0)]], True, True),
    "following": ([[(0, 0), (1, 0), (2, 0)], [(1, 0), (2, 0), (2, 1)]], False, True),
    "cycle": ([[(0, 0), (1, 0)], [(1, 0), (1, 1)], [(1, 1), (0, 1)], [(0, 1), (0, 0)]], False, True),
}


@pytest.mark.parametrize("name", PLANS)
def test_classic_and_robust_validity_of_each_conflict_kind(name):
    plan, classic, robust = PLANS[name]
    instance = Instance(Grid(3, 3), [p[0] for p in plan], [p[-1] for p in plan])
    assert bool(plan_findings(instance, plan)) == classic
    assert bool(plan_findings(instance, plan, robust=1)) == robust
