"""The portfolio's race: each engine in a process of its own, the first proof wins.

:func:`race` starts the processes (forked from a command line, spawned from a Jupyter kernel),
waits for the first *proof*, and stops and joins the others; with ``turns`` the processes take
CPU-time turns on one core (:class:`~ozonav.solvers.schedule.Turns`). A race process ends with
its parent however the parent ends (:func:`_end_with_parent`). :class:`Fork` makes the favourite's
process out of the portfolio's quick phase itself: forked inside the search where its CPU budget
ends, so the race goes on with that search instead of starting it again.
"""

from __future__ import annotations

import os
import time

from ..grid import Instance
from .result import Status

#: CPU seconds of the first turn of each engine when the engines share one core (doubling).
FIRST_TURN = 0.25
#: How often a race process looks whether its parent is still there (seconds).
PARENT_POLL_S = 0.2


def _end_with_parent(parent: int) -> None:
    """End this race process within a second of its parent, however the parent ends (even SIGKILL).

    Linux: the kernel sends SIGKILL when the parent dies (``PR_SET_PDEATHSIG``). Everywhere: a
    thread that sees the parent gone (this process re-parented) ends the process.
    """
    import signal
    import threading
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)   # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError, TypeError):
        pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    if os.getppid() != parent:                    # the parent died before the signal was armed
        os._exit(1)
    threading.Thread(target=watch, name="ozonav-parent-watch", daemon=True).start()


def _worker(conn, engine: str, instance: Instance, options,
            time_limit: float | None, parent: int | None = None, memory_budget: int | None = None) -> None:
    """The body of a race process: run the engine, send its result (or its error) back.

    ``memory_budget``: this process's share of the command's budget (the engines estimate
    their large structures against it), so that the race as a whole stays within the budget.
    """
    _become_worker(engine, instance, parent, memory_budget)
    _answer(conn, lambda: _run(engine, instance, options, time_limit))


def _run(engine, instance, options, time_limit):
    from .portfolio import run_engine
    return run_engine(engine, instance, options, time_limit)


def _become_worker(engine: str, instance: Instance, parent: int | None, memory_budget: int | None) -> None:
    """What a race process sets up first: its lifetime, its signals, its memory share, its niceness."""
    import signal
    if parent is not None:
        _end_with_parent(parent)
    # A forked child inherits the command line's handlers; the parent stops a loser with
    # SIGTERM, which must end it at once, even inside the SAT solver's C code.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the parent, which stops us
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
    if memory_budget is not None:
        from .. import limits
        limits.set_memory_budget(memory_budget)
    from .portfolio import niceness
    if hasattr(os, "nice"):
        os.nice(niceness(engine, instance))


def _answer(conn, run) -> None:
    """Send ``run()``'s result (or its error) to the parent through ``conn``."""
    try:
        conn.send(("ok", run()))
    except BaseException as error:  # noqa: BLE001 - any failure is reported to the parent
        conn.send(("error", f"{type(error).__name__}: {error}"))
    finally:
        conn.close()


class Fork:
    """The quick phase's answer to the end of its CPU budget (:func:`~.deadlines.on_cpu_budget`):
    fork the search where it is.

    The child goes on with the search (``child`` is true there) and, when the engine call returns,
    :meth:`answer` sends its result to the parent and ends the process: it never returns into the
    caller's code. The parent ends its own copy of the search (the budget is over) and races the
    child as ``engine``'s process (:attr:`running`, for :func:`race`'s ``adopted``): no work of the
    favourite is lost, and its plan is the one it finds alone. A fork needs a process with one
    thread (a command line, not a Jupyter kernel); the caller checks that (:func:`can_fork`).
    """

    def __init__(self, engine: str, instance: Instance, memory_budget: int):
        self.engine, self.instance, self.memory_budget = engine, instance, memory_budget
        self.child = False
        #: In the parent: ``(receiving end, process)`` once forked, ``()`` if the fork failed.
        self.running: tuple | None = None
        self._send = None

    def __call__(self) -> bool:
        if self.child:
            return False                     # the child's search goes on without the budget
        if self.running is not None:
            return True                      # forked already (or could not fork): end here
        from multiprocessing.connection import Pipe
        receive, send = Pipe(duplex=False)
        parent = os.getpid()
        try:
            pid = os.fork()
        except OSError:                      # no process to be had: the race starts its own
            receive.close()
            send.close()
            self.running = ()
            return True
        if pid == 0:
            self.child, self._send = True, send
            receive.close()
            _become_worker(self.engine, self.instance, parent, self.memory_budget)
            return False
        send.close()
        self.running = (receive, Forked(pid))
        return True

    def answer(self, result) -> None:
        """In the child: send the search's result to the parent and end the process."""
        self._end(("ok", result))

    def fail(self, error: BaseException) -> None:
        """In the child: report the search's error to the parent and end the process."""
        self._end(("error", f"{type(error).__name__}: {error}"))

    def _end(self, message: tuple) -> None:
        try:
            self._send.send(message)
            self._send.close()
        finally:
            os._exit(0)

    def stop(self) -> None:
        """In the parent: end the child that no race will wait for."""
        if self.running:
            receive, process = self.running
            process.kill()
            process.join()
            receive.close()
            self.running = None


class Forked:
    """A child made by ``os.fork()`` (:class:`Fork`), with the methods of ``multiprocessing.Process``
    that :func:`race` calls."""

    def __init__(self, pid: int):
        self.pid, self.exitcode = pid, None

    def _reap(self, block: bool) -> None:
        if self.exitcode is not None:
            return
        try:
            pid, status = os.waitpid(self.pid, 0 if block else os.WNOHANG)
        except ChildProcessError:      # reaped elsewhere
            self.exitcode = -1
            return
        if pid:
            self.exitcode = os.waitstatus_to_exitcode(status)

    def is_alive(self) -> bool:
        self._reap(block=False)
        return self.exitcode is None

    def join(self, timeout: float | None = None) -> None:
        if timeout is None:
            self._reap(block=True)
            return
        until = time.perf_counter() + timeout
        while self.is_alive() and time.perf_counter() < until:
            time.sleep(0.005)

    def _signal(self, signum: int) -> None:
        if self.is_alive():
            try:
                os.kill(self.pid, signum)
            except ProcessLookupError:
                pass

    def terminate(self) -> None:
        import signal
        self._signal(signal.SIGTERM)

    def kill(self) -> None:
        import signal
        self._signal(signal.SIGKILL)


def can_fork() -> bool:
    """Whether :class:`Fork` may fork here: ``os.fork`` exists and this process has one thread."""
    import threading
    return hasattr(os, "fork") and threading.active_count() == 1


def race(engines, instance, options, time_limit, report, *, turns: bool = False, adopted: dict | None = None):
    """Each engine in its own process; ``(engine, result)`` of the first proof, or ``None``.

    ``turns``: the processes share one core in CPU-time turns, ``engines[0]`` first
    (:class:`~ozonav.solvers.schedule.Turns`). ``adopted``: engine -> ``(receiving end, process)``
    already running (:class:`Fork`), raced instead of being started."""
    import multiprocessing
    import threading
    from multiprocessing.connection import wait
    context = multiprocessing.get_context("fork" if threading.active_count() == 1
                                          and "fork" in multiprocessing.get_all_start_methods()
                                          else "spawn")
    if context.get_start_method() == "fork" and "sat" in engines:
        from . import sat  # noqa: F401 - imported once here, not in the child while it races

    from .. import limits
    share = limits.memory_budget() // len(engines)   # the race, not each engine, keeps to the budget
    began = time.perf_counter()
    running = {}  # receiving end -> (engine, process)
    taking = None  # the Turns of the processes, when they share one core

    def start(engine: str) -> int:
        if engine in (adopted or {}):
            receive, process = adopted.pop(engine)
            running[receive] = (engine, process)
            report[engine] = {"status": "running", "pid": process.pid, "continued": True}
            return process.pid
        left = None if time_limit is None else max(0.0, began + time_limit - time.perf_counter())
        receive, send = context.Pipe(duplex=False)
        process = context.Process(target=_worker, name=f"ozonav-{engine}", daemon=True,
                                  args=(send, engine, instance, options, left, os.getpid(), share))
        process.start()
        send.close()  # the child holds the only sending end: EOF when it dies
        running[receive] = (engine, process)
        report[engine] = {"status": "running", "pid": process.pid}
        return process.pid

    try:
        if turns:  # an engine's process starts at its first turn: one fork where the favourite wins
            from .schedule import POLL_S, Turns
            taking = Turns(list(engines), FIRST_TURN, start)
        else:
            for engine in engines:
                start(engine)
        # Engines stop themselves at the limit; the parent waits a little longer for them.
        until = None if time_limit is None else began + time_limit + 0.2
        while running:
            timeout = None if until is None else max(until - time.perf_counter(), 0.0)
            if taking is not None:
                timeout = POLL_S if timeout is None else min(timeout, POLL_S)
            ready = wait(list(running), timeout=timeout)
            if not ready:
                if taking is None or (until is not None and time.perf_counter() >= until):
                    return None
                taking.step()
                continue
            winners, ended = [], []
            for receive in ready:
                engine, process = running.pop(receive)
                ended.append(engine)
                if taking is not None:
                    taking.resume(engine)  # it may have answered just before its turn ended
                try:
                    kind, value = receive.recv()
                except EOFError:
                    kind, value = "error", f"the {engine} process ended without an answer"
                receive.close()
                process.join()
                if kind == "error":
                    report[engine] = {"status": "error", "error": value, "pid": process.pid}
                elif value.status is not Status.LIMIT:
                    winners.append((engine, value))
                if kind != "error":
                    report[engine] = {"status": value.status.value, "seconds": round(value.runtime_s, 4),
                                      "pid": process.pid}
            if taking is not None and not winners:
                for engine in ended:
                    taking.drop(engine)  # no answer: the next engine's turn (started if need be)
            if winners:  # two at once: the fixed order of ENGINES decides, not the clock
                from .portfolio import ENGINES
                return min(winners, key=lambda w: ENGINES.index(w[0]))
        return None
    finally:
        if taking is not None:
            report["turns"] = {"order": taking.turns}  # whose turn it was, in order
            taking.release()  # a stopped process would not act on SIGTERM
        for receive, process in (adopted or {}).values():   # never started (an error on the way)
            process.kill()
            process.join()
            receive.close()
        for engine, process in running.values():
            report[engine] = {"status": "stopped", "pid": process.pid}
            process.terminate()
        grace = time.perf_counter() + STOP_GRACE_S    # one grace for all: a signal ends us within a second
        for receive, (_, process) in running.items():
            process.join(max(grace - time.perf_counter(), 0.0))
            if process.is_alive():
                process.kill()
                process.join()
            receive.close()


#: Seconds the stopped race processes get to end on SIGTERM before SIGKILL (one that had not yet
#: set up its handlers after the fork would otherwise hold the command 2 s past a Ctrl-C).
STOP_GRACE_S = 0.3

__all__ = ["race", "FIRST_TURN", "Fork", "Forked", "can_fork"]
