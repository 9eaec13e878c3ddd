"""docs/FIGURES.md describes the figures the notebooks store today (issue 24).

Its table comes from ``python -m bench figures --doc docs/FIGURES.md`` (JupyterLab in Chromium,
about 15 minutes); re-executing a notebook changes its figures, and the doc then goes stale
(09's figure was given as 74 kB after it had become 60 kB). What the stored notebooks alone
decide, checked here without a browser (the bench's own :func:`bench.figures.stored_figures`):
which figures there are, in which code cell, how many kB each PNG is, the summary's counts, and,
for a figure narrower than the notebook's column (the lab shows it at its stored CSS size), its
displayed size and smallest label.
"""

import re
from pathlib import Path

from bench.figures import NOTEBOOKS, stored_figures

DOC = Path(__file__).resolve().parents[1] / "docs" / "FIGURES.md"
ROW = re.compile(r"^\| (\S+\.ipynb) \| (\d+) \((\d+)\) \| (\d+) x (\d+) \| [\d.]+ \| ([\w. ]+) \| [\w. ]+ \| (\d+) \|$")
AGAIN = "re-run `python -m bench figures --doc docs/FIGURES.md` (the notebooks' figures changed)"


def documented() -> list[tuple]:
    """The doc's rows: notebook, figure, code cell, kB, CSS width and height (dpr 1), smallest label."""
    rows = [ROW.match(line) for line in DOC.read_text(encoding="utf-8").splitlines()]
    return [(m[1], int(m[2]), int(m[3]), int(m[7]), int(m[4]), int(m[5]), m[6]) for m in rows if m]


def stored() -> list[tuple]:
    """The same from the stored notebooks (kB unrounded; the label as :func:`bench.figures.table` writes it)."""
    def label(meta: dict) -> str:
        return "no text" if meta.get("smallest_label_px") is None else f"{meta['smallest_label_px']:.1f}"
    return [(path.name, k + 1, figure["cell"], figure["bytes"] / 1000,
             figure["meta"].get("width"), figure["meta"].get("height"), label(figure["meta"]))
            for path in sorted(NOTEBOOKS.glob("[0-9][0-9]*-*.ipynb"))
            for k, figure in enumerate(stored_figures(path))]


def test_the_documented_figures_are_the_stored_ones_in_the_same_cells():
    assert [row[:3] for row in documented()] == [row[:3] for row in stored()], AGAIN


def test_the_documented_sizes_are_the_stored_pngs_sizes():
    # Within 1 kB, so a re-execution that moves a PNG by a few bytes across a rounding edge passes.
    wrong = [f"{name} figure {k}: documented {doc} kB, stored {now:.1f} kB"
             for (name, k, _, doc, *_), (*_, now, _, _, _) in zip(documented(), stored()) if abs(doc - now) > 1]
    assert wrong == [], f"{AGAIN}: {wrong}"


def test_the_summary_counts_the_stored_figures():
    rows = stored()
    line = f"{len(rows)} figures in {len({row[0] for row in rows})} notebooks"
    assert line in DOC.read_text(encoding="utf-8"), AGAIN


def test_the_documented_display_sizes_and_labels_are_the_stored_ones():
    # Every figure is narrower than the lab's column at 1920 wide (the doc's summary), so the lab
    # shows it at the CSS size stored with it and its labels at their stored size.
    widest, column = map(int, re.search(r"widest (\d+) px in a column of (\d+) px", DOC.read_text(encoding="utf-8")).groups())
    assert widest < column
    assert [row[4:] for row in documented()] == [row[4:] for row in stored()], AGAIN
