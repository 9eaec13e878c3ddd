"""What the commands share: the parser class, map arguments, loading the instance, --out checks."""

from __future__ import annotations

import argparse
import os
import re
import sys

from ..errors import InstanceError, LimitError, OzonavError


def terminal_columns() -> int:
    """The terminal's width as :func:`shutil.get_terminal_size` gives it (``$COLUMNS``, else the
    terminal of stdout, else 80), without importing :mod:`shutil`: its import loads the zlib, bz2
    and lzma modules, which was a tenth of a trivial ``ozonav solve``'s start-up (issue 25)."""
    try:
        columns = int(os.environ["COLUMNS"])
    except (KeyError, ValueError):
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns or 80


class _Width:
    """An argparse formatter whose default width is :func:`terminal_columns` less 2, as argparse's."""

    def __init__(self, prog, indent_increment=2, max_help_position=24, width=None):
        super().__init__(prog, indent_increment, max_help_position,
                         terminal_columns() - 2 if width is None else width)


class HelpFormatter(_Width, argparse.HelpFormatter):
    """argparse's default formatter (see :class:`_Width`)."""


class RawDescriptionHelpFormatter(_Width, argparse.RawDescriptionHelpFormatter):
    """argparse's formatter that keeps descriptions and epilogues as written (see :class:`_Width`)."""


class Parser(argparse.ArgumentParser):
    """argparse, but its error is one ``ozonav: error:`` line under the usage (exit 2).

    A parser without sub-commands parses intermixed: options and positionals in any order
    (``render MAP --out x.png PLAN``). Its formatters do not import :mod:`shutil` (see
    :func:`terminal_columns`).
    """

    _intermixing = False

    def __init__(self, *args, **kwargs):
        given = kwargs.get("formatter_class", argparse.HelpFormatter)
        kwargs["formatter_class"] = {argparse.HelpFormatter: HelpFormatter,
                                     argparse.RawDescriptionHelpFormatter: RawDescriptionHelpFormatter}.get(given, given)
        super().__init__(*args, **kwargs)

    def parse_known_args(self, args=None, namespace=None):
        if self._subparsers is not None or self._intermixing:
            return super().parse_known_args(args, namespace)
        self._intermixing = True          # parse_known_intermixed_args calls back into this method
        try:
            return self.parse_known_intermixed_args(args, namespace)
        finally:
            self._intermixing = False

    def error(self, message: str):
        self.print_usage(sys.stderr)
        name = self.prog.removeprefix("python -m ").split()[0]     # "ozonav", "ozonav.sim", ...
        self.exit(2, f"{name}: error: {message}\n")


def print_json(obj: object) -> None:
    """One JSON object on one line of stdout."""
    import json  # here, not at import: ``ozonav --help`` stays quick
    json.dump(obj, sys.stdout, indent=None, separators=(",", ":"))
    sys.stdout.write("\n")


def whole_number(text: str) -> int:
    """An argparse type: a whole number written in ASCII digits (``٣`` is not 3 here)."""
    if not re.fullmatch(r"[+-]?[0-9]{1,30}", text.strip()):
        raise argparse.ArgumentTypeError(f"expected a whole number, not {text!r}")
    return int(text)


def real_number(text: str) -> float:
    """An argparse type: a decimal number in ASCII (``-1``, ``2.5``, ``1e3``, ``nan`` and ``inf`` too)."""
    if not re.fullmatch(r"[+-]?(([0-9]{1,30}(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]{1,3})?|nan|inf(inity)?)",
                        text.strip(), flags=re.IGNORECASE):
        raise argparse.ArgumentTypeError(f"expected a number, not {text!r}")
    return float(text)


def memory_size(text: str) -> int:
    """An argparse type: ``4G``, ``512M``, ... (see :func:`ozonav.limits.parse_size`)."""
    from ..limits import parse_size
    try:
        return parse_size(text)
    except LimitError as error:
        raise argparse.ArgumentTypeError(error.message) from None


def command_time_limit(value: float) -> float | None:
    """A command's ``--time-limit`` in seconds, ``None`` for no limit (``inf``, or 10^9 s and
    more); a negative or NaN one is refused (exit 2) before anything is loaded."""
    from .. import arguments
    limit = arguments.seconds(value, "--time-limit", optional=False)
    return None if limit >= arguments.NO_LIMIT_S else limit + 0.0     # -0 is 0


def map_arguments(p: argparse.ArgumentParser) -> None:
    """The map positional, the options that say how to read it, and the memory budget."""
    p.add_argument("map", help="map file (.ozomap/.mpf, .map, or OzoNav .txt) or a bundled map name")
    p.add_argument("--width", type=whole_number, help="grid width for .ozomap files whose name has no WxH")
    p.add_argument("--scen", help="MovingAI scenario for a .map file")
    p.add_argument("--agents", type=whole_number, help="use the first K agents of the scenario")
    p.add_argument("--memory-budget", type=memory_size, metavar="SIZE",
                   help="refuse work estimated to need more memory (default 4G, or $OZONAV_MEMORY_BUDGET)")


def load_instance(args: argparse.Namespace, *, needs_agents: bool = False):
    """The instance named by ``args.map`` (and ``--width``, ``--scen``, ``--agents``)."""
    from ..formats import load_instance as load
    if str(args.map).lower().endswith(".map") and args.scen is None and needs_agents:  # else 0 agents
        raise InstanceError("a MovingAI .map holds no agents: give its scenario with --scen", path=args.map)
    from ._app import keep
    instance = load(args.map, width=args.width, scen=args.scen, agents=args.agents)
    keep(instance)
    return instance


def check_out(args: argparse.Namespace, what: str) -> None:
    """Refuse an ``--out`` that would overwrite an input or cannot be written, before any work."""
    from pathlib import Path

    from .. import maps
    from ..files import writable
    target = Path(args.out)
    if target.is_dir():
        raise OzonavError("--out names a directory, not a file", path=args.out)
    if not target.parent.is_dir():
        raise OzonavError(f"--out: there is no directory {target.parent}", path=args.out)
    for name in ("map", "scen", "plan", "config"):
        given = getattr(args, name, None)
        if name == "map" and given and not Path(given).exists() and given in maps.names():
            given = maps.path(given)                      # a bundled map is an input file too
        if given and target.exists() and Path(given).exists() and target.samefile(given):
            raise OzonavError(f"--out would overwrite the input {name} file; choose another name", path=args.out)
    writable(args.out, OzonavError, what)
