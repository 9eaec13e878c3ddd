"""The ESO-OzoNav behaviour program (thesis Algorithms 4-5), its speeds, and the committed files."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path as FilePath

from ..errors import ConfigError
from .blocks import _block, _chain, _compare, _color, _get, _if, _number, _set, _workspace, ozobot_int, write_ozocode


#: Line-following speeds of the thesis (mm/s) per surface color; ``white`` stands for any color
#: that is not red, black or blue (in practice: no line under the robot).
THESIS_SPEEDS: Mapping[str, int] = {"red": 37, "black": 30, "blue": 23, "white": 21}

#: file shows it; this name follows ``ozobot_choose_way_at_intersection``. See ozoblockly/README.md.
WAY_BLOCK = "ozobot_is_way_at_intersection"

SPEED_FUNCTION = "getSpeedFromLineColor"
#: The variable the confirmed-blocks program's speed function sets to 1 on a line (red, black,
#: blue) and 0 off it, when the white speed equals a line colour's and cannot tell them apart.
LINE_FLAG = "onLine"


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

def _speed_function(speeds: Mapping[str, int], *, note_line: bool = False) -> ET.Element:
    # Algorithm 5: read the surface color once, pick the speed of the first matching color.
    # note_line: also set the variable LINE_FLAG to 1 on red, black or blue and to 0 otherwise.
    def choice(speed: int, line: int) -> ET.Element:
        return _chain([_set("speed", _number(speed))] + ([_set(LINE_FLAG, _number(line))] if note_line else []))
    read = _set("color", _block("system_get_surface_color"))
    branches = [(_compare("EQ", _get("color"), _color(c)), choice(speeds[c], 1)) for c in ("red", "black", "blue")]
    choose = _if(branches, otherwise=choice(speeds["white"], 0))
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
        function found red, black or blue": the speed is not the white one or, when white shares
        a line colour's speed, the speed function sets :data:`LINE_FLAG` to 1.

    >>> root = eso_ozonav_program({"red": 40, "black": 30, "blue": 20, "white": 15})
    >>> [n.text for n in root.iter("field") if n.get("name") == "NUM"]
    ['40', '30', '20', '15']
    """
    speeds = checked_speeds(speeds)
    set_speed = _block("system_set_lf_speed",
                       values=[("LF_SPEED_MMPS", _block("procedures_callreturn", mutation={"name": SPEED_FUNCTION}))])
    straight = _block("ozobot_choose_way_at_intersection", fields=[("DIRECTION", "DIRECTION_FORWARD")])
    note_line = False
    if way_test == "block":
        test = _block(WAY_BLOCK, fields=[("DIRECTION", "DIRECTION_FORWARD")])
        steps = [set_speed]
    elif way_test == "color":
        # Read the speed once into a variable: the same reading decides speed and way.
        set_speed = _block("system_set_lf_speed", values=[("LF_SPEED_MMPS", _get("lineSpeed"))])
        steps = [_set("lineSpeed", _block("procedures_callreturn", mutation={"name": SPEED_FUNCTION})), set_speed]
        # "A line is under me" is "the speed is not white's", unless white shares its speed with a
        # line colour (version 4's white_at_blue_speed): then the speed function notes it.
        note_line = speeds["white"] in (speeds["red"], speeds["black"], speeds["blue"])
        test = (_compare("EQ", _get(LINE_FLAG), _number(1)) if note_line
                else _compare("NEQ", _get("lineSpeed"), _number(speeds["white"])))
    else:
        raise ConfigError(f"way_test must be 'block' or 'color', not {way_test!r}")
    steps += [_if([(test, straight)], otherwise=_block("ozobot_stopMotors")),
              _block("ozobot_go_to_next_intersection")]
    loop = _block("controls_repeat_forever", statements=[("BRANCH", _chain(steps))], at=(20, 20))
    return _workspace(loop, _speed_function(speeds, note_line=note_line))

def default_speeds(config=None, version: int = 3, *, gain: float | None = None) -> dict[str, int]:
    """The speeds the robot program sets for a display configuration (default: ``DisplayConfig()``)
    and display version: :func:`ozonav.display.version4.set_speeds`, the numbers the virtual robot
    runs as well.

    The speeds follow the display: a robot set to black drives the speed of the animation on a
    straight line, given its ``gain`` (driven / set speed; default the inferred
    :data:`~ozonav.display.version4.SPEED_GAIN`, 30.86/30). On the default display version 3 is
    thesis Algorithm 5 as printed; version 4's program (``Version4()``) sets off on white at the
    blue speed.

    >>> default_speeds()
    {'red': 37, 'black': 30, 'blue': 23, 'white': 21}
    >>> default_speeds(version=4), default_speeds(gain=1.0)
    ({'red': 37, 'black': 30, 'blue': 23, 'white': 23}, {'red': 38, 'black': 31, 'blue': 24, 'white': 22})
    """
    from ..display.version4 import SPEED_GAIN, set_speeds   # lazy: only the generator needs it
    return checked_speeds(set_speeds(config, version, gain=SPEED_GAIN if gain is None else gain))


#: The committed programs: file name -> (way test, display version whose speeds it holds). One
#: file per program, named for its display version: the thesis's (versions 0-3 run the same one)
#: and version 4's (another white speed), both of confirmed blocks only ("color": the thesis's
#: "there is way straight" block, whose type no public file shows, is left out; its program is
#: ``eso_ozonav_program(way_test="block")``).
COMMITTED_FILES = {"eso-ozonav-v3.ozocode": ("color", 3), "eso-ozonav-v4.ozocode": ("color", 4)}


def write_programs(directory: str | FilePath = "ozoblockly", speeds: Mapping[str, float] | None = None, *,
                   config=None, gain: float | None = None) -> list[FilePath]:
    """Write the ESO-OzoNav programs that ``ozoblockly/`` commits; the files written.

    Each file holds :func:`default_speeds` of ``config`` and ``gain`` for its version, with
    ``speeds`` (some or all colours, mm/s) put in place of those.
    """
    directory = FilePath(directory)
    directory.mkdir(parents=True, exist_ok=True)
    files = []
    for name, (way_test, version) in COMMITTED_FILES.items():
        write_ozocode(eso_ozonav_program({**default_speeds(config, version, gain=gain), **(speeds or {})},
                                         way_test=way_test),
                      directory / name)
        files.append(directory / name)
    return files


__all__ = ["THESIS_SPEEDS", "WAY_BLOCK", "SPEED_FUNCTION", "LINE_FLAG", "COMMITTED_FILES", "checked_speeds", "eso_ozonav_program",
           "default_speeds", "write_programs"]
