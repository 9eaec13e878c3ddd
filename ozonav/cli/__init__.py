"""The ``ozonav`` command line: check, solve, render, report, simulate, worksheet and records.

Everything that parses arguments or prints lives in this package; one module per command (the
lab class's worksheet and records share :mod:`.records`); each command module has an
``add_parser(sub)`` and a ``run(args) -> exit code`` that only calls the library. How a command
ends (exit codes, signals, a closed or full stdout) is :mod:`._app`. ``python -m ozonav.sim`` is
:mod:`.sim_table`, ``python -m ozonav.ozoblockly`` :mod:`.ozoblockly`.
"""

from __future__ import annotations

import argparse
import sys

from . import check, records, render, report, simulate, solve
from ._app import EXIT_CODES, exit_codes_text, run_main
from ._common import Parser

COMMANDS = (check, solve, render, report, simulate, records)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``ozonav`` parser with every sub-command, or with only ``command``'s (a name of some
    module's ``NAMES``), which is all that parsing ``ozonav COMMAND ...`` needs: each parser costs
    argparse a few milliseconds of start-up (its messages are looked up in gettext's catalogues)."""
    parser = Parser(prog="ozonav", description="Multi-agent path finding for Ozobot robots.",
                    epilog=exit_codes_text(), formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for module in COMMANDS:
        if command is None or command in module.NAMES:
            module.add_parser(sub)
    return parser


def _command(argv: list[str]) -> str | None:
    """The sub-command ``argv`` names first, or ``None`` (``--help``, nothing, an unknown name:
    every parser is built so that help and errors list them all)."""
    first = argv[0] if argv else None
    return first if any(first in module.NAMES for module in COMMANDS) else None


def main(argv: list[str] | None = None) -> int:
    """Run ``ozonav ARGV``; the exit code (see :data:`EXIT_CODES`)."""
    from .. import limits

    def body() -> int:
        given = sys.argv[1:] if argv is None else argv
        args = build_parser(_command(given)).parse_args(given)
        limits.set_memory_budget(args.memory_budget)
        try:
            return args.run(args)
        finally:
            limits.set_memory_budget(None)

    return run_main("ozonav", body)


__all__ = ["main", "build_parser", "EXIT_CODES"]
