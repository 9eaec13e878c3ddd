"""Teaching pictures: they draw what the library computed (paths, tree nodes, layers)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from ozonav.grid import Grid, Instance, wall  # noqa: E402
from ozonav.widgets.pictures import draw_grid, draw_instance, draw_time_expanded, draw_tree  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def test_grid_draws_one_thick_line_per_wall():
    ax = draw_grid(Grid(3, 2, walls={wall((0, 0), (1, 0)), wall((2, 0), (2, 1))}))
    assert len(ax.lines) == 2
    (x0, x1), (y0, y1) = ax.lines[0].get_data() if ax.lines[0].get_xdata()[0] == 1 else ax.lines[1].get_data()
    assert (x0, x1, y0, y1) == (1, 1, 0, 1)           # the vertical wall on x = 1 in row 0
    assert ax.get_ylim()[0] > ax.get_ylim()[1]        # y grows down, as on the screen


def test_instance_draws_each_path_through_its_cells():
    inst = Instance(Grid(3, 1), [(0, 0), (2, 0)], [(1, 0), (2, 0)])
    ax = draw_instance(inst, [[(0, 0), (1, 0)], [(2, 0)]], t=1)
    xs = [list(line.get_xdata()) for line in ax.lines]
    assert len(xs) == 2 and [round(x - 0.5) for x in xs[0]] == [0, 1]   # cell centres, shifted a little
    assert ax.get_title().endswith("t = 1")


def test_tree_puts_children_below_their_parent():
    from ozonav.solvers.cbs import cbs
    inst = Instance(Grid(5, 2, blocked={(0, 0), (1, 0), (3, 0), (4, 0)}), [(0, 1), (4, 1)], [(4, 1), (0, 1)])
    tree = cbs(inst, record_tree=True).tree
    ax = draw_tree(tree)
    points = ax.collections
    assert len(points) == len(tree)                     # one marker per node
    y = {node.id: points[i].get_offsets()[0][1] for i, node in enumerate(tree)}
    assert all(y[n.id] == y[n.parent] + 1 for n in tree if n.parent is not None)
    assert [t.get_text() for t in ax.texts if t.get_text().isdigit()][0] == str(tree[0].cost)


def test_tree_draws_at_most_max_nodes():
    from ozonav.solvers.cbs import TreeNode
    tree = [TreeNode(i, None if i == 0 else (i - 1) // 2, None, (), 1) for i in range(20)]
    assert len(draw_tree(tree, max_nodes=7).collections) == 7


def test_time_expanded_graph_has_a_wait_and_move_arc_per_layer():
    line = Grid(3, 1)                                    # 3 cells, 2 edges: 3 + 4 arcs per layer
    ax = draw_time_expanded(line, 2, paths=[[(0, 0), (1, 0)]])
    grey = [l for l in ax.lines if l.get_color() == "#cccccc"]
    assert len(grey) == 2 * (3 + 4)
    assert list(ax.lines[-1].get_ydata()) == [0, 1, 1]   # the path, row by cell, stays at its goal
