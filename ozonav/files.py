"""Reading the user's files: every failure is an OzoNav error that names the file.

Maps, scenarios, plans and site configurations are all read and written through these functions,
so a missing file, a directory, a binary file or broken JSON reads the same way whatever the file is.
"""

from __future__ import annotations

import json
from pathlib import Path as FilePath

from .errors import OzonavError


def read_text(file: str | FilePath, error: type[OzonavError], what: str) -> str:
    """The UTF-8 text of a ``what`` file ("map", "plan", ...); failures raise ``error``.

    >>> from ozonav.errors import PlanError
    >>> read_text("/no/such/file.json", PlanError, "plan")
    Traceback (most recent call last):
    ozonav.errors.PlanError: /no/such/file.json: no such plan file
    """
    try:
        return FilePath(file).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"no such {what} file", path=file) from None
    except UnicodeDecodeError:
        raise error(f"the {what} file is not UTF-8 text", path=file) from None
    except OSError as e:
        raise error(f"cannot read the {what} file: {e.strerror or e}", path=file) from None


def read_json(file: str | FilePath, error: type[OzonavError], what: str) -> object:
    """The JSON value of a ``what`` file, parsed (never evaluated); failures raise ``error``."""
    text = read_text(file, error, what)
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise error(f"not valid JSON: {e.msg}", path=file, line=e.lineno) from None
    except RecursionError:
        raise error(f"not a {what}: the JSON is nested too deeply", path=file) from None
    except ValueError:  # Python refuses to convert integers of more than 4300 digits
        raise error(f"not a {what}: a number in it is too long to read", path=file) from None


def write_text(file: str | FilePath, text: str, error: type[OzonavError], what: str) -> None:
    """Write a ``what`` file as UTF-8; a missing folder or a read-only place raises ``error``."""
    try:
        FilePath(file).write_text(text, encoding="utf-8")
    except OSError as e:
        raise error(f"cannot write the {what} file: {e.strerror or e}", path=file) from None


__all__ = ["read_text", "read_json", "write_text"]
