"""The blank run-record worksheet of a lab class: the rows to fill in, as CSV and as a printable table.

The rows are :mod:`ozonav.records` rows with the run numbers filled and the outcome empty;
:func:`~ozonav.records.read_records` with ``unfilled=True`` reads a part-filled sheet back.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path as FilePath

from .limits import MAX_RUNS
from .records import COLUMNS, RecordError, row_problems, records_csv


def worksheet(plans: Iterable[str | tuple[str, str]], *, runs: int = 5, versions: Iterable[int] = (3,),
              source: str = "hand") -> list[dict[str, str]]:
    """The blank rows a lab class fills in: per plan and version ``runs`` rows, run numbers filled.

    A plan is a bundled plan name (its map is the plan file's) or a ``(map, plan)`` pair.

    >>> [(r["map"], r["plan"], r["run"], r["outcome"]) for r in worksheet(["swap_robust"], runs=2)]
    [('swap', 'swap_robust', '1', ''), ('swap', 'swap_robust', '2', '')]
    """
    if not isinstance(runs, int) or not 1 <= runs <= MAX_RUNS:
        raise RecordError(f"a worksheet needs a whole number of runs from 1 to {MAX_RUNS:,}, not {runs!r}")
    plans, versions = list(plans), tuple(versions)
    if len(plans) * len(versions) * runs > MAX_RUNS:  # rows are built before anything is written
        raise RecordError(f"a worksheet of {len(plans) * len(versions) * runs:,} rows is more than the "
                          f"{MAX_RUNS:,} OzoNav accepts (plans x versions x runs)")
    rows = []
    for entry in plans:
        map_name, plan_name = entry if isinstance(entry, tuple) else (_map_of(entry), entry)
        for v in versions:
            for run in range(1, runs + 1):
                row = dict.fromkeys(COLUMNS, "")
                row.update(map=map_name, plan=plan_name, version=str(v), run=str(run), source=source)
                problems = [p for p in row_problems(row) if p[0] != "outcome"]
                if problems:
                    raise RecordError(f"not a worksheet row: {'; '.join(f'{c}: {m}' for c, m in problems)}")
                rows.append(row)
    return rows


def _map_of(plan_name: str) -> str:
    from . import maps
    return maps.experiment(plan_name)[0].name


def worksheet_markdown(rows: list[dict[str, str]], title: str = "OzoNav run worksheet") -> str:
    """The worksheet as a printable Markdown table (the columns a group fills in by hand)."""
    shown = ("plan", "version", "run", "outcome", "class", "robot", "tile", "time_s", "notes")
    lines = [f"# {title}", "",
             "outcome: ok / fail. class: SC (collision), MI (missed intersection), CC (Color Code), "
             "WoT (wait on a turn), EC (exit from a curve); empty if unsure. robot: counted from 1. "
             "tile: x y. time_s: seconds after Start.", "",
             "| " + " | ".join(shown) + " |", "|" + "---|" * len(shown)]
    lines += ["| " + " | ".join(r[c] if c in ("plan", "version", "run") else " " * 6 for c in shown) + " |"
              for r in rows]
    return "\n".join(lines) + "\n"


def write_worksheet(path: str | FilePath, plans: Iterable[str | tuple[str, str]], **options) -> FilePath:
    """Write the blank worksheet as CSV at ``path`` and a printable Markdown beside it (``.md``)."""
    from .files import write_text
    rows = worksheet(plans, **options)
    path = FilePath(path)
    write_text(path, records_csv(rows), RecordError, "worksheet")
    printable = path.with_suffix(".md")
    write_text(printable, worksheet_markdown(rows), RecordError, "worksheet")
    return printable


__all__ = ["worksheet", "worksheet_markdown", "write_worksheet"]
