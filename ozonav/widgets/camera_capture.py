"""The camera widget's other frame source: a camera (or a video file) read in a kernel thread.

For a kernel on the computer with the webcam (``CameraView(display, source=0)``): the frames of
:func:`ozonav.camera.capture.local_frames`, stamped with the kernel's wall clock as they arrive.
A video file (``source="run.y4m"``: the benchmark, a test) is replayed at the widget's ``rate``.
Each frame goes through :meth:`CameraView.feed`, as the page's frames do; the poses are sent to
the page for drawing, and what goes wrong (no such camera, it stopped) is said in the status line.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

from ..errors import CameraError
from .camera import CameraView, pose_message


def video_frames(path: str | Path):
    """``(time.time(), frame)`` for each frame of a video file, as fast as it is read."""
    import cv2

    capture = cv2.VideoCapture(str(path))
    try:
        if not capture.isOpened():
            raise CameraError("no camera found there, and no video OpenCV can read", path=path)
        ok, frame = capture.read()
        while ok:
            yield time.time(), frame
            ok, frame = capture.read()
    finally:
        capture.release()


class Capture:
    """Frames of camera ``source`` (a device number) or of a video file, fed to ``view`` in a thread."""

    def __init__(self, view: CameraView, source: int | str):
        from ..camera.capture import local_frames

        self.view = view
        self._stop = threading.Event()
        frames = (local_frames(source, width=view.width, height=view.height, clock=time.time)
                  if isinstance(source, int) else video_frames(source))
        self.thread = threading.Thread(target=self._run, args=(frames,), name="ozonav-camera", daemon=True)
        self.thread.start()

    def _run(self, frames) -> None:
        due = time.monotonic()
        try:
            while not self._stop.is_set():
                if not self.view.active:
                    self._stop.wait(0.05)
                    continue
                # At most `rate` frames a second (a webcam delivers at its own rate anyway; a file
                # would be read as fast as the disk allows).
                due = max(due + 1 / self.view.rate, time.monotonic())
                self._stop.wait(max(0.0, due - time.monotonic()))
                t, frame = next(frames)
                observed = self.view.feed(frame, t)
                if observed is not None:
                    self.view.send({"kind": "observed", **pose_message(observed)})
        except StopIteration:
            self.view._say("the camera stopped sending video (the file ended)")
        except CameraError as e:
            self.view._say(str(e))
        finally:
            frames.close()

    def stop(self) -> None:
        self._stop.set()
        self.thread.join(timeout=2)


__all__ = ["Capture", "video_frames"]
