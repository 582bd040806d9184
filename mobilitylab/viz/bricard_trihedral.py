"""Cardboard models of the trihedral plane-symmetric Bricard mechanism (Sect. 4.2.4): meshes, scene, files.

The poses come from :mod:`mobilitylab.mechanisms.bricard_trihedral`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mobilitylab.mechanisms.bricard_trihedral import configuration, flap_length
from mobilitylab.viz import meshes as chain3d


def meshes(phi1: float = 0.0, branch: int = 1, gamma: float = np.radians(30.0), edge: float = 1.0,
           thickness: float = 0.02) -> list[Any]:
    """Trimesh meshes of the six cardboard bodies at ``phi1`` (see the module notes for ``gamma``)."""
    return chain3d.chain_meshes(configuration(phi1, branch, edge), flap_length(gamma, edge), thickness * edge)


def scene(phi1: float = 0.0, branch: int = 1, gamma: float = np.radians(30.0), edge: float = 1.0,
          thickness: float = 0.02) -> Any:
    """A ``trimesh.Scene`` of the cardboard model (``.show()`` in a notebook)."""
    return chain3d.chain_scene(configuration(phi1, branch, edge), flap_length(gamma, edge), thickness * edge)


def export_model(path: str | Path, phi1: float = 0.0, branch: int = 1, gamma: float = np.radians(30.0),
                 edge: float = 1.0, thickness: float = 0.02) -> Path:
    """Write the cardboard model as STL (one mesh, for printing) or GLB (coloured bodies).

    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     export_model(os.path.join(d, "bricard.glb")).stat().st_size > 1000
    True
    """
    return chain3d.export_meshes(path, configuration(phi1, branch, edge), flap_length(gamma, edge),
                                 thickness * edge)


