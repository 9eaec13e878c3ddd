"""The grid and instance model: neighbours, edges, the networkx graph, and bad input."""

from __future__ import annotations

import dataclasses
import random

import networkx as nx
import pytest

from conftest import random_instance
from ozonav.errors import InstanceError, MapFormatError
from ozonav.grid import STEPS, Grid, Instance, are_neighbours, wall


def test_neighbours_come_right_down_left_up():
    assert STEPS == ((1, 0), (0, 1), (-1, 0), (0, -1))
    assert Grid(3, 3).neighbours((1, 1)) == [(2, 1), (1, 2), (0, 1), (1, 0)]
    assert Grid(3, 3).neighbours((0, 0)) == [(1, 0), (0, 1)]


def test_walls_and_blocked_cells_remove_moves():
    g = Grid(3, 2, blocked={(1, 1)}, walls={wall((0, 0), (1, 0))})
    assert g.neighbours((0, 0)) == [(0, 1)]
    assert g.neighbours((1, 0)) == [(2, 0)]
    assert not g.has_edge((1, 0), (1, 1)) and not g.has_edge((0, 0), (1, 0))
    assert g.neighbours((1, 1)) == [] and not g.is_free((1, 1)) and not g.is_free((3, 0))
    assert g.cells == ((0, 0), (1, 0), (2, 0), (0, 1), (2, 1))


def test_index_and_cell_are_the_thesis_numbering():
    g = Grid(4, 3)
    assert [g.index(c) for c in g.cells] == list(range(12))
    assert all(g.cell(g.index(c)) == c for c in g.cells)
    assert g.index((1, 2)) == 9 and g.size == "4x3"


@pytest.mark.parametrize("seed", range(40))
def test_edges_graph_and_has_edge_agree(seed):
    grid = random_instance(random.Random(seed)).grid
    edges = grid.edges()
    assert len(edges) == len(set(map(frozenset, edges)))                      # each edge once
    assert all(grid.index(a) < grid.index(b) for a, b in edges)
    assert edges == sorted(edges, key=lambda e: (grid.index(e[0]), grid.index(e[1])))
    g = grid.graph()
    assert set(g.nodes) == set(grid.cells) and g.number_of_edges() == len(edges)
    for a in grid.cells:
        for b in grid.neighbours(a):
            assert grid.has_edge(b, a) and g.has_edge(a, b) and are_neighbours(a, b)
            assert wall(a, b) not in grid.walls


def test_graph_is_a_fresh_networkx_graph():
    grid = Grid(3, 1)
    g = grid.graph()
    g.remove_node((1, 0))
    assert nx.shortest_path_length(grid.graph(), (0, 0), (2, 0)) == 2


def test_grid_is_a_frozen_hashable_value_with_normalised_cells():
    a = Grid(2, 2, blocked=[[1, 1]], walls=[[[0, 0], [1, 0]]])
    b = Grid(2, 2, blocked={(1, 1)}, walls={wall((1, 0), (0, 0))})
    assert a == b and hash(a) == hash(b)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.width = 3


@pytest.mark.parametrize("args, words", [
    ((0, 2), "grid width must be a positive whole number"),
    ((2, True), "grid height must be a positive whole number"),
    ((2, 2.0), "grid height"),
    ((2, 2, {(2, 0)}), "blocked cell (2, 0) lies outside the 2x2 grid"),
    ((2, 2, (), {wall((0, 0), (1, 1))}), "between two neighbouring cells"),
    ((2, 2, (), {wall((1, 0), (2, 0))}), "between two neighbouring cells"),
])
def test_bad_grids(args, words):
    with pytest.raises(MapFormatError) as caught:
        Grid(*args)
    assert words in str(caught.value)


@pytest.mark.parametrize("starts, goals, words", [
    ([(0, 0)], [], "1 starts but 0 goals"),
    ([(1, 1)], [(0, 0)], "agent 1: start (1, 1) is a blocked cell"),
    ([(0, 0)], [(5, 0)], "agent 1: goal (5, 0) lies outside the 2x2 grid"),
    ([(0, 0), (0, 0)], [(1, 0), (0, 1)], "agents 1 and 2 share the start (0, 0)"),
    ([(0, 0), (1, 0)], [(0, 1), (0, 1)], "agents 1 and 2 share the goal (0, 1)"),
])
def test_bad_instances(starts, goals, words):
    with pytest.raises(InstanceError, match=words.replace("(", r"\(").replace(")", r"\)")):
        Instance(Grid(2, 2, blocked={(1, 1)}), starts, goals)


def test_with_agents_keeps_the_first_k():
    inst = Instance(Grid(3, 1), [(0, 0), (1, 0)], [(2, 0), (0, 0)], "x")
    assert inst.with_agents(1) == Instance(Grid(3, 1), [(0, 0)], [(2, 0)], "x")
    assert inst.with_agents(0).num_agents == 0
    with pytest.raises(InstanceError, match="asked for 3 agents, the instance has 2"):
        inst.with_agents(3)
