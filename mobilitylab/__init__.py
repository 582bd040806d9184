"""mobilitylab: the degree of freedom (mobility) of mechanisms.

After Chapter 4 of J. Wittenburg, *Kinematics: Theory and Applications*
(Springer, 2016).  The package is layered (imports point down only)::

    core        the model, the joint registry, files, screws, kinematics, linear algebra
    analysis    Grübler's formula, generic, instantaneous and finite mobility, poles, frameworks, reports
    mechanisms  the catalogue of named mechanisms and each chapter's mechanism
    viz         drawings (matplotlib) and 3-D models (trimesh)
    notebook    slider explorers and helpers for the book's notebooks

This module holds the user's vocabulary; each name is imported on first use, so
``import mobilitylab`` stays light (it imports neither matplotlib nor scipy):

* :class:`~mobilitylab.core.model.Mechanism`, :class:`~mobilitylab.core.model.Joint`: the model;
* :func:`~mobilitylab.core.io.load`: read a mechanism file;
* :func:`~mobilitylab.analysis.report.analyze`: every count at once;
* :func:`~mobilitylab.analysis.grubler.grubler`, :func:`~mobilitylab.analysis.generic.generic_mobility`,
  :func:`~mobilitylab.analysis.instantaneous.instantaneous_mobility`,
  :func:`~mobilitylab.analysis.finite.finite_mobility`: the single analyses;
* :func:`~mobilitylab.mechanisms.catalogue.build`: the named mechanisms of the book.

>>> import mobilitylab
>>> mobilitylab.analyze(mobilitylab.build("planar four-bar"), only=["grubler"])["grubler"]
1
"""

from __future__ import annotations

import importlib
import os
import sys
from typing import Any

# One BLAS thread by default (unless the user chose, or numpy is already loaded, when it
# has no effect): the analyses make thousands of LAPACK calls on small matrices, for which
# OpenBLAS's threaded mode is several times slower (measured: the sparse elimination of a
# 40 x 40 framework takes 0.6 s of CPU with one thread and 3.5 s with two, on two cores).
if "numpy" not in sys.modules:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

#: Public name -> module that defines it.
_EXPORTS = {
    "Joint": "mobilitylab.core.model",
    "Mechanism": "mobilitylab.core.model",
    "MechanismError": "mobilitylab.core.errors",
    "MechanismFileError": "mobilitylab.core.errors",
    "load": "mobilitylab.core.io",
    "loads": "mobilitylab.core.io",
    "dumps": "mobilitylab.core.io",
    "analyze": "mobilitylab.analysis.report",
    "report": "mobilitylab.analysis.report",
    "grubler": "mobilitylab.analysis.grubler",
    "grubler_of": "mobilitylab.analysis.grubler",
    "generic_mobility": "mobilitylab.analysis.generic",
    "instantaneous_mobility": "mobilitylab.analysis.instantaneous",
    "finite_mobility": "mobilitylab.analysis.finite",
    "build": "mobilitylab.mechanisms.catalogue",
    "entries": "mobilitylab.mechanisms.catalogue",
}

__all__ = sorted(_EXPORTS)
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    """Import the public name ``name`` from its module on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'mobilitylab' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
