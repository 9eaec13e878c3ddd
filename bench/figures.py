"""Figures as a room sees them: every stored figure of every notebook, opened in JupyterLab in
headless Chromium at 1920x1080, devicePixelRatio 1 and 2, screenshotted and measured.

Per figure: its displayed size in CSS px (as the lab lays it out: a figure wider than the notebook
column is scaled down), how many PNG pixels it has per CSS px (2: sharp at devicePixelRatio 2),
and its smallest label in CSS px as displayed: the smallest font of the figure when it was drawn
(stored with the PNG by :func:`ozonav.display.figstyle.png_2x`) times displayed width / its own
width. The course's goal (issue 24): labels of 14 px or more at 1920 wide. A figure without the
stored font size (an older PNG) counts as not measured. Writes ``bench/results/figures.json``,
the screenshots to ``out/figures/`` and, with ``--doc``, the table as Markdown.

    python -m bench figures                      # every notebook
    python -m bench figures 04 07                # some, by number (the others' rows: from the last run)
    python -m bench figures --doc docs/FIGURES.md
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from bench.display import chromium, jupyter_lab, publish
from ozonav.display.figstyle import LABEL_PX
from ozonav.files import write_text

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
RESULTS = Path(__file__).with_name("results") / "figures.json"
SHOTS = ROOT / "out" / "figures"
SCALES = (1, 2)
VIEW = (1920, 1080)

#: JavaScript: every figure output of the open notebook, in order: its code cell's number, the
#: image's displayed box (CSS px) and its PNG's own pixels.
FIGURES = """() => {
  const panel = window.jupyterapp.shell.currentWidget;
  panel.node.setAttribute('data-ozonav-measured', '1');
  const cells = [...panel.node.querySelectorAll('.jp-Notebook .jp-Cell')];
  const code = cells.filter((c) => c.classList.contains('jp-CodeCell'));
  const column = panel.node.querySelector('.jp-Notebook .jp-Cell .jp-OutputArea, .jp-Notebook .jp-Cell .jp-InputArea');
  return [...panel.node.querySelectorAll('.jp-Notebook .jp-OutputArea-output img')].map((img) => {
    const r = img.getBoundingClientRect();
    return {cell: code.indexOf(img.closest('.jp-Cell')), width: r.width, height: r.height,
            natural: [img.naturalWidth, img.naturalHeight], complete: img.complete,
            column: column ? column.getBoundingClientRect().width : null};
  });
}"""


def stored_figures(path: Path) -> list[dict]:
    """The PNG outputs of a notebook in order: code cell number, bytes, stored metadata."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    out = []
    for k, cell in enumerate(code):
        for o in cell.get("outputs", []):
            if "image/png" in o.get("data", {}):
                meta = o.get("metadata", {}).get("image/png", {})
                out.append({"cell": k, "bytes": len(o["data"]["image/png"]) * 3 // 4, "meta": meta})
    return out


def measure(page, url: str, path: Path, scale: int) -> list[dict]:
    """Open ``path`` in JupyterLab on ``page`` (1920x1080 at devicePixelRatio ``scale``); each
    figure as displayed (and a screenshot of it in :data:`SHOTS`). Shuts the kernel down after."""
    from playwright.sync_api import Error as PlaywrightError
    stored = stored_figures(path)
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.goto(f"{url}/lab/tree/notebooks/{path.name}?reset")    # a fresh workspace: this notebook only
    page.wait_for_function(f"() => {{ const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;"
                           f" return w && w.node.querySelectorAll('.jp-OutputArea-output img').length >= "
                           f"{len(stored)}; }}", timeout=60_000)
    page.wait_for_function("() => [...document.querySelectorAll('.jp-OutputArea-output img')]"
                           ".every((i) => i.complete)", timeout=30_000)
    page.wait_for_timeout(500)
    shown = page.evaluate(FIGURES)
    images = page.locator("[data-ozonav-measured] .jp-Notebook .jp-OutputArea-output img")
    rows = []
    for k, (s, d) in enumerate(zip(stored, shown)):
        shot = SHOTS / f"{path.stem}-fig{k + 1}-dpr{scale}.png"
        try:
            box = images.nth(k).evaluate("(i) => { i.scrollIntoView({block: 'start'}); const r = i.getBoundingClientRect();"
                                         " return {x: r.x, y: r.y, width: r.width, height: Math.min(r.height, innerHeight - r.y)}; }")
            page.wait_for_timeout(100)
            page.screenshot(path=str(shot), clip=box, timeout=20_000)
        except PlaywrightError as e:          # an image the lab does not show (no box)
            shot = None
            print(f"  {path.name} figure {k + 1}: no screenshot ({str(e).splitlines()[0]})")
        own = s["meta"].get("width") or d["natural"][0]
        label = s["meta"].get("smallest_label_px")
        rows.append({"figure": k + 1, "cell": s["cell"], "bytes": s["bytes"], "styled": bool(s["meta"].get("width")),
                     "width": round(d["width"]),
                     "height": round(d["height"]), "column": round(d["column"] or 0),
                     "png_per_css_px": round(d["natural"][0] / d["width"], 2) if d["width"] else None,
                     "label_px": round(label * d["width"] / own, 1) if label else None,
                     "screenshot": str(shot.relative_to(ROOT)) if shot else None})
    page.evaluate("() => window.jupyterapp.serviceManager.sessions.shutdownAll()")
    return rows


def table(results: dict) -> str:
    lines = ["| notebook | figure (code cell) | displayed CSS px (dpr 1) | PNG px per CSS px | smallest label px, dpr 1 "
             "| dpr 2 | kB |", "|---|---|---|---:|---:|---:|---:|"]
    for name, scales in results.items():
        for one, two in zip(scales["1"], scales["2"]):
            label = lambda r: (f"{r['label_px']:.1f}" if r["label_px"] is not None  # noqa: E731
                               else "no text" if r.get("styled") else "not measured")
            lines.append(f"| {name} | {one['figure']} ({one['cell']}) | {one['width']} x {one['height']} "
                         f"| {one['png_per_css_px']} | {label(one)} | {label(two)} | {one['bytes'] / 1000:.0f} |")
    return "\n".join(lines)


def summary(results: dict) -> str:
    rows = [r for scales in results.values() for r in scales["1"]]
    labels = [r["label_px"] for r in rows if r["label_px"] is not None]
    small = [r for r in rows if (r["label_px"] is None and not r.get("styled"))
             or (r["label_px"] is not None and r["label_px"] < LABEL_PX - 0.05)]
    textless = sum(1 for r in rows if r["label_px"] is None and r.get("styled"))
    blurry = [r for r in rows if (r["png_per_css_px"] or 0) < 1.95]
    return (f"{len(rows)} figures in {len(results)} notebooks ({textless} without text); "
            f"smallest label {min(labels, default=0):.1f} px; "
            f"{len(small)} below {LABEL_PX} px or not measured; {len(blurry)} with fewer than 2 PNG px per CSS px; "
            f"widest {max((r['width'] for r in rows), default=0)} px in a column of "
            f"{max((r['column'] for r in rows), default=0)} px")


DOC = """# Figures on a projector

Every stored figure of the notebooks, as JupyterLab shows it at 1920x1080 in Chromium, at
devicePixelRatio 1 and 2 (`{command}`; it opens each notebook in the lab and screenshots each
figure into `out/figures/`). "Smallest label" is the smallest text of the figure in CSS px as
displayed (the figure's smallest font, stored with its PNG when it was drawn, times the displayed
width over the figure's own width); the course's goal is {label} px or more. "PNG px per CSS px" 2
means sharp at devicePixelRatio 2. The style is `ozonav/display/figstyle.py`. What the stored notebooks
decide (figures, cells, sizes, kB) is checked against them by `tests/test_figures_doc.py`.

{summary}

{table}
"""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench figures", description=__doc__.splitlines()[0])
    parser.add_argument("numbers", nargs="*", help="notebook numbers (07, 03b); default: all")
    parser.add_argument("--doc", type=Path, help="also write the table as Markdown to this file")
    parser.add_argument("--again", action="store_true",
                        help="no browser: the table of the last run (bench/results/figures.json) again")
    args = parser.parse_args(argv)
    if args.again:
        return _report(_last_run(), args.doc, again=True)
    paths = sorted(NOTEBOOKS.glob("[0-9][0-9]*-*.ipynb"))
    if args.numbers:
        paths = [p for p in paths if p.name.split("-")[0] in args.numbers]
    paths = [p for p in paths if stored_figures(p)]
    results = {p.name: {} for p in paths}
    with jupyter_lab(ROOT) as url:
        for scale in SCALES:
            with chromium(width=VIEW[0], height=VIEW[1], device_scale_factor=scale) as (page, _):
                for path in paths:
                    results[path.name][str(scale)] = measure(page, url, path, scale)
                    print(f"  {path.name} at dpr {scale}: {len(results[path.name][str(scale)])} figures", flush=True)
    if args.numbers and RESULTS.exists():       # some notebooks: their rows replace those of the last run
        results = {**_last_run(), **results}
        results = dict(sorted(results.items()))
    return _report(results, args.doc)


def _last_run() -> dict:
    results = json.loads(RESULTS.read_text(encoding="utf-8"))["notebooks"]
    for scales in results.values():              # a run before "styled" was recorded: a PNG at 2x is styled
        for r in (r for rows in scales.values() for r in rows):
            r.setdefault("styled", r["png_per_css_px"] is not None and r["png_per_css_px"] >= 1.95)
    return results


def _report(results: dict, doc: Path | None, *, again: bool = False) -> int:
    text = summary(results) + "\n\n" + table(results)
    if again:
        print(text)
    else:
        publish(RESULTS, {"view": VIEW, "load_average": os.getloadavg(), "notebooks": results}, text)
    if doc:
        command = "python -m bench figures --doc " + str(doc)
        write_text(doc, DOC.format(command=command, label=LABEL_PX, summary=summary(results), table=table(results)))
        print(f"  written to {doc}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
