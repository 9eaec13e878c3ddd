"""Bundled maps: they load by name, match thesis Table 5.1, are connected and solvable."""

from __future__ import annotations

import hashlib
from collections import deque
from itertools import product

import networkx as nx
import pytest

from conftest import prioritized_plan
from ozonav import maps
from ozonav.errors import MapFormatError
from ozonav.formats import format_text_map, load_instance, parse_text_map
from ozonav.grid import Grid, Instance, wall
from ozonav.validate import plan_findings

TABLE_5_1 = {  # name: (width, height, agents)
    "snake": (10, 2, 6), "rotation": (5, 5, 4), "swap": (8, 3, 6),
    "ordering": (5, 3, 3), "evacuation": (10, 5, 6), "roundabout": (9, 5, 6),
}
ALL = sorted([*TABLE_5_1, "corridor", "example", "narrow_corridor"])

# The thesis prototype's map files (thesis-experiments/maps, MIT licence), bundled byte for byte:
# their SHA-256 as published, and the agents as the files list them (vertex v = tile (v % W, v // W)).
PROTOTYPE = {
    "snake": ("10x2_6a_snake.ozomap", "bfd34aeec4b187cc28847c00ec5d12f407f257b1f2117129d2b08ac31ad798f7"),
    "evacuation": ("10x5_6a_evacuation.ozomap", "2b395f954df8213bd59d5d82c4ab42f585a53362f9006c4a3fb68aa731ef68ab"),
    "ordering": ("5x3_3a_ordering.ozomap", "9b8fbf6618321876b9c08b6f6cbd70bcc7fa4e870d2375a6696867d570752f30"),
    "rotation": ("5x5_4a_rotation.ozomap", "7c58019222ebd8af2e0cab4bfbc8e86ab9b5746e04a5150bf17c16973c833a78"),
    "corridor": ("6x3_4a_corridor.ozomap", "4c11aaa7c4538dda253b06b32c73be6619bd8240f7b780ecab3a4c1e8e44936d"),
    "swap": ("8x3_6a_swap.ozomap", "74cbe765ccea434301781bca972def08c4c2ddd733cce5a11c7d99e79cd562a9"),
    "roundabout": ("9x5_6a_roundabout.ozomap", "e1808b7867ff8eec1d080ef4f12fb045a6ffffaf6da0c7970897af4a0be4f62a"),
}
AGENTS = {  # name: (starts, goals) as vertex indices, agent 1 first
    "snake": ((5, 4, 3, 2, 1, 0), (10, 11, 12, 13, 14, 15)),
    "evacuation": ((33, 46, 3, 38, 9, 49), (10, 11, 0, 1, 40, 41)),
    "ordering": ((0, 10, 9), (9, 8, 7)),
    "rotation": ((6, 16, 18, 8), (18, 8, 6, 16)),
    "corridor": ((7, 6, 10, 11), (11, 10, 6, 7)),
    "swap": ((0, 8, 16, 7, 15, 23), (7, 15, 23, 0, 8, 16)),
    "roundabout": ((1, 7, 37, 43, 18, 26), (44, 37, 0, 36, 7, 29)),
}

# Plans for the maps where prioritized planning fails because someone must park and come back.
HAND_PLANS = {
    "corridor": [[(1, 1), (2, 1), (2, 0), (2, 0), (2, 0), (2, 1), (3, 1), (4, 1), (5, 1)],
                 [(0, 1), (1, 1), (2, 1), (2, 2), (2, 2), (2, 2), (2, 1), (3, 1), (4, 1)],
                 [(4, 1), (3, 1), (3, 1), (2, 1), (1, 1), (0, 1)],
                 [(5, 1), (4, 1), (4, 1), (3, 1), (2, 1), (1, 1)]],
    "narrow_corridor": [[(0, 1), (1, 1), (2, 1), (2, 0), (2, 1), (3, 1), (4, 1)],
                        [(4, 1), (3, 1), (3, 1), (2, 1), (1, 1), (0, 1)]],
}


def read_prototype_file(text: str):
    """An independent reader of the thesis V=/E= format: free vertices, agents, edges."""
    vertices, edges, starts, goals = set(), set(), {}, {}
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("("):
            v, s, g = map(int, line.strip("()").split(","))
            vertices.add(v)
            if s:
                starts[s] = v
            if g:
                goals[g] = v
        elif line.startswith("{"):
            a, b = map(int, line.strip("{}").split(","))
            edges.add(frozenset((a, b)))
    return vertices, edges, starts, goals


def joint_solvable(instance: Instance) -> bool:
    """Complete search over joint positions (tiny instances only): can all agents reach their goals?"""
    grid, goal = instance.grid, instance.goals
    seen = {instance.starts}
    queue = deque([instance.starts])
    while queue:
        state = queue.popleft()
        if state == goal:
            return True
        options = [[c, *grid.neighbours(c)] for c in state]
        for nxt in product(*options):
            if len(set(nxt)) < len(nxt) or nxt in seen:
                continue
            if any(nxt[i] == state[j] and nxt[j] == state[i] for i in range(len(nxt)) for j in range(i)):
                continue
            seen.add(nxt)
            queue.append(nxt)
    return False


def test_names_are_the_bundled_maps():
    assert maps.names() == ALL


@pytest.mark.parametrize("name", ALL)
def test_map_loads_and_its_agents_share_one_connected_part(name):
    inst = maps.load(name)
    assert inst.name == name
    graph = inst.grid.graph()
    part = nx.node_connected_component(graph, inst.starts[0])
    assert set(inst.starts) | set(inst.goals) <= part   # prototype maps keep unreachable free tiles
    assert len(maps.description(name)) > 20 and "\n" not in maps.description(name)
    assert load_instance(name) == inst                      # the CLI's way of finding it


@pytest.mark.parametrize("name", sorted(TABLE_5_1))
def test_experiment_maps_match_table_5_1(name):
    inst = maps.load(name)
    assert (inst.grid.width, inst.grid.height, inst.num_agents) == TABLE_5_1[name]


@pytest.mark.parametrize("name", sorted(PROTOTYPE))
def test_experiment_maps_are_the_prototype_files(name):
    file_name, sha256 = PROTOTYPE[name]
    file = maps.path(name)
    assert file.name == file_name
    assert hashlib.sha256(file.read_bytes()).hexdigest() == sha256     # the published bytes
    vertices, edges, starts, goals = read_prototype_file(file.read_text())
    assert (tuple(starts[a] for a in sorted(starts)), tuple(goals[a] for a in sorted(goals))) == AGENTS[name]
    inst = maps.load(name)
    width = inst.grid.width
    cell = lambda v: (v % width, v // width)  # noqa: E731
    assert set(inst.grid.cells) == {cell(v) for v in vertices}
    assert {frozenset(e) for e in inst.grid.edges()} == {frozenset(map(cell, e)) for e in edges}
    assert inst.starts == tuple(cell(v) for v in AGENTS[name][0])
    assert inst.goals == tuple(cell(v) for v in AGENTS[name][1])


def test_the_prototype_licence_is_bundled():
    text = (maps.folder() / "LICENSE-prototype").read_text()
    assert text.startswith("MIT License") and "Jan Chudy" in text
    assert "LICENSE-prototype" in (maps.folder() / "README.md").read_text()


@pytest.mark.parametrize("name", ALL)
def test_map_has_a_valid_plan(name):
    inst = maps.load(name)
    if name in maps.plan_names():
        plan = maps.plan(name)
    else:
        plan = HAND_PLANS.get(name) or prioritized_plan(inst)
    assert plan is not None
    assert plan_findings(inst, plan) == []


@pytest.mark.parametrize("name", sorted(HAND_PLANS))
def test_prioritized_planning_alone_fails_where_we_wrote_plans(name):
    assert prioritized_plan(maps.load(name)) is None          # so the hand plans are needed


def test_thesis_example_is_figure_4_4():
    inst = maps.load("example")
    assert maps.path("example").name == "2x3_2a_example.ozomap"
    assert inst.grid.size == "2x3" and not inst.grid.blocked
    assert inst.starts == ((0, 0), (1, 2)) and inst.goals == ((1, 2), (0, 1))
    assert sorted(tuple(sorted(e)) for e in inst.grid.edges()) == [
        ((0, 0), (1, 0)), ((0, 1), (0, 2)), ((0, 2), (1, 2)), ((1, 0), (1, 1)), ((1, 1), (1, 2))]


def test_snake_is_figure_5_1():
    inst = maps.load("snake")
    assert inst.starts == tuple((5 - a, 0) for a in range(6))        # S: 6 5 4 3 2 1 from the left
    assert inst.goals == tuple((a, 1) for a in range(6))             # F: 1 2 3 4 5 6 from the left
    # one wall along the rows, open at the right end: a U-shaped corridor
    assert inst.grid.walls == {wall((x, 0), (x, 1)) for x in range(9)}


def test_narrow_corridor_swap_needs_the_pocket():
    inst = maps.load("narrow_corridor")
    assert inst.grid.cells.count((2, 0)) == 1 and len(inst.grid.cells) == 6
    assert joint_solvable(inst)
    blocked = Grid(5, 2, inst.grid.blocked | {(2, 0)})
    assert not joint_solvable(Instance(blocked, inst.starts, inst.goals))


@pytest.mark.parametrize("name", [n for n in ALL if maps.path(n).suffix == ".txt"])
def test_text_maps_read_back_after_rewriting(name):
    inst = maps.load(name)
    assert parse_text_map(format_text_map(inst, description=maps.description(name))) == inst


def test_unknown_name_lists_the_bundled_maps():
    with pytest.raises(MapFormatError, match="no bundled map named 'snak'.*snake"):
        maps.load("snak")


def test_folder_is_the_repository_maps():
    assert (maps.folder() / "README.md").is_file()


def test_a_wheel_keeps_the_maps_in_ozonav_maps(tmp_path, monkeypatch):
    package = tmp_path / "ozonav"
    (package / "_maps").mkdir(parents=True)
    (package / "_maps" / "tiny.txt").write_text("description: one agent on one tile\n+------+\n| s1g1 |\n+------+\n")
    monkeypatch.setattr(maps, "__file__", str(package / "maps.py"))
    assert maps.folder() == package / "_maps"
    assert maps.names() == ["tiny"] and maps.load("tiny").starts == ((0, 0),)
    assert maps.description("tiny") == "one agent on one tile"


def test_two_bundled_files_with_one_name_are_refused(tmp_path, monkeypatch):
    package = tmp_path / "ozonav"
    (package / "_maps").mkdir(parents=True)
    (package / "_maps" / "hall.txt").write_text("+---+\n|   |\n+---+\n")
    (package / "_maps" / "1x1_hall.ozomap").write_text("V =\n(0,0,0)\nE =\n")
    monkeypatch.setattr(maps, "__file__", str(package / "maps.py"))
    with pytest.raises(MapFormatError, match="two bundled maps are named 'hall'"):
        maps.names()
