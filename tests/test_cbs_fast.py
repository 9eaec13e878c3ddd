"""The improved CBS returns the optimum of plain CBS and of exhaustive search, with every flag combination."""

from __future__ import annotations

import functools
import itertools
import json
import random

import pytest

from conftest import instance_source, optimal_by_bound, random_instance, under_two_hash_seeds
from ozonav.grid import Grid, Instance
from ozonav.solvers.cbs import cbs
from ozonav.plan import cost as path_cost
from ozonav.solvers.cbs_fast import cbs_fast
from ozonav.solvers.conflicts import RobustConflict, VertexConflict, pair_conflicts
from ozonav.solvers.heuristics import min_vertex_cover
from ozonav.solvers.joint import joint_optimum
from ozonav.solvers.avoidance import occupancy
from ozonav.solvers.lowlevel import ArriveAfter, Compact, NotAt, low_level
from ozonav.solvers.mdd import build_mdd, dependent
from ozonav.validate import is_valid

FLAGS = {
    "all": {},
    "no-prioritize": dict(prioritize_conflicts=False, heuristic=None),
    "no-bypass": dict(bypass=False),
    "h-none": dict(heuristic=None),
    "h-cg": dict(heuristic="cg"),
    "h-dg": dict(heuristic="dg"),
    "no-symmetry": dict(symmetry=False),
    "plain-ish": dict(prioritize_conflicts=False, bypass=False, heuristic=None, symmetry=False),
    "fewer-moves": dict(prefer_fewer_moves=True),
}


def _instances(seed: int, count: int, **kw):
    rng = random.Random(seed)
    out = []
    while len(out) < count:
        inst = random_instance(rng, **kw)
        if inst.num_agents >= 2:
            out.append(inst)
    return out


@functools.lru_cache(maxsize=None)
def _plain_cases():
    """Seeded instances with plain CBS's answer (computed once for all flag combinations)."""
    cases = []
    for inst in _instances(7, 40, max_side=6, max_agents=5):
        ref = cbs(inst, time_limit=5)
        if ref.status.value != "limit":
            cases.append((inst, ref))
    return cases


@pytest.mark.parametrize("flags", FLAGS.values(), ids=FLAGS.keys())
def test_same_optimum_as_plain_cbs(flags):
    assert len(_plain_cases()) > 25
    for inst, ref in _plain_cases():
        got = cbs_fast(inst, time_limit=10, **flags)
        assert got.status == ref.status, inst
        if ref.solved:
            assert got.sum_of_costs == ref.sum_of_costs, inst
            assert is_valid(inst, got.plan)


def test_same_optimum_as_exhaustive_joint_search():
    checked = 0
    for inst in _instances(11, 60, max_side=4, max_agents=4, blocked=0.25):
        got = cbs_fast(inst, time_limit=5)
        if optimal_by_bound(inst, got):          # proven without the search
            checked += 1
            continue
        ref = joint_optimum(inst, "soc", max_states=200_000)
        if ref.status.value == "limit":
            continue
        if got.status.value == "limit":
            # Some tiny instances are hard for every CBS (an agent must leave its goal and come
            # back); a limit is no wrong answer when plain CBS cannot finish either.
            assert cbs(inst, time_limit=5).status.value == "limit", inst
            continue
        assert got.status == ref.status, inst
        if ref.solved:
            checked += 1
            assert got.sum_of_costs == ref.sum_of_costs, inst
    assert checked > 20


def test_dense_open_grids_match_plain_cbs():
    # Open grids with many agents: where rectangle and target conflicts show up.
    rng = random.Random(5)
    splits = {"rectangle_splits": 0, "target_splits": 0}
    for _ in range(60):
        w, h, k = rng.randint(3, 6), rng.randint(3, 6), rng.randint(2, 7)
        cells = [(x, y) for y in range(h) for x in range(w)]
        blocked = {c for c in cells if rng.random() < 0.1}
        free = [c for c in cells if c not in blocked]
        if len(free) < k:
            continue
        inst = Instance(Grid(w, h, blocked=blocked), rng.sample(free, k), rng.sample(free, k))
        ref = cbs(inst, time_limit=5)
        if ref.status.value == "limit":
            continue
        for flags in ({}, dict(heuristic=None), dict(symmetry=("rectangle",), heuristic=None, bypass=False)):
            got = cbs_fast(inst, time_limit=20, **flags)
            assert got.status == ref.status, (inst, flags)
            assert got.sum_of_costs == ref.sum_of_costs, (inst, flags)
            if got.solved:
                assert is_valid(inst, got.plan)
            for key in splits:
                splits[key] += got.stats[key]
    assert splits["rectangle_splits"] > 0 and splits["target_splits"] > 0  # both were exercised


@pytest.mark.parametrize("robust", [1, 2])
def test_k_robust_matches_plain_cbs(robust):
    for inst in _instances(5, 25, max_side=5, max_agents=4):
        ref = cbs(inst, robust=robust, time_limit=10)
        if ref.status.value == "limit":
            continue
        got = cbs_fast(inst, robust=robust, time_limit=10)
        assert got.status == ref.status, inst
        if ref.solved:
            assert got.sum_of_costs == ref.sum_of_costs, inst
            assert is_valid(inst, got.plan, robust=robust)


def test_target_conflict_needs_the_sitter_to_wait():
    # Agent 1 reaches its goal (1, 0) at t=1, right where agent 2 passes at t=1: a target
    # conflict. Cheapest: agent 1 waits one step (4), not agent 2's detour (2 + 4).
    inst = Instance(Grid(3, 2), [(1, 1), (0, 0)], [(1, 0), (2, 0)])
    r = cbs_fast(inst, heuristic=None, bypass=False)
    assert r.stats["target_splits"] >= 1
    assert r.sum_of_costs == cbs(inst).sum_of_costs == joint_optimum(inst).sum_of_costs == 4
    assert is_valid(inst, r.plan)


def test_unsolvable_and_limits():
    swap = Instance(Grid(2, 1), [(0, 0), (1, 0)], [(1, 0), (0, 0)])
    assert cbs_fast(swap).status.value == "unsolvable"
    walled = Instance(Grid(3, 1, blocked={(1, 0)}), [(0, 0)], [(2, 0)])
    r = cbs_fast(walled)
    assert r.status.value == "unsolvable" and r.reason
    big = Instance(Grid(6, 6), [(0, y) for y in range(6)], [(5, 5 - y) for y in range(6)])
    r = cbs_fast(big, node_limit=1, heuristic=None)
    assert r.status.value in ("limit", "solved")
    if r.status.value == "limit":
        assert r.plan is None and "node limit" in r.reason


def test_bad_arguments():
    inst = Instance(Grid(2, 1), [(0, 0)], [(1, 0)])
    with pytest.raises(ValueError, match="heuristic"):
        cbs_fast(inst, heuristic="magic")
    with pytest.raises(ValueError, match="robust"):
        cbs_fast(inst, robust=-1)


def test_improvements_cut_the_tree():
    # Not a timing: the node count on a crowded 5x5 grid drops with the improvements on.
    rng = random.Random(1)
    cells = [(x, y) for y in range(5) for x in range(5)]
    inst = Instance(Grid(5, 5), rng.sample(cells, 8), rng.sample(cells, 8))
    plain = cbs_fast(inst, prioritize_conflicts=False, bypass=False, heuristic=None, symmetry=False)
    full = cbs_fast(inst)
    assert full.sum_of_costs == plain.sum_of_costs
    assert full.stats["nodes_generated"] <= plain.stats["nodes_generated"]


def test_pair_conflicts_kinds():
    assert pair_conflicts(0, (0, 1, 2), 1, (3, 4, 5)) == []
    # b parks on 1, a passes it later: a vertex conflict after b's path ended.
    assert pair_conflicts(0, (0, 0, 1, 2), 1, (1,)) == [VertexConflict(0, 1, 1, 2)]
    assert pair_conflicts(0, (0, 1, 2), 1, (5, 5, 1)) == []  # following is fine at k=0
    # 1-robust: b enters the cell a left one step before.
    assert RobustConflict(0, 1, 1, 1, 2) in pair_conflicts(0, (0, 1, 2), 1, (5, 5, 1), robust=1)


def _all_paths(g: Compact, start: int, goal: int, cost: int):
    """Brute force: every path of exactly ``cost`` (arriving for good at ``cost``)."""
    paths = [(start,)]
    for _ in range(cost):
        paths = [p + (v,) for p in paths for v in g.moves[p[-1]]]
    return [p for p in paths if p[-1] == goal and path_cost(p) == cost]


def _obeys(path, cons) -> bool:
    vertex = [c for c in cons if isinstance(c, NotAt)]
    after = [c.t for c in cons if isinstance(c, ArriveAfter)]
    return not any(path[min(c.t, len(path) - 1)] == c.cell for c in vertex) and all(path_cost(path) > t for t in after)


def test_mdd_equals_brute_force_levels():
    rng = random.Random(2)
    for _ in range(30):
        inst = random_instance(rng, max_side=4, max_agents=1, walls=0.1)
        if inst.num_agents == 0:
            continue
        g = Compact(inst.grid)
        s, t = inst.grid.index(inst.starts[0]), inst.grid.index(inst.goals[0])
        if g.dist_to(t)[s] > 6:
            continue
        cons = tuple(NotAt(rng.choice(sorted(g.free)), rng.randint(1, 4)) for _ in range(2))
        if rng.random() < 0.3:
            cons += (ArriveAfter(g.dist_to(t)[s] + rng.randint(0, 2)),)
        path = low_level(g, s, t, constraints=cons)
        if path is None:
            continue
        c = path_cost(path)
        ok = [p for p in _all_paths(g, s, t, c) if _obeys(p, cons)]
        assert ok, "low level found a path brute force does not know"
        mdd = build_mdd(g, s, t, c, constraints=cons)
        for lvl in range(c + 1):
            assert mdd[lvl] == {p[lvl] for p in ok}  # exact: every cell on some path, no other
        # ... and no path shorter than the low level's exists.
        for shorter in range(c):
            assert not [p for p in _all_paths(g, s, t, shorter) if _obeys(p, cons)]


def test_dependent_agents_in_a_corridor_pair():
    g = Compact(Grid(4, 1))
    a = build_mdd(g, 0, 3, 3)
    b = build_mdd(g, 3, 0, 3)
    assert dependent(g, a, 3, b, 0)
    g2 = Compact(Grid(3, 3))
    assert not dependent(g2, build_mdd(g2, 0, 2, 2), 2, build_mdd(g2, 6, 8, 2), 8)


def _brute_cover(weights):
    nodes = sorted({v for e in weights for v in e})
    top = max(weights.values(), default=0)
    best = None
    for xs in itertools.product(range(top + 1), repeat=len(nodes)):
        x = dict(zip(nodes, xs))
        if all(x[i] + x[j] >= w for (i, j), w in weights.items()):
            best = sum(xs) if best is None else min(best, sum(xs))
    return best or 0


def test_min_vertex_cover_matches_brute_force():
    rng = random.Random(4)
    for _ in range(60):
        n = rng.randint(1, 5)
        weights = {(i, j): rng.randint(1, 3) for i in range(n) for j in range(i + 1, n) if rng.random() < 0.5}
        assert min_vertex_cover(weights) == _brute_cover(weights), weights


def test_same_plan_and_counts_under_two_hash_seeds():
    inst = _instances(9, 1, max_side=6, max_agents=5)[0]
    out = under_two_hash_seeds(f"import json; from ozonav.solvers.cbs_fast import cbs_fast\n"
                               f"r = cbs_fast({instance_source(inst)})\n"
                               f"print(json.dumps([r.plan, r.stats], sort_keys=True))")
    here = cbs_fast(inst)
    assert json.loads(out) == json.loads(json.dumps([here.plan, here.stats]))


def test_command_line_toggles_reach_cbs_fast(tmp_path, capsys, monkeypatch):
    import json

    import ozonav.solvers.cbs_fast as module
    from ozonav.cli import main
    from ozonav.formats import format_text_map
    seen = []
    real = module.cbs_fast

    def cbs_fast(instance, **kwargs):  # the command recognises the improved CBS by this name
        seen.append(kwargs)
        return real(instance, **kwargs)

    monkeypatch.setattr(module, "cbs_fast", cbs_fast)
    inst = Instance(Grid(4, 3, blocked={(1, 1), (2, 1)}), [(0, 0), (3, 0)], [(3, 2), (0, 2)])
    path = tmp_path / "two.txt"
    path.write_text(format_text_map(inst), encoding="utf-8")
    outputs = []
    for flags in ([], ["--heuristic", "none", "--no-bypass", "--no-symmetry", "--no-prioritize"]):
        assert main(["solve", str(path), "--solver", "cbs_fast", "--json", *flags]) == 0
        outputs.append(json.loads(capsys.readouterr().out))
    assert [outputs[0]["engine"], outputs[1]["engine"]] == ["cbs_fast", "cbs_fast"]
    assert outputs[0]["sum_of_costs"] == outputs[1]["sum_of_costs"] == cbs(inst).sum_of_costs
    # Without switches the command passes none (cbs_fast's own defaults: wdg, all on).
    assert seen[0] | {"time_limit": None} == dict(robust=0, time_limit=None, prefer_fewer_moves=False)
    assert (seen[1]["heuristic"], seen[1]["prioritize_conflicts"], seen[1]["bypass"],
            seen[1]["symmetry"]) == (None, False, False, False)


def _dense_open_instances(seed: int, count: int, *, side: int = 5, density: float = 0.15):
    rng = random.Random(seed)
    out = []
    while len(out) < count:
        w, h, k = rng.randint(3, side), rng.randint(3, side), rng.randint(2, 4)
        cells = [(x, y) for y in range(h) for x in range(w)]
        blocked = {c for c in cells if rng.random() < density}
        free = [c for c in cells if c not in blocked]
        if len(free) > k:
            out.append(Instance(Grid(w, h, blocked=blocked), rng.sample(free, k), rng.sample(free, k)))
    return out


def _alone_against_joint(kind, instances, max_states):
    """(instance, result) of cbs_fast with one symmetry kind alone (no heuristic, no bypass hiding
    its splits), each checked against exhaustive search unless its plan is optimal by the lower
    bound (a proof, no search needed); instances either side gives up on are skipped."""
    for inst in instances:
        got = cbs_fast(inst, time_limit=10, symmetry=(kind,), heuristic=None, bypass=False)
        if got.status.value == "limit":
            continue
        if optimal_by_bound(inst, got):
            yield inst, got
            continue
        ref = joint_optimum(inst, "soc", max_states=max_states)
        if ref.status.value == "limit":
            continue
        assert got.status == ref.status, inst
        assert got.sum_of_costs == ref.sum_of_costs, inst
        yield inst, got


def test_rectangle_reasoning_keeps_the_joint_optimum():
    checked = [got.stats["rectangle_splits"]
               for _, got in _alone_against_joint("rectangle", _dense_open_instances(3, 70), 200_000)]
    assert len(checked) > 40 and sum(checked) > 0


def test_rectangle_split_needs_no_anti_diagonal():
    # Three agents crossing an open 6x6 grid, starts on three different anti-diagonals (the old
    # rule needed one): rectangle splits save most nodes against time-step splitting (3 vs 40
    # when written). Same optimum as plain CBS and exhaustive joint search (its 22, 13 s of
    # joint_optimum(inst): a fixed instance's known optimum, as test_cbs.KNOWN_OPTIMA).
    inst = Instance(Grid(6, 6), [(5, 4), (3, 4), (4, 5)], [(1, 1), (0, 2), (0, 0)])
    rect = cbs_fast(inst, symmetry=("rectangle",), heuristic=None, bypass=False)
    plain = cbs_fast(inst, symmetry=False, heuristic=None, bypass=False)
    assert rect.stats["rectangle_splits"] >= 1
    assert rect.stats["nodes_expanded"] < plain.stats["nodes_expanded"]
    assert rect.sum_of_costs == plain.sum_of_costs == cbs(inst).sum_of_costs == 22


def test_every_symmetry_kind_alone_keeps_the_optimum():
    for inst, ref in _plain_cases()[:20]:
        for kind in ("target", "corridor", "rectangle"):
            got = cbs_fast(inst, time_limit=10, symmetry=(kind,))
            assert got.status == ref.status and got.sum_of_costs == ref.sum_of_costs, (inst, kind)


def test_engine_names():
    inst = Instance(Grid(2, 1), [(0, 0)], [(1, 0)])
    assert (cbs(inst).solver, cbs_fast(inst).solver) == ("cbs", "cbs_fast")


def test_corridor_splits_with_starts_inside_keep_the_joint_optimum():
    # Dense small maps are mostly corridors, and agents often start inside one (the split then
    # bounds the way out by the near end and round; see corridors.py). Corridor splits alone
    # (no heuristic, no bypass hiding them) against exhaustive search.
    checked = splits = inside = 0
    for inst, got in _alone_against_joint("corridor", _dense_open_instances(2, 70, side=6, density=0.35), 100_000):
        checked += 1
        splits += got.stats["corridor_splits"]
        g = Compact(inst.grid)
        inside += got.stats["corridor_splits"] > 0 and any(len(g.neighbours[inst.grid.index(s)]) == 2
                                                            for s in inst.starts)
    assert checked > 50 and splits > 30 and inside > 5


def test_pseudo_corridor_splits_keep_the_joint_optimum(monkeypatch):
    # Cardinal head-on conflicts split over the edge the two agents cross (k = 1 corridor,
    # corridors.Corridors.edge_split), counted through a wrapper; against exhaustive search.
    from ozonav.solvers import corridors
    found = []
    edge_split = corridors.Corridors.edge_split

    def counted(self, *args):
        split = edge_split(self, *args)
        found.append(split is not None)
        return split

    monkeypatch.setattr(corridors.Corridors, "edge_split", counted)
    checked, splits = 0, []
    for inst in _dense_open_instances(1, 60):
        del found[:]
        got = cbs_fast(inst, time_limit=5, symmetry=("corridor",), bypass=False)
        if got.status.value == "limit":
            continue
        if not optimal_by_bound(inst, got):                   # else proven without the search
            ref = joint_optimum(inst, "soc", max_states=60_000)
            if ref.status.value == "limit":
                continue
            assert got.status == ref.status and got.sum_of_costs == ref.sum_of_costs, inst
        checked += 1
        splits += found                          # the splits of the instances checked only
    assert checked > 40 and sum(splits) > 20


def test_target_splits_with_bypass_and_wdg_keep_the_joint_optimum():
    # Every improvement on (WDG sub-searches with their own path memo, bypass only where a target
    # split's replanned agents end free of conflicts) on open grids crowded with goals, where
    # agents must cross goals others already sit on; against exhaustive search.
    checked = splits = settled = 0
    rng = random.Random(13)
    while checked < 60:
        side = rng.randint(3, 5)
        inst = random_instance(rng, width=side, height=side, agents=3, blocked=0.1, walls=0.0)
        got = cbs_fast(inst, time_limit=10)
        if not optimal_by_bound(inst, got):                   # else proven without the search
            ref = joint_optimum(inst, "soc", max_states=20_000)
            if ref.status.value == "limit":
                continue
            assert got.status == ref.status and got.sum_of_costs == ref.sum_of_costs, inst
        assert got.plan is None or is_valid(inst, got.plan)
        checked += 1
        splits += got.stats["target_splits"]
        settled += got.stats["target_bypasses"]
    assert splits > 15 and settled > 0


def test_low_level_tie_break_avoids_swaps():
    """Among equally short paths the low level takes the one that does not swap with another agent."""
    g = Compact(Grid(2, 2))  # cells 0 1 / 2 3
    other = (1, 0)  # moves 1 -> 0 at t = 0: going 0 -> 1 then would swap with it
    assert low_level(g, 0, 3) == (0, 1, 3)
    assert low_level(g, 0, 3, avoid=occupancy([None, other], 0, g.n)) == (0, 2, 3)


def test_low_level_without_constraints_finds_the_same_path_as_the_full_search():
    """The heap-free dive for unconstrained agents gives the A*'s own path: a constraint that
    never binds (a far-off time) makes the A* run in full, and the paths must be equal."""
    rng = random.Random(3)
    for _ in range(60):
        side = rng.randint(3, 8)
        cells = [(x, y) for y in range(side) for x in range(side)]
        blocked = set(rng.sample(cells, rng.randint(0, side)))
        free = [c for c in cells if c not in blocked]
        grid = Grid(side, side, blocked=blocked)
        g = Compact(grid)
        others = []
        for _ in range(rng.randint(0, 4)):
            path = [grid.index(rng.choice(free))]
            for _ in range(rng.randint(0, 6)):
                path.append(rng.choice(g.moves[path[-1]]))
            others.append(tuple(path))
        start, goal = (grid.index(c) for c in rng.sample(free, 2))
        avoid = occupancy([None, *others], 0, g.n)
        far = next(v for v in range(g.n) if v != goal)
        full = low_level(g, start, goal, constraints=(NotAt(far, 10 ** 4),), avoid=avoid)
        assert low_level(g, start, goal, avoid=avoid) == full
