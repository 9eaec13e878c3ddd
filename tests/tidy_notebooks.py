"""Tidy executed notebooks (and link lessons) for the repository:
``python tests/tidy_notebooks.py notebooks/*.ipynb lessons/*.md``.

`make notebooks` runs it after ``nbconvert --execute``. It keeps what tests/test_notebooks.py asks
of a committed notebook: the language_info of the course's kernel (``ozonav.widgets.kernel``: no
exact Python version, which differs between machines; JupyterLab opens a notebook storing it
unmodified), no execution timestamps, nbval's markers as cell tags (``nbval-skip``,
``nbval-ignore-output``: a leading ``# NBVAL_SKIP`` comment, which students would read, becomes
the tag nbval reads), no widget outputs (JupyterLab would show "model not found"; a progress bar's text says 0 %), and no
stored output in the browser-only ``nbval-skip`` cells (their widget
state is stale the moment it is saved). Repository paths and notebook mentions in Markdown become
relative links, and each notebook ends with a navigation cell (``tests/course_links.py``).
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

from course_links import link_markdown, link_notebook
from ozonav.widgets.kernel import LANGUAGE_INFO
from ozonav.widgets.lab import without_widget_views


MARKER = re.compile(r"# NBVAL_([A-Z_]+)[ \t]*(?:\n|$)")


def markers_to_tags(cell: dict) -> None:
    """Leading ``# NBVAL_X`` comment lines of a cell become its ``nbval-x`` tags."""
    source = "".join(cell["source"])
    tags = cell.setdefault("metadata", {}).get("tags", [])
    while match := MARKER.match(source):
        tag = "nbval-" + match.group(1).lower().replace("_", "-")
        tags = tags if tag in tags else [*tags, tag]
        source = source[match.end():]
    if tags:
        cell["metadata"]["tags"] = tags
        cell["source"] = source.splitlines(keepends=True)


def tidy(path: Path) -> bool:
    """Tidy one notebook in place; whether anything changed."""
    path = path.resolve()
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".md":
        new = link_markdown(text, path)
        if new != text:
            path.write_text(new, encoding="utf-8")
        return new != text
    nb = json.loads(text)
    link_notebook(nb, path)
    nb["metadata"]["language_info"] = LANGUAGE_INFO
    nb["metadata"].pop("widgets", None)
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        cell.get("metadata", {}).pop("execution", None)
        markers_to_tags(cell)
        cell["outputs"] = without_widget_views(cell["outputs"], keep_text=False)   # e.g. a progress bar
        if "nbval-skip" in cell["metadata"].get("tags", []):
            cell["outputs"], cell["execution_count"] = [], None
    new = json.dumps(nb, indent=1, sort_keys=True, ensure_ascii=False) + "\n"  # as nbformat writes
    if new != text:
        path.write_text(new, encoding="utf-8")
    return new != text


if __name__ == "__main__":
    for name in sys.argv[1:]:
        if tidy(Path(name)):
            print(f"tidied {name}")
