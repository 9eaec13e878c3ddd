"""Argument checks for the library's public entry points: one wording, the argument named.

A wrong type raises :class:`~ozonav.errors.ArgumentTypeError` (also a ``TypeError``), a wrong
value :class:`~ozonav.errors.ArgumentValueError` (also a ``ValueError``), so that a call from a
notebook fails at its first line with what to change, never deep inside a solver.

>>> whole(1.5, "robust")
Traceback (most recent call last):
ozonav.errors.ArgumentTypeError: robust must be a whole number, not 1.5 (float)
>>> seconds(float("nan"), "time_limit")
Traceback (most recent call last):
ozonav.errors.ArgumentValueError: time_limit must be None or 0 or more seconds, not nan
>>> cell([0.5, 1], "agent 1, time 2")
Traceback (most recent call last):
ozonav.errors.ArgumentTypeError: agent 1, time 2: expected an [x, y] cell of two whole numbers, got [0.5, 1]
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from numbers import Real

from .errors import ArgumentTypeError, ArgumentValueError, OzonavError
from .limits import MAX_AGENTS, MAX_PATH_LENGTH, MAX_PLAN_CELLS, check_count
from .types import Cell, Plan

#: A larger k is almost surely a typo, and each conflict would add k constraints per branch.
MAX_ROBUST = 100


def _shown(value: object) -> str:
    """A value as a message shows it: JSON where it has one (``[0.5, 1]``), else its repr."""
    import json  # here, not at import: a command that reads no JSON never loads it (start-up)
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _typed(value: object) -> str:
    return f"{_shown(value)} ({type(value).__name__})"


def is_whole(value: object) -> bool:
    """Whether ``value`` is a whole number (an ``int`` or numpy integer, never a ``bool``)."""
    return not isinstance(value, bool) and hasattr(value, "__index__") and isinstance(value, Real)


def whole(value: object, name: str, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an ``int`` if it is a whole number in ``low..high`` (either end may be open)."""
    if not is_whole(value):
        raise ArgumentTypeError(f"{name} must be a whole number, not {_typed(value)}")
    value = int(value)
    if (low is not None and value < low) or (high is not None and value > high):
        span = (f"from {low:,} to {high:,}" if low is not None and high is not None
                else f">= {low:,}" if low is not None else f"<= {high:,}")
        raise ArgumentValueError(f"{name} must be a whole number {span}, not {value}")
    return value


def robust(value: object) -> int:
    """``k`` of a k-robust plan: a whole number from 0 to :data:`MAX_ROBUST`."""
    return whole(value, "robust", 0, MAX_ROBUST)


#: A time limit of this many seconds or more (``inf`` too) is no limit: ``None``.
NO_LIMIT_S = 1e9


def seconds(value: object, name: str, *, optional: bool = True) -> float | None:
    """A duration: ``None`` (no limit, when ``optional``) or a real number >= 0 (not NaN).

    With ``optional``, :data:`NO_LIMIT_S` or more (``inf``) is ``None`` too: a clock reading that
    far ahead overflows the system's timers.
    """
    if value is None and optional:
        return None
    none = "None or " if optional else ""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ArgumentTypeError(f"{name} must be {none}a number of seconds, not {_typed(value)}")
    if not value >= 0:                                         # NaN too: it would never stop
        raise ArgumentValueError(f"{name} must be {none}0 or more seconds, not {value:g}")
    return None if optional and value >= NO_LIMIT_S else float(value)


def solver_arguments(instance_: object, robust_: object, time_limit: object,
                     node_limit: object = None) -> tuple[int, float | None]:
    """What every solver checks first: the instance, ``robust``, ``time_limit`` (and ``node_limit``)."""
    instance(instance_)
    if node_limit is not None:
        whole(node_limit, "node_limit", 0)
    return robust(robust_), seconds(time_limit, "time_limit")


def choice(value: object, name: str, options: Iterable[str]) -> str:
    """One of ``options`` (a string)."""
    options = tuple(options)
    if value not in options:
        raise ArgumentValueError(f"{name} must be one of {', '.join(map(repr, options))}, not {_shown(value)}")
    return value


def file_name(value: object, name: str = "file") -> object:
    """A file name: a ``str`` or a path-like object."""
    if not isinstance(value, (str, os.PathLike)) or value == "":
        raise ArgumentTypeError(f"{name} must be a file name (str or pathlib.Path), not {_typed(value)}")
    if "\0" in os.fspath(value):                 # the system's calls refuse it with a bare ValueError
        raise ArgumentValueError(f"{name}: a file name cannot hold a NUL character, not {_shown(os.fspath(value))}")
    return value


def instance(value: object, name: str = "instance"):
    """An :class:`~ozonav.grid.Instance` (``maps.load("snake")``, ``Instance(Grid(3, 1), ...)``)."""
    from .grid import Instance
    if not isinstance(value, Instance):
        raise ArgumentTypeError(f"{name} must be an ozonav.grid.Instance (e.g. maps.load('snake')), "
                                f"not {_typed(value)}")
    return value


def cell(value: object, where: str, error: type[OzonavError] = ArgumentTypeError) -> Cell:
    """``value`` as an ``(x, y)`` tuple if it is a pair of whole numbers; else ``error`` at ``where``."""
    if type(value) is tuple and len(value) == 2 and type(value[0]) is int and type(value[1]) is int:
        return value                                              # the common case, fast
    if not (isinstance(value, (list, tuple)) and len(value) == 2 and all(is_whole(v) for v in value)):
        raise error(f"{where}: expected an [x, y] cell of two whole numbers, got {_shown(value)}")
    return (int(value[0]), int(value[1]))


def plan(value: object, error: type[OzonavError], *, source: object = None, empty_ok: bool = False) -> Plan:
    """``value`` as a list of paths of ``(x, y)`` tuples, within the documented bounds.

    A plan is a list of paths (one per agent), a path a non-empty list of cells; ``error``
    (located at ``source``) says which agent and time is wrong. ``empty_ok`` lets an empty path
    through (the validator reports it as a finding).
    """
    if not isinstance(value, (list, tuple)):
        raise error(f"a plan must be a list of paths (one per agent), not {_typed(value)}", path=source)
    try:
        check_count(len(value), MAX_AGENTS, "paths")
        paths, cells = [], 0
        for agent, path in enumerate(value, start=1):
            if not isinstance(path, (list, tuple)) or not (path or empty_ok):
                raise error(f"agent {agent}: the path must be a non-empty list of [x, y] cells, "
                            f"not {_typed(path)}", path=source)
            check_count(len(path), MAX_PATH_LENGTH, f"cells in the path of agent {agent}")
            cells += len(path)
            check_count(cells, MAX_PLAN_CELLS, f"cells in the paths of agents 1 to {agent}")
            paths.append([cell(c, f"agent {agent}, time {t}", error) for t, c in enumerate(path)])
    except OzonavError as e:
        raise e.at(source) if source is not None else e from None
    return paths


__all__ = ["MAX_ROBUST", "NO_LIMIT_S", "is_whole", "whole", "robust", "seconds", "solver_arguments", "choice", "file_name", "instance", "cell",
           "plan"]
