"""Recording a run seen by the camera: what ran, and every robot's poses, in files that survive a crash.

A recording ``NAME`` is two files side by side:

- ``NAME.run.json``: what ran (the map as a text map, the plan, the display version and
  configuration, the wall-clock time of the display's Start, the fiducials), written once
  through the atomic writer of :mod:`ozonav.files`;
- ``NAME.poses.csv``: the pose file of the run-record format (``t_s,robot,x_mm,y_mm,heading_deg,
  confidence``; ``t_s`` in seconds after Start), created with its header through the atomic
  writer, then only appended to, one line per pose, each line flushed as it is written. A kernel
  restart or a killed process leaves every line written before it; :func:`read_poses` reads up to
  the last complete line and ignores a cut-off last line.

:func:`run_record` turns a recording and its classification into a row of the run-record CSV
(:mod:`ozonav.records`) whose ``trajectory`` column points at the pose file.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..display.config import DisplayConfig, config_from_json
from ..errors import CameraError
from ..files import read_text, write_text
from ..formats.textmap import format_text_map, parse_text_map
from ..grid import Instance
from ..plan import plan_from_json, plan_to_json
from ..types import Plan
from .detect import Observation, Pose

POSE_COLUMNS = ("t_s", "robot", "x_mm", "y_mm", "heading_deg", "confidence")
FORMAT = "ozonav-camera-run 1"


def paths(name: str | Path) -> tuple[Path, Path]:
    """The two files of recording ``name``: ``(NAME.run.json, NAME.poses.csv)``."""
    name = Path(name)
    return name.with_name(name.name + ".run.json"), name.with_name(name.name + ".poses.csv")


class Recorder:
    """Records one run under ``name`` (see the module doc); use as a context manager, or call
    :meth:`close`. ``start_unix_s``: the wall-clock time of the display's Start."""

    def __init__(self, name: str | Path, instance: Instance, plan: Plan, *, version: int,
                 config: DisplayConfig | None = None, start_unix_s: float | None = None, map_name: str = "",
                 plan_name: str = "", layout=()):
        self.run_path, self.poses_path = paths(name)
        config = config or DisplayConfig()
        about = {"format": FORMAT, "map": map_name or instance.name, "plan_name": plan_name, "version": int(version),
                 "start_unix_s": start_unix_s, "config": config.to_json(derived=False),
                 "text_map": format_text_map(instance), "plan": plan_to_json(plan),
                 "fiducials": [{"id": f.id, "centre_mm": list(f.centre_mm), "size_mm": f.size_mm} for f in layout],
                 "poses": self.poses_path.name}
        write_text(self.run_path, json.dumps(about, indent=1) + "\n", CameraError, "recording")
        write_text(self.poses_path, ",".join(POSE_COLUMNS) + "\n", CameraError, "pose")
        try:
            self._file = open(self.poses_path, "a", encoding="utf-8", newline="\n")
        except OSError as e:
            raise CameraError(f"cannot append to the pose file: {e.strerror or e}", path=self.poses_path) from None
        self.lines = 0

    def add(self, poses: Observation | Iterable[Pose]) -> None:
        """Append the poses of an observation (or any poses), one flushed line each."""
        for p in poses.poses if isinstance(poses, Observation) else poses:
            self._file.write(f"{p.t_s:.4f},{p.robot},{p.x_mm:.2f},{p.y_mm:.2f},{p.heading_deg:.2f},{p.confidence:.3f}\n")
            self._file.flush()
            self.lines += 1

    def close(self) -> None:
        if not self._file.closed:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_poses(path: str | Path) -> tuple[Pose, ...]:
    """The poses of a pose file, up to its last complete line (a cut-off last line is ignored)."""
    text = read_text(path, CameraError, "pose")
    lines = text.split("\n")
    if lines[0].strip() != ",".join(POSE_COLUMNS):
        raise CameraError(f"not a pose file: the first line must be {','.join(POSE_COLUMNS)}", path=path, line=1)
    poses = []
    for number, line in enumerate(lines[1:-1], start=2):        # lines[-1] has no line end: unfinished
        if not line.strip():
            continue
        cells = line.split(",")
        try:
            if len(cells) != len(POSE_COLUMNS):
                raise ValueError
            t, robot, x, y, h, c = float(cells[0]), int(cells[1]), *map(float, cells[2:])
            if robot < 1 or not all(math.isfinite(v) for v in (t, x, y, h, c)):
                raise ValueError
        except ValueError:
            raise CameraError(f"expected {len(POSE_COLUMNS)} numbers t_s,robot,x_mm,y_mm,heading_deg,confidence "
                              f"(robot a whole number from 1), not {line!r}", path=path, line=number) from None
        poses.append(Pose(robot, t, x, y, h, c))
    return tuple(poses)


@dataclass(frozen=True)
class Recording:
    """A recording read back: what ran and the poses."""

    instance: Instance
    plan: Plan
    version: int
    config: DisplayConfig
    map: str
    plan_name: str
    start_unix_s: float | None
    poses: tuple[Pose, ...] = field(repr=False)
    poses_path: Path = Path()

    def trajectories(self) -> tuple[np.ndarray, np.ndarray]:
        """``(times, poses)`` of :func:`trajectories`."""
        return trajectories(self.poses, self.instance.num_agents)


def read_recording(name: str | Path) -> Recording:
    """Recording ``name`` (the ``NAME`` of ``NAME.run.json``, or that file's path)."""
    name = str(name)
    run_path = Path(name) if name.endswith(".run.json") else paths(name)[0]
    raw = read_text(run_path, CameraError, "recording")
    try:
        about = json.loads(raw)
        if not isinstance(about, dict) or about.get("format") != FORMAT:
            raise CameraError(f"not an OzoNav camera recording (no \"format\": \"{FORMAT}\")", path=run_path)
        instance = parse_text_map(about["text_map"], source=run_path)
        plan = plan_from_json(about["plan"], source=run_path)
        config = config_from_json(about["config"], source=run_path)
        version, poses_name = int(about["version"]), str(about["poses"])
    except json.JSONDecodeError as e:
        raise CameraError(f"not valid JSON: {e.msg}", path=run_path, line=e.lineno) from None
    except (KeyError, TypeError, ValueError) as e:
        raise CameraError(f"not an OzoNav camera recording: {type(e).__name__} {e}", path=run_path) from None
    poses_path = run_path.with_name(poses_name)
    return Recording(instance, plan, version, config, str(about.get("map", "")), str(about.get("plan_name", "")),
                     about.get("start_unix_s"), read_poses(poses_path), poses_path)


def trajectories(poses: Iterable[Pose], robots: int) -> tuple[np.ndarray, np.ndarray]:
    """Poses grouped by time: ``times`` (sorted, unique) and ``poses[k, robot - 1] = (x_mm, y_mm,
    heading)`` (heading in radians, as the simulator's), NaN where a robot has no pose at that time."""
    poses = [p for p in poses if 1 <= p.robot <= robots]
    times = np.array(sorted({p.t_s for p in poses}), dtype=float)
    out = np.full((len(times), robots, 3), np.nan)
    index = {t: k for k, t in enumerate(times)}
    for p in poses:
        out[index[p.t_s], p.robot - 1] = (p.x_mm, p.y_mm, math.radians(p.heading_deg))
    return times, out


def run_record(recording: Recording, failure, *, run: int, records_dir: str | Path | None = None, notes: str = ""):
    """The run-record row (:class:`ozonav.records.Record`, source ``camera``) of a classified
    recording; ``failure`` is None for a success. ``trajectory`` is the pose file's path relative
    to ``records_dir`` (the folder of the record file), POSIX-style."""
    from ..records import Record
    trajectory = recording.poses_path
    if records_dir is not None:
        trajectory = Path(os.path.relpath(recording.poses_path, records_dir))
    plan_name = recording.plan_name or recording.map
    if failure is None:
        return Record(recording.map, plan_name, recording.version, run, "ok", source="camera",
                      trajectory=trajectory.as_posix(), notes=notes)
    return Record(recording.map, plan_name, recording.version, run, "fail", kind=failure.kind, robot=failure.robot + 1,
                  tile=tuple(failure.cell), time_s=round(failure.time, 2), source="camera",
                  trajectory=trajectory.as_posix(), notes=notes or failure.why)


__all__ = ["Recorder", "Recording", "read_poses", "read_recording", "trajectories", "run_record", "paths",
           "POSE_COLUMNS"]
