"""Triangle meshes with trimesh: cardboard models of closed chains, scenes and files.

:func:`chain_meshes` builds one mesh per body of a
:class:`~mobilitylab.mechanisms.chains.ChainConfiguration` (plates thickened
into thin prisms by :func:`thick_triangle`), :func:`chain_scene` puts them into
a :class:`trimesh.Scene`, and :func:`export_meshes` / :func:`write_meshes` write
STL or GLB files for 3-D printing or viewing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms.chains import GEOMETRY_TOL, ChainConfiguration, body_plates
from mobilitylab.viz.chains import BODY_COLORS


def thick_triangle(tri: np.ndarray, thickness: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a triangle thickened symmetrically along its normal (a thin prism).

    >>> v, f = thick_triangle(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), 0.1)
    >>> v.shape, f.shape, float(v[:, 2].max())
    ((6, 3), (8, 3), 0.05)
    """
    n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
    norm = np.linalg.norm(n)
    n = n / norm if norm > GEOMETRY_TOL else np.zeros(3)
    h = 0.5 * thickness * n
    verts = np.vstack([tri - h, tri + h])
    faces = np.array([[0, 2, 1], [3, 4, 5], [0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4],
                      [2, 0, 3], [2, 3, 5]])
    return verts, faces


def chain_meshes(config: ChainConfiguration, flap: float | Sequence[float] = 0.5,
                 thickness: float = 0.02) -> list[Any]:
    """One ``trimesh.Trimesh`` per body: its two flaps as thin plates of ``thickness``.

    >>> cfg = ChainConfiguration.from_axes([[1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 1]])
    >>> [len(m.faces) for m in chain_meshes(cfg)]
    [16, 16]
    """
    import trimesh

    if not (np.isfinite(thickness) and thickness > 0):
        raise MechanismError(f"plate thickness must be a positive number, got {thickness!r}")
    plates = body_plates(config, flap)
    meshes = []
    for b in range(config.n_bodies):
        parts = [thick_triangle(tri, thickness) for tri in plates[b]]
        verts = np.vstack([v for v, _ in parts])
        faces = np.vstack([f + 6 * i for i, (_, f) in enumerate(parts)])
        mesh = trimesh.Trimesh(verts, faces, process=False)
        rgb = np.array([int(BODY_COLORS[b % len(BODY_COLORS)][i:i + 2], 16) for i in (1, 3, 5)])
        mesh.visual.face_colors = np.append(rgb, 255).astype(np.uint8)
        mesh.metadata["name"] = f"body {config.body_names[b]}"
        meshes.append(mesh)
    return meshes


def meshes_scene(meshes: Sequence[Any]) -> Any:
    """A ``trimesh.Scene`` of body meshes, each node named by its ``metadata['name']``."""
    import trimesh

    scene = trimesh.Scene()
    for b, mesh in enumerate(meshes):
        name = str(mesh.metadata.get("name", f"body {b}")).replace(" ", "_")
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    return scene


def chain_scene(config: ChainConfiguration, flap: float | Sequence[float] = 0.5,
                thickness: float = 0.02) -> Any:
    """A ``trimesh.Scene`` of the body meshes (``scene.show()`` in a notebook draws it inline)."""
    return meshes_scene(chain_meshes(config, flap, thickness))


def export_meshes(path: str | Path, config: ChainConfiguration, flap: float | Sequence[float] = 0.5,
                  thickness: float = 0.02) -> Path:
    """Write the cardboard model to ``path``; the suffix chooses the format.

    ``.glb``/``.gltf``/``.ply``/``.obj`` keep the bodies apart (a scene with
    colours); ``.stl`` holds all bodies in one mesh, ready for a slicer.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    MechanismError
        For an unknown suffix.

    Examples
    --------
    >>> import tempfile, os
    >>> cfg = ChainConfiguration.from_axes([[1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 1]])
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = export_meshes(os.path.join(d, "chain.stl"), cfg)
    ...     p.stat().st_size > 0
    True
    """
    return write_meshes(path, chain_meshes(config, flap, thickness))


def write_meshes(path: str | Path, meshes: Sequence[Any]) -> Path:
    """Write body meshes to ``path``: ``.stl`` (all in one mesh, for a slicer) or ``.glb``/``.gltf``/``.ply``/``.obj``.

    The scene formats keep the bodies apart, named by their ``metadata['name']`` and coloured.

    Raises
    ------
    MechanismError
        For an unknown suffix.
    """
    import trimesh

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".stl":
        trimesh.util.concatenate(list(meshes)).export(path)
    elif suffix in (".glb", ".gltf", ".ply", ".obj"):
        meshes_scene(meshes).export(path)
    else:
        raise MechanismError(f"cannot export meshes as {suffix or 'a file without suffix'!r}: "
                             "use .stl, .glb, .gltf, .ply or .obj")
    return path


