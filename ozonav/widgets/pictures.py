"""Teaching pictures for the notebooks (matplotlib): a map with its agents and paths, the CBS
constraint tree, a time-expanded graph.

These draw what the library computed; they compute nothing themselves. The robot's view of the
screen is :func:`ozonav.display.raster.figure`; these are the textbook view, with agent numbers.

>>> import matplotlib; matplotlib.use("Agg")
>>> from ozonav.grid import Grid, Instance
>>> ax = draw_instance(Instance(Grid(3, 2), [(0, 0)], [(2, 1)]), plan=[[(0, 0), (1, 0), (2, 0), (2, 1)]])
>>> len(ax.lines)
1
"""

from __future__ import annotations

from collections.abc import Sequence

from ..grid import Grid, Instance
from ..plan import position
from ..types import Cell, Plan

#: One color per agent (agent k uses AGENT_COLORS[k % 10]), matplotlib's tab10.
AGENT_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")


def _axes(ax, size: tuple[float, float]):
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=size, dpi=72)
    return ax


def draw_grid(grid: Grid, *, ax=None, labels: bool = False):
    """The tiles (blocked ones grey), the walls (thick) and the outer border; returns the Axes."""
    from matplotlib.patches import Rectangle
    ax = _axes(ax, (max(2.5, 0.6 * grid.width), max(1.5, 0.6 * grid.height)))
    for y in range(grid.height):
        for x in range(grid.width):
            blocked = (x, y) in grid.blocked
            ax.add_patch(Rectangle((x, y), 1, 1, facecolor="#9a9a9a" if blocked else "white",
                                   edgecolor="#d0d0d0", linewidth=0.8))
            if labels and not blocked:
                ax.text(x + 0.06, y + 0.1, f"{x},{y}", fontsize=6, color="#999999", va="top")
    for w in grid.walls:
        (ax_, ay), (bx, by) = sorted(w)
        if ax_ != bx:
            ax.plot([bx, bx], [ay, ay + 1], color="black", linewidth=3, solid_capstyle="butt")
        else:
            ax.plot([ax_, ax_ + 1], [by, by], color="black", linewidth=3, solid_capstyle="butt")
    ax.add_patch(Rectangle((0, 0), grid.width, grid.height, fill=False, edgecolor="black", linewidth=3))
    ax.set_xlim(-0.1, grid.width + 0.1)
    ax.set_ylim(grid.height + 0.1, -0.1)                 # y grows down, as on the screen
    ax.set_aspect("equal")
    ax.set_xticks([x + 0.5 for x in range(grid.width)], [str(x) for x in range(grid.width)])
    ax.set_yticks([y + 0.5 for y in range(grid.height)], [str(y) for y in range(grid.height)])
    ax.tick_params(length=0, labelsize=7)
    for side in ax.spines.values():
        side.set_visible(False)
    return ax


def draw_instance(instance: Instance, plan: Plan | None = None, *, t: int | None = None, ax=None,
                  title: str | None = None, labels: bool = False):
    """The map, each agent's start (filled circle) and goal (ring), and optionally its path.

    With ``t`` the agents are drawn where ``plan`` has them at time ``t`` instead of at their starts.
    Paths are offset a little per agent so that shared corridors stay readable.
    """
    ax = draw_grid(instance.grid, ax=ax, labels=labels)
    n = max(instance.num_agents, 1)
    for k, (start, goal) in enumerate(zip(instance.starts, instance.goals)):
        color = AGENT_COLORS[k % len(AGENT_COLORS)]
        shift = (k - (n - 1) / 2) * min(0.08, 0.4 / n)
        if plan is not None:
            path = plan[k]
            xs = [c[0] + 0.5 + shift for c in path]
            ys = [c[1] + 0.5 + shift for c in path]
            ax.plot(xs, ys, color=color, linewidth=2, alpha=0.8)
        ax.scatter([goal[0] + 0.5], [goal[1] + 0.5], s=260, facecolors="none", edgecolors=color, linewidths=2)
        here = start if plan is None or t is None else position(plan[k], t)
        ax.scatter([here[0] + 0.5], [here[1] + 0.5], s=170, color=color, zorder=3)
        ax.text(here[0] + 0.5, here[1] + 0.5, str(k + 1), color="white", fontsize=8, ha="center", va="center",
                zorder=4, fontweight="bold")
    heading = title if title is not None else (instance.name or "")
    if t is not None:
        heading = f"{heading}  t = {t}".strip()
    if heading:
        ax.set_title(heading, fontsize=9)
    return ax


def draw_tree(tree: Sequence, *, ax=None, max_nodes: int = 60):
    """A recorded CBS constraint tree (``cbs(..., record_tree=True).tree``), root on top.

    Each node shows its sum of costs; edges are labelled with the constraint added. Expanded
    nodes are blue, the solution green, nodes never expanded grey. Only the first ``max_nodes``
    nodes are drawn (the tree can be large).
    """
    nodes = list(tree)[:max_nodes]
    ids = {node.id for node in nodes}
    children: dict[int | None, list] = {}
    for node in nodes:
        children.setdefault(node.parent if node.parent in ids else None, []).append(node)
    # Leaves get consecutive x positions; a parent sits above the middle of its children.
    pos: dict[int, tuple[float, int]] = {}
    next_x = [0.0]

    def place(node, depth: int) -> float:
        kids = children.get(node.id, [])
        if not kids:
            x = next_x[0]
            next_x[0] += 1.8
        else:
            xs = [place(k, depth + 1) for k in kids]
            x = (xs[0] + xs[-1]) / 2
        pos[node.id] = (x, depth)
        return x

    for root in children.get(None, []):
        place(root, 0)
    depth = max((d for _, d in pos.values()), default=0)
    ax = _axes(ax, (min(14, max(4, 0.6 * next_x[0])), min(9, 1.0 + 1.0 * depth)))
    for node in nodes:
        if node.parent in pos:
            (x0, y0), (x1, y1) = pos[node.parent], pos[node.id]
            ax.plot([x0, x1], [y0, y1], color="#888888", linewidth=1, zorder=1)
            label = "\n".join(_short(c) for c in node.constraints)
            ax.text(x1, y1 - 0.36, label, fontsize=6, ha="center", va="center",
                    bbox=dict(facecolor="white", edgecolor="none", pad=0.5), zorder=2)
    for node in nodes:
        x, y = pos[node.id]
        color = "#2ca02c" if node.solution else ("#1f77b4" if node.expanded else "#bbbbbb")
        ax.scatter([x], [y], s=420, color=color, zorder=3)
        ax.text(x, y, str(node.cost), color="white", fontsize=8, ha="center", va="center", zorder=4,
                fontweight="bold")
    ax.set_ylim(depth + 0.6, -0.6)
    ax.set_xlim(-0.8, max(next_x[0] - 0.2, 0.8))
    ax.axis("off")
    return ax


def _short(constraint) -> str:
    """``a1 ¬(2,1)@3`` for a vertex constraint, ``a1 ¬(1,1)→(2,1)@2`` for an edge constraint."""
    cell = lambda c: f"({c[0]},{c[1]})"  # noqa: E731
    if hasattr(constraint, "cell"):
        return f"a{constraint.agent + 1} ¬{cell(constraint.cell)}@{constraint.t}"
    return f"a{constraint.agent + 1} ¬{cell(constraint.from_cell)}→{cell(constraint.to_cell)}@{constraint.t}"


def draw_time_expanded(grid: Grid, horizon: int, *, paths: Sequence[Sequence[Cell]] = (), ax=None):
    """The time-expanded graph of a one-row (or small) map: a column of cells per time step,
    arcs for waits and moves, and optional paths drawn on top."""
    cells = list(grid.cells)
    row = {c: i for i, c in enumerate(cells)}
    ax = _axes(ax, (min(12, 1.2 + 0.9 * horizon), min(8, 0.8 + 0.45 * len(cells))))
    for t in range(horizon):
        for c in cells:
            for d in [c, *grid.neighbours(c)]:
                ax.plot([t, t + 1], [row[c], row[d]], color="#cccccc", linewidth=0.8, zorder=1)
    for t in range(horizon + 1):
        ax.scatter([t] * len(cells), [row[c] for c in cells], s=30, color="#555555", zorder=2)
    for k, path in enumerate(paths):
        ts = range(horizon + 1)
        ax.plot(list(ts), [row[position(list(path), t)] for t in ts], color=AGENT_COLORS[k % 10], linewidth=2.5,
                zorder=3, label=f"agent {k + 1}")
    ax.set_yticks(range(len(cells)))
    ax.set_yticklabels([str(c) for c in cells], fontsize=7)
    ax.set_xticks(range(horizon + 1))
    ax.set_xlabel("time step t")
    ax.invert_yaxis()
    if paths:
        ax.legend(fontsize=7, loc="upper right")
    return ax


__all__ = ["AGENT_COLORS", "draw_grid", "draw_instance", "draw_tree", "draw_time_expanded"]
