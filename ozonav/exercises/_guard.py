"""What keeps a checker reliable when it runs a student's code: a time budget and a guard against
calling the very library function the exercise asks the student to write.

Budget: a call gets ``seconds``; in the main thread (a Jupyter kernel runs cells there, and so
does pytest) ``signal.setitimer`` interrupts even a pure-Python ``while True`` loop. Should the
student's code catch the interrupt (``except BaseException:``), a trace hook raises it again at
the next line the student's frames run, the except clause included, and the timer re-arms every
50 ms until the call has returned. Elsewhere (a thread) a trace hook checks the clock on every line.

Guard ("calling the library is not an answer"), two ways:

- while the student's function runs, each forbidden library function is replaced, in every
  ``ozonav`` module and in the function's own globals (the notebook's namespace), by a stub that
  records the call and raises :class:`Delegated`; a recorded call fails the answer even if the
  student's code caught the exception;
- before it runs, the function itself, a ``functools.partial`` of it, its defaults and its closure
  are searched for a forbidden function (``def f(..., _search=space_time_astar)`` would escape the
  first way).

>>> from ozonav.search import space_time_astar
>>> forbidden_reference(space_time_astar, ("ozonav.search:space_time_astar",))
'ozonav.search.space_time_astar'
"""

from __future__ import annotations

import functools
import importlib
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

#: The library functions each exercise asks for (module:name), forbidden while its answer runs.
SEARCH = ("ozonav.search:space_time_astar", "ozonav.search:space_time_search",
          "ozonav.solvers.lowlevel:low_level", "ozonav.solvers.lowlevel:earliest_arrival")
VALIDATION = ("ozonav.validate:plan_findings", "ozonav.validate:is_valid", "ozonav.validate:check_plan")
CONFLICTS = ("ozonav.solvers.cbs:first_conflict", "ozonav.exercises.cbs_lab:node_conflicts", *VALIDATION)
SOLVERS = ("ozonav.solvers.cbs:cbs", "ozonav.solvers.cbs_fast:cbs_fast", "ozonav.solvers.sat:sat",
           "ozonav.solvers.by_name:solve", "ozonav.solvers.portfolio:portfolio",
           "ozonav.solvers.portfolio:run_engine", "ozonav.solvers.joint:joint_optimum",
           "ozonav.solvers.prioritized:prioritized", "ozonav.solvers.pibt:pibt",
           "ozonav.solvers.eecbs:eecbs", "ozonav.solvers.lacam:lacam", "ozonav.exercises.cbs_lab:small_cbs")
PRIORITIZED = ("ozonav.solvers.prioritized:prioritized", "ozonav.solvers.prioritized:avoidance_constraints")
CLAUSES = ("ozonav.solvers.sat_encode:_conflict_clauses", "ozonav.solvers.sat_encode:encode",
           "ozonav.solvers.sat:sat")
DEPENDENCIES = ("ozonav.execution:action_graph",)
DISTANCES = ("ozonav.search:distance_table", "ozonav.search:breadth_first")
OSCILLATIONS = ("ozonav.maneuvers:visits", "ozonav.maneuvers:is_oscillation", "ozonav.oscillations:find_oscillations")
TURNS = ("ozonav.maneuvers:visits", "ozonav.maneuvers:is_turn", "ozonav.maneuvers:maneuver_report")
RATIOS = ("ozonav.exercises.scale:suboptimality",)
NEIGHBOURS = ("ozonav.grid:Grid.neighbours", "ozonav.grid:Grid.has_edge", "ozonav.grid:Grid.edges",
              "ozonav.grid:Grid.graph")


#: A student release's stand-ins (:mod:`.locks`): ``id(stand-in) -> (stand-in, the function it
#: locks)``. Kept here, not on the stand-in, so that no attribute of a locked name leads to the function.
STAND_INS: dict[int, tuple[object, Callable]] = {}

#: The guards running now: (thread, the forbidden functions by id, the calls recorded).
ACTIVE: list[tuple[int, dict, list]] = []


def unlocked(value):
    """The function a release's stand-in locks, or ``value`` itself."""
    entry = STAND_INS.get(id(value))
    return entry[1] if entry is not None and entry[0] is value else value


def guarded_call(function) -> str | None:
    """The forbidden name of ``function`` if a guard of this thread forbids it now (a stand-in
    called while a student's answer runs), after recording the call; else None."""
    me = threading.get_ident()
    for owner, bad, calls in ACTIVE:
        if owner == me and id(function) in bad:
            calls.append(bad[id(function)][1])
            return bad[id(function)][1]
    return None


class Spent(BaseException):
    """A student's call ran out of its budget (a BaseException: ``except Exception`` cannot eat it)."""

    def __init__(self, seconds: float) -> None:
        super().__init__(f"budget of {seconds:g} s spent")
        self.seconds = seconds


class Delegated(BaseException):
    """A student's function called a forbidden library function."""


def _resolve(names: tuple[str, ...]) -> dict[int, tuple[object, str]]:
    """``{id(function): (function, 'module.name')}`` of the forbidden functions (``Class.method``
    names a method)."""
    found = {}
    for dotted in names:
        module, name = dotted.split(":")
        fn = importlib.import_module(module)
        for part in name.split("."):
            fn = getattr(fn, part)
        found[id(fn)] = (fn, f"{module}.{name}")
    return found


def _methods(names: tuple[str, ...]) -> list[tuple[type, str]]:
    """The (class, method name) pairs among the forbidden names."""
    pairs = []
    for dotted in names:
        module, name = dotted.split(":")
        if "." in name:
            owner, attr = name.rsplit(".", 1)
            cls = importlib.import_module(module)
            for part in owner.split("."):
                cls = getattr(cls, part)
            pairs.append((cls, attr))
    return pairs


def forbidden_reference(fn: Callable, names: tuple[str, ...]) -> str | None:
    """The forbidden function ``fn`` is, wraps, copies (the same code object), or holds in its
    defaults, closure or the globals its code names (functions of the student's own followed a
    few levels deep), or None."""
    if not names:
        return None
    bad = _resolve(names)
    codes = {id(f.__code__): name for f, name in bad.values() if hasattr(f, "__code__")}
    seen: set[int] = set()

    def search(obj, depth: int) -> str | None:
        if id(obj) in bad:
            return bad[id(obj)][1]
        code = getattr(obj, "__code__", None)
        if code is not None and id(code) in codes:
            return codes[id(code)]
        if depth > 3 or id(obj) in seen:
            return None
        seen.add(id(obj))
        if isinstance(obj, functools.partial):
            return search(obj.func, depth + 1) or _first(search, (*obj.args, *obj.keywords.values()), depth)
        inner = getattr(obj, "__func__", None) or getattr(obj, "__wrapped__", None)
        if unlocked(obj) is not obj:
            inner = unlocked(obj)
        if inner is not None:
            return search(inner, depth + 1)
        held = [*(getattr(obj, "__defaults__", None) or ()), *(getattr(obj, "__kwdefaults__", None) or {}).values()]
        held += [cell.cell_contents for cell in (getattr(obj, "__closure__", None) or ()) if _filled(cell)]
        if code is not None and not (getattr(obj, "__module__", None) or "").startswith("ozonav"):
            space = getattr(obj, "__globals__", {})
            held += [space[n] for n in _names(code) if n in space and callable(space[n])]
        return _first(search, held, depth)

    return search(fn, 0)


def _names(code) -> set[str]:
    """The global names a code object and the functions defined inside it use."""
    names = set(code.co_names)
    for const in code.co_consts:
        if hasattr(const, "co_names"):
            names |= _names(const)
    return names


def _first(search: Callable, objects, depth: int) -> str | None:
    return next((name for name in (search(o, depth + 1) for o in objects) if name), None)


def _filled(cell) -> bool:
    try:
        return cell.cell_contents is not _filled        # any value; reading an empty cell raises
    except ValueError:                      # an empty cell (a name not yet bound)
        return False


@contextmanager
def guarded(fn: Callable, names: tuple[str, ...], calls: list) -> Iterator[None]:
    """Replace the forbidden functions by recording stubs while the block runs (module doc)."""
    if not names:
        yield
        return
    bad = _resolve(names)
    owner = threading.get_ident()
    stubs = {key: _stub(fn, name, calls, owner) for key, (fn, name) in bad.items()}
    spaces = [vars(m) for n, m in list(sys.modules.items()) if (n == "ozonav" or n.startswith("ozonav.")) and m]
    own = getattr(getattr(fn, "func", fn), "__globals__", None)
    if own is not None:
        spaces.append(own)
    patched = [(space, key, value) for space in spaces for key, value in list(space.items())
               if id(unlocked(value)) in bad]       # a release's stand-in too
    methods = [(cls, attr, vars(cls)[attr]) for cls, attr in _methods(names)]
    for space, key, value in patched:
        space[key] = stubs[id(unlocked(value))]
    for cls, attr, value in methods:
        setattr(cls, attr, stubs[id(value)])
    active = (owner, bad, calls)
    ACTIVE.append(active)                        # a stand-in held elsewhere (a list) reports too
    try:
        yield
    finally:
        ACTIVE.remove(active)
        for space, key, value in patched:
            space[key] = value
        for cls, attr, value in methods:
            setattr(cls, attr, value)


def _stub(original: Callable, name: str, calls: list, owner: int) -> Callable:
    def stub(*args, **kwargs):
        if threading.get_ident() != owner:      # another thread (a live display): the real function
            return original(*args, **kwargs)
        calls.append(name)
        raise Delegated(name)
    return stub


@contextmanager
def limited(seconds: float) -> Iterator[None]:
    """Interrupt the block with :class:`Spent` once ``seconds`` have passed (module doc)."""
    spent = []
    caller = sys._getframe(2)                  # the frame running the ``with`` (contextmanager adds one)
    if threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer"):
        def interrupt(signum, frame):
            spent.append(True)
            signal.setitimer(signal.ITIMER_REAL, 0.05)   # again, should the student's code catch it
            _trap(frame, caller, seconds)
            raise Spent(seconds)
        old = signal.signal(signal.SIGALRM, interrupt)
        outer, _ = signal.setitimer(signal.ITIMER_REAL, seconds)
        began = time.monotonic()
        previous = sys.gettrace()
        try:
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            sys.settrace(previous)
            signal.signal(signal.SIGALRM, old)
            if outer:                          # an enclosing budget keeps running
                signal.setitimer(signal.ITIMER_REAL, max(0.001, outer - (time.monotonic() - began)))
    else:
        deadline = time.monotonic() + seconds
        previous = sys.gettrace()

        def trace(frame, event, arg):
            if time.monotonic() > deadline and frame.f_code.co_filename not in _OURS:
                spent.append(True)
                raise Spent(seconds)
            return trace
        sys.settrace(trace)
        try:
            yield
        finally:
            sys.settrace(previous)
    if spent:
        raise Spent(seconds)


#: Files whose code the interrupt never stops in (the checker's own clean-up runs there).
_OURS = (__file__, __file__.replace("_guard.py", "_common.py"))


def _trap(frame, stop, seconds: float) -> None:
    """Raise :class:`Spent` again at the next line the student's code runs (an ``except:`` that
    caught the interrupt included), in every frame between the interrupted one and ``stop``."""
    def raiser(f, event, arg):
        if f.f_code.co_filename in _OURS:
            return None
        if event == "line":                # not at the 'exception' event: that only replaces the one raised
            raise Spent(seconds)           # (CPython then drops the trace: the timer re-arms it)
        return raiser
    sys.settrace(raiser)
    while frame is not None and frame is not stop:
        if frame.f_code.co_filename not in _OURS:
            frame.f_trace, frame.f_trace_lines = raiser, True
        frame = frame.f_back


__all__ = ["STAND_INS", "unlocked", "Spent", "Delegated", "forbidden_reference", "guarded", "limited", "SEARCH", "VALIDATION",
           "CONFLICTS", "SOLVERS", "PRIORITIZED", "CLAUSES", "DEPENDENCIES", "DISTANCES", "NEIGHBOURS",
           "OSCILLATIONS", "TURNS", "RATIOS"]
