"""Blockly workspace XML for Ozobot programs: the block builders, Ozobot integers, .ozocode files."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections import Counter
from collections.abc import Mapping, Sequence
from copy import deepcopy
from pathlib import Path as FilePath

from ..errors import ConfigError, OzonavError
from ..files import write_text


#: The namespace attribute of a Blockly workspace file.
BLOCKLY_XMLNS = "http://www.w3.org/1999/xhtml"

#: Colors as OzoBlockly's ``ozobot_color_type`` spells them. White is not seen in a public file.
COLOR_VALUES: Mapping[str, str] = {"black": "#000000", "red": "#ff0000", "green": "#00ff00",
                                   "blue": "#0000ff", "yellow": "#ffff00", "white": "#ffffff"}

#: UNCONFIRMED: the block type of "there is way [straight]" (line navigation, level 5). No public

#: Largest integer an Ozobot program holds (numbers are signed 8-bit).
OZOBOT_MAX_INT = 127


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

# --- Files -------------------------------------------------------------------------------------

def to_ozocode(root: ET.Element) -> str:
    """The workspace as ``.ozocode`` text: indented two spaces, one trailing newline."""
    copy = deepcopy(root)  # indenting changes the tree in place
    ET.indent(copy, space="  ")
    return ET.tostring(copy, encoding="unicode") + "\n"


def write_ozocode(root: ET.Element, file: str | FilePath) -> None:
    write_text(file, to_ozocode(root), OzonavError, "program")


def read_ozocode(file: str | FilePath) -> ET.Element:
    """Parse an ``.ozocode`` file (for tests and for checking a file saved from the editor)."""
    try:
        root = ET.parse(file).getroot()
    except (OSError, ET.ParseError) as e:
        raise ConfigError(f"cannot read the OzoBlockly program: {e}", path=file) from None
    return root


def block_counts(root: ET.Element) -> Counter:
    """How many blocks of each type a program holds (namespace-agnostic).

    >>> block_counts(_workspace(_set("x", _number(3)), _number(4)))
    Counter({'math_number': 2, 'variables_set': 1})
    """
    return Counter(b.get("type") for b in root.iter() if b.tag.rsplit("}", 1)[-1] == "block")


__all__ = ["BLOCKLY_XMLNS", "COLOR_VALUES", "OZOBOT_MAX_INT", "ozobot_int", "to_ozocode", "write_ozocode",
           "read_ozocode", "block_counts"]
