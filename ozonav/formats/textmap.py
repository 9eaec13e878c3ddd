"""The OzoNav hand-drawn text map (``.txt``, format in ``maps/README.md``).

``+---+`` corners, ``---`` and ``|`` walls, ``###`` blocked tiles, ``s1``/``g1`` for agent 1's start
and goal, and ``name:`` / ``description:`` header lines before the drawing.

>>> inst = parse_text_map(format_text_map(Instance(Grid(2, 1), [(0, 0)], [(1, 0)], "tiny")))
>>> inst.name, inst.starts, inst.goals
('tiny', ((0, 0),), ((1, 0),))
"""

from __future__ import annotations

import re
from pathlib import Path as FilePath

from ..errors import MapFormatError
from ..grid import Grid, Instance, wall
from ..types import Cell
from ._common import agents_in_order, located_instance, name_from_filename, read_text

_TOKENS = re.compile(r"(?:[sSgG][0-9]{1,9})+")   # at most 9 digits: int() refuses 4300+ with a ValueError
_TOKEN = re.compile(r"([sSgG])([0-9]{1,9})")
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
    start_cells, goal_cells = agents_in_order(starts, goals, source=source, show_where=True)
    # A wall next to a blocked tile changes nothing; dropping it keeps one Instance per map.
    walls = {w for w in walls if not (w & blocked)}
    grid = Grid(width, height, frozenset(blocked), frozenset(walls))
    return located_instance(grid, start_cells, goal_cells, header.get("name", name), source)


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
    return parse_text_map(read_text(path, "map"), source=path, name=name_from_filename(path))


__all__ = ["read_header", "parse_text_map", "format_text_map", "read_text_map", "HEADER_KEYS"]
