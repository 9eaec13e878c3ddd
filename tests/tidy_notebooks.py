"""Tidy executed notebooks for the repository: ``python tests/tidy_notebooks.py notebooks/*.ipynb``.

`make notebooks` runs it after ``nbconvert --execute``. It keeps what tests/test_notebooks.py asks
of a committed notebook: the language_info of the course's kernel (``ozonav.widgets.kernel``: no
exact Python version, which differs between machines; JupyterLab opens a notebook storing it
unmodified), no execution timestamps, and no stored output in the
browser-only ``# NBVAL_SKIP`` cells (their widget state is stale the moment it is saved).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ozonav.widgets.kernel import LANGUAGE_INFO


def tidy(path: Path) -> bool:
    """Tidy one notebook in place; whether anything changed."""
    text = path.read_text(encoding="utf-8")
    nb = json.loads(text)
    nb["metadata"]["language_info"] = LANGUAGE_INFO
    nb["metadata"].pop("widgets", None)
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        cell.get("metadata", {}).pop("execution", None)
        if "".join(cell["source"]).startswith("# NBVAL_SKIP"):
            cell["outputs"], cell["execution_count"] = [], None
    new = json.dumps(nb, indent=1, sort_keys=True, ensure_ascii=False) + "\n"  # as nbformat writes
    if new != text:
        path.write_text(new, encoding="utf-8")
    return new != text


if __name__ == "__main__":
    for name in sys.argv[1:]:
        if tidy(Path(name)):
            print(f"tidied {name}")
