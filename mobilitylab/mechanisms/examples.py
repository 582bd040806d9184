"""The example mechanism files that ship inside the package.

The chapter "Analyse your own mechanism", the tests and the command line
(``python -m mobilitylab examples``) read them from here, through
``importlib.resources``, so they work with any installation (a wheel, an
editable install, a clone) and from any folder.  The files are package data in
``mobilitylab/mechanisms/example_files/``; the ones in ``bad/`` each hold one
typical mistake.

>>> "planar_fourbar.json" in names()
True
>>> from mobilitylab.core.io import load
>>> load(path("planar_fourbar")).n
4
>>> names(bad=True)[0]
'bad/line_without_direction.json'
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from mobilitylab.core.errors import MechanismError

FOLDER = "example_files"
"""The data folder inside :mod:`mobilitylab.mechanisms`."""


def _root() -> Path:
    return Path(str(files("mobilitylab.mechanisms") / FOLDER))


def names(bad: bool = False) -> list[str]:
    """The shipped example file names, sorted (``bad=True``: the broken ones, as ``bad/NAME``).

    Parameters
    ----------
    bad
        List the files of ``bad/`` (each with one mistake) instead of the good ones.

    Returns
    -------
    list of str
        File names such as ``"planar_fourbar.json"`` (``"bad/zero_axis.json"``).

    Examples
    --------
    >>> len(names()) >= 8 and all(n.endswith(".json") for n in names())
    True
    """
    folder = _root() / "bad" if bad else _root()
    prefix = "bad/" if bad else ""
    return sorted(prefix + p.name for p in folder.iterdir() if p.suffix == ".json")


def path(name: str) -> Path:
    """The path of the shipped example file ``name`` (the ``.json`` may be left out).

    Parameters
    ----------
    name
        A name from :func:`names` (for example ``"planar_fourbar.json"``,
        ``"planar_fourbar"`` or ``"bad/zero_axis.json"``).

    Returns
    -------
    pathlib.Path
        The file inside the installed package (read it, do not write to it).

    Raises
    ------
    MechanismError
        If there is no such example; the message lists the ones there are.

    Examples
    --------
    >>> path("spatial_rssr").name
    'spatial_rssr.json'
    >>> path("nonsense")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mobilitylab.core.errors.MechanismError: no example file 'nonsense' (shipped: five_point_contact.json, ...)
    """
    key = name if name.endswith(".json") else name + ".json"
    if key in names() or key in names(bad=True):
        return _root() / key
    raise MechanismError(f"no example file {name!r} (shipped: {', '.join(names())})")


def read_text(name: str) -> str:
    """The text of the shipped example file ``name`` (see :func:`path`).

    Examples
    --------
    >>> '"motion": "planar"' in read_text("planar_fourbar")
    True
    """
    return path(name).read_text(encoding="utf-8")
