"""What the three map readers share: file names, reading a file, and turning agents into an instance.

Each reader locates its errors in the file it reads; these helpers keep the wording the same for
every format.

>>> name_from_filename("maps/10x2_6a_snake.ozomap"), size_from_filename("maps/10x2_6a_snake.ozomap")
('snake', (10, 2))
"""

from __future__ import annotations

import re
from pathlib import Path as FilePath
from typing import TypeVar

from .. import files
from ..errors import MapFormatError, OzonavError
from ..grid import Grid, Instance
from ..types import Cell

# ``10x2`` at the start of a file name, then the end or ``_``; an optional ``6a_`` agent count.
_SIZE_NAME = re.compile(r"^([0-9]+)x([0-9]+)(?=_|$)(?:_(?:[0-9]+a_)?)?(.*)$")

Where = TypeVar("Where")   # how a reader names an agent's place: a vertex index or a cell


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


def read_text(path: FilePath, what: str) -> str:
    """The UTF-8 text of a ``what`` file (map, scenario); any failure is a located MapFormatError."""
    return files.read_text(path, MapFormatError, what)


def agents_in_order(starts: dict[int, tuple[Where, int]], goals: dict[int, tuple[Where, int]], *,
                    source: object, show_where: bool = False) -> tuple[list[Where], list[Where]]:
    """The starts and goals of agents ``1..k`` found in a file, each given as ``agent -> (where, line)``.

    Every agent needs both a start and a goal, and no number may be skipped; ``show_where`` puts
    the place of the lone start or goal into the message.

    >>> agents_in_order({1: ((0, 0), 2)}, {1: ((1, 0), 2)}, source="m.txt")
    ([(0, 0)], [(1, 0)])
    >>> agents_in_order({2: (5, 3)}, {2: (6, 3)}, source="m.ozomap")
    Traceback (most recent call last):
    ozonav.errors.MapFormatError: m.ozomap: agents must be numbered 1 to 1; agent 1 is missing
    """
    for agent in sorted(set(starts) | set(goals)):
        for table, kind, other in ((starts, "start", goals), (goals, "goal", starts)):
            if agent not in table:
                where = f" at {other[agent][0]}" if show_where else ""
                raise MapFormatError(f"agent {agent} has a {'goal' if kind == 'start' else 'start'}{where} "
                                     f"but no {kind}", path=source, line=other[agent][1])
    count = len(starts)
    if sorted(starts) != list(range(1, count + 1)):
        missing = min(set(range(1, count + 1)) - set(starts))
        raise MapFormatError(f"agents must be numbered 1 to {count}; agent {missing} is missing", path=source)
    return [starts[a][0] for a in range(1, count + 1)], [goals[a][0] for a in range(1, count + 1)]


def located_instance(grid: Grid, starts: list[Cell], goals: list[Cell], name: str, source: object) -> Instance:
    """``Instance(grid, starts, goals, name)``, its InstanceError located in ``source``."""
    try:
        return Instance(grid, tuple(starts), tuple(goals), name)
    except OzonavError as e:
        raise e.at(source) from None
