"""Map and instance files: the thesis/boOX format, MovingAI ``.map``/``.scen`` and OzoNav text maps.

Three formats, each read and written:

``.ozomap`` / ``.mpf``
    The text format of thesis Figure 4.4 (also read by boOX): ``V =``, one ``(v,s,g)`` line per
    free cell (vertex index ``v = y * W + x``, ``s``/``g`` the agent starting/ending there, agents
    numbered from 1, 0 for none), then ``E =`` and one ``{a,b}`` line per edge. The width is not in
    the file; it comes from a leading ``WxH`` in the file name (``10x2_6a_snake.ozomap``) or the
    ``width`` argument. Unlisted cells are blocked; a missing edge between two listed neighbours
    is a wall.
``.map`` + ``.scen``
    The MovingAI benchmark: an ASCII grid (``.``, ``G``, ``S`` free; ``@``, ``O``, ``T``, ``W``
    blocked) and a scenario whose first ``k`` lines are the agents. It has no walls.
``.txt``
    The OzoNav hand-drawn map (see ``maps/README.md``): ``+---+`` corners, ``---`` and ``|``
    walls, ``###`` blocked tiles, ``s1``/``g1`` for agent 1's start and goal, and ``name:`` /
    ``description:`` header lines.

Every reader parses with regular expressions (nothing is evaluated) and raises a
:class:`~ozonav.errors.MapFormatError` or :class:`~ozonav.errors.InstanceError` naming the file and
the line.

>>> inst = parse_text_map('''name: tiny
... +---+---+
... | s1| g1|
... +---+---+''')
>>> inst.starts, inst.goals, inst.grid.walls == {wall((0, 0), (1, 0))}
(((0, 0),), ((1, 0),), True)
"""

from __future__ import annotations

import heapq
import math
import re
from pathlib import Path as FilePath

from .errors import InstanceError, MapFormatError, OzonavError
from .grid import Grid, Instance, are_neighbours, wall
from .types import Cell

OZOMAP_SUFFIXES = (".ozomap", ".mpf")
MOVINGAI_SUFFIX = ".map"
TEXT_SUFFIX = ".txt"
SUFFIXES = (*OZOMAP_SUFFIXES, MOVINGAI_SUFFIX, TEXT_SUFFIX)

# ``10x2`` at the start of a file name, then the end or ``_``; an optional ``6a_`` agent count.
_SIZE_NAME = re.compile(r"^(\d+)x(\d+)(?=_|$)(?:_(?:\d+a_)?)?(.*)$")


def _read_text(path: FilePath, what: str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MapFormatError(f"no such {what} file", path=path) from None
    except UnicodeDecodeError:
        raise MapFormatError(f"the {what} file is not UTF-8 text", path=path) from None
    except OSError as e:
        raise MapFormatError(f"cannot read the {what} file: {e.strerror or e}", path=path) from None


def _instance(grid: Grid, starts: list[Cell], goals: list[Cell], name: str, source: object) -> Instance:
    try:
        return Instance(grid, tuple(starts), tuple(goals), name)
    except OzonavError as e:
        raise e.at(source) from None


def size_from_filename(path: str | FilePath) -> tuple[int, int] | None:
    """The ``(width, height)`` a file name starts with, as in ``10x2_6a_snake.ozomap``.

    >>> size_from_filename("maps/10x2_6a_snake.ozomap"), size_from_filename("snake.ozomap")
    ((10, 2), None)
    """
    match = _SIZE_NAME.match(FilePath(path).stem)
    return (int(match[1]), int(match[2])) if match else None


def name_from_filename(path: str | FilePath) -> str:
    """The map name in a file name, without a leading ``WxH_`` and ``Na_``.

    >>> name_from_filename("10x2_6a_snake.ozomap"), name_from_filename("maps/rotation.txt")
    ('snake', 'rotation')
    """
    stem = FilePath(path).stem
    match = _SIZE_NAME.match(stem)
    return match[3] if match and match[3] else stem


def ozomap_filename(instance: Instance) -> str:
    """The file name that lets the thesis format be read back: ``WxH_Ka_name.ozomap``.

    >>> ozomap_filename(Instance(Grid(10, 2), [(0, 0)], [(9, 1)], "snake"))
    '10x2_1a_snake.ozomap'
    """
    name = instance.name or "map"
    return f"{instance.grid.size}_{instance.num_agents}a_{name}.ozomap"


# --------------------------------------------------------------------------- thesis / boOX format

_VERTEX = re.compile(r"\(\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*\)")
_EDGE = re.compile(r"\{\s*(\d+)\s*,\s*(\d+)\s*\}")
_HEADER = re.compile(r"([VE])\s*=")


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
    for agent in sorted(set(starts) | set(goals)):
        for table, kind, other in ((starts, "start", goals), (goals, "goal", starts)):
            if agent not in table:
                raise MapFormatError(f"agent {agent} has a {'goal' if kind == 'start' else 'start'} "
                                     f"but no {kind}", path=source, line=other[agent][1])
    count = len(starts)
    if sorted(starts) != list(range(1, count + 1)):
        missing = min(set(range(1, count + 1)) - set(starts))
        raise MapFormatError(f"agents must be numbered 1 to {count}; agent {missing} is missing", path=source)

    def cell(v: int) -> Cell:
        return (v % width, v // width)

    free = {cell(v) for v in vertices}
    blocked = {(x, y) for y in range(height) for x in range(width)} - free
    joined = {frozenset(map(cell, key)) for key in edges}
    walls = set()
    for x, y in free:
        for other in ((x + 1, y), (x, y + 1)):
            if other in free and frozenset(((x, y), other)) not in joined:
                walls.add(wall((x, y), other))
    grid = Grid(width, height, frozenset(blocked), frozenset(walls))
    return _instance(grid, [cell(starts[a][0]) for a in range(1, count + 1)],
                     [cell(goals[a][0]) for a in range(1, count + 1)], name, source)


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
    return parse_ozomap(_read_text(path, "map"), width=width, height=height, source=path,
                        name=name_from_filename(path))


# --------------------------------------------------------------------------- MovingAI .map and .scen

_MOVINGAI_FREE = frozenset(".GS")
_MOVINGAI_BLOCKED = frozenset("@OTW")


def parse_movingai_map(text: str, *, source: object = "<map>") -> Grid:
    """Read a MovingAI ``.map`` grid.

    >>> g = parse_movingai_map("type octile\\nheight 2\\nwidth 3\\nmap\\n..@\\nT..\\n")
    >>> g.size, sorted(g.blocked)
    ('3x2', [(0, 1), (2, 0)])
    """
    lines = text.splitlines()
    fields: dict[str, int] = {}
    number = 0
    for key in ("type", "height", "width", "map"):
        number += 1
        line = lines[number - 1].strip() if number <= len(lines) else ""
        if key == "type":
            if not re.fullmatch(r"type\s+\S+", line):
                raise MapFormatError(f"expected 'type octile', got '{line}'", path=source, line=number)
        elif key == "map":
            if line != "map":
                raise MapFormatError(f"expected 'map', got '{line}'", path=source, line=number)
        else:
            match = re.fullmatch(rf"{key}\s+(\d+)", line)
            if not match or int(match[1]) < 1:
                raise MapFormatError(f"expected '{key} N' with a whole number N >= 1, got '{line}'",
                                     path=source, line=number)
            fields[key] = int(match[1])
    width, height = fields["width"], fields["height"]
    rows = lines[4:]
    while rows and not rows[-1].strip():
        rows.pop()
    if len(rows) != height:
        raise MapFormatError(f"the header says height {height} but {len(rows)} rows follow 'map'", path=source,
                             line=4 + min(len(rows), height) + (len(rows) < height))
    blocked = set()
    for y, row in enumerate(rows):
        number = 5 + y
        row = row.rstrip("\r")
        if len(row) != width:
            raise MapFormatError(f"row {y} has {len(row)} tiles, the header says width {width}",
                                 path=source, line=number)
        for x, char in enumerate(row):
            if char in _MOVINGAI_BLOCKED:
                blocked.add((x, y))
            elif char not in _MOVINGAI_FREE:
                raise MapFormatError(f"column {x + 1}: unknown tile {char!r} (free: . G S, blocked: @ O T W)",
                                     path=source, line=number)
    return Grid(width, height, frozenset(blocked))


def format_movingai_map(grid: Grid) -> str:
    """The MovingAI ``.map`` text of a grid; walls cannot be written (the format has none).

    >>> print(format_movingai_map(Grid(3, 1, blocked={(1, 0)})), end="")
    type octile
    height 1
    width 3
    map
    .@.
    """
    if grid.walls:
        raise MapFormatError(f"a MovingAI .map has no walls between tiles and this grid has {len(grid.walls)}; "
                             "save it as .ozomap or .txt")
    rows = ["".join("@" if (x, y) in grid.blocked else "." for x in range(grid.width)) for y in range(grid.height)]
    return "\n".join([f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap", *rows]) + "\n"


def octile_distance(grid: Grid, start: Cell, goal: Cell) -> float:
    """The MovingAI ``optimal_length``: shortest 8-connected length, no corner cutting.

    A diagonal step costs sqrt(2) and needs both side tiles free. Returns 0.0 when the goal is
    unreachable (MovingAI scenarios never hold such agents).

    >>> round(octile_distance(Grid(3, 3), (0, 0), (2, 1)), 4)
    2.4142
    """
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) == goal:
            return d
        if d > dist[(x, y)]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                nxt = (x + dx, y + dy)
                if (dx, dy) == (0, 0) or not grid.is_free(nxt):
                    continue
                if dx and dy and not (grid.is_free((x + dx, y)) and grid.is_free((x, y + dy))):
                    continue
                nd = d + (math.sqrt(2) if dx and dy else 1.0)
                if nd < dist.get(nxt, math.inf) - 1e-12:
                    dist[nxt] = nd
                    heapq.heappush(heap, (nd, nxt))
    return 0.0


def parse_scen(text: str, grid: Grid, *, agents: int | None = None,
               source: object = "<scen>") -> tuple[list[Cell], list[Cell]]:
    """The starts and goals of the first ``agents`` lines (default: all) of a MovingAI scenario.

    >>> parse_scen("version 1\\n0\\tm.map\\t3\\t1\\t0\\t0\\t2\\t0\\t2\\n", Grid(3, 1))
    ([(0, 0)], [(2, 0)])
    """
    lines = text.splitlines()
    if not lines or not re.fullmatch(r"version\s+\S+", lines[0].strip()):
        raise MapFormatError("expected 'version 1' on the first line", path=source, line=1)
    starts: list[Cell] = []
    goals: list[Cell] = []
    seen: dict[tuple[str, Cell], tuple[int, int]] = {}
    for number, raw in enumerate(lines[1:], start=2):
        if agents is not None and len(starts) == agents:
            break
        if not raw.strip():
            continue
        parts = raw.strip().split("\t")
        if len(parts) != 9:
            parts = raw.split()   # a scenario with spaces and a map name without spaces also reads
        if len(parts) != 9:
            raise MapFormatError("expected 9 tab-separated fields: bucket, map, width, height, "
                                 "start_x, start_y, goal_x, goal_y, optimal_length", path=source, line=number)
        numbers = parts[2:8]
        if not all(re.fullmatch(r"\d+", n) for n in numbers):
            raise MapFormatError(f"width, height and coordinates must be whole numbers >= 0, got "
                                 f"{' '.join(numbers)}", path=source, line=number)
        w, h, sx, sy, gx, gy = map(int, numbers)
        if (w, h) != (grid.width, grid.height):
            raise MapFormatError(f"the scenario is for a {w}x{h} map, the map is {grid.size}", path=source, line=number)
        agent = len(starts) + 1
        for kind, cell in (("start", (sx, sy)), ("goal", (gx, gy))):
            if not grid.in_bounds(cell):
                raise InstanceError(f"agent {agent}: {kind} {cell} lies outside the {grid.size} grid",
                                    path=source, line=number)
            if cell in grid.blocked:
                raise InstanceError(f"agent {agent}: {kind} {cell} is a blocked cell", path=source, line=number)
            if (kind, cell) in seen:
                other, other_line = seen[(kind, cell)]
                raise InstanceError(f"agents {other} and {agent} share the {kind} {cell} "
                                    f"(agent {other} on line {other_line})", path=source, line=number)
            seen[(kind, cell)] = (agent, number)
        starts.append((sx, sy))
        goals.append((gx, gy))
    if agents is not None and len(starts) < agents:
        raise InstanceError(f"asked for {agents} agents, the scenario has {len(starts)}", path=source)
    return starts, goals


def format_scen(instance: Instance, *, map_name: str = "map.map") -> str:
    """The MovingAI scenario of an instance; ``optimal_length`` is the octile distance.

    The bucket is ``int(optimal_length // 4)`` as in the MovingAI scenarios.

    >>> format_scen(Instance(Grid(3, 1), [(0, 0)], [(2, 0)]), map_name="m.map").split()
    ['version', '1', '0', 'm.map', '3', '1', '0', '0', '2', '0', '2.00000000']
    """
    grid = instance.grid
    lines = ["version 1"]
    for (sx, sy), (gx, gy) in zip(instance.starts, instance.goals):
        length = octile_distance(grid, (sx, sy), (gx, gy))
        lines.append("\t".join(map(str, (int(length // 4), map_name, grid.width, grid.height, sx, sy, gx, gy)))
                     + f"\t{length:.8f}")
    return "\n".join(lines) + "\n"


def read_movingai(path: str | FilePath, *, scen: str | FilePath | None = None,
                  agents: int | None = None) -> Instance:
    """Load a MovingAI ``.map`` and, if given, the first ``agents`` agents of a ``.scen``."""
    path = FilePath(path)
    grid = parse_movingai_map(_read_text(path, "map"), source=path)
    if scen is None:
        if agents:
            raise InstanceError(f"asked for {agents} agents but no scenario was given (--scen)", path=path)
        return Instance(grid, (), (), name_from_filename(path))
    scen = FilePath(scen)
    starts, goals = parse_scen(_read_text(scen, "scenario"), grid, agents=agents, source=scen)
    return _instance(grid, starts, goals, name_from_filename(path), scen)


# --------------------------------------------------------------------------- OzoNav text maps

_TOKENS = re.compile(r"(?:[sSgG]\d+)+")
_TOKEN = re.compile(r"([sSgG])(\d+)")
_HEADER_LINE = re.compile(r"([A-Za-z_]+)\s*:\s*(.*)")
HEADER_KEYS = ("name", "description")


def read_header(text: str, *, source: object = "<map>") -> dict[str, str]:
    """The ``key: value`` lines before the drawing of a text map.

    >>> read_header("# a comment\\nname: snake\\ndescription: six agents\\n+---+\\n")
    {'name': 'snake', 'description': 'six agents'}
    """
    header: dict[str, str] = {}
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if raw.startswith("+"):
            break
        if not line or line.startswith("#"):
            continue
        match = _HEADER_LINE.fullmatch(line)
        if not match:
            raise MapFormatError(f"expected 'name: ...', 'description: ...', a '# comment' or the drawing "
                                 f"starting with '+', got '{line}'", path=source, line=number)
        key = match[1].lower()
        if key not in HEADER_KEYS:
            raise MapFormatError(f"unknown header '{match[1]}' (known: {', '.join(HEADER_KEYS)})",
                                 path=source, line=number)
        if key in header:
            raise MapFormatError(f"'{key}:' is given twice", path=source, line=number)
        header[key] = match[2].strip()
    return header


def parse_text_map(text: str, *, source: object = "<map>", name: str = "") -> Instance:
    """Read an OzoNav hand-drawn text map (format in ``maps/README.md``).

    The ``name:`` header, if present, names the instance; otherwise ``name``.

    >>> inst = parse_text_map('''+---+---+---+
    ... | s1     ###|
    ... +   +---+---+
    ... | g1  s2  g2|
    ... +---+---+---+''')
    >>> inst.grid.size, sorted(inst.grid.blocked), sorted(map(sorted, inst.grid.walls))
    ('3x2', [(2, 0)], [[(1, 0), (1, 1)]])
    """
    header = read_header(text, source=source)
    lines = text.splitlines()
    first = next((i for i, raw in enumerate(lines) if raw.startswith("+")), None)
    if first is None:
        raise MapFormatError("no drawing: a text map needs a grid drawn from '+---+' lines", path=source)
    drawing: list[tuple[int, str]] = []
    for i in range(first, len(lines)):
        raw = lines[i].rstrip()
        if raw.startswith(("+", "|")):
            if len(drawing) != i - first:
                raise MapFormatError("the drawing must be one block of lines, without blank or comment "
                                     "lines in it", path=source, line=i + 1)
            drawing.append((i + 1, raw))
        elif raw and not raw.lstrip().startswith("#"):
            raise MapFormatError(f"a drawing line starts with '+' or '|', got '{raw}'", path=source, line=i + 1)
    if len(drawing) < 3 or len(drawing) % 2 == 0:
        raise MapFormatError("the drawing alternates '+---+' border lines and '|...|' tile lines, beginning "
                             "and ending with a border line", path=source, line=drawing[-1][0])
    top_number, top = drawing[0]
    corners = [i for i, char in enumerate(top) if char == "+"]
    if corners[0] != 0 or corners[-1] != len(top) - 1 or len(corners) < 2:
        raise MapFormatError("the top border must start and end with '+'", path=source, line=top_number)
    if any(b - a < 2 for a, b in zip(corners, corners[1:])):
        raise MapFormatError("two '+' corners touch: every tile needs at least one character",
                             path=source, line=top_number)
    width, height = len(corners) - 1, len(drawing) // 2
    spans = list(zip(corners, corners[1:]))

    blocked: set[Cell] = set()
    walls: set[frozenset[Cell]] = set()
    starts: dict[int, tuple[Cell, int]] = {}
    goals: dict[int, tuple[Cell, int]] = {}
    for row, (number, raw) in enumerate(drawing):
        if len(raw) > len(top):
            raise MapFormatError(f"the line is {len(raw)} characters long, the top border {len(top)}",
                                 path=source, line=number)
        line = raw.ljust(len(top))
        if row % 2 == 0:                                   # a border line: corners and '---' walls
            y = row // 2                                   # the wall is above tile row y
            for x, (a, b) in enumerate(spans):
                for corner in (a, b):
                    if line[corner] != "+":
                        raise MapFormatError(f"expected '+' at column {corner + 1}, as in the top border",
                                             path=source, line=number)
                segment = line[a + 1:b]
                outer = y in (0, height)
                if set(segment) == {"-"}:
                    if not outer:
                        walls.add(wall((x, y - 1), (x, y)))
                elif set(segment) == {" "} and not outer:
                    pass
                else:
                    raise MapFormatError(f"column {a + 2}: between two '+' write '{'-' * len(segment)}' for a wall"
                                         + ("" if outer else " or spaces for none") + f", got '{segment}'",
                                         path=source, line=number)
        else:                                              # a tile line: '|' walls and tile contents
            y = row // 2
            for i, corner in enumerate(corners):
                char = line[corner]
                if i in (0, width):
                    if char != "|":
                        raise MapFormatError(f"column {corner + 1}: the outer border needs '|', got {char!r}",
                                             path=source, line=number)
                elif char == "|":
                    walls.add(wall((i - 1, y), (i, y)))
                elif char != " ":
                    raise MapFormatError(f"column {corner + 1}: between tiles write '|' for a wall or a space, "
                                         f"got {char!r} (is a tile's text too wide?)", path=source, line=number)
            for x, (a, b) in enumerate(spans):
                content = line[a + 1:b].strip()
                if content in ("", "."):
                    continue
                if set(content) == {"#"}:
                    blocked.add((x, y))
                    continue
                tokens = content.split()
                if not all(_TOKENS.fullmatch(t) for t in tokens):
                    raise MapFormatError(f"tile ({x}, {y}): cannot read '{content}'; write s<agent> for a start, "
                                         "g<agent> for a goal, ### for a blocked tile", path=source, line=number)
                for token in tokens:
                    for kind, agent in _TOKEN.findall(token):
                        agent = int(agent)
                        table, what = (starts, "start") if kind in "sS" else (goals, "goal")
                        if agent < 1:
                            raise MapFormatError(f"tile ({x}, {y}): agents are numbered from 1, not {agent}",
                                                 path=source, line=number)
                        if agent in table:
                            raise MapFormatError(f"agent {agent} has a second {what} at ({x}, {y}) "
                                                 f"(first at {table[agent][0]}, line {table[agent][1]})",
                                                 path=source, line=number)
                        table[agent] = ((x, y), number)
    for agent in sorted(set(starts) | set(goals)):
        for table, kind, other in ((starts, "start", goals), (goals, "goal", starts)):
            if agent not in table:
                raise MapFormatError(f"agent {agent} has a {'goal' if kind == 'start' else 'start'} at "
                                     f"{other[agent][0]} but no {kind}", path=source, line=other[agent][1])
    count = len(starts)
    if sorted(starts) != list(range(1, count + 1)):
        missing = min(set(range(1, count + 1)) - set(starts))
        raise MapFormatError(f"agents must be numbered 1 to {count}; agent {missing} is missing", path=source)
    # A wall next to a blocked tile changes nothing; dropping it keeps one Instance per map.
    walls = {w for w in walls if not (w & blocked)}
    grid = Grid(width, height, frozenset(blocked), frozenset(walls))
    return _instance(grid, [starts[a][0] for a in range(1, count + 1)], [goals[a][0] for a in range(1, count + 1)],
                     header.get("name", name), source)


def format_text_map(instance: Instance, *, description: str = "") -> str:
    """The OzoNav text map of an instance; tiles are as wide as the longest tile text.

    >>> print(format_text_map(Instance(Grid(2, 1), [(0, 0)], [(1, 0)], "tiny")), end="")
    name: tiny
    +-----+-----+
    | s1    g1  |
    +-----+-----+
    """
    grid = instance.grid
    text: dict[Cell, str] = {}
    for agent, cell in enumerate(instance.starts, start=1):
        text[cell] = f"s{agent}"
    for agent, cell in enumerate(instance.goals, start=1):
        text[cell] = (text[cell] + " " if cell in text else "") + f"g{agent}"
    inner = max([3, *map(len, text.values())]) + 2         # one space either side
    lines = [f"name: {instance.name}"] if instance.name else []
    if description:
        lines.append(f"description: {description}")

    def border(y: int) -> str:                             # the line above tile row y
        segments = []
        for x in range(grid.width):
            closed = y in (0, grid.height) or not grid.has_edge((x, y - 1), (x, y))
            segments.append("-" * inner if closed else " " * inner)
        return "+" + "+".join(segments) + "+"

    for y in range(grid.height):
        lines.append(border(y))
        line = "|"
        for x in range(grid.width):
            if (x, y) in grid.blocked:
                line += "#" * inner
            else:
                line += (" " + text.get((x, y), "")).ljust(inner)
            line += "|" if x == grid.width - 1 or not grid.has_edge((x, y), (x + 1, y)) else " "
        lines.append(line)
    lines.append(border(grid.height))
    return "\n".join(lines) + "\n"


def read_text_map(path: str | FilePath) -> Instance:
    """Load an OzoNav ``.txt`` map; without a ``name:`` header the instance takes the file's name."""
    path = FilePath(path)
    return parse_text_map(_read_text(path, "map"), source=path, name=name_from_filename(path))


# --------------------------------------------------------------------------- dispatch on extension

def load_instance(path_or_name: str | FilePath, *, width: int | None = None, scen: str | FilePath | None = None,
                  agents: int | None = None) -> Instance:
    """Load an instance from a map file (by extension) or a bundled map name.

    Parameters
    ----------
    width : the grid width of a ``.ozomap``/``.mpf`` file whose name does not start with ``WxH``.
    scen : the MovingAI scenario of a ``.map`` file.
    agents : keep only the first ``agents`` agents (of the scenario, or of the map).

    Raises
    ------
    MapFormatError, InstanceError
        naming the file and line.

    >>> load_instance("snake").grid.size
    '10x2'
    """
    path = FilePath(path_or_name)
    if not path.exists() and path.suffix.lower() not in SUFFIXES and len(path.parts) == 1:
        from . import maps                                 # a bundled name, not a file
        if str(path_or_name) in maps.names():
            return load_instance(maps.path(str(path_or_name)), width=width, scen=scen, agents=agents)
        raise MapFormatError(f"no such file, and no bundled map of that name (bundled: {', '.join(maps.names())})",
                             path=path)
    if agents is not None and (isinstance(agents, bool) or not isinstance(agents, int) or agents < 0):
        raise InstanceError(f"the number of agents must be a whole number >= 0, not {agents!r}", path=path)
    suffix = path.suffix.lower()
    if width is not None and suffix not in OZOMAP_SUFFIXES:
        raise MapFormatError(f"a width only applies to .ozomap/.mpf files, not to {suffix or 'this'} files",
                             path=path)
    if scen is not None and suffix != MOVINGAI_SUFFIX:
        raise MapFormatError("a scenario (--scen) only applies to MovingAI .map files", path=path)
    if suffix == MOVINGAI_SUFFIX:
        return read_movingai(path, scen=scen, agents=agents)
    if suffix in OZOMAP_SUFFIXES:
        instance = read_ozomap(path, width=width)
    elif suffix == TEXT_SUFFIX:
        instance = read_text_map(path)
    else:
        what = f"unknown map extension '{path.suffix}'" if path.suffix else "the map file name has no extension"
        raise MapFormatError(f"{what} (known: {', '.join(SUFFIXES)})", path=path)
    if agents is None:
        return instance
    try:
        return instance.with_agents(agents)
    except OzonavError as e:
        raise e.at(path) from None


def save_instance(instance: Instance, path: str | FilePath, *, scen: str | FilePath | None = None,
                  description: str = "") -> list[FilePath]:
    """Write an instance in the format of ``path``'s extension; returns the files written.

    A ``.map`` also writes its agents to ``scen`` (default: the same name with ``.scen``) when the
    instance has agents. An ``.ozomap`` reads back only if its name starts with ``WxH``
    (see :func:`ozomap_filename`). ``description`` goes into a ``.txt`` header.
    """
    path = FilePath(path)
    suffix = path.suffix.lower()
    if suffix in OZOMAP_SUFFIXES:
        path.write_text(format_ozomap(instance), encoding="utf-8")
        return [path]
    if suffix == TEXT_SUFFIX:
        path.write_text(format_text_map(instance, description=description), encoding="utf-8")
        return [path]
    if suffix == MOVINGAI_SUFFIX:
        text = format_movingai_map(instance.grid)
        path.write_text(text, encoding="utf-8")
        if not instance.num_agents and scen is None:
            return [path]
        scen = path.with_suffix(".scen") if scen is None else FilePath(scen)
        scen.write_text(format_scen(instance, map_name=path.name), encoding="utf-8")
        return [path, scen]
    raise MapFormatError(f"unknown map extension '{path.suffix}' (known: {', '.join(SUFFIXES)})", path=path)


__all__ = ["load_instance", "save_instance", "parse_ozomap", "format_ozomap", "read_ozomap",
           "parse_movingai_map", "format_movingai_map", "parse_scen", "format_scen", "read_movingai",
           "octile_distance", "parse_text_map", "format_text_map", "read_text_map", "read_header",
           "size_from_filename", "name_from_filename", "ozomap_filename", "SUFFIXES"]
