"""The thesis/boOX text format (thesis Figure 4.4): ``.ozomap`` and ``.mpf`` files.

``V =``, one ``(v,s,g)`` line per free cell (vertex index ``v = y * W + x``, ``s``/``g`` the agent
starting/ending there, agents numbered from 1, 0 for none), then ``E =`` and one ``{a,b}`` line per
edge. The width is not in the file; it comes from a leading ``WxH`` in the file name
(``10x2_6a_snake.ozomap``) or the ``width`` argument. Unlisted cells are blocked; a missing edge
between two listed neighbours is a wall.

>>> inst = parse_ozomap(format_ozomap(Instance(Grid(3, 1), [(0, 0)], [(2, 0)])), width=3)
>>> inst.grid.size, inst.starts, inst.goals
('3x1', ((0, 0),), ((2, 0),))
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path as FilePath

from ..errors import MapFormatError
from ..limits import MAX_TILES, MIN_FREE_SHARE, SPARSE_TILES, check_blocked
from ..grid import Grid, Instance, are_neighbours, wall
from ..types import Cell
from ._common import agents_in_order, located_instance, name_from_filename, read_text, size_from_filename

# At most 12 digits: int() refuses numbers over 4300 digits with a ValueError, not a located error.
_VERTEX = re.compile(r"\(\s*([0-9]{1,12})\s*,\s*([0-9]{1,12})\s*,\s*([0-9]{1,12})\s*\)")
_EDGE = re.compile(r"\{\s*([0-9]{1,12})\s*,\s*([0-9]{1,12})\s*\}")
_HEADER = re.compile(r"([VE])\s*=")


def ozomap_filename(instance: Instance) -> str:
    """The file name that lets the thesis format be read back: ``WxH_Ka_name.ozomap``.

    >>> ozomap_filename(Instance(Grid(10, 2), [(0, 0)], [(9, 1)], "snake"))
    '10x2_1a_snake.ozomap'
    """
    name = instance.name or "map"
    return f"{instance.grid.size}_{instance.num_agents}a_{name}.ozomap"


def parse_ozomap(text: str, *, width: int, height: int | None = None, source: object = "<ozomap>",
                 name: str = "") -> Instance:
    """Read the thesis/boOX format (Figure 4.4) of a grid ``width`` tiles wide.

    ``height`` defaults to the last row that holds a listed vertex.

    >>> inst = parse_ozomap("V =\\n(0,1,0)\\n(1,0,1)\\n(2,0,0)\\nE =\\n{0,1}\\n{1,2}\\n", width=3)
    >>> inst.grid.size, inst.starts, inst.goals
    ('3x1', ((0, 0),), ((1, 0),))
    """
    if isinstance(width, bool) or not isinstance(width, int) or width < 1:
        raise MapFormatError(f"the grid width must be a positive whole number, not {width!r}", path=source)
    vertices: dict[int, int] = {}       # vertex -> line
    starts: dict[int, tuple[int, int]] = {}   # agent -> (vertex, line)
    goals: dict[int, tuple[int, int]] = {}
    edges: dict[frozenset[int], int] = {}
    section = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        header = _HEADER.fullmatch(line)
        if header:
            expected = "V" if section is None else "E" if section == "V" else None
            if header[1] != expected:
                raise MapFormatError(f"unexpected '{line}': the file is 'V =', vertex lines, 'E =', edge lines",
                                     path=source, line=number)
            section = header[1]
        elif section is None:
            raise MapFormatError(f"expected 'V =' before '{line}'", path=source, line=number)
        elif section == "V":
            match = _VERTEX.fullmatch(line)
            if not match:
                raise MapFormatError(f"expected a vertex '(v,s,g)' with whole numbers >= 0, got '{line}'",
                                     path=source, line=number)
            v, s, g = (int(group) for group in match.groups())
            if v in vertices:
                raise MapFormatError(f"vertex {v} is listed twice (first on line {vertices[v]})",
                                     path=source, line=number)
            if height is not None and v >= width * height:
                raise MapFormatError(f"vertex {v} lies outside the {width}x{height} grid", path=source, line=number)
            vertices[v] = number
            for agent, table, kind in ((s, starts, "start"), (g, goals, "goal")):
                if agent:
                    if agent in table:
                        raise MapFormatError(f"agent {agent} has a second {kind} (first on line {table[agent][1]})",
                                             path=source, line=number)
                    table[agent] = (v, number)
        else:
            match = _EDGE.fullmatch(line)
            if not match:
                raise MapFormatError(f"expected an edge '{{a,b}}' with whole numbers >= 0, got '{line}'",
                                     path=source, line=number)
            a, b = int(match[1]), int(match[2])
            for v in (a, b):
                if v not in vertices:
                    raise MapFormatError(f"edge {{{a},{b}}}: vertex {v} is not listed after 'V ='",
                                         path=source, line=number)
            ca, cb = (a % width, a // width), (b % width, b // width)
            if not are_neighbours(ca, cb):
                raise MapFormatError(f"edge {{{a},{b}}} joins cells {ca} and {cb}, which are not neighbours "
                                     f"in a grid {width} wide", path=source, line=number)
            key = frozenset((a, b))
            if key in edges:
                raise MapFormatError(f"edge {{{a},{b}}} is listed twice (first on line {edges[key]})",
                                     path=source, line=number)
            edges[key] = number
    if section != "E":
        raise MapFormatError("missing " + ("'V =' and 'E ='" if section is None else "'E ='"), path=source)
    if not vertices:
        raise MapFormatError("the map lists no vertex", path=source)
    height = max(vertices) // width + 1 if height is None else height
    if width * height > MAX_TILES:  # every unlisted tile becomes a blocked cell: refuse, do not hang
        raise MapFormatError(f"a {width}x{height} grid has more than {MAX_TILES:,} tiles; is the width "
                             f"or the largest vertex ({max(vertices)}) a typo?", path=source)
    start_vertices, goal_vertices = agents_in_order(starts, goals, source=source)

    def cell(v: int) -> Cell:
        return (v % width, v // width)

    free = {cell(v) for v in vertices}
    if width * height > SPARSE_TILES and len(free) < MIN_FREE_SHARE * width * height:
        raise MapFormatError(f"the file lists {len(free):,} free tiles of a {width}x{height} grid, under "
                             f"{MIN_FREE_SHARE:.0%} of it: is the width or the size in the file name a typo? (a "
                             f"map over {SPARSE_TILES:,} tiles lists at least {MIN_FREE_SHARE:.0%})", path=source)
    check_blocked(width * height - len(free), source)
    blocked = frozenset(itertools.product(range(width), range(height))).difference(free)
    joined = {frozenset(map(cell, key)) for key in edges}
    walls = set()
    for x, y in free:
        for other in ((x + 1, y), (x, y + 1)):
            if other in free and frozenset(((x, y), other)) not in joined:
                walls.add(wall((x, y), other))
    grid = Grid.of_checked_cells(width, height, blocked, frozenset(walls), free)
    return located_instance(grid, [cell(v) for v in start_vertices], [cell(v) for v in goal_vertices], name, source)


def format_ozomap(instance: Instance) -> str:
    """The thesis/boOX text of an instance: free cells in index order, edges sorted.

    >>> print(format_ozomap(Instance(Grid(2, 1), [(0, 0)], [(1, 0)])), end="")
    V =
    (0,1,0)
    (1,0,1)
    E =
    {0,1}
    """
    grid = instance.grid
    start_of = {cell: agent for agent, cell in enumerate(instance.starts, start=1)}
    goal_of = {cell: agent for agent, cell in enumerate(instance.goals, start=1)}
    lines = ["V ="]
    lines += [f"({grid.index(c)},{start_of.get(c, 0)},{goal_of.get(c, 0)})" for c in grid.cells]
    lines.append("E =")
    lines += [f"{{{i},{j}}}" for i, j in sorted(sorted((grid.index(a), grid.index(b))) for a, b in grid.edges())]
    return "\n".join(lines) + "\n"


def read_ozomap(path: str | FilePath, *, width: int | None = None) -> Instance:
    """Load a ``.ozomap``/``.mpf`` file; its width comes from ``width`` or a ``WxH`` file name."""
    path = FilePath(path)
    size = size_from_filename(path)
    height = None
    if size is not None:
        if width is not None and width != size[0]:
            raise MapFormatError(f"the width {width} contradicts the {size[0]}x{size[1]} in the file name",
                                 path=path)
        width, height = size
    elif width is None:
        raise MapFormatError("the grid width is unknown: name the file WxH_... (e.g. 10x2_6a_snake.ozomap) "
                             "or give the width (--width W)", path=path)
    return parse_ozomap(read_text(path, "map"), width=width, height=height, source=path,
                        name=name_from_filename(path))


__all__ = ["parse_ozomap", "format_ozomap", "read_ozomap", "ozomap_filename"]
