"""Simulated tables beside thesis Table 5.3 (or a lecturer's records), and simulated runs as records.

:func:`compare` puts one seed's table beside the reference, :func:`compare_seeds` several seeds'
(successes as mean and spread over the seeds); :func:`records_of` turns an experiment's runs into
run records (:mod:`ozonav.records`), written with the same writer as real runs.
"""

from __future__ import annotations

import statistics
from dataclasses import fields

from ..records import THESIS_CLASSES, Record
from .experiments import ThesisResult, results, thesis_table
from .failures import FAILURE_CLASSES
from .noise import CALIBRATED, NOISE_LEVELS, Noise
from .run import Experiment

_HEAD = "ok fail SC MI CC WoT EC"


def compare(rows: dict[str, Experiment], thesis: dict[str, ThesisResult] | None = None, *,
            label: str = "thesis") -> str:
    """Thesis Table 5.3 (or ``thesis``: rows of records, named ``label``) and the simulation side by
    side: per plan the reference's successes and classes, the simulated ones, the difference in
    successes (scaled to the reference's runs) and whether the dominant failure class agrees.

    >>> print(compare({}))  # doctest: +NORMALIZE_WHITESPACE
    plan | thesis ok fail SC MI CC WoT EC | sim ok fail SC MI CC WoT EC other | d_ok dominant
    """
    thesis = thesis_table() if thesis is None else thesis
    lines = [f"plan | {label} {_HEAD} | sim {_HEAD} other | d_ok dominant"]
    for name, e in rows.items():
        row = thesis.get(name)
        classes = e.classes
        other = sum(v for k, v in classes.items() if k not in THESIS_CLASSES)
        sim = f"{e.successes:3d} {e.failures:4d} " + " ".join(f"{classes[k]:2d}" for k in THESIS_CLASSES) + f" {other:5d}"
        if row is None:
            lines.append(f"{name:18s} | {'(not run in the ' + label + ')':33s} | {sim} |")
            continue
        d_ok = e.successes * row.runs / e.runs - row.successes
        lines.append(f"{name:18s} | {_reference(row):>33s} | {sim} | {d_ok:+5.1f} {_dominant_agrees(row, classes)}")
    return "\n".join(lines)


def compare_seeds(tables: dict[int, dict[str, Experiment]], reference: dict[str, ThesisResult] | None = None, *,
                  label: str = "thesis") -> str:
    """Per plan the reference row beside the simulation over several seeds (``{seed: {plan: experiment}}``):
    successes as mean and spread (sample standard deviation) over the seeds, the classes as their
    mean over the seeds, all scaled to the reference's runs; the dominant class judged on those means.

    >>> print(compare_seeds({0: {}, 100: {}}))  # doctest: +NORMALIZE_WHITESPACE
    plan | thesis ok fail SC MI CC WoT EC | sim (2 seeds) ok +- sd SC MI CC WoT EC other | d_ok dominant
    """
    reference = thesis_table() if reference is None else reference
    seeds = list(tables)
    classes = " ".join(f"{c:>4s}" for c in THESIS_CLASSES)
    lines = [f"plan | {label} {_HEAD} | sim ({len(seeds)} seeds) ok +- sd {classes} other | d_ok dominant"]
    for name in (tables[seeds[0]] if seeds else {}):
        runs = [tables[s][name] for s in seeds]
        row = reference.get(name)
        scale = [(row.runs if row else e.runs) / e.runs for e in runs]
        ok = [e.successes * k for e, k in zip(runs, scale)]
        summed = {c: sum(e.classes[c] * k for e, k in zip(runs, scale)) / len(runs) for c in FAILURE_CLASSES}
        other = sum(v for c, v in summed.items() if c not in THESIS_CLASSES)
        spread = statistics.stdev(ok) if len(ok) > 1 else 0.0
        sim = (f"{statistics.fmean(ok):5.1f} +- {spread:4.1f} " + " ".join(f"{summed[c]:4.1f}" for c in THESIS_CLASSES)
               + f" {other:5.1f}")
        if row is None:
            lines.append(f"{name:18s} | {'(not in the ' + label + ')':33s} | {sim} |")
            continue
        lines.append(f"{name:18s} | {_reference(row):>33s} | {sim} | {statistics.fmean(ok) - row.successes:+5.1f} "
                     f"{_dominant_agrees(row, summed)}")
    return "\n".join(lines)


def format_results(records) -> str:
    """Run records counted per display version and plan, as thesis Table 5.3 counts them.

    >>> from ozonav.records import Record
    >>> print(format_results([Record("swap", "swap", 3, 1, "ok"), Record("swap", "swap", 3, 2, "fail", kind="MI")]))
    version  plan                runs  ok fail SC MI CC WoT EC other
    3        swap                   2   1    1  0  1  0  0  0     0
    """
    lines = [f"version  {'plan':18s}  runs  {_HEAD} other"]
    for version in sorted({r.version for r in records}):
        for plan, row in results(records, version=version).items():
            lines.append(f"{version:<7d}  {plan:18s} {row.runs:5d} {_reference(row)} {row.other:5d}")
    return "\n".join(lines)


def _reference(row: ThesisResult) -> str:
    return f"{row.successes:3d} {row.failures:4d} " + " ".join(f"{row.classes[k]:2d}" for k in THESIS_CLASSES)


def _dominant_agrees(row: ThesisResult, classes: dict[str, float]) -> str:
    """``yes``/``no`` whether the simulation's most frequent class is (one of) the reference's, ``-``
    for a plan that never failed there."""
    if row.failures == 0:
        return "-"
    top = max(row.classes.values())
    mine = max(classes.values()) if classes else 0
    if mine == 0:
        return "no (no failure)"
    ours = sorted(k for k in FAILURE_CLASSES if classes.get(k, 0) == mine)
    theirs = {k for k, v in row.classes.items() if v == top}
    return "yes" if set(ours) & theirs else f"no ({'/'.join(ours)})"


def model_name(noise: str | Noise) -> str:
    """How a record's source names the noise: a level's name, or ``default`` with the changed fields.

    >>> model_name("none"), model_name(Noise())
    ('none', 'none')
    >>> from dataclasses import replace
    >>> model_name(replace(CALIBRATED, miss_p=0.05))
    'default+miss_p=0.05'
    """
    if isinstance(noise, str):
        return noise
    for name, level in NOISE_LEVELS.items():
        if noise == level:
            return name
    changed = [f"{f.name}={getattr(noise, f.name):g}" for f in fields(Noise)
               if getattr(noise, f.name) != getattr(CALIBRATED, f.name)]
    return "+".join(["default", *changed])


def records_of(plan: str, map_name: str, experiment: Experiment, noise: str | Noise | None = None) -> list[Record]:
    """The runs of ``experiment`` as run records: source ``sim seed=S model=M`` (run ``k`` drew from
    ``default_rng([S, k - 1])``), the failing robot counted from 1, its tile, time and reason."""
    source = f"sim seed={experiment.seed} model={model_name(experiment.noise if noise is None else noise)}"
    out = []
    for r in experiment.results:
        f = r.failure
        if f is None:
            out.append(Record(map_name, plan, experiment.version, r.run + 1, "ok", source=source))
            continue
        on_map = f.cell[0] >= 0 and f.cell[1] >= 0
        notes = f.why if on_map else f"{f.why} (off the map at {f.cell})".lstrip()
        out.append(Record(map_name, plan, experiment.version, r.run + 1, "fail", kind=f.kind, robot=f.robot + 1,
                          tile=tuple(f.cell) if on_map else None, time_s=round(f.time, 2), source=source,
                          notes=notes))
    return out


__all__ = ["compare", "compare_seeds", "format_results", "model_name", "records_of"]
