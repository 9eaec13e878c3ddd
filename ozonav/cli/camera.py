"""``python -m ozonav.camera``: print the robots' marker caps (``caps``)."""

from __future__ import annotations

from collections.abc import Sequence

from ._app import run_main
from ._common import Parser


def build_parser() -> Parser:
    parser = Parser(prog="python -m ozonav.camera", description="Camera tools: the robots' marker caps.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    caps = sub.add_parser("caps", help="write a printable sheet of robot caps (PDF or PNG, physical size)")
    caps.add_argument("--robots", type=int, default=6, help="how many caps, robots 1..N (default 6)")
    caps.add_argument("--out", default="caps.pdf", help="file to write, .pdf or .png (default caps.pdf)")
    caps.add_argument("--dpi", type=int, default=300, help="print resolution (default 300)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    return run_main("ozonav.camera", lambda: _run(build_parser().parse_args(argv)))


def _run(args) -> int:
    from ..camera.markers import CAP_MM, cap_sheet
    path = cap_sheet(args.robots, path=args.out, dpi=args.dpi)
    print(f"{path}: {args.robots} caps of {CAP_MM:g} mm for robots 1..{args.robots}; print at 100 %")
    return 0
