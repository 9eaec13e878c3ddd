"""Map and instance files: the thesis/boOX format, MovingAI ``.map``/``.scen`` and OzoNav text maps.

Three formats, each read and written by its own module:

``.ozomap`` / ``.mpf``
    The thesis/boOX format of thesis Figure 4.4: :mod:`ozonav.formats.ozomap`.
``.map`` + ``.scen``
    The MovingAI benchmark grid and scenario: :mod:`ozonav.formats.movingai`.
``.txt``
    The OzoNav hand-drawn map (see ``maps/README.md``): :mod:`ozonav.formats.textmap`.

This package loads and saves by extension (:func:`load_instance`, :func:`save_instance`) and
re-exports every reader and writer, so ``from ozonav.formats import parse_ozomap`` works.

Every reader parses with regular expressions (nothing is evaluated) and raises a
:class:`~ozonav.errors.MapFormatError` or :class:`~ozonav.errors.InstanceError` naming the file and
the line.

>>> from ozonav.grid import wall
>>> inst = parse_text_map('''name: tiny
... +---+---+
... | s1| g1|
... +---+---+''')
>>> inst.starts, inst.goals, inst.grid.walls == {wall((0, 0), (1, 0))}
(((0, 0),), ((1, 0),), True)
"""

from __future__ import annotations

from pathlib import Path as FilePath

from ..errors import InstanceError, MapFormatError, OzonavError
from .. import arguments
from ..files import write_text
from ..grid import Instance
# Every public name of the one-module ozonav.formats is re-exported here, so no caller changes.
from ._common import name_from_filename, size_from_filename
from .movingai import (format_movingai_map, format_scen, octile_distance, parse_movingai_map, parse_scen,
                       read_movingai)
from .ozomap import format_ozomap, ozomap_filename, parse_ozomap, read_ozomap
from .textmap import HEADER_KEYS, format_text_map, parse_text_map, read_header, read_text_map

OZOMAP_SUFFIXES = (".ozomap", ".mpf")
MOVINGAI_SUFFIX = ".map"
TEXT_SUFFIX = ".txt"
SUFFIXES = (*OZOMAP_SUFFIXES, MOVINGAI_SUFFIX, TEXT_SUFFIX)


def load_instance(path_or_name: str | FilePath, *, width: int | None = None, scen: str | FilePath | None = None,
                  agents: int | None = None) -> Instance:
    """Load an instance from a map file (by extension) or a bundled map name.

    Parameters
    ----------
    width : the grid width of a ``.ozomap``/``.mpf`` file whose name does not start with ``WxH``.
    scen : the MovingAI scenario of a ``.map`` file.
    agents : keep only the first ``agents`` agents (of the scenario, or of the map).

    Raises
    ------
    MapFormatError, InstanceError
        naming the file and line.

    >>> load_instance("snake").grid.size
    '10x2'
    """
    arguments.file_name(path_or_name, "path_or_name")
    if width is not None:
        arguments.whole(width, "width")
    if scen is not None:
        arguments.file_name(scen, "scen")
    path = FilePath(path_or_name)
    if not path.exists() and path.suffix.lower() not in SUFFIXES and len(path.parts) == 1:
        from .. import maps                                # a bundled name, not a file
        if str(path_or_name) in maps.names():
            return load_instance(maps.path(str(path_or_name)), width=width, scen=scen, agents=agents)
        raise MapFormatError(f"no such file, and no bundled map of that name{maps.did_you_mean(str(path_or_name))} "
                             f"(bundled: {', '.join(maps.names())})", path=path)
    if agents is not None and (isinstance(agents, bool) or not isinstance(agents, int) or agents < 0):
        raise InstanceError(f"the number of agents must be a whole number >= 0, not {agents!r}", path=path)
    suffix = path.suffix.lower()
    if width is not None and suffix not in OZOMAP_SUFFIXES:
        raise MapFormatError(f"a width only applies to .ozomap/.mpf files, not to {suffix or 'this'} files",
                             path=path)
    if scen is not None and suffix != MOVINGAI_SUFFIX:
        raise MapFormatError("a scenario (--scen) only applies to MovingAI .map files", path=path)
    if suffix == MOVINGAI_SUFFIX:
        return read_movingai(path, scen=scen, agents=agents)
    if suffix in OZOMAP_SUFFIXES:
        instance = read_ozomap(path, width=width)
    elif suffix == TEXT_SUFFIX:
        instance = read_text_map(path)
    else:
        what = f"unknown map extension '{path.suffix}'" if path.suffix else "the map file name has no extension"
        raise MapFormatError(f"{what} (known: {', '.join(SUFFIXES)})", path=path)
    if agents is None:
        return instance
    try:
        return instance.with_agents(agents)
    except OzonavError as e:
        raise e.at(path) from None


def save_instance(instance: Instance, path: str | FilePath, *, scen: str | FilePath | None = None,
                  description: str = "") -> list[FilePath]:
    """Write an instance in the format of ``path``'s extension; returns the files written.

    A ``.map`` also writes its agents to ``scen`` (default: the same name with ``.scen``) when the
    instance has agents. An ``.ozomap`` reads back only if its name starts with ``WxH``
    (see :func:`ozomap_filename`). ``description`` goes into a ``.txt`` header.
    """
    arguments.instance(instance)
    arguments.file_name(path, "path")
    path = FilePath(path)
    suffix = path.suffix.lower()
    if suffix in OZOMAP_SUFFIXES:
        write_text(path, format_ozomap(instance), MapFormatError, "map")
        return [path]
    if suffix == TEXT_SUFFIX:
        write_text(path, format_text_map(instance, description=description), MapFormatError, "map")
        return [path]
    if suffix == MOVINGAI_SUFFIX:
        text = format_movingai_map(instance.grid)
        write_text(path, text, MapFormatError, "map")
        if not instance.num_agents and scen is None:
            return [path]
        scen = path.with_suffix(".scen") if scen is None else FilePath(scen)
        write_text(scen, format_scen(instance, map_name=path.name), MapFormatError, "scenario")
        return [path, scen]
    raise MapFormatError(f"unknown map extension '{path.suffix}' (known: {', '.join(SUFFIXES)})", path=path)



__all__ = ["load_instance", "save_instance", "parse_ozomap", "format_ozomap", "read_ozomap",
           "parse_movingai_map", "format_movingai_map", "parse_scen", "format_scen", "read_movingai",
           "octile_distance", "parse_text_map", "format_text_map", "read_text_map", "read_header",
           "size_from_filename", "name_from_filename", "ozomap_filename", "SUFFIXES", "HEADER_KEYS"]
