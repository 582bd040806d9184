"""Triangle meshes of mobile tilings (Sect. 4.2.7) for viewing and 3-D printing.

The folded patches come from :mod:`mobilitylab.mechanisms.tilings`.
"""

from __future__ import annotations

import numpy as np

from mobilitylab.core.linalg import unit


def patch_mesh(vertices: np.ndarray, thickness: float = 0.0):
    """A :class:`trimesh.Trimesh` of the patch (two triangles per tile, or a plate per tile).

    With ``thickness > 0`` every tile becomes a closed plate of that thickness
    (centred on the tile), suitable for 3-D printing; export with
    ``mesh.export("patch.stl")`` or ``.glb`` (see :func:`export_patch`).

    >>> from mobilitylab.mechanisms.tilings import DEFAULT_QUAD, flat_patch
    >>> patch_mesh(flat_patch(DEFAULT_QUAD, 2, 2)).faces.shape
    (8, 3)
    """
    import trimesh

    V = np.asarray(vertices, float)
    if V.shape[-1] == 2:
        V = np.concatenate([V, np.zeros(V.shape[:2] + (1,))], axis=2)
    N, M = V.shape[0] - 1, V.shape[1] - 1
    pts, faces = [], []
    for i in range(N):
        for j in range(M):
            quad = np.array([V[i, j], V[i + 1, j], V[i + 1, j + 1], V[i, j + 1]])
            k = len(pts)
            if thickness <= 0:
                pts.extend(quad)
                faces += [[k, k + 1, k + 2], [k, k + 2, k + 3]]
            else:
                nrm = unit(np.cross(quad[2] - quad[0], quad[3] - quad[1]))
                pts.extend(quad - nrm * thickness / 2)
                pts.extend(quad + nrm * thickness / 2)
                b, t = k, k + 4
                faces += [[b, b + 2, b + 1], [b, b + 3, b + 2], [t, t + 1, t + 2], [t, t + 2, t + 3]]
                for s in range(4):
                    s1 = (s + 1) % 4
                    faces += [[b + s, b + s1, t + s1], [b + s, t + s1, t + s]]
    return trimesh.Trimesh(vertices=np.array(pts), faces=np.array(faces), process=False)


def export_patch(vertices: np.ndarray, path: str, thickness: float = 0.0) -> str:
    """Write the patch mesh to ``path`` (format from the suffix: ``.stl``, ``.glb``, ``.obj``, ...)."""
    patch_mesh(vertices, thickness).export(path)
    return path


