"""The maps and plans bundled with OzoNav, found by name.

The maps live in the repository's top-level ``maps/`` folder (an editable install) or in
``ozonav/_maps`` (a wheel, where ``pyproject.toml`` copies them). A map's name is its file name
without the extension and without a leading ``WxH_Ka_`` (``2x3_2a_example.ozomap`` is ``example``).
The thesis experiment maps are the prototype's own files (``maps/README.md``).

The plans of the thesis experiments (Table 5.2) live in ``maps/plans/``: :func:`plan` reads one by
name, :func:`experiment` gives it with its map.

>>> "snake" in names()
True
>>> load("snake").grid.size, load("snake").num_agents
('10x2', 6)
>>> instance, steps = experiment("swap_robust")
>>> instance.name, len(steps), steps == plan("swap_robust")
('swap', 6, True)
"""

from __future__ import annotations

from difflib import get_close_matches
from pathlib import Path as FilePath

from .errors import MapFormatError, PlanError
from .grid import Instance
from .types import Plan

#: Descriptions of bundled maps whose format has no room for one (text maps carry their own).
_DESCRIPTIONS = {
    "example": "The example instance of thesis Figures 4.3-4.4: two agents on a 2x3 U-shaped map.",
    "snake": "Thesis Figure 5.1 (prototype file): six agents follow each other round a U-shaped two-row "
             "corridor and reverse their order.",
    "rotation": "Thesis Figure 5.2 (prototype file): four agents rotate round a 5x5 maze of short walls.",
    "swap": "Thesis Figure 5.3 (prototype file): two groups of three agents swap the ends of an 8x3 hall.",
    "ordering": "Thesis Figure 5.4 (prototype file): three agents reverse their order in a corridor "
                "with one side pocket; one parks and turns back (a U-turn Color Code).",
    "evacuation": "Thesis Figure 5.5 (prototype file): six agents leave a walled 10x5 room through a "
                  "long hall and gather in the corner.",
    "roundabout": "Thesis Figure 5.6 (prototype file): six agents cross a 9x5 map of roads and rings; "
                  "every path has many turns.",
    "corridor": "A corridor scenario of the thesis prototype (its file 6x3_4a_corridor): four agents "
                "reverse their order in a corridor with a pocket above and below.",
}


def folder() -> FilePath:
    """The folder holding the bundled maps."""
    here = FilePath(__file__).resolve().parent
    wheel = here / "_maps"
    return wheel if wheel.is_dir() else here.parent / "maps"


def _files() -> dict[str, FilePath]:
    from .formats import SUFFIXES, name_from_filename
    directory = folder()
    if not directory.is_dir():
        return {}
    found: dict[str, FilePath] = {}
    for file in sorted(directory.iterdir()):
        if file.suffix.lower() in SUFFIXES and file.is_file():
            name = name_from_filename(file)
            if name in found:
                raise MapFormatError(f"two bundled maps are named '{name}': {found[name].name} and {file.name}",
                                     path=directory)
            found[name] = file
    return found


def names() -> list[str]:
    """The names of the bundled maps, sorted."""
    return sorted(_files())


def path(name: str) -> FilePath:
    """The file of a bundled map; an unknown name says which bundled name it is closest to.

    >>> path("snak")
    Traceback (most recent call last):
    ozonav.errors.MapFormatError: no bundled map named 'snak'; did you mean 'snake'? (bundled: corridor, evacuation, example, narrow_corridor, ordering, rotation, roundabout, snake, swap)
    """
    files = _files()
    if name not in files:
        raise MapFormatError(f"no bundled map named '{name}'{did_you_mean(name)} "
                             f"(bundled: {', '.join(sorted(files))})")
    return files[name]


def did_you_mean(name: str) -> str:
    """``"; did you mean 'snake'?"`` for a typo of a bundled name, else ``""``."""
    close = get_close_matches(name, names(), n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def load(name: str) -> Instance:
    """The bundled map ``name`` as an instance.

    >>> load("corridor").grid.size, load("narrow_corridor").grid.size
    ('6x3', '5x2')
    """
    from .arguments import file_name
    from .formats import load_instance
    return load_instance(path(file_name(name, "name")))


def plan_folder() -> FilePath:
    """The folder holding the bundled plans (``maps/plans``)."""
    return folder() / "plans"


def records_folder() -> FilePath:
    """The folder holding the shipped run records (``maps/records``: thesis Table 5.3)."""
    return folder() / "records"


def plan_names() -> list[str]:
    """The names of the bundled plans, sorted (thesis Table 5.2 names, ``_robust``: 1-robust)."""
    directory = plan_folder()
    return sorted(f.stem for f in directory.glob("*.json")) if directory.is_dir() else []


def _plan_file(name: str) -> FilePath:
    known = plan_names()
    if name not in known:
        close = get_close_matches(name, known, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise PlanError(f"no bundled plan named '{name}'{hint} (bundled: {', '.join(known)})")
    return plan_folder() / f"{name}.json"


def plan(name: str) -> Plan:
    """The bundled plan ``name``: one path per agent, in the map's agent order.

    >>> [len(p) for p in plan("ordering")]
    [6, 6, 6]
    >>> plan("swap_robst")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ozonav.errors.PlanError: no bundled plan named 'swap_robst'; did you mean 'swap_robust'? (bundled: ...)
    """
    from .plan import read_plan
    return read_plan(_plan_file(name))


def experiment(name: str) -> tuple[Instance, Plan]:
    """A bundled plan with the bundled map it was made for (the file's ``"map"`` key)."""
    from .files import read_json
    from .formats import name_from_filename
    file = _plan_file(name)
    map_file = read_json(file, PlanError, "plan").get("map", "")
    return load(name_from_filename(map_file)), plan(name)


def description(name: str) -> str:
    """The one-line description of a bundled map.

    >>> description("snake").startswith("Thesis Figure 5.1")
    True
    """
    file = path(name)
    if file.suffix.lower() == ".txt":
        from .formats import read_header
        return read_header(file.read_text(encoding="utf-8"), source=file).get("description", "")
    return _DESCRIPTIONS.get(name, "")


__all__ = ["names", "load", "path", "description", "folder", "plan_folder", "records_folder", "plan_names", "plan", "experiment"]
