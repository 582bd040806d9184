"""The recorded benchmark results that the Performance chapter plots, shipped as package data.

``python benchmarks/run.py`` (in a clone of the repository) writes one JSON file per
benchmark into ``mobilitylab/notebook/benchmark_results/``; the wheel ships them, and
the chapter reads them here through ``importlib.resources``, so it runs with any
installation and from any folder, without the ``benchmarks/`` folder.

>>> "speed" in names()
True
>>> recorded("no such benchmark") is None
True
"""

from __future__ import annotations

import json
from importlib.resources import files
from pathlib import Path
from typing import Any

FOLDER = "benchmark_results"
"""The data folder inside :mod:`mobilitylab.notebook`."""


def results_dir() -> Path:
    """The folder of the recorded results (inside the installed package).

    >>> results_dir().name
    'benchmark_results'
    """
    return Path(str(files("mobilitylab.notebook") / FOLDER))


def names() -> list[str]:
    """The benchmarks with recorded results, sorted (file names without ``.json``).

    >>> isinstance(names(), list)
    True
    """
    folder = results_dir()
    return sorted(p.stem for p in folder.glob("*.json")) if folder.is_dir() else []


def recorded(name: str) -> dict[str, Any] | None:
    """The recorded results of benchmark ``name`` (``benchmarks/bench_<name>.py``), or ``None`` if absent.

    >>> recorded("speed")["records"]["startup"]["target"]
    '<= 2 x import numpy'
    """
    path = results_dir() / f"{name}.json"
    return json.loads(path.read_text()) if path.is_file() else None
