"""The ``ozonav`` command line: check, solve, render, report and simulate; one module per command.

Exit codes: 0 success, 1 a negative answer (invalid plan, no solution within the limit),
2 unusable input. An :class:`~ozonav.errors.OzonavError` is printed on one line, never a traceback.

Everything that parses arguments or prints lives in this package; each command module has an
``add_parser(sub)`` and a ``run(args) -> exit code`` that only calls the library.
``python -m ozonav.sim`` is :mod:`.sim_table`, ``python -m ozonav.ozoblockly`` :mod:`.ozoblockly`.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import OzonavError
from . import check, render, report, simulate, solve
from ._common import Parser

COMMANDS = (check, solve, render, report, simulate)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="ozonav", description="Multi-agent path finding for Ozobot robots.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except OzonavError as error:
        print(f"ozonav: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ozonav: interrupted", file=sys.stderr)
        return 130


__all__ = ["main", "build_parser"]
