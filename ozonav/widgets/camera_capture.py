"""The camera widget's other frame source: ``cv2.VideoCapture`` in a kernel thread.

For a kernel on the computer with the webcam (``CameraView(display, source=0)``), or a video
file (``source="run.y4m"``, read at the widget's ``rate``). Each frame is stamped with the
kernel's clock when it was read and goes through :meth:`CameraView.feed`, as the page's frames do;
the poses are sent to the page for drawing.
"""

from __future__ import annotations

import threading
import time

from .camera import CameraView, pose_message


class Capture:
    """``cv2.VideoCapture(source)`` in a kernel thread, feeding ``view`` (a :class:`CameraView`)."""

    def __init__(self, view: CameraView, source: int | str):
        import cv2

        self.view = view
        self.capture = cv2.VideoCapture(source)
        self._stop = threading.Event()
        if not self.capture.isOpened():
            view._say(f"no camera found at {source!r}: plug in a webcam or name another device, then make a new view")
            return
        self.thread = threading.Thread(target=self._run, name="ozonav-camera", daemon=True)
        self.thread.start()

    def _run(self) -> None:
        due = time.monotonic()
        while not self._stop.is_set():
            if not self.view.active:
                time.sleep(0.05)
                continue
            # At most `rate` frames a second (a webcam's read() waits for its next frame anyway; a
            # video file would be read as fast as the disk allows).
            due = max(due + 1 / self.view.rate, time.monotonic())
            self._stop.wait(max(0.0, due - time.monotonic()))
            ok, frame = self.capture.read()
            if not ok:
                self.view._say("the camera stopped sending video (unplugged, or the file ended)")
                return
            observed = self.view.feed(frame, time.time())
            if observed is not None:
                self.view.send({"kind": "observed", **pose_message(observed)})

    def stop(self) -> None:
        self._stop.set()
        self.capture.release()


__all__ = ["Capture"]
