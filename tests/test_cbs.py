"""Conflict-Based Search: known optima, agreement with exhaustive joint search, k-robustness,
unsolvable instances, limits, the recorded tree and determinism."""

from __future__ import annotations

import random

import pytest

from conftest import grid_from, instance_source, random_instance, under_two_hash_seeds

from ozonav.grid import Grid, Instance
from ozonav.plan import fuel, sum_of_costs
from ozonav.solvers.cbs import Conflict, cbs, first_conflict, split, tree_graph
from ozonav.solvers.cbs_fast import cbs_fast
from ozonav.solvers.joint import joint_optimum, structural_reason
from ozonav.solvers.result import Status
from ozonav.validate import is_valid, plan_findings


#: The random instance families of these tests, as arguments of conftest's generator: small, so
#: the exhaustive joint search is the reference and textbook CBS finishes well within its 20 s
#: limit (three agents queueing in a corridor can take it 20,000 nodes: two there).
FAMILIES = {"open": dict(width=(2, 4), height=(2, 4), blocked=0.0, walls=0.0, agents=(2, 3)),
            "walls": dict(width=(3, 4), height=(3, 4), blocked=0.15, walls=0.15, agents=(2, 3)),
            "corridor": dict(width=(4, 6), height=2, blocked=0.15, walls=0.0, agents=2)}  # queue and pass


def random_case(rng: random.Random, family: str) -> Instance:
    """A small instance of one family, its agents anywhere free (a goal may be out of reach)."""
    return random_instance(rng, one_part=False, **FAMILIES[family])


KNOWN_OPTIMA = [
    # (map, starts, goals, sum of costs)
    ("...", [(0, 0)], [(2, 0)], 2),
    ("... ...", [(0, 0), (2, 0)], [(2, 0), (0, 0)], 6),          # one steps aside into row 1
    ("... #.#", [(0, 0), (2, 0)], [(2, 0), (0, 0)], 7),          # a T: one ducks into the stem
    ("....", [(1, 0), (0, 0)], [(3, 0), (2, 0)], 4),             # following is allowed (k = 0)
    (".... ....", [(0, 0), (1, 0)], [(3, 0), (2, 0)], 6),        # the front agent parks in the way
    ("... ... ...", [(0, 1), (1, 0)], [(2, 1), (1, 2)], 5),      # crossing in the centre: one waits
    (".. ..", [(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (1, 1), (0, 1), (0, 0)], 4),  # a full 2x2 rotates
]


@pytest.mark.parametrize("rows, starts, goals, soc", KNOWN_OPTIMA)
def test_known_optima(rows, starts, goals, soc):
    inst = Instance(grid_from(rows), starts, goals)
    result = cbs(inst)
    assert result.status is Status.SOLVED
    assert result.sum_of_costs == soc
    assert is_valid(inst, result.plan)
    assert joint_optimum(inst).sum_of_costs == soc


@pytest.mark.parametrize("family", ["open", "walls", "corridor"])
@pytest.mark.parametrize("seed", range(12))
def test_cbs_is_optimal_on_random_instances(family, seed):
    rng = random.Random(f"{family}-{seed}")
    inst = random_case(rng, family)
    reference = joint_optimum(inst)
    result = cbs(inst, time_limit=20)
    if reference.status is Status.UNSOLVABLE:
        assert result.status is Status.UNSOLVABLE
        return
    assert result.status is Status.SOLVED, result.reason
    assert plan_findings(inst, result.plan) == []
    assert result.sum_of_costs == reference.sum_of_costs


@pytest.mark.parametrize("robust", [1, 2])
@pytest.mark.parametrize("seed", range(10))
def test_k_robust_cbs_is_valid_and_optimal(robust, seed):
    rng = random.Random(f"robust-{robust}-{seed}")
    inst = random_case(rng, ["open", "walls", "corridor"][seed % 3])
    reference = joint_optimum(inst, robust=robust)
    result = cbs(inst, robust=robust, time_limit=20)
    if reference.status is Status.UNSOLVABLE:
        assert result.status is Status.UNSOLVABLE
        return
    assert result.status is Status.SOLVED, result.reason
    assert plan_findings(inst, result.plan, robust=robust) == []
    assert result.sum_of_costs == reference.sum_of_costs


def test_robust_plan_keeps_a_gap_where_the_classic_plan_follows():
    inst = Instance(grid_from("...."), [(1, 0), (0, 0)], [(3, 0), (2, 0)])
    classic, robust = cbs(inst), cbs(inst, robust=1)
    assert classic.sum_of_costs == 4 and robust.sum_of_costs == 5
    assert not is_valid(inst, classic.plan, robust=1)
    assert is_valid(inst, robust.plan, robust=1)


def test_first_conflict_kinds():
    assert first_conflict([[(0, 0), (1, 0)], [(2, 0), (1, 0)]]) == Conflict("vertex", 0, 1, (1, 0), 1, 1)
    assert first_conflict([[(0, 0), (1, 0)], [(1, 0), (0, 0)]]) == Conflict("swap", 0, 1, (0, 0), 0, 0, (1, 0))
    following = [[(1, 0), (2, 0)], [(0, 0), (1, 0)]]
    assert first_conflict(following) is None
    assert first_conflict(following, robust=1) == Conflict("robust", 0, 1, (1, 0), 0, 1)
    # a parked agent is still there after its path ends
    assert first_conflict([[(0, 0)], [(2, 0), (1, 0), (0, 0)]]) == Conflict("vertex", 0, 1, (0, 0), 2, 2)


def test_robust_split_ranges_overlap_within_k():
    conflict = Conflict("robust", 0, 1, (1, 0), 3, 4)
    (a1, c1), (a2, c2) = split(conflict, robust=2)
    assert (a1, a2) == (0, 1)
    t1s, t2s = [c.t for c in c1], [c.t for c in c2]
    assert 3 in t1s and 4 in t2s
    # completeness: any pair of forbidden times is a conflict, so no valid plan is cut off
    assert all(abs(a - b) <= 2 for a in t1s for b in t2s)


@pytest.mark.parametrize("rows, starts, goals", [
    ("....", [(0, 0), (3, 0)], [(3, 0), (0, 0)]),                          # corridor swap
    (".. ..", [(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (0, 0), (1, 1), (0, 1)]),  # a full cycle only rotates
    (".#.", [(0, 0)], [(2, 0)]),                                           # unreachable goal
])
def test_unsolvable_instances_are_reported_with_a_reason(rows, starts, goals):
    inst = Instance(grid_from(rows), starts, goals)
    result = cbs(inst, time_limit=30)
    assert result.status is Status.UNSOLVABLE
    assert result.reason and result.plan is None


@pytest.mark.parametrize("starts, goals, reason", [
    ([(0, 0), (3, 0), (0, 2)], [(3, 0), (0, 0), (3, 3)], "agents 1 and 2 must pass each other in a corridor"),
    ([(0, 2), (0, 0)], [(3, 3), (1, 2)], "agent 2: its goal (1, 2) cannot be reached from its start (0, 0)"),
])
def test_structural_reasons_are_found_beside_an_open_part_of_the_map(starts, goals, reason):
    # Row 0 is a corridor of its own (a simple path); rows 2-3 are open: the cheap structural
    # check of cbs() finds the corridor from its start and the unreachable goal in the tables.
    inst = Instance(grid_from(".... #### .... ...."), starts, goals)
    result = cbs(inst, time_limit=30)
    assert result.status is Status.UNSOLVABLE and reason in result.reason
    assert joint_optimum(inst).status is Status.UNSOLVABLE


def test_both_engines_give_the_structural_reason_of_the_whole_map_check():
    # One idea in one place (joint.structural_reason_of): cbs and cbs_fast, each from its own
    # distance tables and nodes, give exactly joint.structural_reason's answer, which walks the map.
    rng, found = random.Random("structural"), 0
    for _ in range(60):
        inst = random_instance(rng, width=(2, 5), height=(1, 3), agents=3, blocked=0.3, walls=0.0,
                               one_part=False)
        reason = structural_reason(inst)
        if reason:
            found += 1
            assert cbs(inst, time_limit=30).reason == cbs_fast(inst, time_limit=30).reason == reason
    assert found >= 10  # both kinds, unreachable goals and corridors, among them


def test_dead_end_below_a_t_is_solvable():
    # Two agents in the stem of a T swap: one waits in an arm while the other goes back in.
    inst = Instance(grid_from("... #.# #.#"), [(1, 1), (1, 2)], [(1, 2), (1, 1)])
    result = cbs(inst)
    assert result.status is Status.SOLVED and is_valid(inst, result.plan)
    assert result.sum_of_costs == joint_optimum(inst).sum_of_costs


def test_limits_give_status_limit():
    rng = random.Random(5)
    grid = Grid(6, 6)
    cells = rng.sample(list(grid.cells), 16)
    inst = Instance(grid, cells[:8], cells[8:])
    result = cbs(inst, node_limit=1)
    assert result.status is Status.LIMIT and "node limit" in result.reason
    assert cbs(inst, time_limit=0).status is Status.LIMIT


def test_same_plan_stats_and_tree_under_two_hash_seeds():
    # Three agents crossing in a 3x3 room with a pillar: conflicts to split, a tree to record.
    inst = Instance(grid_from("... .#. ..."), [(0, 0), (2, 0), (1, 2)], [(2, 2), (0, 2), (1, 0)])
    out = under_two_hash_seeds(f"from ozonav.solvers.cbs import cbs\n"
                               f"r = cbs({instance_source(inst)}, record_tree=True)\n"
                               f"print(repr((r.plan, sorted(r.stats.items()), r.tree)))")
    here = cbs(inst, record_tree=True)
    assert out.strip() == repr((here.plan, sorted(here.stats.items()), here.tree))
    assert len(here.tree) > 1                               # a tree with conflicts to split


def test_recorded_tree_links_children_to_parents():
    inst = Instance(grid_from("... ..."), [(0, 0), (2, 0)], [(2, 0), (0, 0)])
    result = cbs(inst, record_tree=True)
    tree = result.tree
    assert tree[0].parent is None and tree[0].constraints == ()
    assert len(tree) == result.stats["nodes_generated"]
    assert sum(node.expanded for node in tree) == result.stats["nodes_expanded"]
    for node in tree[1:]:
        parent = tree[node.parent]
        assert parent.expanded and parent.conflict is not None
        assert node.cost >= parent.cost  # children never cost less
        assert all(c.agent == node.agent for c in node.constraints)
    assert [node.solution for node in tree].count(True) == 1
    assert cbs(inst).tree is None
    graph = tree_graph(tree)
    assert graph.number_of_nodes() == len(tree) and graph.number_of_edges() == len(tree) - 1
    assert all(graph.in_degree(n) == (0 if n == 0 else 1) for n in graph)
    assert [n for n, d in graph.nodes(data=True) if d["solution"]] == [
        node.id for node in tree if node.solution]


@pytest.mark.parametrize("seed", range(8))
def test_prefer_fewer_moves_keeps_soc_and_minimises_fuel(seed):
    rng = random.Random(f"fuel-{seed}")
    inst = random_case(rng, ["open", "walls", "corridor"][seed % 3])
    plain, frugal = cbs(inst, time_limit=20), cbs(inst, prefer_fewer_moves=True, time_limit=20)
    assert plain.status is frugal.status
    if plain.status is not Status.SOLVED:
        return
    assert is_valid(inst, frugal.plan)
    assert frugal.sum_of_costs == plain.sum_of_costs
    assert frugal.fuel <= plain.fuel


def test_prefer_fewer_moves_waits_instead_of_dodging():
    # Agent 2 has to let agent 1 through the crossing; waiting costs the same as a detour.
    inst = Instance(grid_from("... ... ..."), [(0, 1), (1, 0)], [(2, 1), (1, 2)])
    result = cbs(inst, prefer_fewer_moves=True)
    assert result.sum_of_costs == 5 and result.fuel == 4
    assert fuel(result.plan) == 4 and sum_of_costs(result.plan) == 5


def test_result_json_has_the_plan_file_shape():
    inst = Instance(grid_from("..."), [(0, 0)], [(2, 0)])
    data = cbs(inst).to_json()
    assert data["status"] == "solved" and data["solver"] == "cbs" and data["objective"] == "soc"
    assert data["paths"] == [[[0, 0], [1, 0], [2, 0]]]
    assert data["sum_of_costs"] == 2 and data["makespan"] == 2
    assert set(data["stats"]) >= {"nodes_generated", "nodes_expanded", "conflicts", "low_level_expansions"}


def test_full_cycle_rotation_is_unsolvable_when_robust():
    # Four agents rotating around a full 2x2 cycle each follow the next one: fine classically,
    # forbidden by 1-robustness, and nothing else can move.
    inst = Instance(grid_from(".. .."), [(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (1, 1), (0, 1), (0, 0)])
    assert cbs(inst).solved
    result = cbs(inst, robust=1, time_limit=60)
    assert result.status is Status.UNSOLVABLE and "joint states" in result.reason


def test_unsolvable_beyond_the_proof_size_stops_at_the_limit():
    # The full-cycle swap again, next to a large separate room: too many joint states to prove.
    grid = Grid(12, 12, blocked={(x, y) for x in range(12) for y in range(12)
                                 if x == 2 or (x < 2 and y >= 2)})
    starts, goals = [(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (0, 0), (1, 1), (0, 1)]
    result = cbs(Instance(grid, starts, goals), node_limit=400)
    assert result.status is Status.LIMIT and "node limit" in result.reason


@pytest.mark.parametrize("robust", [0, 1])
def test_every_bundled_map_solves(robust):
    from ozonav import maps
    for name in maps.names():
        if robust and name in ("evacuation", "corridor"):
            continue  # the prototype's maps: > 60 s and 17 s for plain CBS; test_thesis_plans checks plans
        inst = maps.load(name)
        result = cbs(inst, robust=robust, time_limit=60)
        assert result.solved, (name, result.reason)
        assert plan_findings(inst, result.plan, robust=robust) == [], name


def test_result_metrics_follow_the_plan():
    from ozonav.solvers.result import Result
    r = Result("limit", None, "cbs", "soc", 1.5, {"nodes_expanded": 3}, reason="time")
    assert r.status is Status.LIMIT and not r.solved
    assert (r.sum_of_costs, r.makespan, r.fuel) == (None, None, None)
    assert r.to_json()["paths"] is None and r.to_json()["status"] == "limit"
    solved = Result(Status.SOLVED, [[(0, 0), (1, 0), (1, 0)], [(2, 0), (2, 1), (2, 0)]], "x", "soc", 0.0)
    assert (solved.sum_of_costs, solved.makespan, solved.fuel) == (3, 2, 3)
    with pytest.raises(ValueError):
        Result("done", None, "x", "soc", 0.0)
