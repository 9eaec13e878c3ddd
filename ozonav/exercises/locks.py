"""The student release's locks: a library function an exercise asks for cannot be called (or its
source read) from the release's kernel before that exercise's checker has said ``right``.

The release notebook (``python -m ozonav.exercises build``) runs, right after its setup cell,
``lock(globals(), {checker: guard names}, demos=[...])``. Each of those library functions is
replaced by a :class:`Locked` stand-in wherever the kernel can reach it by name: in the
notebook's namespace and in every loaded ``ozonav`` module (the one that defines it and every
one that imported it), so ``from ozonav.search import space_time_astar``, ``import
ozonav.search``, ``importlib.import_module``, ``sys.modules[...]`` and ``vars(module)`` all give
the stand-in. The function's lines read as blank through ``linecache`` (so ``inspect.getsource``
of the function or of its module shows no solution), and importing its module afresh
(``importlib.reload``, or ``del sys.modules[...]`` and ``import``) raises :class:`LockedError`.

Who still gets the real function:

- the course's own demonstration cells, as written: a cell's code is known by the file name
  IPython compiles it under (a hash of the cell's source, ``ipykernel.compiler``), and ``demos``
  lists those hashes; every cell on the call's stack must be one of them;
- the checkers (a ``check_*`` function of this package on the stack, nearer than any other
  cell), which compare an answer with the library; while the student's answer runs under a
  checker, a call of the stand-in is recorded as delegation (:mod:`._guard`) and fails it;
- library code called with no notebook cell on the stack (a widget's callback, a display thread);
- everybody, once the checker has said ``right``: the real functions are put back.

A call from any other cell (the student's, or a demonstration the student edited) raises
:class:`LockedError` naming the checker that unlocks it. Not stopped: reading the installed
files themselves (``open``, ``importlib.util.spec_from_file_location``) or this package's
private tables; the grader's guard still fails an answer that calls the library by any name.

>>> space = {"f": len}
>>> lock(space, {"check_nothing": ()}, demos=[]) == []
True
"""

from __future__ import annotations

import importlib
import inspect
import linecache
import os
import sys
from collections.abc import Callable, Iterable

from ..errors import OzonavError
from ._common import ON_RIGHT, PASSED
from ._guard import STAND_INS, _resolve, guarded_call, unlocked

_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))      # .../ozonav
_EXERCISES = os.path.dirname(os.path.abspath(__file__))


class LockedError(OzonavError):
    """A locked library function was called from a cell that is not the course's demonstration."""


class Locked:
    """Stands in for a library function in the release's kernel until ``checker`` has said right."""

    __slots__ = ("__name__", "_checker", "_demos")      # no __dict__: nothing on it leads to the function

    def __init__(self, function: Callable, checker: str, demos: frozenset[str]) -> None:
        STAND_INS[id(self)] = (self, function)
        self.__name__ = getattr(function, "__name__", "function")
        self._checker, self._demos = checker, demos

    def __call__(self, *args, **kwargs):
        real = unlocked(self)
        if self._checker in PASSED:
            return real(*args, **kwargs)
        name = guarded_call(real)
        if name is not None:                     # a student's answer runs under its checker
            from ._guard import Delegated
            raise Delegated(name)
        if _allowed(sys._getframe(1), self._demos):
            return real(*args, **kwargs)
        raise LockedError(f"{self.__name__} is what an exercise of this notebook asks you to write: it is "
                          f"yours to call once {self._checker} has said right (the demonstrations above "
                          "call it as the course wrote them).")

    def __repr__(self) -> str:
        return f"<{self.__name__}: locked until {self._checker} has said right>"


_CELLS: list[str] = []


def _cell_folder() -> str:
    if not _CELLS:
        from ipykernel.compiler import get_tmp_directory
        _CELLS.append(get_tmp_directory())
    return _CELLS[0]


def _allowed(frame, demos: frozenset[str]) -> bool:
    """Whether the call from ``frame`` gets the real function (module doc: demonstrations,
    checkers, library code without a cell on the stack)."""
    cells, caller, seen = _cell_folder(), frame, False
    while frame is not None:
        name = frame.f_code.co_filename
        if name.startswith(cells):
            if name[len(cells) + 1:].removesuffix(".py") not in demos:
                return False
            seen = True
        elif name.startswith(_EXERCISES) and frame.f_code.co_name.startswith("check_"):
            return True
        frame = frame.f_back
    first = caller.f_code.co_filename
    return seen or (first.startswith(_PACKAGE) and not first.startswith(_EXERCISES))


def cell_hash(source: str) -> str:
    """The name IPython's kernel compiles a cell of this source under (without folder and ``.py``)."""
    from ipykernel.compiler import get_tmp_hash_seed, murmur2_x86
    return str(murmur2_x86(source, get_tmp_hash_seed()))


#: What is locked in this kernel: (namespace, key, library function, checker), one per binding.
_LOCKED: list[tuple[dict, str, Callable, str]] = []
#: The stand-in of each locked function (by id of the function) and its checker.
_STANDS: dict[int, tuple[Locked, Callable, str]] = {}


def forbidden(constant: str) -> tuple[str, ...]:
    """The guard's ``module:name`` tuple that a ``module:CONSTANT`` string names.

    >>> forbidden("ozonav.exercises._guard:DEPENDENCIES")
    ('ozonav.execution:action_graph',)
    """
    module, name = constant.split(":")
    return getattr(importlib.import_module(module), name)


def _spaces(namespace: dict) -> list[dict]:
    """The notebook's namespace and every loaded ``ozonav`` module's."""
    modules = [m for n, m in list(sys.modules.items()) if (n == "ozonav" or n.startswith("ozonav.")) and m]
    return [namespace, *(vars(m) for m in modules)]


def lock(namespace: dict, exercises: dict[str, str | Iterable[str]], demos: Iterable[str]) -> list[str]:
    """Lock the library functions of each checker's exercise (a ``module:name`` tuple as in
    :mod:`._guard`, or the ``module:CONSTANT`` that holds one) in ``namespace`` and in the loaded
    ``ozonav`` modules; the names locked in ``namespace``."""
    allowed = frozenset(demos)
    for checker, names in exercises.items():
        if checker in PASSED:
            continue
        for key, (function, _) in _resolve(forbidden(names) if isinstance(names, str) else tuple(names)).items():
            if key not in _STANDS and inspect.isfunction(function):   # a method: in no module's namespace
                _STANDS[key] = (Locked(function, checker, allowed), function, checker)
    locked = []
    for space in _spaces(namespace):
        for name, value in list(space.items()):
            entry = _STANDS.get(id(value))
            if entry is not None and entry[1] is value:
                space[name] = entry[0]
                _LOCKED.append((space, name, value, entry[2]))
                if space is namespace:
                    locked.append(name)
    _hide_sources()
    if _unlock not in ON_RIGHT:
        ON_RIGHT.append(_unlock)
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)
    return locked


def _unlock(checker: str) -> None:
    """Put the real functions of ``checker``'s exercise back (a checker has just said right)."""
    for entry in [e for e in _LOCKED if e[3] == checker]:
        space, key, value, _ = entry
        if isinstance(space.get(key), Locked):
            space[key] = value
        _LOCKED.remove(entry)
    for key in [k for k, (_, _, c) in _STANDS.items() if c == checker]:
        del _STANDS[key]
    _hide_sources()


_HIDDEN: set[str] = set()


def _hide_sources() -> None:
    """Blank, in ``linecache``, the lines of every function still locked (so ``inspect`` shows
    none of them; line numbers stay); the files of functions unlocked read as they are again."""
    for file in _HIDDEN:
        linecache.cache.pop(file, None)
    _HIDDEN.clear()
    blanks: dict[str, list[str]] = {}
    for _, function, checker in _STANDS.values():
        file = function.__code__.co_filename
        lines = blanks.setdefault(file, list(linecache.getlines(file)))
        first = function.__code__.co_firstlineno
        body = inspect.getblock(lines[first - 1:])
        lines[first - 1:first - 1 + len(body)] = [f"# {function.__name__}: locked until {checker} has said right\n",
                                                  *["\n"] * (len(body) - 1)]
    for file, lines in blanks.items():
        linecache.cache[file] = (sum(map(len, lines)), None, lines, file)      # mtime None: kept
        _HIDDEN.add(file)


class _Reimport:
    """A ``sys.meta_path`` finder that refuses to load afresh a module holding a locked function."""

    def find_spec(self, name, path=None, target=None):
        if any(f.__module__ == name for _, f, _ in _STANDS.values()):
            raise LockedError(f"{name} holds a function an exercise of this notebook asks you to write: it is "
                              "not imported again until its checker has said right.")
        return None


_FINDER = _Reimport()


def unwrap(function):
    """The library function behind a stand-in (or ``function`` itself)."""
    return unlocked(function)


__all__ = ["Locked", "LockedError", "lock", "forbidden", "cell_hash", "unwrap"]
