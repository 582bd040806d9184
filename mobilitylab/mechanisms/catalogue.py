"""A catalogue of named mechanisms: the book's examples and classic test cases.

Every entry builds a :class:`~mobilitylab.core.model.Mechanism` and records what
the book (or classical kinematics) says about it, so tests, doctests and chapters
share one source.  The recorded values are the *claims* to be checked; nothing
here computes them.

Entries are registered with :func:`register` by the modules of
:mod:`mobilitylab.mechanisms` (the classic cases in
:mod:`~mobilitylab.mechanisms.classic`, each chapter's mechanism in its own
module).  :func:`build` and :func:`entries` find those modules themselves: every
module of the package is a provider, so a new one needs no list to be kept.

>>> 'planar four-bar' in entries()
True
>>> build("planar four-bar").n
4
"""

from __future__ import annotations

import functools
import importlib
import pkgutil
from dataclasses import dataclass, field
from typing import Any, Callable

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism


@dataclass
class Entry:
    """A catalogue entry: how to build the mechanism and what is claimed about it.

    ``expected`` maps result keys of :func:`mobilitylab.analysis.report.analyze`
    (``grubler``, ``generic``, ``instantaneous``, ``defect``, ``idle``,
    ``finite``) to the values the source states; ``source`` says where.
    """

    name: str
    builder: Callable[..., Mechanism]
    description: str
    expected: dict[str, Any] = field(default_factory=dict)
    source: str = ""


CATALOGUE: dict[str, Entry] = {}


def provider_modules() -> list[str]:
    """Names of the modules that register entries: every module of :mod:`mobilitylab.mechanisms`.

    >>> "mobilitylab.mechanisms.classic" in provider_modules()
    True
    """
    package = importlib.import_module("mobilitylab.mechanisms")
    return sorted(f"{package.__name__}.{info.name}" for info in pkgutil.iter_modules(package.__path__)
                  if info.name != "catalogue" and not info.name.startswith("_"))


def register(name: str, description: str, expected: dict[str, Any] | None = None,
             source: str = "", params: dict[str, Any] | None = None
             ) -> Callable[[Callable[..., Mechanism]], Callable[..., Mechanism]]:
    """Decorator: add a builder to the catalogue under ``name``.

    ``params`` are keyword arguments the entry always passes to the builder, so
    one builder serves several entries (``register(...)(builder)`` with other
    ``params``); keywords given to :func:`build` override them.

    >>> from mobilitylab.mechanisms.classic import revolute_loop
    >>> _ = register("doctest: 7R loop", "a probe", {"grubler": 1}, "this doctest", params={"k": 7})(revolute_loop)
    >>> build("doctest: 7R loop").m, build("doctest: 7R loop", k=6).m
    (7, 6)
    >>> del CATALOGUE["doctest: 7R loop"]
    """
    def deco(fn: Callable[..., Mechanism]) -> Callable[..., Mechanism]:
        builder = fn
        if params:
            @functools.wraps(fn)
            def builder(**kw: Any) -> Mechanism:
                return fn(**{**params, **kw})
        CATALOGUE[name] = Entry(name, builder, description, dict(expected or {}), source)
        return fn
    return deco


_LOADED = False


def _load_providers() -> None:
    global _LOADED
    if not _LOADED:
        for module in provider_modules():
            importlib.import_module(module)
        _LOADED = True


def entries() -> dict[str, Entry]:
    """All entries, including those of provider modules."""
    _load_providers()
    return dict(CATALOGUE)


def build(name: str, **params: Any) -> Mechanism:
    """Build the catalogue mechanism ``name`` (keyword parameters go to its builder)."""
    if name not in CATALOGUE:
        _load_providers()
    if name not in CATALOGUE:
        close = ", ".join(sorted(CATALOGUE))
        raise MechanismError(f"no catalogue mechanism is named {name!r}; known: {close}")
    return CATALOGUE[name].builder(**params)


