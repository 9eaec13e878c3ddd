"""``python -m ozonav.ozoblockly``: write the ESO-OzoNav OzoBlockly programs (``ozoblockly/*.ozocode``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..errors import OzonavError
from ._app import run_main
from ._common import Parser, real_number


def build_parser() -> Parser:
    from ..ozoblockly.eso import THESIS_SPEEDS
    parser = Parser(prog="python -m ozonav.ozoblockly",
                    description="Write the ESO-OzoNav OzoBlockly programs (.ozocode).")
    parser.add_argument("--out", default="ozoblockly", help="directory to write to (default: ozoblockly)")
    parser.add_argument("--config", help="site configuration (JSON) whose speeds to use (default: the defaults)")
    parser.add_argument("--gain", type=real_number, default=None,
                        help="your robots' driven / set speed, measured (lessons/robot-setup.md); default "
                             "30.86/30, inferred from the thesis")
    for color in THESIS_SPEEDS:
        parser.add_argument(f"--{color}", type=real_number,
                            help=f"{color} line speed in mm/s as the program sets it (default from the display "
                                 "configuration and the gain)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    return run_main("ozonav.ozoblockly", lambda: _write(build_parser().parse_args(argv)))


def _write(args) -> int:
    from ..ozoblockly.eso import THESIS_SPEEDS, write_programs
    config = None
    if args.config:
        from ..display.config import load_config
        config = load_config(args.config)
    try:
        Path(args.out).mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OzonavError(f"--out: cannot make the directory: {error.strerror or error}", path=args.out) from None
    speeds = {c: getattr(args, c) for c in THESIS_SPEEDS if getattr(args, c) is not None}
    for file in write_programs(args.out, speeds, config=config, gain=args.gain):
        print(file)
    return 0
