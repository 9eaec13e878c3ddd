"""Display benchmark: the live player in JupyterLab + headless Chromium, and a Python-driven peer.

Run with ``make bench`` (or ``python -m bench display [--seconds S]``). On a 1920x1080
full-screen canvas showing a six-robot experiment map planned with CBS, in the final version (3),
it measures the player's frame rate, p95 frame gap, animation clock error after 60 s and the
displayed duration of each color of the flashing U-turn code, first with the kernel idle, then
with the kernel running a busy loop. The peer, measured in the same run, is the design the issue
measured first: a Python loop drawing ``scene_at(t)`` on an ipycanvas canvas inside
``hold_canvas`` every frame. Figures are printed and written to ``bench/results/display.json``;
nothing is asserted (a benchmark informs, the tests check behaviour).

This module also holds the small JupyterLab + Chromium harness that ``tests/test_browser.py``
uses: :func:`jupyter_lab` (a throw-away server) and :func:`chromium` (a Playwright browser on the
system's Debian Chromium; never a downloaded one).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from ozonav.files import write_text

CHROMIUM = Path("/usr/bin/chromium")
#: Flags for a quiet, sandbox-free headless browser in a container (no GPU, no network chatter).
LAUNCH_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--no-first-run"]
RESULTS = Path(__file__).with_name("results") / "display.json"

#: JavaScript: true once the notebook's kernel is connected and idle.
KERNEL_READY = """() => {
  const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
  const k = w && w.sessionContext && w.sessionContext.session && w.sessionContext.session.kernel;
  return !!k && k.connectionStatus === 'connected' && k.status === 'idle';
}"""


def free_port() -> int:
    """A TCP port on localhost that nobody listens on right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write_notebook(path: Path, cells: list[str]) -> Path:
    """A notebook of code cells (not executed)."""
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(src) for src in cells]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


@contextlib.contextmanager
def jupyter_lab(root: Path, *, timeout: float = 60.0, settings: dict | None = None):
    """A JupyterLab server on a free localhost port serving ``root``; yields its base URL.

    ``settings`` adds user settings: ``{"@jupyterlab/docmanager-extension/plugin": {...}}``.

    Token and password are off (localhost only, a temporary folder); the app is exposed as
    ``window.jupyterapp`` so a test can run cells and talk to the kernel. Settings, workspaces and
    runtime files live in a temporary folder, so the user's own JupyterLab is untouched.
    """
    port = free_port()
    home = Path(tempfile.mkdtemp(prefix="ozonav-lab-"))
    env = dict(os.environ,
               JUPYTER_CONFIG_DIR=str(home / "config"), JUPYTER_RUNTIME_DIR=str(home / "runtime"),
               JUPYTERLAB_SETTINGS_DIR=str(home / "settings"),
               JUPYTERLAB_WORKSPACES_DIR=str(home / "workspaces"), IPYTHONDIR=str(home / "ipython"))
    # No news feed, update check or PyPI extension manager: nothing leaves localhost, and no
    # "get notified about news?" pop-up covers the page.
    notification = home / "settings" / "@jupyterlab" / "apputils-extension"
    notification.mkdir(parents=True)
    (notification / "notification.jupyterlab-settings").write_text(
        json.dumps({"checkForUpdates": False, "fetchNews": "false"}))
    # Every cell stays rendered: with JupyterLab's default windowing a cell scrolled far away has
    # no layout, and a test cannot click a button in its output.
    notebook = home / "settings" / "@jupyterlab" / "notebook-extension"
    notebook.mkdir(parents=True)
    (notebook / "tracker.jupyterlab-settings").write_text(json.dumps({"windowingMode": "none"}))
    for name, values in (settings or {}).items():
        folder, plugin = name.rsplit("/", 1)
        (home / "settings" / folder).mkdir(parents=True, exist_ok=True)
        (home / "settings" / folder / f"{plugin}.jupyterlab-settings").write_text(json.dumps(values))
    # The course's own server configuration and lab settings, as ``make lab`` writes them into the
    # venv (saves that keep the checkout clean, kernels in the root): what the lecturer runs.
    from ozonav.widgets.lab import write_config
    write_config(home / "prefix")
    env["JUPYTER_CONFIG_PATH"] = str(home / "prefix" / "etc" / "jupyter")
    env["JUPYTER_PATH"] = str(home / "prefix" / "share" / "jupyter")
    (home / "config").mkdir()
    (home / "config" / "jupyter_server_config.json").write_text(json.dumps({"LabApp": {
        "news_url": None, "extension_manager": "readonly", "expose_app_in_browser": True,
        "check_for_updates_class": "jupyterlab.handlers.announcements.NeverCheckForUpdate"}}))
    cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1", f"--port={port}",
           f"--ServerApp.root_dir={root}", "--IdentityProvider.token=", "--ServerApp.password=",
           "--ServerApp.disable_check_xsrf=True", "--allow-root"]
    log = open(home / "server.log", "wb")
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=root,
                            start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + timeout
        while True:
            if proc.poll() is not None:
                raise RuntimeError(f"JupyterLab exited with {proc.returncode}: "
                                   + (home / "server.log").read_text(errors="replace")[-2000:])
            try:
                with urllib.request.urlopen(f"{url}/api/status", timeout=2) as reply:
                    if reply.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"JupyterLab did not answer on {url} within {timeout:.0f} s")
            time.sleep(0.3)
        yield url
    finally:
        stop_group(proc)
        log.close()
        shutil.rmtree(home, ignore_errors=True)


def stop_group(proc: subprocess.Popen, wait: float = 10) -> None:
    """End a server started with ``start_new_session=True`` and every process of its group (the
    kernels and terminals it started): SIGTERM, then SIGKILL after ``wait`` seconds."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(wait)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(5)


@contextlib.contextmanager
def chromium(*, width: int = 1280, height: int = 800, device_scale_factor: float = 1, args: tuple[str, ...] = ()):
    """A headless Chromium page (Playwright, the system's browser); yields ``(page, problems)``.

    ``device_scale_factor`` is the page's devicePixelRatio (2 for a high-density laptop screen);
    ``args`` are more command-line flags (the camera test's fake webcam).

    ``problems`` collects console errors and uncaught page errors as they happen.
    """
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=LAUNCH_ARGS + list(args))
        try:
            page = browser.new_page(viewport={"width": width, "height": height},
                                    device_scale_factor=device_scale_factor)
            problems: list[str] = []
            page.on("console", lambda m: problems.append(f"console.{m.type}: {m.text}")
                    if m.type == "error" else None)
            page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            yield page, problems
        finally:
            browser.close()


def open_notebook(page, url: str, name: str, *, timeout: float = 60.0) -> None:
    """Open a notebook of the server in JupyterLab and wait until its kernel is idle."""
    page.goto(f"{url}/lab/tree/{name}")
    page.wait_for_function(KERNEL_READY, timeout=timeout * 1000)


def run_all_cells(page, *, timeout: float = 60.0) -> None:
    """Run every cell of the open notebook and wait until the kernel is idle again."""
    page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
    page.wait_for_timeout(300)
    page.wait_for_function(KERNEL_READY, timeout=timeout * 1000)


def kernel_execute(page, code: str, *, wait: bool = True) -> dict:
    """Run ``code`` in the open notebook's kernel (not as a cell).

    Returns ``{"status": ..., "stdout": ...}`` once the kernel replied, or at once with
    ``wait=False`` (``status`` is then ``'sent'``).
    """
    return page.evaluate("""async ([code, wait]) => {
      const k = window.jupyterapp.shell.currentWidget.sessionContext.session.kernel;
      const future = k.requestExecute({ code, stop_on_error: true });
      if (!wait) return { status: 'sent', stdout: '' };
      let stdout = '';
      future.onIOPub = (msg) => {
        if (msg.header.msg_type === 'stream') stdout += msg.content.text;
        if (msg.header.msg_type === 'error') stdout += msg.content.ename + ': ' + msg.content.evalue;
      };
      const reply = await future.done;
      return { status: reply.content.status, stdout };
    }""", [code, wait])


def player_stats(page, index: int = 0) -> dict:
    """The figures of the ``index``-th live player on the page, read in the browser (they are
    there while the kernel is busy, too)."""
    return page.evaluate("(i) => document.querySelectorAll('.ozonav-stage')[i].ozonavStats()", index)


# ---- the benchmark ------------------------------------------------------------------------------

SETUP = """\
from ozonav import maps
from ozonav.display.config import DisplayConfig, PRESETS
from ozonav.display.live import RobotDisplay
from ozonav.solvers.cbs import cbs
config = DisplayConfig(screen=PRESETS["monitor-24"])
def looping_view(name):
    instance = maps.load(name)
    return RobotDisplay(instance, cbs(instance).plan, config=config, version=3, loop=True)
"""
VIEW = "view{index} = looping_view({map!r})\nview{index}\n"

# The peer: a Python loop drawing scene_at(t) each frame on an ipycanvas canvas. Each frame also
# paints its number into the top-left pixel so the browser can tell when a new frame is shown.
PEER = """\
import time
from ipycanvas import Canvas, hold_canvas
from ozonav.display.scene import scene_at

def _rgb(c):
    return f"rgb({c[0]},{c[1]},{c[2]})"

def _draw(canvas, shapes, k):
    for s in shapes:
        kind = type(s).__name__
        if kind == "Polyline":
            canvas.stroke_style = _rgb(s.color); canvas.line_width = s.width * k
            canvas.stroke_lines([(x * k, y * k) for x, y in s.points])
        elif kind == "Polygon":
            canvas.fill_style = _rgb(s.color)
            canvas.fill_polygon([(x * k, y * k) for x, y in s.points])
        elif kind == "Circle":
            canvas.fill_style = _rgb(s.color)
            canvas.fill_circle(s.center[0] * k, s.center[1] * k, s.radius * k)

peer = Canvas(width=1920, height=1080, _dom_classes=["ozonav-peer"])
peer.line_cap = "butt"; peer.line_join = "round"
peer
"""

PEER_RUN = """\
_k = view0.config.screen.px_per_mm
_tl = view0.timeline
_t0 = time.perf_counter()
_n = 0
while True:
    _t = time.perf_counter() - _t0
    if _t > {seconds}:
        break
    _n += 1
    with hold_canvas(peer):
        peer.clear()
        _draw(peer, scene_at(_tl, _t % (_tl.duration + 1.0)), _k)
        peer.fill_style = f"rgb({{_n % 256}},{{(_n // 256) % 256}},1)"
        peer.fill_rect(0, 0, 2, 2)
    # Aim at 60 frames per second on the wall clock, as the player does.
    time.sleep(max(0.0, _n / 60 - (time.perf_counter() - _t0)))
"""

# Browser side of the peer measurement: on every animation frame read the marker pixel and note
# when a new frame number appears.
PEER_WATCH = """() => {
  const c = document.querySelector('.ozonav-peer canvas') || document.querySelector('canvas.ozonav-peer');
  const g = c.getContext('2d', { willReadFrequently: true });
  const w = { times: [], last: null, stop: false };
  window.__peerWatch = w;
  const tick = (ts) => {
    if (w.stop) return;
    const d = g.getImageData(0, 0, 1, 1).data;
    const key = d[0] + 256 * d[1] + 65536 * d[2];
    if (d[2] === 1 && key !== w.last) { w.last = key; w.times.push(ts); }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}"""


def _gap_figures(times_ms: list[float]) -> dict:
    gaps = sorted(b - a for a, b in zip(times_ms, times_ms[1:]))
    if not gaps:
        return {"frames": len(times_ms), "fps": None, "p95_gap_ms": None}
    elapsed = (times_ms[-1] - times_ms[0]) / 1000
    return {"frames": len(times_ms), "fps": (len(times_ms) - 1) / elapsed,
            "p50_gap_ms": gaps[len(gaps) // 2], "p95_gap_ms": gaps[min(len(gaps) - 1, int(0.95 * len(gaps)))],
            "max_gap_ms": gaps[-1]}


def _measure_player(page, index: int, seconds: float, *, busy: bool) -> dict:
    """Run the ``index``-th player (in full screen) for ``seconds`` from Start; its figures."""
    page.click(f":nth-match(.ozonav-live button[data-act=fullscreen], {index + 1})")
    page.wait_for_function(f"() => document.fullscreenElement === document.querySelectorAll('.ozonav-stage')[{index}]")
    page.keyboard.press("r")          # back to the preview (full screen: keys, no buttons)
    page.wait_for_timeout(500)
    if busy:
        # A pure-Python busy loop: the kernel answers nothing until it ends.
        kernel_execute(page, f"import time\n_e = time.time() + {seconds + 3}\nwhile time.time() < _e: pass",
                       wait=False)
        page.wait_for_timeout(500)
    wall0 = time.time()
    page.keyboard.press(" ")          # Start
    page.wait_for_timeout(seconds * 1000)
    stats = player_stats(page, index)
    stats["python_clock_error_ms"] = (stats["t"] - (time.time() - wall0)) * 1000
    stats["kernel"] = "busy" if busy else "idle"
    # The machine is shared: its load (1-minute average) says how much the figures could get.
    stats["loadavg_1min"] = os.getloadavg()[0]
    page.keyboard.press("r")
    page.evaluate("() => document.exitFullscreen()")
    page.wait_for_timeout(300)
    if busy:
        page.wait_for_function(KERNEL_READY, timeout=30_000)
    return stats


def _measure_peer(page, seconds: float) -> dict:
    # On screen, like the player: JupyterLab may skip painting cells scrolled out of view.
    page.evaluate("() => document.querySelector('.ozonav-peer').scrollIntoView()")
    page.wait_for_timeout(300)
    page.evaluate(PEER_WATCH)
    reply = kernel_execute(page, PEER_RUN.format(seconds=seconds))
    page.evaluate("() => { window.__peerWatch.stop = true; }")
    times = page.evaluate("() => window.__peerWatch.times")
    return {"status": reply["status"], "output": reply["stdout"][-500:], **_gap_figures(times)}


def run(*, map_name: str = "roundabout", code_map: str = "ordering", seconds: float = 60.0,
        code_seconds: float = 30.0, peer_seconds: float = 20.0) -> dict:
    """Measure the player (kernel idle and busy) and the ipycanvas peer; returns the figures.

    The six-robot experiment maps show no U-turn code, so the code's colors are timed on
    ``code_map`` (a map where a robot parks and comes back), also in full screen at 1920x1080.
    """
    if not CHROMIUM.exists():
        raise SystemExit(f"the display benchmark needs {CHROMIUM} (Debian package chromium)")
    with tempfile.TemporaryDirectory(prefix="ozonav-bench-") as tmp:
        root = Path(tmp)
        write_notebook(root / "bench.ipynb", [SETUP, VIEW.format(index=0, map=map_name),
                                              VIEW.format(index=1, map=code_map), PEER])
        with jupyter_lab(root) as url, chromium(width=1920, height=1080) as (page, problems):
            open_notebook(page, url, "bench.ipynb")
            run_all_cells(page, timeout=120)
            page.wait_for_selector(":nth-match(.ozonav-stage, 2)")
            figures = {"map": map_name, "code_map": code_map, "version": 3, "seconds": seconds,
                       "cpu_count": os.cpu_count(), "browser": CHROMIUM.name}
            for kernel in ("idle", "busy"):
                figures[f"player_{kernel}"] = _measure_player(page, 0, seconds, busy=kernel == "busy")
                figures[f"codes_{kernel}"] = _measure_player(page, 1, code_seconds, busy=kernel == "busy")
            figures["peer_ipycanvas"] = _measure_peer(page, peer_seconds)
            figures["browser_problems"] = problems[:20]
            return figures


def _codes_line(stats: dict) -> str:
    parts = [f"{color} {c['mean_ms']:.1f} ms [{c['min_ms']:.1f}-{c['max_ms']:.1f}] "
             f"{c['within_17ms']}/{c['count']} within 50+-17"
             for color, c in sorted(stats.get("codes", {}).items())]
    return "; ".join(parts) if parts else "no flashing code shown"


def report(figures: dict) -> str:
    """The figures as the lines ``make bench`` prints."""
    idle = figures["player_idle"]
    lines = [f"display: {figures['map']} (6 robots) v{figures['version']}, full-screen canvas "
             f"{idle['canvas_px'][0]}x{idle['canvas_px'][1]} device px (dpr {idle['device_pixel_ratio']}), "
             f"{figures['cpu_count']} cores, headless Chromium"]
    for kernel in ("idle", "busy"):
        s, c = figures[f"player_{kernel}"], figures[f"codes_{kernel}"]
        lines.append(f"  player, kernel {kernel}: {s['fps']:.1f} fps, p50 gap {s['p50_gap_ms']:.1f} ms, "
                     f"p95 gap {s['p95_gap_ms']:.1f} ms, max gap {s['max_gap_ms']:.1f} ms, "
                     f"clock error after {s['t']:.1f} s {s['clock_error_ms']:+.2f} ms "
                     f"(max {s['max_clock_error_ms']:.2f}); late callbacks p95 {s['p95_late_ms']:.1f} ms, "
                     f"draw p95 {s['p95_draw_ms']:.1f} ms; vs Python's wall clock, key press included: "
                     f"{s['python_clock_error_ms']:+.0f} ms")
        lines.append(f"    {s['items']} items rasterised in {s['load_ms']:.0f} ms; machine load average "
                     f"{s['loadavg_1min']:.1f} on {figures['cpu_count']} cores")
        lines.append(f"    U-turn code on {figures['code_map']} ({c['fps']:.1f} fps): {_codes_line(c)}")
    p = figures["peer_ipycanvas"]
    if p.get("fps"):
        lines.append(f"  peer, Python loop + ipycanvas hold_canvas: {p['fps']:.1f} fps, "
                     f"p95 gap {p['p95_gap_ms']:.1f} ms, max gap {p['max_gap_ms']:.1f} ms")
        lines.append(f"  player / peer: fps x{idle['fps'] / p['fps']:.2f}, "
                     f"p95 gap x{idle['p95_gap_ms'] / p['p95_gap_ms']:.2f}")
    else:
        lines.append(f"  peer: no frames seen ({p.get('status')}: {p.get('output')})")
    if figures["browser_problems"]:
        lines.append(f"  browser problems: {figures['browser_problems'][:3]}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.display", description=__doc__.splitlines()[0])
    parser.add_argument("--map", default="roundabout", help="the six-robot map (default: roundabout)")
    parser.add_argument("--code-map", default="ordering", help="a map whose plan shows a U-turn code")
    parser.add_argument("--seconds", type=float, default=60.0, help="player run per kernel state")
    parser.add_argument("--code-seconds", type=float, default=30.0)
    parser.add_argument("--peer-seconds", type=float, default=20.0)
    args = parser.parse_args(argv)
    figures = run(map_name=args.map, code_map=args.code_map, seconds=args.seconds,
                  code_seconds=args.code_seconds, peer_seconds=args.peer_seconds)
    publish(RESULTS, figures, report(figures))
    return 0


def publish(path: Path, figures: dict, text: str) -> None:
    """Write a benchmark's figures as JSON to ``path`` and print its report."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, json.dumps(figures, indent=2) + "\n")
    print(text)
    print(f"  written to {path}")


if __name__ == "__main__":
    raise SystemExit(main())
