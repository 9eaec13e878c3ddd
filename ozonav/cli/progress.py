"""Progress of long runs (simulation tables, fits, sweeps) through tqdm: a widget in Jupyter, a bar
on stderr in a terminal, nothing when stderr is neither (a pipe, a log file, the test suite).

Library functions take a plain ``progress(done, total)`` callback; this module makes one.

>>> show = progress_bar("runs", 2, enabled=False)
>>> show(1, 2); show(2, 2)
"""

from __future__ import annotations

import sys
from collections.abc import Callable


def _in_jupyter() -> bool:
    shell = sys.modules.get("IPython")
    try:
        return shell is not None and type(shell.get_ipython()).__name__ == "ZMQInteractiveShell"
    except AttributeError:
        return False


def progress_bar(label: str, total: int, *, enabled: bool | None = None) -> Callable[[int, int], None]:
    """A ``progress(done, total)`` callback showing a tqdm bar labelled ``label``.

    ``enabled=None`` shows it in Jupyter and when stderr is a terminal. The bar closes when
    ``done`` reaches ``total``.
    """
    if enabled is None:
        enabled = _in_jupyter() or sys.stderr.isatty()
    if not enabled:
        return lambda done, total: None
    if _in_jupyter():
        from tqdm.auto import tqdm
    else:
        from tqdm import tqdm
    bar = tqdm(total=total, desc=label, file=sys.stderr, leave=True, dynamic_ncols=True)

    def show(done: int, total: int) -> None:
        bar.total = total
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    return show


__all__ = ["progress_bar"]
