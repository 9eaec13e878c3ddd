"""A tracked run classified: the thesis failure classes from the camera's poses against the plan.

The classifier is the simulator's trajectory classifier, :func:`ozonav.sim.observed.observed_failure`
(one piece of code for both: it reads only poses, which the simulator records and the camera
tracks). This module feeds it a :class:`~ozonav.camera.record.Recording` or a virtual camera.
"""

from __future__ import annotations

from ..sim.failures import Failure
from ..sim.observed import observed_failure
from .detect import Pose, Tracker
from .record import Recording, trajectories


def classify(recording: Recording) -> Failure | None:
    """The first failure of a recorded run (class, robot counted from 0, tile, time), or None
    when every robot ended on its goal."""
    times, poses = trajectories(recording.poses, recording.instance.num_agents)
    if len(times) == 0:
        return Failure("lost_line", 0, recording.instance.starts[0], 0.0, "no robot was ever seen")
    return observed_failure(recording.instance, recording.plan, times, poses, version=recording.version,
                            config=recording.config)


def track(camera, robots: int, fps: float, t1: float | None = None) -> tuple[Pose, ...]:
    """Every pose a :class:`Tracker` finds in a virtual camera's frames at ``fps`` up to ``t1``
    (default: 2 s after the run's poses end, robots standing where they ended)."""
    tracker = Tracker(camera.layout, robots=robots)
    end = float(camera.times[-1]) + 2.0 if t1 is None else t1
    found: list[Pose] = []
    for frame in camera.stream(fps, 0.0, end):
        found += tracker.update(frame.image, frame.t_s).poses
    return tuple(found)


__all__ = ["classify", "track"]
