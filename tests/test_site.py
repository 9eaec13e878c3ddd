"""The course site (``make site``): it builds offline from the stored outputs, every page of its table
of contents is there, and no link on any page is broken, checked in Chromium.

One build into a temporary folder (about a minute), then every page is opened from a local HTTP
server and each of its links to the site (pages, downloads, pictures) must answer 200.
"""

import contextlib
import functools
import http.server
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path
from urllib.parse import urldefrag, urlparse

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    book = Path(sys.prefix) / "bin" / "jupyter-book"
    if not book.exists():
        pytest.fail("jupyter-book is missing: pip install '.[test]'")
    out = tmp_path_factory.mktemp("site")
    build = subprocess.run([str(book), "build", str(ROOT), "--config", str(ROOT / "site/_config.yml"),
                            "--toc", str(ROOT / "site/_toc.yml"), "--path-output", str(out)],
                           capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    log = re.sub(r"\x1b\[[0-9;]*m", "", build.stdout + build.stderr)
    # No link MyST could not resolve (a missing page or file), no page left out of the contents.
    assert not [line for line in log.splitlines() if "xref_missing" in line or "isn't included" in line], log
    yield out / "_build" / "html"
    shutil.rmtree(out, ignore_errors=True)


@contextlib.contextmanager
def served(folder: Path):
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()


def test_every_notebook_and_lesson_is_a_page_with_its_outputs(site):
    for notebook in sorted((ROOT / "notebooks").glob("[0-9]*.ipynb")):
        assert (site / "notebooks" / f"{notebook.stem}.html").is_file(), notebook.name
    for lesson in sorted((ROOT / "lessons").glob("*.md")):
        assert (site / "lessons" / f"{lesson.stem}.html").is_file(), lesson.name
    page = (site / "notebooks" / "09-experiments.html").read_text(encoding="utf-8")
    assert "evacuation_robust" in page and "<img" in page          # stored text and pictures


def test_no_link_on_any_page_is_broken(site, lab):
    pages = sorted(p.relative_to(site).as_posix() for p in site.rglob("*.html") if "_static" not in p.parts)
    broken, checked = [], set()
    with served(site) as url, lab.chromium(width=1920, height=1080) as (page, problems):
        missing = []                                 # what the pages load (scripts, styles, pictures)
        page.on("response", lambda r: missing.append(r.url) if r.status >= 400 and not r.url.endswith(
            "/favicon.ico") else None)               # (the browser asks every site for one)
        for name in pages:
            page.goto(f"{url}/{name}")
            if name == "index.html":                 # it forwards to the first page
                page.wait_for_url("**/site/index.html")
            links = page.evaluate("() => [...document.querySelectorAll('a[href], img[src]')]"
                                  ".map((a) => a.href || a.src)")
            for link in {urldefrag(link)[0] for link in links} - checked:
                checked.add(link)
                if urlparse(link).netloc != urlparse(url).netloc:
                    continue                                     # the site links nowhere else that matters
                status = page.request.get(link).status
                if status != 200:
                    broken.append(f"{name}: {link} ({status})")
    assert len(pages) > 30 and broken == [] and missing == []
