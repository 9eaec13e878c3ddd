"""A virtual camera above the screen: what a webcam would see of a display run with robots on it.

The screen plane is the display scene (:func:`ozonav.display.raster.render_image` of the timeline
at each time) with the fiducials around it; the robots are discs of the simulator's radius, as
tall as :data:`~ozonav.camera.markers.CAP_HEIGHT_MM`, wearing their caps on top, at the poses of a
recorded simulator run (:attr:`ozonav.sim.run.RunResult.poses`). A pinhole camera of
:class:`CameraSpec` looks at the screen's centre from a tilted position and adds what a cheap
webcam adds: lens blur, noise, exposure, vignetting, motion blur (the robots drawn at several
instants of the exposure), JPEG compression, dropped frames and a delivery latency with jitter.
All randomness comes from ``seed``.

:func:`write_y4m` writes frames as a YUV4MPEG2 file, which Chromium plays as its webcam
(``--use-fake-device-for-media-stream --use-file-for-fake-video-capture=FILE.y4m``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

import numpy as np

from .. import arguments
from ..display.raster import render_image
from ..display.scene import Timeline
from ..errors import CameraError
from ..files import atomic_file
from .fiducials import Fiducial, draw_fiducials, extent_mm
from .markers import CAP_HEIGHT_MM, CAP_MM, cap_image

BODY_RADIUS_MM = 16.0
BODY_BGR = (60, 60, 60)
#: A source pixel's centre (where warpPerspective samples it) lies half a pixel into it.
_HALF_PIXEL = np.array([[1, 0, 0.5], [0, 1, 0.5], [0, 0, 1.0]])


@dataclass(frozen=True)
class CameraSpec:
    """A camera and its flaws; the defaults are a cheap webcam at 960x540 tilted 15 degrees."""

    width_px: int = 960
    height_px: int = 540
    fov_deg: float = 60.0          # horizontal field of view
    tilt_deg: float = 15.0         # away from straight down, towards a random side
    fill: float = 0.92             # share of the image the display's marked area spans
    blur_px: float = 0.9           # lens blur (Gaussian sigma, px)
    noise: float = 4.0             # sensor noise (standard deviation, gray levels)
    exposure: float = 0.9          # gain on the scene's brightness
    vignette: float = 0.25         # brightness lost in the image's corners
    shutter_s: float = 1 / 30      # motion blur: the exposure time
    jpeg_quality: int = 75         # 0: no compression
    drop_p: float = 0.02           # share of frames lost
    latency_s: float = 0.06        # capture to delivery
    jitter_s: float = 0.01         # spread of the latency (standard deviation)
    cap_height_mm: float = CAP_HEIGHT_MM

    @property
    def focal_px(self) -> float:
        return self.width_px / 2 / math.tan(math.radians(self.fov_deg / 2))


@dataclass(frozen=True)
class CameraFrame:
    """A frame taken at ``t_s`` (display time) that reaches the program at ``arrives_s``."""

    t_s: float
    arrives_s: float
    image: np.ndarray = field(repr=False)


class VirtualCamera:
    """Frames of ``timeline`` with robots at ``poses`` over ``times`` (see the module doc).

    ``times``: shape (K,); ``poses``: (K, robots, 3) as ``x_mm, y_mm, heading`` (radians), the
    simulator's :attr:`~ozonav.sim.run.RunResult.poses`. Robot ``i`` (0-based) wears cap ``i + 1``.
    ``px_per_mm``: the resolution of the rendered screen before the camera sees it.
    """

    def __init__(self, timeline: Timeline, layout: tuple[Fiducial, ...], times=None, poses=None, *,
                 spec: CameraSpec = CameraSpec(), seed: int = 0, px_per_mm: float = 3.0, caps: Iterable[int] | None = None):
        import cv2
        self.timeline, self.layout, self.spec = timeline, tuple(layout), spec
        self.seed = arguments.whole(seed, "seed", 0)
        self.times = np.zeros(1) if times is None else np.asarray(times, dtype=float)
        self.poses = np.zeros((len(self.times), 0, 3)) if poses is None else np.asarray(poses, dtype=float)
        if self.poses.ndim != 3 or self.poses.shape[0] != len(self.times) or self.poses.shape[2] != 3:
            raise CameraError(f"poses must have shape (times, robots, 3), not {self.poses.shape}")
        n = self.poses.shape[1]
        self.caps = tuple(range(1, n + 1)) if caps is None else tuple(caps)   # 0: that robot wears no cap
        self.k = float(px_per_mm)
        x0, y0, x1, y1 = extent_mm(self.layout)
        pad = 12.0
        self.origin = (x0 - pad, y0 - pad)
        self.size_mm = (x1 - x0 + 2 * pad, y1 - y0 + 2 * pad)
        rng = np.random.default_rng([self.seed, 7])
        self.camera = _camera(spec, ((x0 + x1) / 2, (y0 + y1) / 2), (x1 - x0, y1 - y0), rng)
        self._cap = {c: cv2.cvtColor(cap_image(c, 10.0), cv2.COLOR_GRAY2BGR) for c in set(self.caps) if c}
        yy, xx = np.mgrid[0:spec.height_px, 0:spec.width_px]
        r2 = ((xx - spec.width_px / 2) ** 2 + (yy - spec.height_px / 2) ** 2) / ((spec.width_px / 2) ** 2 + (spec.height_px / 2) ** 2)
        self._light = (spec.exposure * (1 - spec.vignette * r2)).astype(np.float32)[:, :, None]
        self._screens: dict[tuple[int, ...], np.ndarray] = {}

    # -- geometry ------------------------------------------------------------------------------

    def plane_to_px(self, height_mm: float = 0.0) -> np.ndarray:
        """The homography display mm -> image px of the plane ``height_mm`` above the screen."""
        k, r, t, _ = self.camera
        return k @ np.column_stack([r[:, 0], r[:, 1], t - height_mm * r[:, 2]])

    def truth(self, t: float) -> np.ndarray:
        """The robots' poses ``(robots, 3)`` at ``t`` (linear between recorded steps)."""
        if len(self.times) == 1 or self.poses.shape[1] == 0:
            return self.poses[0].copy()
        i = int(np.clip(np.searchsorted(self.times, t) - 1, 0, len(self.times) - 2))
        f = float(np.clip((t - self.times[i]) / max(self.times[i + 1] - self.times[i], 1e-9), 0, 1))
        a, b = self.poses[i], self.poses[i + 1]
        dh = (b[:, 2] - a[:, 2] + math.pi) % (2 * math.pi) - math.pi
        return np.column_stack([a[:, :2] + f * (b[:, :2] - a[:, :2]), a[:, 2] + f * dh])

    # -- images --------------------------------------------------------------------------------

    def screen(self, t: float) -> np.ndarray:
        """The display (BGR, ``px_per_mm``) at ``t``: the scene, white around it, the fiducials."""
        visible = tuple(i for i, item in enumerate(self.timeline.items) if item.t_on <= t < item.t_off)
        if visible not in self._screens:
            if len(self._screens) > 64:
                self._screens.clear()
            w, h = (round(v * self.k) for v in self.size_mm)
            canvas = np.full((h, w, 3), 255, np.uint8)
            scene = np.asarray(render_image(self.timeline, t, px_per_mm=self.k))[:, :, ::-1]
            ox, oy = round(-self.origin[0] * self.k), round(-self.origin[1] * self.k)
            canvas[oy:oy + scene.shape[0], ox:ox + scene.shape[1]] = scene[:h - oy, :w - ox]
            self._screens[visible] = draw_fiducials(canvas, self.layout, self.origin, self.k)
        return self._screens[visible]

    def frame(self, t: float, *, clean: bool = False) -> np.ndarray:
        """What the camera sees at ``t`` (HxWx3 uint8 BGR): an exposure of ``shutter_s`` centred on
        ``t``; ``clean``: without motion blur, lens blur, noise and compression."""
        import cv2
        s = self.spec
        # Texture pixel i spans [i, i + 1) / k mm: its centre, where warpPerspective samples it, is (i + 0.5) / k.
        texture = np.array([[1 / self.k, 0, self.origin[0] + 0.5 / self.k], [0, 1 / self.k, self.origin[1] + 0.5 / self.k],
                            [0, 0, 1]])
        base = cv2.warpPerspective(self.screen(t), self.plane_to_px() @ texture, (s.width_px, s.height_px),
                                   flags=cv2.INTER_AREA if self.k > 2 else cv2.INTER_LINEAR,
                                   borderMode=cv2.BORDER_CONSTANT, borderValue=(70, 75, 80))
        instants = (t,) if clean or s.shutter_s <= 0 else tuple(t + s.shutter_s * f for f in (-0.5, 0.0, 0.5))
        acc = np.zeros(base.shape, np.float32)
        for u in instants:
            img = base.copy()
            self._draw_robots(img, self.truth(u))
            acc += img
        img = acc / len(instants)
        if clean:
            return np.clip(img, 0, 255).astype(np.uint8)
        rng = np.random.default_rng([self.seed, int(round(t * 1000)) & 0x7FFFFFFF])
        img = img * self._light
        if s.blur_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), s.blur_px)
        if s.noise > 0:
            img = img + s.noise * rng.standard_normal(img.shape, dtype=np.float32)
        img = np.clip(img, 0, 255).astype(np.uint8)
        if s.jpeg_quality:
            ok, data = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, int(s.jpeg_quality)])
            img = cv2.imdecode(data, cv2.IMREAD_COLOR)
        return img

    def _draw_robots(self, img: np.ndarray, poses: np.ndarray) -> None:
        import cv2
        h = self.spec.cap_height_mm
        ground, top = self.plane_to_px(0.0), self.plane_to_px(h)
        ring = np.linspace(0, 2 * math.pi, 24, endpoint=False)
        # Farthest from the camera first, so that nearer robots cover them.
        order = np.argsort(-np.hypot(poses[:, 0] - self.camera[3][0], poses[:, 1] - self.camera[3][1]))
        for i in order:
            x, y, heading = poses[i]
            circle = np.column_stack([x + BODY_RADIUS_MM * np.cos(ring), y + BODY_RADIUS_MM * np.sin(ring)])
            body = np.vstack([_project(ground, circle), _project(top, circle)])
            cv2.fillConvexPoly(img, cv2.convexHull(body.astype(np.float32)).astype(np.int32), BODY_BGR, cv2.LINE_AA)
            cap = self._cap.get(self.caps[i]) if i < len(self.caps) else None
            if cap is None:
                continue
            n = cap.shape[0]
            c, sn = math.cos(heading), math.sin(heading)
            # Cap pixel (u, v) -> mm: its top (-v) along the heading, its right (+u) 90 degrees clockwise.
            a = CAP_MM / n
            to_mm = np.array([[-sn * a, -c * a, x + (sn + c) * CAP_MM / 2], [c * a, -sn * a, y + (sn - c) * CAP_MM / 2],
                              [0, 0, 1]])
            m = top @ to_mm @ _HALF_PIXEL
            quad = _project(m, np.array([(0, 0), (n, 0), (n, n), (0, n)], float))
            x0, y0 = np.floor(quad.min(axis=0)).astype(int) - 1
            x1, y1 = np.ceil(quad.max(axis=0)).astype(int) + 1
            x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, img.shape[1]), min(y1, img.shape[0])
            if x1 <= x0 or y1 <= y0:
                continue
            shift = np.array([[1, 0, -x0], [0, 1, -y0], [0, 0, 1.0]]) @ m
            patch = cv2.warpPerspective(cap, shift, (x1 - x0, y1 - y0), flags=cv2.INTER_AREA)
            mask = cv2.warpPerspective(np.full((n, n), 255, np.uint8), shift, (x1 - x0, y1 - y0), flags=cv2.INTER_AREA)
            alpha = (mask.astype(np.float32) / 255)[:, :, None]
            roi = img[y0:y1, x0:x1]
            roi[:] = (roi * (1 - alpha) + patch * alpha).astype(np.uint8)

    def deliveries(self, fps: float, t0: float = 0.0, t1: float | None = None) -> list[tuple[float, float]]:
        """``(frame time, arrival)`` of the frames taken at ``fps`` from ``t0`` to ``t1`` (default:
        the run's end) that are not dropped, each late by the latency and its jitter, in order."""
        t1 = float(self.times[-1]) if t1 is None else t1
        rng = np.random.default_rng([self.seed, 11])
        out, last = [], -math.inf
        for k in range(int(math.floor((t1 - t0) * fps)) + 1):
            t = t0 + k / fps
            if rng.random() < self.spec.drop_p:
                continue
            last = max(last, t + max(0.0, self.spec.latency_s + rng.normal(0, self.spec.jitter_s)))
            out.append((round(t, 6), last))
        return out

    def stream(self, fps: float, t0: float = 0.0, t1: float | None = None) -> Iterator[CameraFrame]:
        """The frames of :meth:`deliveries`, rendered, as they arrive."""
        for t, arrives in self.deliveries(fps, t0, t1):
            yield CameraFrame(t, arrives, self.frame(t))


def simulated_camera(instance, plan, *, version: int = 3, seed: int = 0, spec: CameraSpec = CameraSpec(),
                     config=None, noise="default", run_options=None, **camera):
    """A simulated run of ``plan`` (:func:`ozonav.sim.run_once`, recorded) and a virtual camera over
    it: returns ``(camera, result)``. ``camera`` keywords go to :class:`VirtualCamera`."""
    from ..display.config import DisplayConfig
    from ..display.scene import timeline
    from ..sim.run import RunOptions, run_once
    from .fiducials import fiducial_layout
    options = RunOptions.of(run_options, version=version, config=config or DisplayConfig(), noise=noise)
    tl = timeline(instance, plan, options.config, options.version, **options.display_options)
    result = run_once(instance, plan, options, seed=seed, record=True)
    layout = fiducial_layout(options.config, instance)
    return VirtualCamera(tl, layout, result.times, result.poses, spec=spec, seed=seed, **camera), result


def _camera(spec: CameraSpec, centre: tuple[float, float], size: tuple[float, float], rng: np.random.Generator):
    """(K, R, t, (x, y) under the camera): a camera tilted by ``spec.tilt_deg`` towards a random
    side, turned at random about its axis by up to 8 degrees, looking at ``centre``, as far away
    as makes the area ``size`` span ``spec.fill`` of the image."""
    f = spec.focal_px
    k = np.array([[f, 0, spec.width_px / 2], [0, f, spec.height_px / 2], [0, 0, 1.0]])
    side = rng.uniform(0, 2 * math.pi)
    roll = math.radians(rng.uniform(-8, 8))
    tilt = math.radians(spec.tilt_deg)
    # The viewing direction (world; z points into the screen): down, leaning by the tilt.
    d = np.array([math.sin(tilt) * math.cos(side), math.sin(tilt) * math.sin(side), math.cos(tilt)])
    up = np.array([0.0, -1.0, 0.0])                 # the image's top towards the screen's top
    right = np.cross(d, up)
    right /= np.linalg.norm(right)
    down = np.cross(d, right)
    r = np.vstack([right, down, d])                 # rows: camera x (right), y (down), z (forward)
    c, s = math.cos(roll), math.sin(roll)
    r = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ r
    corners = np.array([(centre[0] + sx * size[0] / 2, centre[1] + sy * size[1] / 2, 0.0)
                        for sx in (-1, 1) for sy in (-1, 1)])
    distance = 1000.0
    for _ in range(4):
        position = np.array([centre[0], centre[1], 0.0]) - distance * d
        cam = (corners - position) @ r.T
        u = f * cam[:, 0] / cam[:, 2]
        v = f * cam[:, 1] / cam[:, 2]
        spread = max(np.abs(u).max() / (spec.width_px / 2), np.abs(v).max() / (spec.height_px / 2))
        distance *= spread / spec.fill
    position = np.array([centre[0], centre[1], 0.0]) - distance * d
    t = -r @ position
    return k, r, t, (float(position[0]), float(position[1]))


def _project(h: np.ndarray, points: np.ndarray) -> np.ndarray:
    p = np.column_stack([points, np.ones(len(points))]) @ h.T
    return p[:, :2] / p[:, 2:3]


def write_y4m(frames: Iterable[np.ndarray], path, fps: float = 30) -> int:
    """Write BGR frames (all one size, even width and height) as a YUV4MPEG2 (4:2:0) file for
    Chromium's ``--use-file-for-fake-video-capture``; returns the number of frames written."""
    import cv2
    fps_num = arguments.whole(round(fps * 1000), "fps * 1000", 1)
    count = 0
    with atomic_file(path, CameraError, "Y4M video") as f:
        size = None
        for image in frames:
            if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
                raise CameraError("a Y4M frame must be an HxWx3 uint8 BGR image", path=path)
            h, w = image.shape[:2]
            if size is None:
                if h % 2 or w % 2:
                    raise CameraError(f"a Y4M frame needs an even width and height, not {w}x{h}", path=path)
                size = (w, h)
                f.write(f"YUV4MPEG2 W{w} H{h} F{fps_num}:1000 Ip A1:1 C420\n".encode("ascii"))
            elif (w, h) != size:
                raise CameraError(f"frame {count + 1} is {w}x{h}, the first was {size[0]}x{size[1]}", path=path)
            f.write(b"FRAME\n")
            f.write(cv2.cvtColor(image, cv2.COLOR_BGR2YUV_I420).tobytes())
            count += 1
        if count == 0:
            raise CameraError("no frames to write", path=path)
    return count


__all__ = ["CameraSpec", "CameraFrame", "VirtualCamera", "simulated_camera", "write_y4m", "BODY_RADIUS_MM"]
