"""Run records: what happened in each run of a plan on real (or virtual) robots, as a CSV file.

One row per run of one plan, a header row first, UTF-8, comma-separated (issue #20):

==============  ================================================================================
``map``         bundled map name or file stem (``snake``)
``plan``        plan name (``snake_robust``)
``version``     display version, ``0``..``4``
``run``         run number within (plan, version, source), from 1
``outcome``     ``ok`` or ``fail`` (empty only on a worksheet row not yet run)
``class``       failure class when ``fail``: ``SC MI CC WoT EC`` (thesis Table 5.3), the
                simulator's ``wrong_way orientation lost_line``, or empty (not classified);
                empty when ``ok``
``robot``       robot that failed first, counted from 1 (empty if unknown or ``ok``)
``tile``        ``x y`` of the failure tile (empty if unknown)
``time_s``      seconds after the display's Start when it failed (empty if unknown)
``source``      ``thesis``, ``hand``, ``camera`` or ``sim seed=N model=...`` (first word counts)
``trajectory``  optional relative path of a pose file of the run
                (CSV ``t_s,robot,x_mm,y_mm,heading_deg,confidence``)
``notes``       free text
==============  ================================================================================

The columns may come in any order; ``class`` ... ``time_s``, ``trajectory`` and ``notes`` may be
left out. :func:`read_records` checks every row and raises one :class:`RecordError` that names
file, line and column of each bad row. :func:`write_records` writes through the atomic writer of
:mod:`ozonav.files`. :func:`ozonav.worksheet.worksheet` makes the blank sheet a lab class fills in.

>>> r = Record("swap", "swap", 3, 1, "fail", kind="MI", robot=2, tile=(3, 1), time_s=12.5, source="hand")
>>> r.ok, row_of(r)["tile"], row_of(r)["class"]
(False, '3 1', 'MI')
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path as FilePath, PurePosixPath

from .errors import OzonavError
from .types import Cell

#: The columns in the order the writer puts them.
COLUMNS: tuple[str, ...] = ("map", "plan", "version", "run", "outcome", "class", "robot", "tile", "time_s",
                            "source", "trajectory", "notes")
#: The columns a file must have (the others default to empty).
REQUIRED: tuple[str, ...] = ("map", "plan", "version", "run", "outcome", "source")
#: The failure classes the thesis counted (Table 5.3) and the simulator's further ones.
THESIS_CLASSES: tuple[str, ...] = ("SC", "MI", "CC", "WoT", "EC")
SIM_CLASSES: tuple[str, ...] = ("wrong_way", "orientation", "lost_line")
CLASSES: tuple[str, ...] = THESIS_CLASSES + SIM_CLASSES
#: The first word of ``source``.
SOURCES: tuple[str, ...] = ("thesis", "hand", "camera", "sim")
VERSIONS = range(5)


class RecordError(OzonavError):
    """A run-record file has bad rows; ``problems`` lists ``(line, column, message)`` of each."""

    def __init__(self, message: str, problems: tuple[tuple[int, int, str], ...] = (), **where):
        self.problems = tuple(problems)
        super().__init__(message, **where)


@dataclass(frozen=True)
class Record:
    """One run of one plan (see the module doc); ``kind`` is the ``class`` column."""

    map: str
    plan: str
    version: int
    run: int
    outcome: str                       # "ok" or "fail"
    kind: str = ""
    robot: int | None = None
    tile: Cell | None = None
    time_s: float | None = None
    source: str = "hand"
    trajectory: str = ""
    notes: str = ""

    def __post_init__(self):
        def whole(v) -> bool:
            return v is None or (isinstance(v, int) and not isinstance(v, bool))
        tile = self.tile is None or (isinstance(self.tile, tuple) and len(self.tile) == 2 and all(map(whole, self.tile)))
        time = self.time_s is None or (isinstance(self.time_s, (int, float)) and not isinstance(self.time_s, bool))
        if not (whole(self.version) and whole(self.run) and whole(self.robot) and tile and time):
            raise RecordError("not a run record: version, run, robot and the tile's x and y must be whole numbers, "
                              "time_s a number")
        problems = [f"{c}: {m}" for c, m in row_problems(row_of(self))]
        if problems:
            raise RecordError(f"not a run record: {'; '.join(problems)}")

    @property
    def ok(self) -> bool:
        return self.outcome == "ok"


def row_of(record: Record) -> dict[str, str]:
    """The record as the CSV row the writer puts (column -> text)."""
    r = record
    return {"map": r.map, "plan": r.plan, "version": str(r.version), "run": str(r.run), "outcome": r.outcome,
            "class": r.kind, "robot": "" if r.robot is None else str(r.robot),
            "tile": "" if r.tile is None else f"{r.tile[0]} {r.tile[1]}",
            "time_s": "" if r.time_s is None else _seconds(r.time_s), "source": r.source,
            "trajectory": r.trajectory, "notes": r.notes}


def _seconds(t) -> str:
    """The shortest text that reads back as ``t`` (no exponent: the reader takes plain decimals)."""
    text = repr(float(t)) if isinstance(t, (int, float)) else str(t)
    return f"{float(t):.17f}".rstrip("0").rstrip(".") if "e" in text and math.isfinite(float(t)) else text


# ---------------------------------------------------------------------------------------------
# Reading

_INT = re.compile(r"[0-9]{1,9}")
_REAL = re.compile(r"[0-9]{1,9}(\.[0-9]*)?|\.[0-9]+")


def _whole(text: str, low: int, what: str) -> int:
    if not _INT.fullmatch(text) or int(text) < low:
        raise ValueError(f"{text!r} is not {what}")
    return int(text)


def _parsers():
    """Column -> function from the cell's text to the field's value (raising ``ValueError``)."""
    def name(what):
        def parse(text):
            if not text or any(ord(c) < 32 for c in text):
                raise ValueError(f"give the {what} name" if not text else f"{text!r} has control characters")
            return text
        return parse

    def version(text):
        if text not in {str(v) for v in VERSIONS}:
            raise ValueError(f"{text!r} is not a display version 0..4")
        return int(text)

    def outcome(text):
        if text not in ("ok", "fail"):
            raise ValueError(f"{text!r} is not ok or fail" if text else "empty: write ok or fail (a row not run yet: "
                             "read with unfilled=True, --unfilled)")
        return text

    def kind(text):
        if text and text not in CLASSES:
            raise ValueError(f"{text!r} is not a failure class ({' '.join(CLASSES)})")
        return text

    def tile(text):
        parts = text.split()
        if len(parts) != 2 or not all(_INT.fullmatch(p) for p in parts):
            raise ValueError(f"{text!r} is not a tile 'x y' (two whole numbers from 0)")
        return int(parts[0]), int(parts[1])

    def time_s(text):
        if not _REAL.fullmatch(text):
            raise ValueError(f"{text!r} is not a time in seconds (a number from 0)")
        return float(text)

    def source(text):
        if text.split(" ", 1)[0] not in SOURCES:
            raise ValueError(f"{text!r} does not start with one of {', '.join(SOURCES)}")
        return text

    def trajectory(text):
        path = PurePosixPath(text.replace("\\", "/"))
        if path.is_absolute() or ".." in path.parts or re.match(r"[A-Za-z]:", text):
            raise ValueError(f"{text!r} is not a relative path inside the records' folder")
        return text

    optional = {"robot": lambda t: _whole(t, 1, "a robot number from 1"), "tile": tile, "time_s": time_s,
                "trajectory": trajectory}
    required = {"map": name("map"), "plan": name("plan"), "version": version,
                "run": lambda t: _whole(t, 1, "a run number from 1"), "outcome": outcome, "class": kind,
                "source": source, "notes": str}
    return required, optional


def row_problems(row: dict[str, str]) -> list[tuple[str, str]]:
    """``(column, message)`` of every bad cell of a row, including rules across its cells."""
    required, optional = _parsers()
    problems = []
    for column in COLUMNS:
        text = row.get(column, "")
        parse = required.get(column) or (optional[column] if text else None)
        if parse is None:
            continue
        try:
            parse(text)
        except ValueError as e:
            problems.append((column, str(e)))
    if row.get("outcome") == "ok":
        problems += [(c, f"{row[c]!r}: must be empty when the outcome is ok")
                     for c in ("class", "robot", "tile", "time_s") if row.get(c)]
    return problems


def _record(row: dict[str, str]) -> Record:
    required, optional = _parsers()
    values = {c: (required.get(c) or optional[c])(row[c]) if row.get(c) else None for c in COLUMNS}
    return Record(map=values["map"], plan=values["plan"], version=values["version"], run=values["run"],
                  outcome=values["outcome"], kind=values["class"] or "", robot=values["robot"],
                  tile=values["tile"], time_s=values["time_s"], source=values["source"],
                  trajectory=values["trajectory"] or "", notes=values["notes"] or "")


def parse_records(text: str, path: object = "<records>", *, unfilled: bool = False) -> list[Record]:
    """The records of CSV ``text`` (see :func:`read_records`)."""
    lines = text.splitlines(keepends=True)
    reader = csv.reader(lines, strict=True)
    problems: list[tuple[int, int, str]] = []
    try:
        header = next(reader, None)
    except csv.Error as e:
        raise RecordError(f"not a CSV file: {e}", path=path, line=1) from None
    if not header:
        raise RecordError(f"empty: the first row names the columns ({','.join(COLUMNS)})", path=path)
    header = [h.strip() for h in header]
    for k, h in enumerate(header, 1):
        if h not in COLUMNS:
            problems.append((1, k, f"unknown column {h!r} (known: {', '.join(COLUMNS)})"))
        elif header.index(h) != k - 1:
            problems.append((1, k, f"column {h!r} appears twice"))
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        problems.append((1, 0, f"missing column{'s' * (len(missing) > 1)} {', '.join(missing)}"))
    if problems:
        raise _error(path, problems)
    records, seen = [], {}
    line = reader.line_num + 1
    while True:
        try:
            cells = next(reader)
        except StopIteration:
            break
        except csv.Error as e:
            problems.append((line, 0, f"not a CSV row: {e}"))
            break
        start, line = line, reader.line_num + 1
        if not any(c.strip() for c in cells):
            continue
        if len(cells) != len(header):
            problems.append((start, 0, f"{len(cells)} cells, the header has {len(header)}"))
            continue
        row = dict(zip(header, cells))
        if unfilled and not any(row.get(c) for c in ("outcome", "class", "robot", "tile", "time_s")):
            continue
        bad = row_problems(row)
        if bad:
            problems.append((start, header.index(bad[0][0]) + 1,
                             "; ".join(f"{c}: {m}" for c, m in bad)))
            continue
        key = (row["plan"], row["version"], row["source"], int(row["run"]))
        if key in seen:
            problems.append((start, header.index("run") + 1, f"run {key[3]} of plan {key[0]}, version "
                             f"{key[1]}, source {key[2]!r} is already on line {seen[key]}"))
            continue
        seen[key] = start
        records.append(_record(row))
    if problems:
        raise _error(path, problems)
    return records


def _error(path, problems) -> RecordError:
    where = [f"{path}:{line}:{col}: {m}" if col else f"{path}:{line}: {m}" for line, col, m in problems]
    count = f"{len(problems)} bad row{'s' * (len(problems) > 1)}" if problems[0][0] > 1 else "a bad header"
    return RecordError(f"{count}:\n" + "\n".join(where), tuple(problems), path=path)


def read_records(path: str | FilePath, *, unfilled: bool = False) -> list[Record]:
    """The run records of a CSV file; every bad row is named (file:line:column) in one :class:`RecordError`.

    ``unfilled=True`` skips worksheet rows not yet run (no outcome, class, robot, tile or time).
    """
    from .files import read_text
    return parse_records(read_text(path, RecordError, "run-record"), path, unfilled=unfilled)


# ---------------------------------------------------------------------------------------------
# Writing

def records_csv(records: Iterable[Record | dict[str, str]]) -> str:
    """The CSV text of ``records`` (records, or rows as :func:`row_of` gives them), header first."""
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for r in records:
        writer.writerow(row_of(r) if isinstance(r, Record) else r)
    return out.getvalue()


def write_records(path: str | FilePath, records: Iterable[Record]) -> None:
    """Write ``records`` as a run-record CSV file, atomically (:func:`ozonav.files.write_text`)."""
    from .files import write_text
    write_text(path, records_csv(records), RecordError, "run-record")


__all__ = ["COLUMNS", "REQUIRED", "THESIS_CLASSES", "SIM_CLASSES", "CLASSES", "SOURCES", "Record", "RecordError",
           "row_of", "row_problems", "parse_records", "read_records", "records_csv", "write_records"]
