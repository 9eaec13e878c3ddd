"""``make lab`` as the README says: the lab it starts has the venv on PATH in its terminals, and
the notebooks' kernel is the venv's Python under the name and display name the notebooks carry.

Starts ``make lab`` on this test's venv (the install step is taken as done: ``-o`` the stamp),
opens a terminal through the server's REST and websocket API and runs ``ozonav --help`` and
``python -m ozonav --help`` in it. Needs ``make`` and a POSIX terminal; skips without ``make``.
"""

import asyncio
import contextlib
import json
import os
import shutil
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))


def harness():
    """``bench/display.py``, the JupyterLab harness of the browser tests."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("ozonav_bench_display", ROOT / "bench" / "display.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@contextlib.contextmanager
def make_lab(tmp_path):
    """``make lab`` on this venv, headless on a free port; yields the server's URL."""
    if shutil.which("make") is None:
        pytest.skip("no make on this machine")
    venv = Path(sys.prefix)
    port = harness().free_port()
    home = tmp_path / "home"
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(home / "config"), JUPYTER_RUNTIME_DIR=str(home / "runtime"),
               JUPYTERLAB_SETTINGS_DIR=str(home / "settings"), JUPYTERLAB_WORKSPACES_DIR=str(home / "ws"),
               IPYTHONDIR=str(home / "ipython"),
               # What a lecturer's shell has: no venv on PATH.
               PATH=os.pathsep.join(p for p in os.environ["PATH"].split(os.pathsep)
                                    if not p.startswith(str(venv))))
    env.pop("VIRTUAL_ENV", None)
    args = (f"--no-browser --ip=127.0.0.1 --port={port} --IdentityProvider.token= --ServerApp.password= "
            "--ServerApp.disable_check_xsrf=True --LabApp.news_url=None")
    log = open(tmp_path / "lab.log", "wb")
    proc = subprocess.Popen(["make", "-C", str(ROOT), "-o", str(venv / ".ozonav-installed"), "lab",
                             f"VENV={venv}", f"LAB_ARGS={args}"],
                            stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90
        while True:
            if proc.poll() is not None:
                raise AssertionError("make lab exited: " + (tmp_path / "lab.log").read_text()[-2000:])
            with contextlib.suppress(OSError):
                with urllib.request.urlopen(f"{url}/api/status", timeout=2):
                    break
            assert time.monotonic() < deadline, "make lab did not answer within 90 s"
            time.sleep(0.3)
        yield url
    finally:
        harness().stop_group(proc, wait=15)
        log.close()


async def terminal_output(url: str, command: str, until: str, timeout: float = 30.0) -> str:
    """Run ``command`` in a new lab terminal; its output once ``until`` appeared in it."""
    from tornado.websocket import websocket_connect

    request = urllib.request.Request(f"{url}/api/terminals", data=b"{}", method="POST",
                                     headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=10) as reply:
        name = json.loads(reply.read())["name"]
    ws = await websocket_connect(f"{url.replace('http', 'ws')}/terminals/websocket/{name}")
    ws.write_message(json.dumps(["stdin", command + "\r"]))
    out, deadline = "", time.monotonic() + timeout
    while until not in out:
        remaining = deadline - time.monotonic()
        assert remaining > 0, f"no {until!r} in the terminal within {timeout} s:\n{out[-2000:]}"
        message = await asyncio.wait_for(ws.read_message(), remaining)
        assert message is not None, out
        kind, *data = json.loads(message)
        if kind == "stdout":
            out += data[0]
    ws.close()
    return out


def test_make_lab_puts_the_venv_on_the_terminals_path_and_registers_the_notebooks_kernel(tmp_path):
    with make_lab(tmp_path) as url:
        out = asyncio.run(terminal_output(
            url, "cd /; ozonav --help | head -1; python -m ozonav --help | head -1; echo END-$((6 * 7))", "END-42"))
        assert out.count("usage: ozonav") >= 2 or out.count("usage:") >= 2, out
        assert "command not found" not in out and "No module named" not in out, out
        with urllib.request.urlopen(f"{url}/api/kernelspecs", timeout=10) as reply:
            specs = json.loads(reply.read())
    # The kernel the notebooks name, with their display name (so they open unmodified), is this venv's.
    spec = specs["kernelspecs"]["python3"]["spec"]
    assert specs["default"] == "python3" and spec["display_name"] == "Python 3"
    assert Path(spec["argv"][0]).resolve() == Path(sys.executable).resolve()
    for path in NOTEBOOKS:
        kernelspec = json.loads(path.read_text(encoding="utf-8"))["metadata"]["kernelspec"]
        assert (kernelspec["name"], kernelspec["display_name"]) == ("python3", "Python 3"), path.name


def test_the_venvs_kernel_reports_the_language_info_the_notebooks_store():
    """So JupyterLab opens them unmodified (tests/test_course_browser.py checks that in the browser)."""
    from jupyter_client.manager import start_new_kernel

    from ozonav.widgets.kernel import LANGUAGE_INFO
    config = json.loads((Path(sys.prefix) / "etc" / "ipython" / "ipython_kernel_config.json").read_text())
    assert config == {"IPKernelApp": {"kernel_class": "ozonav.widgets.kernel.Kernel"}}
    manager, client = start_new_kernel(kernel_name="python3")
    try:
        info = client.kernel_info(reply=True, timeout=30)["content"]["language_info"]
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    assert info == LANGUAGE_INFO and info["version"] == str(sys.version_info.major)
    for path in NOTEBOOKS:
        assert json.loads(path.read_text(encoding="utf-8"))["metadata"]["language_info"] == info, path.name
