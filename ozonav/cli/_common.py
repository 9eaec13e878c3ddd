"""What the commands share: the parser class, map arguments, loading the instance, --out checks."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import InstanceError, OzonavError


class Parser(argparse.ArgumentParser):
    """argparse, but its error is one ``ozonav: error:`` line under the usage (exit 2)."""

    def error(self, message: str):
        self.print_usage(sys.stderr)
        name = self.prog.removeprefix("python -m ").split()[0]     # "ozonav", "ozonav.sim", ...
        self.exit(2, f"{name}: error: {message}\n")


def print_json(obj: object) -> None:
    """One JSON object on one line of stdout."""
    json.dump(obj, sys.stdout, indent=None, separators=(",", ":"))
    sys.stdout.write("\n")


def map_arguments(p: argparse.ArgumentParser) -> None:
    """The map positional and the options that say how to read it."""
    p.add_argument("map", help="map file (.ozomap/.mpf, .map, or OzoNav .txt) or a bundled map name")
    p.add_argument("--width", type=int, help="grid width for .ozomap files whose name has no WxH")
    p.add_argument("--scen", help="MovingAI scenario for a .map file")
    p.add_argument("--agents", type=int, help="use the first K agents of the scenario")


def load_instance(args: argparse.Namespace, *, needs_agents: bool = False):
    """The instance named by ``args.map`` (and ``--width``, ``--scen``, ``--agents``)."""
    from ..formats import load_instance as load
    if str(args.map).lower().endswith(".map") and args.scen is None and needs_agents:  # else 0 agents
        raise InstanceError("a MovingAI .map holds no agents: give its scenario with --scen", path=args.map)
    return load(args.map, width=args.width, scen=args.scen, agents=args.agents)


def check_out(args: argparse.Namespace) -> None:
    """Refuse an ``--out`` that would overwrite an input or cannot be written, before any work."""
    from .. import maps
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
