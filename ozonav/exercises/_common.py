"""Shared by every checker: the verdict line, safe calls of student code, seeded random material."""

from __future__ import annotations

import inspect
import sys
from collections.abc import Callable

import numpy as np

from ..grid import STEPS, Grid, Instance, wall
from ..search import distance_table
from ..types import Plan

#: The seed of every random map a checker builds: the same answer always gets the same verdict.
SEED = 2020


class Verdict:
    """A checker's answer: true when right. It prints nothing more in a notebook.

    A checker prints its verdict line itself; returning a plain ``bool`` made Jupyter echo a stray
    ``True`` / ``False`` under it. A ``Verdict`` behaves as that bool (``if``, ``not``, ``==``) and
    shows nothing as a cell's last value.

    >>> v = Verdict(False)
    >>> bool(v), v == False, not v
    (False, True, True)
    """

    __slots__ = ("ok",)

    def __init__(self, ok: bool) -> None:
        self.ok = bool(ok)

    def __bool__(self) -> bool:
        return self.ok

    def __eq__(self, other: object) -> bool:
        return self.ok == bool(other) if isinstance(other, (bool, Verdict)) else NotImplemented

    def __hash__(self) -> int:
        return hash(self.ok)

    def __repr__(self) -> str:
        return f"Verdict({self.ok})"

    def _ipython_display_(self) -> None:
        """Jupyter shows nothing: the verdict line is already printed."""


#: The checkers that have said ``right`` in this kernel (by function name): the library's own
#: solution of an exercise is shown (:func:`show_solution`) only after its checker has.
PASSED: set[str] = set()

#: Called with the checker's name when it says ``right`` (the release's locks, :mod:`.locks`).
ON_RIGHT: list[Callable[[str], None]] = []


def _verdict(ok: bool, message: str, hint: str = "") -> Verdict:
    if ok:
        name = sys._getframe(1).f_code.co_name        # the checker that calls _verdict
        PASSED.add(name)
        for hook in ON_RIGHT:
            hook(name)
    if message.startswith(DELEGATED):
        hint = "write it yourself from the building blocks the notebook names; the library's own comes after the exercise."
    print(("right: " if ok else "not yet: ") + message)
    if not ok and hint:
        print("  hint: " + hint)
    return Verdict(ok)


def _call(fn: Callable, *args, seconds: float | None = None, cause: str = "", forbid: tuple = (),
          scan: bool = True):
    """Run the student's function; ``(True, value)`` or ``(False, 'what went wrong')``.

    A starter that still raises ``NotImplementedError`` gives ``(False, 'not done yet ...')``. The
    call gets a budget of ``seconds`` (default :data:`CALL_SECONDS`): spent, it is interrupted and
    the answer names ``cause``, the usual reason. The library functions in ``forbid`` (the ones the
    exercise asks the student to write) raise while it runs; a call of one is reported as such
    (:mod:`._guard`); with ``scan`` (the default) ``fn`` itself is searched for them first (off
    when ``fn`` is the checker's own wrapper and the caller searched the student's functions).
    """
    from ._guard import Delegated, Spent, forbidden_reference, guarded, limited
    held = forbidden_reference(fn, forbid) if scan else None
    if held:
        return False, delegated(held)
    calls: list = []
    try:
        with guarded(fn, forbid, calls), limited(CALL_SECONDS if seconds is None else seconds):
            value = fn(*args)
    except NotImplementedError:
        return False, NOT_DONE
    except Spent as e:
        return False, f"your function did not finish within {e.seconds:g} s" + (f": {cause}" if cause else ".")
    except Delegated:
        pass                                # reported below, even if the student's code caught it
    except Exception as e:  # a student's function may fail in any way: report it, do not crash
        if not calls:
            return False, f"your function raised {type(e).__name__}: {e}"
    if calls:
        return False, delegated(calls[0])
    return True, value


#: Seconds one call of a student's function may take (on these small maps a right answer needs
#: milliseconds; a budget this generous never fails a slow but right one on a loaded machine).
CALL_SECONDS = 10.0


DELEGATED = "your function calls the library's "


def delegated(name: str) -> str:
    """What a checker says when the answer calls the library function it is meant to replace."""
    return (f"{DELEGATED}{name}, the function this exercise asks you to write: "
            "calling it is not an answer.")


def show_solution(checker: Callable | str, fn: Callable, *, start: str | None = None) -> None:
    """Print the library's source of ``fn`` (from the line that begins with ``start``), but only
    once ``checker`` has said ``right`` in this kernel: before, the answer stays off the screen.

    >>> show_solution("check_nothing", show_solution)
    The library's show_solution is shown here once check_nothing has said right (run your exercise first).
    """
    from ._guard import unlocked
    fn = unlocked(fn)                                 # a release's stand-in: the library's function
    name = checker if isinstance(checker, str) else checker.__name__
    if name not in PASSED:
        print(f"The library's {fn.__name__} is shown here once {name} has said right (run your exercise first).")
        return
    source = inspect.getsource(fn)
    if start is not None:
        source = source[source.index(start):]
    print(source.rstrip())


def _say(text: str) -> None:
    """Print a checker's detail lines (a table of measurements) under its verdict."""
    if text:
        print(text)


#: What a checker says while the exercise cell still holds its starter.
NOT_DONE = "the exercise is not done yet: the function still raises NotImplementedError."


# --- random material -----------------------------------------------------------------------------

def random_grid(rng: np.random.Generator, width: int, height: int, *, blocked: float = 0.15,
                walls: float = 0.1) -> Grid:
    """A grid with about ``blocked`` of its tiles blocked and ``walls`` of its borders walled.

    >>> g = random_grid(np.random.default_rng(1), 4, 3)
    >>> (g.width, g.height) == (4, 3)
    True
    """
    cells = [(x, y) for y in range(height) for x in range(width)]
    blocked_cells = {c for c in cells if rng.random() < blocked}
    borders = [((x, y), (x + dx, y + dy)) for x, y in cells for dx, dy in STEPS[:2]
               if x + dx < width and y + dy < height]
    wall_set = {wall(a, b) for a, b in borders if rng.random() < walls}
    return Grid(width, height, blocked=blocked_cells, walls=wall_set)


def random_instance(rng: np.random.Generator, width: int, height: int, agents: int, **density) -> Instance:
    """A random instance whose every goal is reachable from its start (it may still be unsolvable)."""
    while True:
        grid = random_grid(rng, width, height, **density)
        free = list(grid.cells)
        if len(free) < agents:
            continue
        order = rng.permutation(len(free))
        starts = [free[i] for i in order[:agents]]
        goals = [free[i] for i in rng.permutation(len(free))[:agents]]
        if all(s in distance_table(grid, g) for s, g in zip(starts, goals)):
            return Instance(grid, starts, goals, name=f"random {width}x{height}")


def random_plan(rng: np.random.Generator, grid: Grid, agents: int, length: int) -> Plan:
    """Random walks (moves and waits) from distinct cells: plans that often collide."""
    free = list(grid.cells)
    starts = [free[i] for i in rng.permutation(len(free))[:agents]]
    plan = []
    for cell in starts:
        path = [cell]
        for _ in range(length - 1):
            options = [path[-1], *grid.neighbours(path[-1])]
            path.append(options[rng.integers(len(options))])
        plan.append(path)
    return plan


__all__ = ["SEED", "Verdict", "random_grid", "random_instance", "random_plan", "show_solution", "PASSED"]
