"""Bundled maps: they load by name, match thesis Table 5.1, are connected and solvable."""

from __future__ import annotations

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
ALL = sorted([*TABLE_5_1, "example", "corridor"])

# Plans for the maps where prioritized planning fails because someone must park and come back.
HAND_PLANS = {
    "corridor": [[(0, 1), (1, 1), (2, 1), (2, 0), (2, 1), (3, 1), (4, 1)],
                 [(4, 1), (3, 1), (3, 1), (2, 1), (1, 1), (0, 1)]],
    "ordering": [[(0, 1), (0, 1), (0, 1), (1, 1), (2, 1), (3, 1)],
                 [(1, 1), (1, 1), (1, 1), (2, 1), (3, 1), (4, 1)],
                 [(4, 1), (3, 1), (2, 1), (2, 0), (2, 0), (2, 1), (1, 1), (0, 1)]],
}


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
def test_map_loads_is_connected_and_described(name):
    inst = maps.load(name)
    assert inst.name == name
    assert nx.is_connected(inst.grid.graph())
    assert len(maps.description(name)) > 20 and "\n" not in maps.description(name)
    assert load_instance(name) == inst                      # the CLI's way of finding it


@pytest.mark.parametrize("name", sorted(TABLE_5_1))
def test_experiment_maps_match_table_5_1(name):
    inst = maps.load(name)
    assert (inst.grid.width, inst.grid.height, inst.num_agents) == TABLE_5_1[name]


@pytest.mark.parametrize("name", ALL)
def test_map_has_a_valid_plan(name):
    inst = maps.load(name)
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


def test_corridor_swap_needs_the_pocket():
    inst = maps.load("corridor")
    assert inst.grid.cells.count((2, 0)) == 1 and len(inst.grid.cells) == 6
    assert joint_solvable(inst)
    blocked = Grid(5, 2, inst.grid.blocked | {(2, 0)})
    assert not joint_solvable(Instance(blocked, inst.starts, inst.goals))


def test_ordering_needs_a_pocket():
    inst = maps.load("ordering")
    assert joint_solvable(inst)
    no_pockets = Grid(5, 3, inst.grid.blocked | {(2, 0), (2, 2)})
    assert not joint_solvable(Instance(no_pockets, inst.starts, inst.goals))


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
