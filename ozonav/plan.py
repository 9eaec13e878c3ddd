"""Plans: one path per agent, their metrics, and the plan file.

An agent stays at its last cell after its path ends. Its *cost* is the last time it arrives at
its goal and stays there (the MAPF benchmark definition), so trailing waits cost nothing.

>>> plan = [[(0, 0), (1, 0), (1, 0)], [(2, 0), (2, 1), (2, 0), (2, 0)]]
>>> sum_of_costs(plan), makespan(plan), fuel(plan)
(3, 2, 3)
>>> position(plan[0], 10)
(1, 0)
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path as FilePath

from . import arguments
from .errors import LimitError, PlanError, PlanShapeError
from .files import decode_text, parse_json, read_bytes, write_text
from .limits import MAX_AGENTS, MAX_PLAN_CELLS
from .types import Cell, Path, Plan


def position(path: Path, t: int) -> Cell:
    """Where an agent is at time ``t`` (its last cell once the path has ended)."""
    return path[t] if t < len(path) else path[-1]


def cost(path: Path) -> int:
    """The last time the agent arrives at its final cell and stays."""
    t = len(path) - 1
    while t > 0 and path[t - 1] == path[-1]:
        t -= 1
    return t


def trimmed(path: Path) -> Path:
    """The path without the waits at its goal after its cost."""
    return list(path[: cost(path) + 1])


def sum_of_costs(plan: Plan) -> int:
    return sum(cost(p) for p in plan)


def makespan(plan: Plan) -> int:
    """The time when every agent has arrived for good."""
    return max((cost(p) for p in plan), default=0)


def fuel(plan: Plan) -> int:
    """Moves made (waits are free)."""
    return sum(a != b for p in plan for a, b in zip(p, p[1:]))


def padded(plan: Plan, length: int | None = None) -> Plan:
    """Every path extended by waits at its end to ``length`` cells (default: the longest)."""
    length = max((len(p) for p in plan), default=0) if length is None else length
    return [list(p) + [p[-1]] * (length - len(p)) for p in plan]


def plan_to_json(plan: Plan) -> dict:
    """The plan-file object ``{"paths": [[[x, y], ...], ...]}``."""
    return {"paths": [[[x, y] for x, y in p] for p in plan]}


def plan_from_json(data: object, *, source: object = "<plan>") -> Plan:
    """Read the plan-file object, checking its shape and bounds; errors name ``source``."""
    paths = data.get("paths") if isinstance(data, dict) else None
    if not isinstance(paths, list):
        raise PlanShapeError('expected an object {"paths": [[[x, y], ...], ...]}', path=source)
    return arguments.plan(paths, PlanShapeError, source=source)


def read_plan(file: str | FilePath) -> Plan:
    """Load a plan file (JSON); one over the bounds is refused before it is parsed (see :func:`read_plan_json`)."""
    return plan_from_json(read_plan_json(file), source=file)


def read_plan_json(file: str | FilePath, *, before_parse: Callable[[int, int], None] | None = None) -> object:
    """The JSON value of a plan file, not yet checked as a plan; one over the bounds is refused unparsed.

    Every cell is a ``[x, y]`` list, so the ``[`` in the text bound the cells from above: a file
    with more than :data:`~ozonav.limits.MAX_PLAN_CELLS` (plus one per path) is refused at once,
    not after a parse of gigabytes. ``before_parse(cells, paths)``, when given, sees lower bounds
    on the file's cells and paths counted in its text (see :func:`counted_cells`) and may refuse
    the work they imply before the parse (as ``ozonav simulate`` does).
    """
    arguments.file_name(file)
    data = read_bytes(file, PlanError, "plan")
    lists = data.count(b"[")                       # before the text is decoded: no second copy
    if lists > MAX_PLAN_CELLS + MAX_AGENTS + 1:
        raise LimitError(f"the plan file holds up to {lists:,} cells ([x, y] lists), more than the "
                         f"{MAX_PLAN_CELLS:,} cells of all paths OzoNav accepts", path=file)
    if before_parse is not None:
        before_parse(*counted_cells(data))
    text = decode_text(data, file, PlanError, "plan")
    del data
    return parse_json(text, file, PlanError, "plan")


_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"')
_NUMBERS = bytes.maketrans(b"-123456789", b"0" * 10)


def counted_cells(data: bytes) -> tuple[int, int]:
    """The cells (lists that begin with a number) and the non-empty paths (``[[``) in a plan
    file's text, outside its strings, counted without parsing it.

    >>> counted_cells(b'{"paths": [[[0, 0], [1, 0]], [ [2,0] ], []], "note": "[[9, 9]]"}')
    (3, 2)
    """
    if b'"' in data:
        data = _STRING.sub(b'""', data)
    data = data.translate(_NUMBERS, b" \t\r\n")    # every number's first character a 0, no spaces
    return data.count(b"[0"), data.count(b"[[")


def write_plan(plan: Plan, file: str | FilePath) -> None:
    """Save a plan file (atomically): one agent a line, so diffs stay readable.

    The plan is checked as :func:`read_plan` checks a file, so what is written reads back.
    """
    plan = arguments.plan(plan, PlanShapeError)
    arguments.file_name(file)
    import json  # here, not at import: ``ozonav solve`` without a plan file never loads it (start-up)
    lines = ",\n  ".join(json.dumps(p) for p in plan_to_json(plan)["paths"])
    write_text(file, '{"paths": [\n  ' + lines + "\n]}\n", PlanError, "plan")


__all__ = ["position", "cost", "trimmed", "sum_of_costs", "makespan", "fuel", "padded",
           "plan_to_json", "plan_from_json", "read_plan", "read_plan_json", "counted_cells", "write_plan"]
