"""OzoBlockly programs for Ozobot Evo, generated as ``.ozocode`` (Blockly workspace XML).

Two ways of making robots execute a plan, so the course can compare them:

* **ESO-OzoNav** (thesis Algorithms 4-5, section 4.3.2): every robot runs the same short program
  that follows the line the screen animates under it and sets its speed from the line's color.
  The robot knows nothing about the plan. :func:`eso_ozonav_program`.
* **Memorized paths** (Barták et al.): each robot gets its own program, a list of
  follow-to-next-intersection / pick-direction / rotate / wait steps on a printed line grid,
  started for all robots at once by a 300 ms red flash of the screen. :func:`memorized_program`,
  :func:`export_plan`.

Programs are built as :mod:`xml.etree` trees from the block names in the Ozobot facts and written
deterministically (same input, same bytes). Every integer an Ozobot program holds must lie in
-127..127, so speeds are checked against 1..127 and long waits are split into several delays.

``python -m ozonav.ozoblockly`` writes the committed ``ozoblockly/*.ozocode`` files.

>>> program = eso_ozonav_program()
>>> block_counts(program)["system_set_lf_speed"]
1
>>> memorized_steps([(0, 0), (1, 0), (1, 0), (1, 1)])
[Step(action='forward', time=0, count=1), Step(action='wait', time=1, count=1), Step(action='right', time=2, count=1)]
"""

from __future__ import annotations

import argparse
import math
import xml.etree.ElementTree as ET
from collections import Counter
from collections.abc import Mapping, Sequence
from copy import deepcopy
from dataclasses import dataclass
from pathlib import Path as FilePath

from .errors import ConfigError, OzonavError, PlanError
from .plan import trimmed
from .types import Cell, Path, Plan

#: The namespace attribute of a Blockly workspace file.
BLOCKLY_XMLNS = "http://www.w3.org/1999/xhtml"

#: Line-following speeds of the thesis (mm/s) per surface color; ``white`` stands for any color
#: that is not red, black or blue (in practice: no line under the robot).
THESIS_SPEEDS: Mapping[str, int] = {"red": 37, "black": 30, "blue": 23, "white": 21}

#: Colors as OzoBlockly's ``ozobot_color_type`` spells them. White is not seen in a public file.
COLOR_VALUES: Mapping[str, str] = {"black": "#000000", "red": "#ff0000", "green": "#00ff00",
                                   "blue": "#0000ff", "yellow": "#ffff00", "white": "#ffffff"}

#: UNCONFIRMED: the block type of "there is way [straight]" (line navigation, level 5). No public
#: file shows it; this name follows ``ozobot_choose_way_at_intersection``. See ozoblockly/README.md.
WAY_BLOCK = "ozobot_is_way_at_intersection"

#: Largest integer an Ozobot program holds (numbers are signed 8-bit).
OZOBOT_MAX_INT = 127

SPEED_FUNCTION = "getSpeedFromLineColor"

# Headings on the grid, y pointing down the screen: a turn's sign is the z of heading x move.
_DIRECTIONS = {"forward": "DIRECTION_FORWARD", "left": "DIRECTION_LEFT", "right": "DIRECTION_RIGHT"}


def ozobot_int(value: float, *, what: str, low: int = 1, high: int = OZOBOT_MAX_INT) -> int:
    """``value`` rounded to the whole number a program can hold, or a ConfigError.

    >>> ozobot_int(29.6, what="black speed")
    30
    >>> ozobot_int(140, what="red speed")
    Traceback (most recent call last):
    ...
    ozonav.errors.ConfigError: red speed 140 mm/s is outside the Ozobot range 1..127
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{what} must be a number, not {value!r}")
    number = int(round(value))
    if not low <= number <= high:
        unit = " mm/s" if "speed" in what else ""
        raise ConfigError(f"{what} {value:g}{unit} is outside the Ozobot range {low}..{high}")
    return number


def checked_speeds(speeds: Mapping[str, float]) -> dict[str, int]:
    """The four behaviour speeds (red, black, blue, white) as Ozobot integers.

    ``speeds`` may carry more colors (they are ignored); the four are required.

    >>> checked_speeds({"red": 37.2, "black": 30, "blue": 23, "white": 21})
    {'red': 37, 'black': 30, 'blue': 23, 'white': 21}
    """
    missing = [c for c in THESIS_SPEEDS if c not in speeds]
    if missing:
        raise ConfigError(f"robot speeds need the colors {', '.join(THESIS_SPEEDS)}; missing {', '.join(missing)}")
    return {c: ozobot_int(speeds[c], what=f"{c} speed") for c in THESIS_SPEEDS}


# --- Blockly XML building blocks -------------------------------------------------------------

def _block(kind: str, *, fields: Sequence[tuple[str, str]] = (), values: Sequence[tuple[str, ET.Element]] = (),
           statements: Sequence[tuple[str, ET.Element | None]] = (), inputs: Sequence[tuple[str, str, ET.Element | None]] = (),
           mutation: Mapping[str, str] | None = None, at: tuple[int, int] | None = None) -> ET.Element:
    """One ``<block>``; children in Blockly's own order: mutation, fields, then the inputs.

    ``inputs`` lists ``("value" | "statement", name, block)`` where the order matters (an if's
    IF0, DO0, IF1, ...); ``values`` and ``statements`` are the shorthand when it does not. An empty
    statement (None) is left out, as Blockly saves it.
    """
    block = ET.Element("block", {"type": kind})
    if at is not None:
        block.set("x", str(at[0]))
        block.set("y", str(at[1]))
    if mutation is not None:
        ET.SubElement(block, "mutation", dict(mutation))
    for name, text in fields:
        ET.SubElement(block, "field", {"name": name}).text = text
    ordered = [("value", n, b) for n, b in values] + [("statement", n, b) for n, b in statements] + list(inputs)
    for tag, name, inner in ordered:
        if inner is not None:
            ET.SubElement(block, tag, {"name": name}).append(inner)
    return block


def _chain(blocks: Sequence[ET.Element]) -> ET.Element | None:
    """Link statement blocks one after another with ``<next>``; the first block, or None."""
    for earlier, later in zip(reversed(blocks[:-1]), reversed(blocks[1:])):
        ET.SubElement(earlier, "next").append(later)
    return blocks[0] if blocks else None


def _number(n: int) -> ET.Element:
    return _block("math_number", fields=[("NUM", str(n))])


def _color(name: str) -> ET.Element:
    return _block("ozobot_color_type", fields=[("INDEXED_COLOR", COLOR_VALUES[name])])


def _get(var: str) -> ET.Element:
    return _block("variables_get", fields=[("VAR", var)])


def _set(var: str, value: ET.Element) -> ET.Element:
    return _block("variables_set", fields=[("VAR", var)], values=[("VALUE", value)])


def _compare(op: str, a: ET.Element, b: ET.Element) -> ET.Element:
    return _block("logic_compare", fields=[("OP", op)], values=[("A", a), ("B", b)])


def _if(branches: Sequence[tuple[ET.Element, ET.Element]], otherwise: ET.Element | None = None) -> ET.Element:
    """``controls_if`` with else-if branches and an optional else, as Blockly's mutation says."""
    mutation = {}
    if len(branches) > 1:
        mutation["elseif"] = str(len(branches) - 1)
    if otherwise is not None:
        mutation["else"] = "1"
    inputs = []
    for i, (test, body) in enumerate(branches):
        inputs += [("value", f"IF{i}", test), ("statement", f"DO{i}", body)]
    inputs.append(("statement", "ELSE", otherwise))
    return _block("controls_if", mutation=mutation or None, inputs=inputs)


def _workspace(*top: ET.Element) -> ET.Element:
    root = ET.Element("xml", {"xmlns": BLOCKLY_XMLNS})
    root.extend(top)
    return root


def _delays(ms: int) -> list[ET.Element]:
    """``system_delay`` blocks (10 ms units, at most 127 each) that wait ``ms`` milliseconds."""
    units = round(ms / 10)
    out = []
    while units > 0:
        chunk = min(units, OZOBOT_MAX_INT)
        out.append(_block("system_delay", values=[("TIME_DELAY", _number(chunk))]))
        units -= chunk
    return out


# --- ESO-OzoNav: one program for every robot ---------------------------------------------------

def _speed_function(speeds: Mapping[str, int]) -> ET.Element:
    # Algorithm 5: read the surface color once, pick the speed of the first matching color.
    read = _set("color", _block("system_get_surface_color"))
    branches = [(_compare("EQ", _get("color"), _color(c)), _set("speed", _number(speeds[c])))
                for c in ("red", "black", "blue")]
    choose = _if(branches, otherwise=_set("speed", _number(speeds["white"])))
    return _block("procedures_defreturn", fields=[("NAME", SPEED_FUNCTION)],
                  inputs=[("statement", "STACK", _chain([read, choose])), ("value", "RETURN", _get("speed"))],
                  at=(20, 360))


def eso_ozonav_program(speeds: Mapping[str, float] = THESIS_SPEEDS, *, way_test: str = "block") -> ET.Element:
    """The ESO-OzoNav behaviour program (thesis Algorithms 4 and 5) as a Blockly workspace.

    ::

        while true:
            set line-following speed: getSpeedFromLineColor() mm/s
            if there is way straight: pick direction straight
            else: stop motors
            follow line to next intersection or line end

    Parameters
    ----------
    speeds
        mm/s for ``red``, ``black``, ``blue`` and ``white`` (any other color); rounded, 1..127.
    way_test
        ``"block"``: the thesis's "there is way straight" block (:data:`WAY_BLOCK`, unconfirmed).
        ``"color"``: only confirmed blocks; "a line is under the robot" is read as "the speed
        function found red, black or blue", which needs the white speed to differ from the others.

    >>> root = eso_ozonav_program({"red": 40, "black": 30, "blue": 20, "white": 15})
    >>> [n.text for n in root.iter("field") if n.get("name") == "NUM"]
    ['40', '30', '20', '15']
    """
    speeds = checked_speeds(speeds)
    set_speed = _block("system_set_lf_speed",
                       values=[("LF_SPEED_MMPS", _block("procedures_callreturn", mutation={"name": SPEED_FUNCTION}))])
    straight = _block("ozobot_choose_way_at_intersection", fields=[("DIRECTION", "DIRECTION_FORWARD")])
    if way_test == "block":
        test = _block(WAY_BLOCK, fields=[("DIRECTION", "DIRECTION_FORWARD")])
        steps = [set_speed]
    elif way_test == "color":
        if speeds["white"] in (speeds["red"], speeds["black"], speeds["blue"]):
            raise ConfigError("way_test='color' needs a white speed different from the red, black and blue speeds")
        # Read the speed once into a variable: the same reading decides speed and way.
        set_speed = _block("system_set_lf_speed", values=[("LF_SPEED_MMPS", _get("lineSpeed"))])
        steps = [_set("lineSpeed", _block("procedures_callreturn", mutation={"name": SPEED_FUNCTION})), set_speed]
        test = _compare("NEQ", _get("lineSpeed"), _number(speeds["white"]))
    else:
        raise ConfigError(f"way_test must be 'block' or 'color', not {way_test!r}")
    steps += [_if([(test, straight)], otherwise=_block("ozobot_stopMotors")),
              _block("ozobot_go_to_next_intersection")]
    loop = _block("controls_repeat_forever", statements=[("BRANCH", _chain(steps))], at=(20, 20))
    return _workspace(loop, _speed_function(speeds))


# --- Memorized paths: one program per robot -------------------------------------------------

@dataclass(frozen=True)
class Step:
    """One instruction of a memorized path: a move (``forward``, ``left``, ``right``, ``back``:
    relative to the robot's heading) or ``wait`` for ``count`` plan steps, due at ``time``."""

    action: str
    time: int
    count: int = 1


def heading_at_start(path: Path) -> Cell:
    """The direction ``(dx, dy)`` the robot must face at its start: that of its first move.

    A robot that never moves may face any way; it gets ``(1, 0)`` (right).

    >>> heading_at_start([(2, 2), (2, 2), (2, 1)])
    (0, -1)
    """
    for a, b in zip(path, path[1:]):
        if a != b:
            return (b[0] - a[0], b[1] - a[1])
    return (1, 0)


def memorized_steps(path: Path) -> list[Step]:
    """A path as robot instructions relative to its heading; waits at the goal are dropped.

    >>> [s.action for s in memorized_steps([(0, 0), (1, 0), (1, 1), (0, 1), (1, 1)])]
    ['forward', 'right', 'right', 'back']
    """
    path = trimmed(path)
    heading = heading_at_start(path)
    steps: list[Step] = []
    for t, (a, b) in enumerate(zip(path, path[1:])):
        move = (b[0] - a[0], b[1] - a[1])
        if move == (0, 0):
            if steps and steps[-1].action == "wait":
                steps[-1] = Step("wait", steps[-1].time, steps[-1].count + 1)
            else:
                steps.append(Step("wait", t))
            continue
        if abs(move[0]) + abs(move[1]) != 1:
            raise PlanError(f"time {t}: {a} -> {b} is not a move to a neighbouring cell")
        if move == heading:
            action = "forward"
        elif move == (-heading[0], -heading[1]):
            action = "back"
        else:
            # y grows down the screen, so a negative cross product is a turn to the left.
            action = "left" if heading[0] * move[1] - heading[1] * move[0] < 0 else "right"
        steps.append(Step(action, t))
        heading = move
    return steps


def _wait_for_red() -> ET.Element:
    # Barták et al. start: block until the sensor sees the screen's red flash (300 ms).
    return _block("controls_whileUntil", fields=[("MODE", "WHILE")],
                  values=[("BOOL", _compare("NEQ", _block("system_get_surface_color"), _color("red")))])


def memorized_program(path: Path, *, speed: float = 30, step_ms: int | None = None,
                      tile_mm: float = 52.0) -> ET.Element:
    """One robot's memorized-path program: wait for red, then its steps one after another.

    ``step_ms`` is how long one plan step (a wait) lasts; by default the time a move takes,
    ``tile_mm / speed``. A U-turn is two 90 degree rotations (180 does not fit in a program's
    integers) followed by a move straight on.

    >>> root = memorized_program([(0, 0), (1, 0), (1, 0), (0, 0)], speed=30)
    >>> [b.get("type") for b in root.iter("block")][:3]
    ['controls_whileUntil', 'logic_compare', 'system_get_surface_color']
    >>> [n.text for n in root.iter("field") if n.get("name") == "NUM"]
    ['30', '127', '46', '90', '30', '90', '30']
    """
    speed = ozobot_int(speed, what="line-following speed")
    if step_ms is None:
        step_ms = round(1000 * tile_mm / speed)
    if isinstance(step_ms, bool) or not isinstance(step_ms, int) or step_ms < 10:
        raise ConfigError(f"step_ms must be a whole number of milliseconds >= 10, not {step_ms!r}")
    blocks = [_wait_for_red(), _block("system_set_lf_speed", values=[("LF_SPEED_MMPS", _number(speed))])]
    for step in memorized_steps(path):
        if step.action == "wait":
            blocks += _delays(step.count * step_ms)
            continue
        if step.action == "back":
            blocks += [_block("system_rotate", values=[("ANGLE_DEG", _number(90)), ("SPEED_MMPS", _number(speed))])
                       for _ in range(2)]
        direction = _DIRECTIONS.get(step.action, "DIRECTION_FORWARD")
        blocks += [_block("ozobot_choose_way_at_intersection", fields=[("DIRECTION", direction)]),
                   _block("ozobot_go_to_next_intersection")]
    blocks.append(_block("ozobot_stopMotors"))
    first = _chain(blocks)
    first.set("x", "20")
    first.set("y", "20")
    return _workspace(first)


def export_plan(plan: Plan, directory: str | FilePath, *, prefix: str = "robot", **options) -> list[FilePath]:
    """Write one memorized-path program per agent, ``robot-01.ozocode``, ...; the files written.

    ``options`` go to :func:`memorized_program` (``speed``, ``step_ms``, ``tile_mm``).
    """
    directory = FilePath(directory)
    directory.mkdir(parents=True, exist_ok=True)
    files = []
    for agent, path in enumerate(plan, start=1):
        file = directory / f"{prefix}-{agent:02d}.ozocode"
        try:
            program = memorized_program(path, **options)
        except PlanError as e:
            raise PlanError(f"agent {agent}: {e.message}") from None
        write_ozocode(program, file)
        files.append(file)
    return files


def line_grid_timeline(instance, config=None, *, flash_s: float = 0.3):
    """The screen for memorized-path robots: a line along every edge of the map, the intersections
    at the tile centres (the printed map of Barták et al.), and the whole map red for ``flash_s``
    seconds at Start, the signal every memorized program waits for.

    Show it with ``RobotDisplay(timeline=...)`` (:mod:`ozonav.display.live`) or draw it with
    :func:`ozonav.display.raster.figure`.

    >>> from ozonav.grid import Grid, Instance
    >>> from ozonav.display.scene import scene_at
    >>> tl = line_grid_timeline(Instance(Grid(2, 1), [(0, 0)], [(1, 0)]))
    >>> len(scene_at(tl, 0.1)) - len(scene_at(tl, 0.5)), tl.duration
    (1, 0.3)
    """
    from .display.config import RED, DisplayConfig
    from .display.geometry import Polyline, rectangle
    from .display.scene import INF, Item, Timeline, cell_center, map_items
    config = DisplayConfig() if config is None else config
    if isinstance(flash_s, bool) or not isinstance(flash_s, (int, float)) or not flash_s > 0:
        raise ConfigError(f"flash_s must be a positive number of seconds, not {flash_s!r}")
    grid = instance.grid
    items = list(map_items(instance, config))
    items += [Item(Polyline((cell_center(a, config), cell_center(b, config)), config.line_color, config.line_mm),
                   -INF, INF, "map") for a, b in grid.edges()]
    size = (grid.width * config.tile_mm, grid.height * config.tile_mm)
    # Drawn last: over the lines too, so a robot standing on an intersection reads red.
    items.append(Item(rectangle(0.0, 0.0, size[0], size[1], RED), 0.0, float(flash_s), "plan"))
    return Timeline(tuple(items), size, float(flash_s), 0, config)


# --- Files -------------------------------------------------------------------------------------

def to_ozocode(root: ET.Element) -> str:
    """The workspace as ``.ozocode`` text: indented two spaces, one trailing newline."""
    copy = deepcopy(root)  # indenting changes the tree in place
    ET.indent(copy, space="  ")
    return ET.tostring(copy, encoding="unicode") + "\n"


def write_ozocode(root: ET.Element, file: str | FilePath) -> None:
    FilePath(file).write_text(to_ozocode(root), encoding="utf-8", newline="\n")


def read_ozocode(file: str | FilePath) -> ET.Element:
    """Parse an ``.ozocode`` file (for tests and for checking a file saved from the editor)."""
    try:
        root = ET.parse(file).getroot()
    except (OSError, ET.ParseError) as e:
        raise ConfigError(f"cannot read the OzoBlockly program: {e}", path=file) from None
    return root


def block_counts(root: ET.Element) -> Counter:
    """How many blocks of each type a program holds (namespace-agnostic).

    >>> block_counts(memorized_program([(0, 0), (0, 1)]))["ozobot_go_to_next_intersection"]
    1
    """
    return Counter(b.get("type") for b in root.iter() if b.tag.rsplit("}", 1)[-1] == "block")


def default_speeds(config=None) -> dict[str, int]:
    """The robot speeds of a display configuration (default: ``DisplayConfig()``), as integers.

    The speeds follow the display: black is the speed of the animation on a straight line.

    >>> default_speeds()["black"]
    31
    """
    from .display.config import DisplayConfig, robot_speeds   # lazy: only the generator needs it
    return checked_speeds(robot_speeds(DisplayConfig() if config is None else config))


COMMITTED_FILES = {"eso-ozonav.ozocode": "block", "eso-ozonav-confirmed-blocks.ozocode": "color"}


def write_programs(directory: str | FilePath = "ozoblockly", speeds: Mapping[str, float] | None = None) -> list[FilePath]:
    """Write the ESO-OzoNav programs that ``ozoblockly/`` commits; the files written."""
    directory = FilePath(directory)
    directory.mkdir(parents=True, exist_ok=True)
    speeds = default_speeds() if speeds is None else speeds
    files = []
    for name, way_test in COMMITTED_FILES.items():
        write_ozocode(eso_ozonav_program(speeds, way_test=way_test), directory / name)
        files.append(directory / name)
    return files


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ozonav.ozoblockly",
                                     description="Write the ESO-OzoNav OzoBlockly programs (.ozocode).")
    parser.add_argument("--out", default="ozoblockly", help="directory to write to (default: ozoblockly)")
    parser.add_argument("--config", help="site configuration (JSON) whose speeds to use (default: the defaults)")
    for color, mmps in THESIS_SPEEDS.items():
        parser.add_argument(f"--{color}", type=float, help=f"{color} line speed in mm/s (default from the display configuration)")
    args = parser.parse_args(argv)
    try:
        config = None
        if args.config:
            from .display.config import load_config
            config = load_config(args.config)
        speeds = default_speeds(config)
        speeds.update({c: getattr(args, c) for c in THESIS_SPEEDS if getattr(args, c) is not None})
        for file in write_programs(args.out, speeds):
            print(file)
    except OzonavError as e:
        parser.exit(2, f"ozonav.ozoblockly: error: {e}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["THESIS_SPEEDS", "WAY_BLOCK", "Step", "eso_ozonav_program", "memorized_steps", "memorized_program",
           "heading_at_start", "export_plan", "line_grid_timeline", "to_ozocode", "write_ozocode", "read_ozocode", "block_counts",
           "checked_speeds", "ozobot_int", "write_programs", "default_speeds"]
