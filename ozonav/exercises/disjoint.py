"""Disjoint splitting (Li, Harabor, Stuckey, Felner, Ma and Koenig, ICAPS 2019), a student exercise.

Standard CBS splits a vertex conflict of agents ``a`` and ``b`` at ``(v, t)`` into "a not at v at
t" and "b not at v at t": a plan where neither is there satisfies both children, so the two
subtrees overlap and the same plans are searched twice. Disjoint splitting picks one agent ``a``:
"a not at v at t" and "a *at* v at t" (a positive constraint). Every plan satisfies exactly one
child. A positive constraint also forbids every other agent that vertex at that time, so the
second child replans the others that are there. Swaps are split the standard way here (Li et al.
treat edges the same way, with positive edge constraints).

:func:`disjoint_cbs` is the CBS high level with a split function as a parameter; a positive
constraint reaches space-time A* as "not at any other free cell at t".

>>> from ozonav.grid import Grid, Instance
>>> r = disjoint_cbs(Instance(Grid(3, 2), [(0, 0), (2, 0)], [(2, 0), (0, 0)]), disjoint_split)
>>> r.sum_of_costs, r.stats["nodes_expanded"] > 0
(6, True)
"""

from __future__ import annotations

import functools
import heapq
from collections.abc import Callable
from dataclasses import dataclass
from itertools import count

from ..grid import Instance
from ..plan import position, sum_of_costs
from ..search import EdgeConstraint, VertexConstraint, space_time_astar
from ..solvers.cbs import Conflict, first_conflict, split
from ..solvers.result import Result, Status
from ._common import SEED, Verdict, _call, _say, _verdict, random_instance

#: The library's own answer, forbidden while the student's split runs.
DISJOINT = ("ozonav.exercises.disjoint:disjoint_split",)

#: Nodes one run may expand: the exercise maps need under 100 with either split (at most 70).
NODE_LIMIT = 200


@dataclass(frozen=True)
class PositiveConstraint:
    """Agent ``agent`` (from 0) must be on ``cell`` at time ``t``."""

    agent: int
    cell: tuple[int, int]
    t: int

    def __str__(self) -> str:
        return f"agent {self.agent + 1} at {self.cell} at t={self.t}"


def disjoint_split(conflict: Conflict, num_agents: int) -> list[list]:
    """The two children of a vertex conflict, disjointly (module doc): for agent ``conflict.a1``,
    "not at v at t" and "at v at t" plus "not at v at t" for every other agent. A swap: the
    standard two children."""
    if conflict.kind != "vertex":
        return standard_split(conflict, num_agents)
    a, v, t = conflict.a1, conflict.cell, conflict.t1
    return [[VertexConstraint(a, v, t)],
            [PositiveConstraint(a, v, t), *(VertexConstraint(j, v, t) for j in range(num_agents) if j != a)]]


def _negatives(instance: Instance, agent: int, constraints) -> list:
    """The agent's constraints as space-time A* takes them (a positive one: every other cell)."""
    out = []
    for c in constraints:
        if c.agent != agent:
            continue
        if isinstance(c, PositiveConstraint):
            out += [VertexConstraint(agent, cell, c.t) for cell in instance.grid.cells if cell != c.cell]
        else:
            out.append(c)
    return out


def disjoint_cbs(instance: Instance, split_fn: Callable, *, node_limit: int = NODE_LIMIT) -> Result:
    """CBS (Sharon et al. 2015) whose children come from ``split_fn(conflict, num_agents)``: a
    list of children, each a list of constraints; an agent is replanned in a child when a new
    constraint is its own and its path breaks it. A child that replans no agent is its parent
    again (the same conflict would come back for ever): status ``limit`` at once."""
    stats = {"nodes_expanded": 0}
    horizon = 4 * len(instance.grid.cells)

    def replan(agent, constraints):
        return space_time_astar(instance.grid, instance.starts[agent], instance.goals[agent], agent=agent,
                                constraints=_negatives(instance, agent, constraints), max_time=horizon)

    def breaks(path, c) -> bool:
        if isinstance(c, EdgeConstraint):
            return (position(path, c.t), position(path, c.t + 1)) == (c.from_cell, c.to_cell)
        at = position(path, c.t) == c.cell
        return not at if isinstance(c, PositiveConstraint) else at

    def result(status, plan=None):
        return Result(status, plan, "disjoint-cbs", "soc", 0.0, stats)

    root = [replan(i, ()) for i in range(instance.num_agents)]
    if any(p is None for p in root):
        return result(Status.UNSOLVABLE)
    tie = count()
    OPEN = [(sum_of_costs(root), next(tie), (), root)]
    while OPEN:
        if stats["nodes_expanded"] >= node_limit:
            return result(Status.LIMIT)
        _, _, constraints, plan = heapq.heappop(OPEN)
        stats["nodes_expanded"] += 1
        conflict = first_conflict(plan)
        if conflict is None:
            return result(Status.SOLVED, plan)
        for child in split_fn(conflict, instance.num_agents):
            kept, paths = constraints + tuple(child), list(plan)
            replanned = sorted({c.agent for c in child if breaks(paths[c.agent], c)})
            if not replanned:                  # the child is its parent again: the search would loop
                return result(Status.LIMIT)
            for agent in replanned:
                paths[agent] = replan(agent, kept)
                if paths[agent] is None:
                    break
            else:
                heapq.heappush(OPEN, (sum_of_costs(paths), next(tie), kept, paths))
    return result(Status.UNSOLVABLE)


@functools.lru_cache(maxsize=2)
def _cases(count_: int = 6, seed: int = SEED + 30) -> tuple[Instance, ...]:
    import numpy as np
    rng = np.random.default_rng(seed)
    chosen = []
    while len(chosen) < count_:
        inst = random_instance(rng, 4, 4, 4, blocked=0.2, walls=0.0)
        r = disjoint_cbs(inst, standard_split, node_limit=150)
        if r.solved and r.stats["nodes_expanded"] >= 5:
            chosen.append(inst)
    return tuple(chosen)


def standard_split(conflict: Conflict, num_agents: int) -> list[list]:
    """CBS's own split in this module's form: one child per agent of the conflict."""
    return [list(new) for _, new in split(conflict)]


def _overlap(children: list[list], conflict: Conflict, num_agents: int) -> str:
    """Why the children are not disjoint or not complete for the conflict's vertex and time ('' if
    they are): every way of placing the two agents on v or not at t must satisfy exactly one child."""
    a, b, v, t = conflict.a1, conflict.a2, conflict.cell, conflict.t1
    for at_a in (True, False):
        for at_b in (True, False):
            if at_a and at_b:
                continue                     # a conflict itself: no child may allow it
            where = {a: at_a, b: at_b}
            allowed = [all(c.agent not in where or c.cell != v or c.t != t
                           or (where[c.agent] if isinstance(c, PositiveConstraint) else not where[c.agent])
                           for c in child) for child in children]
            if sum(allowed) != 1:
                who = (f"agent {a + 1} {'on' if at_a else 'off'} {v} and agent {b + 1} {'on' if at_b else 'off'} "
                       f"at t={t}")
                return f"a plan with {who} satisfies {sum(allowed)} of your children, not exactly one"
    return ""


def check_disjoint_split(split_fn: Callable, *, instances: list[Instance] | None = None) -> Verdict:
    """``split_fn(conflict, num_agents)``: two children whose plans do not overlap, and a CBS that
    uses them stays optimal (compared with the library's ``cbs_fast``) on seeded 4x4 maps."""
    from ..solvers.cbs_fast import cbs_fast
    vertex = Conflict("vertex", 0, 1, (1, 1), 2, 2)
    ok, children = _call(split_fn, vertex, 3, seconds=5, forbid=DISJOINT)
    if not ok:
        return _verdict(False, children, "call it like split_fn(conflict, num_agents); return [child1, child2].")
    try:
        children = [list(child) for child in children]
    except TypeError:
        return _verdict(False, f"you returned {children!r}, not a list of two lists of constraints.")
    if len(children) != 2:
        return _verdict(False, f"{vertex}: you gave {len(children)} children; disjoint splitting has two.")
    why = _overlap(children, vertex, 3)
    if why:
        return _verdict(False, f"{vertex}: {why}.", "child 1: VertexConstraint(a, v, t); child 2: "
                        "PositiveConstraint(a, v, t), which also forbids every other agent v at t.")
    rows, mine_total, base_total = [], 0, 0
    for k, inst in enumerate(_cases() if instances is None else instances, start=1):
        best = cbs_fast(inst)
        ok, mine = _call(disjoint_cbs, inst, split_fn, seconds=30, forbid=DISJOINT,
                         cause="the same conflict comes back in a child: a positive constraint must also "
                               "forbid the vertex to every other agent at that time.")
        if not ok:
            return _verdict(False, f"map {k}: {mine}", "child 2 needs the other agents' negative constraints.")
        if not mine.solved or mine.sum_of_costs != best.sum_of_costs:
            hint = ("the same conflict comes back in child 2: a positive constraint must also forbid the vertex "
                    "to every other agent at that time." if mine.status is Status.LIMIT else
                    "the two children together must allow every plan.")
            return _verdict(False, f"map {k} (starts {list(inst.starts)}, goals {list(inst.goals)}): your CBS "
                            f"returned {mine.status.value} (sum of costs {mine.sum_of_costs}); the optimum is "
                            f"{best.sum_of_costs}.", hint)
        plain = disjoint_cbs(inst, standard_split)
        mine_total += mine.stats["nodes_expanded"]
        base_total += plain.stats["nodes_expanded"]
        rows.append(f"  map {k}: standard split {plain.stats['nodes_expanded']:4d}, "
                    f"yours {mine.stats['nodes_expanded']:4d}")
    verdict = _verdict(True, f"disjoint and optimal on {len(rows)} maps: {mine_total} nodes expanded against "
                       f"{base_total} with the standard split.")
    _say("\n".join(rows))
    return verdict


__all__ = ["PositiveConstraint", "disjoint_split", "standard_split", "disjoint_cbs", "check_disjoint_split", "NODE_LIMIT"]
