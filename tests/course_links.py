"""Links between the course's texts, made mechanically (``tests/tidy_notebooks.py`` applies them).

In a notebook's or a lesson's Markdown, a repository path in backticks (`` `lessons/README.md` ``)
becomes a relative link to it (a folder's: to its ``README.md``, if it has one), and "notebook 07" a link to notebook 07: JupyterLab, whose root is
the repository, opens them in the lab (so does a rendered site). Each notebook ends with a
navigation cell: the previous and next notebook and its lesson plan. Applying it twice changes
nothing.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
LESSONS = ROOT / "lessons"
#: A backticked path into one of the course's folders, not already a link's text.
PATH = re.compile(r"(?<!\[)`((?:lessons|docs|ozoblockly|maps|notebooks|tests|ozonav|bench)/[\w./-]*)`(?!\]\()")
NOTEBOOK = re.compile(r"(?<![\[\w])notebook (\d\db?)(?![\w\]])")
FENCE = re.compile(r"^```.*?^```[ \t]*$", re.M | re.S)
NAV_ID = "course-nav"


def numbered() -> dict[str, Path]:
    """The course's notebooks by number (``"07"``, ``"03b"``)."""
    return {p.name.split("-")[0]: p for p in sorted(NOTEBOOKS.glob("[0-9][0-9]*-*.ipynb"))}


def _relative(target: Path, here: Path) -> str:
    return Path(os.path.relpath(target, here.parent)).as_posix()


def link_markdown(text: str, here: Path) -> str:
    """``text`` (Markdown of the file ``here``) with its repository paths and notebook mentions linked."""
    books = numbered()

    def path(match: re.Match) -> str:
        target = ROOT / match.group(1).rstrip("/")
        if target.is_dir():                                 # a folder: its README (a page on the site too)
            target = target / "README.md"
        if "*" in match.group(1) or not target.is_file():
            return match.group(0)
        return f"[{match.group(0)}]({_relative(target, here)})"

    def notebook(match: re.Match) -> str:
        target = books.get(match.group(1))
        if target is None or target == here:
            return match.group(0)
        return f"[{match.group(0)}]({_relative(target, here)})"

    parts, last = [], 0
    for fence in FENCE.finditer(text):                      # code blocks stay as they are
        parts.append(NOTEBOOK.sub(notebook, PATH.sub(path, text[last:fence.start()])))
        parts.append(fence.group(0))
        last = fence.end()
    parts.append(NOTEBOOK.sub(notebook, PATH.sub(path, text[last:])))
    return "".join(parts)


def title(notebook: Path) -> str:
    """``"07 · From plan to screen"``: the notebook's first heading, without ``# ``."""
    import json
    first = json.loads(notebook.read_text(encoding="utf-8"))["cells"][0]["source"]
    return "".join(first).splitlines()[0].lstrip("# ").strip()


def navigation(here: Path) -> str:
    """The Markdown of the last cell of notebook ``here``: previous, lesson plan, next."""
    books = list(numbered().values())
    i = books.index(here)
    parts = []
    if i > 0:
        parts.append(f"← [{title(books[i - 1])}]({books[i - 1].name})")
    lesson = LESSONS / (here.stem + ".md")
    if lesson.exists():
        parts.append(f"[lesson plan]({_relative(lesson, here)})")
    parts.append(f"[all lessons]({_relative(LESSONS / 'README.md', here)})")
    if i + 1 < len(books):
        parts.append(f"[{title(books[i + 1])}]({books[i + 1].name}) →")
    return "---\n" + " · ".join(parts)


def link_notebook(nb: dict, here: Path) -> None:
    """Link the Markdown cells of notebook ``nb`` (the file ``here``) and end it with its navigation cell."""
    cells = [c for c in nb["cells"] if c.get("id") != NAV_ID]
    for cell in cells:
        if cell["cell_type"] == "markdown":
            cell["source"] = link_markdown("".join(cell["source"]), here).splitlines(keepends=True)
    if here.parent == NOTEBOOKS and here in numbered().values():
        cells.append({"cell_type": "markdown", "id": NAV_ID, "metadata": {},
                      "source": navigation(here).splitlines(keepends=True)})
    nb["cells"] = cells
