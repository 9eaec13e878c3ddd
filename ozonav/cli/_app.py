"""How every OzoNav command ends: one exit code, at most one line on stderr, never a traceback.

:func:`run_main` runs a command's body and turns what can go wrong into the documented exit codes
(:data:`EXIT_CODES`). SIGTERM is handled like Ctrl-C: the work stops where it is (an atomic write
in progress leaves the old file and no temporary), one line, exit 143.
"""

from __future__ import annotations

import errno
import os
import signal
import sys
import threading
from collections.abc import Callable

from ..errors import OzonavError

DEBUG_ENV = "OZONAV_DEBUG"
EXIT_CODES = {
    0: "success (valid plan, solved, written)",
    1: "a negative answer: invalid plan, no solution within the limit, a failed simulated run",
    2: "bad input or options, a bound or the memory budget exceeded, an output that cannot be written",
    3: f"internal error: a bug in OzoNav, please report it ({DEBUG_ENV}=1 shows the traceback)",
    130: "interrupted (Ctrl-C)",
    141: "stdout was closed (e.g. piped into head): ends quietly",
    143: "terminated (SIGTERM)",
}


class Terminated(BaseException):
    """Raised in the main thread by SIGTERM, so that ``finally`` blocks run as for Ctrl-C."""


def exit_codes_text() -> str:
    """The exit codes as ``--help`` shows them."""
    return "exit codes:\n" + "\n".join(f"  {code:<4} {what}" for code, what in EXIT_CODES.items())


def run_main(prog: str, body: Callable[[], int]) -> int:
    """``body()``'s exit code, or the code of what it raised (see :data:`EXIT_CODES`)."""
    previous = _catch_sigterm()
    try:
        code = body()
        sys.stdout.flush()                 # a full or closed stdout shows here, not at shutdown
        return code
    except OzonavError as error:
        return _fail(f"{prog}: error: {error}", 2)
    except KeyboardInterrupt:
        return _fail(f"{prog}: interrupted", 130)
    except Terminated:
        return _fail(f"{prog}: terminated", 143)
    except BrokenPipeError:
        _silence_stdout()
        return 141
    except OSError as error:
        if error.errno in (errno.ENOSPC, errno.EDQUOT, errno.EIO, errno.EFBIG) and error.filename is None:
            _silence_stdout()              # only stdout is written outside the atomic writer
            return _fail(f"{prog}: error: cannot write the output: {error.strerror}", 2)
        return _internal(prog, error)
    except MemoryError as error:
        return _internal(prog, error, "ran out of memory (a bound that should have refused this is missing)")
    except Exception as error:     # the one place that turns a bug into exit 3
        return _internal(prog, error)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _catch_sigterm():
    if threading.current_thread() is not threading.main_thread():
        return None

    def stop(signum, frame):
        raise Terminated()

    return signal.signal(signal.SIGTERM, stop)


def _fail(line: str, code: int) -> int:
    try:
        print(line, file=sys.stderr)
    except OSError:
        pass
    return code


def _internal(prog: str, error: BaseException, what: str | None = None) -> int:
    if os.environ.get(DEBUG_ENV):
        import traceback
        traceback.print_exc()
    what = what or f"{type(error).__name__}: {error}"
    return _fail(f"{prog}: internal error: {what}; this is a bug in OzoNav, please report it with the command "
                 f"you ran ({DEBUG_ENV}=1 shows the traceback)", 3)


def _silence_stdout() -> None:
    """Point the real stdout at /dev/null so that Python's flush at exit does not fail again."""
    if sys.stdout is not sys.__stdout__ or sys.stdout is None:
        return
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass
