"""Simulation tables as stored data: what a class reads in a second instead of simulating for minutes.

Version 3 against version 4 on the twelve thesis plans takes minutes of simulation; the course
ships the runs as a run-record file (:mod:`ozonav.records`) in ``maps/records/`` and the notebooks
read it. One command recomputes it (:data:`RECOMPUTE`); the records say which seed and robot
model made each run (``source``: ``sim seed=S model=M``).
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from ..records import Record, read_records
from .experiments import ThesisResult, compare_versions, results

#: The stored runs of the twelve thesis plans on display versions 3 and 4.
VERSIONS_FILE = "versions-3-4.csv"
#: The command that writes :data:`VERSIONS_FILE` (one seed; the shipped file may join several).
RECOMPUTE = "python -m ozonav.sim --versions 3,4 --runs 32 --seed 0 --records maps/records/versions-3-4.csv"


def stored_runs(name: str = VERSIONS_FILE) -> list[Record]:
    """The run records of the stored file ``name`` in ``maps/records/``."""
    from .. import maps
    return read_records(maps.records_folder() / name)


def version_tables(records: Iterable[Record], versions: Iterable[int] = (3, 4)) -> dict[int, list[tuple[str, ThesisResult]]]:
    """Per display version, ``(plan, row)`` in the records' plan order: what :func:`compare_versions` prints."""
    records = list(records)
    return {v: list(results(records, version=v).items()) for v in versions}


def seeds_and_models(records: Iterable[Record]) -> tuple[list[int], list[str]]:
    """The seeds (of the first plan: plan ``p`` ran on ``seed + p``) and the robot models of
    simulated records, each once, in order (from ``source``).

    >>> r = Record("snake", "snake", 3, 1, "ok", source="sim seed=100 model=default")
    >>> seeds_and_models([r, r, Record("swap", "swap", 3, 1, "ok", source="sim seed=101 model=default")])
    ([100], ['default'])
    """
    records = list(records)
    seeds, models = {}, {}
    for r in records:
        if r.plan == records[0].plan and (m := re.search(r"\bseed=(\d+)", r.source)) is not None:
            seeds[int(m.group(1))] = None
        if (m := re.search(r"\bmodel=(\S+)", r.source)) is not None:
            models[m.group(1)] = None
    return list(seeds), list(models)


def stored_comparison(name: str = VERSIONS_FILE, versions: Iterable[int] = (3, 4)) -> str:
    """The stored version comparison as :func:`compare_versions` prints it, with where it comes from.

    >>> table = stored_comparison().splitlines()
    >>> table[0].split("|")[1].split(), table[-1].split(":")[0]
    (['v3', 'ok', 'classes'], 'simulated, stored in maps/records/versions-3-4.csv')
    """
    records = stored_runs(name)
    seeds, models = seeds_and_models(records)
    note = (f"simulated, stored in maps/records/{name}: seeds {', '.join(map(str, seeds)) or '-'} "
            f"(plan p: seed + p), robot model {', '.join(models) or '-'}")
    if name == VERSIONS_FILE:
        note += f"; recompute: {RECOMPUTE}"
    return compare_versions(version_tables(records, versions)) + "\n" + note
