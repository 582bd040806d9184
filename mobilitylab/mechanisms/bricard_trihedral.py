"""The trihedral plane-symmetric Bricard mechanism (Wittenburg, Sect. 4.2.4, Fig. 4.6).

Six bodies ``0 .. 5`` (body 0 fixed) and six revolute joints form one closed
chain.  In the *cube configuration* (all joint angles zero) every body-fixed
basis ``e^i`` is parallel to ``e^0``, the six edges of the chain are edges of a
unit cube and the axes are

====== ===================== ========== ====================================
joint  joins bodies           axis       through
====== ===================== ========== ====================================
1      0-1                    ``e^0_1``   ``Q1 = P - e^0_2``
2      1-2                    ``e^1_2``   ``Q2 = Q1 - e^1_3``
3      2-3                    ``e^2_3``   ``Q3 = Q2 + e^2_1``
4      3-4                    ``e^3_1``   ``Q4 = Q3 + e^3_2``
5      4-5                    ``e^4_2``   ``Q5 = Q4 + e^4_3``
6      5-0                    ``e^5_3``   ``P = Q5 - e^5_1`` (the cut joint)
====== ===================== ========== ====================================

so that the closure conditions are the vector loop (4.11) and the two scalar
conditions (4.12) of the book.  The joint angles follow the book: ``phi_i``
is the rotation of body ``i`` relative to body ``i - 1``, right-handed about
``e_1, e_2, e_3`` for ``i = 1, 2, 3`` and left-handed about ``e_1, e_2`` for
``i = 4, 5`` (the matrices ``A_i`` of (4.13)).  In the
:class:`~mobilitylab.mechanisms.chains.ChainConfiguration` built here the axes of joints
4, 5, 6 therefore point along ``-e^3_1``, ``-e^4_2``, ``-e^5_3``, so that every
angle is right-handed about its stored axis; ``phi_6`` (not named in the book)
is the rotation of body 0 relative to body 5 in the same sense as
``phi_4, phi_5``.  All stored axes then point from the joint point towards the
vertex of the cube where the axes of a trihedral meet.

The motion (4.20), (4.22): ``phi_3 = phi_5 = phi_1``, ``phi_4 = phi_2`` and
``sin phi_2 = sin phi_1 / (1 - sin phi_1)``, with two assembly branches for a
given ``phi_1``: ``phi_2 = arcsin(...)`` (branch 1, through the cube
configuration) and ``pi - arcsin(...)`` (branch 2).

Cardboard bodies
----------------
The figure is not reproduced here; this module reads the angle ``gamma`` of
Fig. 4.6 as follows.  Each body is folded from two right triangles along its
edge (the common perpendicular of its two axes, of length ``edge``); each
triangle has a leg on one of the body's joint axes, of length
``edge * tan(gamma)``, pointing towards the trihedral vertex, so that ``gamma``
is the triangle's angle at the far end of the edge.  ``gamma = 45 deg`` makes
the triangles half faces of the cube, which meet along its face diagonals.

Examples
--------
>>> import numpy as np
>>> np.round(np.degrees(joint_angles(np.radians(-30.0))), 4).tolist()
[-30.0, -19.4712, -30.0, -19.4712, -30.0, -19.4712]
>>> from mobilitylab.analysis.report import analyze
>>> r = analyze(build_mechanism(np.radians(-30.0)), only=["grubler", "instantaneous"])
>>> r["grubler"], r["instantaneous"], r["defect"]
(0, 1, 1)
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism
from mobilitylab.mechanisms import chains as chain3d
from mobilitylab.mechanisms.catalogue import register
from mobilitylab.mechanisms.chains import ChainConfiguration

__all__ = [
    "NAME", "PHI1_RANGE_DEG", "PHI2_RANGE_DEG", "ASSEMBLY_TOL", "book_matrices", "closure_residuals",
    "phi2_of", "joint_angles", "configuration", "configuration_from_angles", "build_mechanism", "phi2_dot",
    "phi2_ddot", "flap_length", "trihedral_check", "plane_symmetry_error", "collisions", "collision_scan",
    "motion_loop",
]

NAME = "trihedral plane-symmetric Bricard mechanism"
PHI1_RANGE_DEG = (-210.0, 30.0)
"""Range of ``phi_1`` stated in the book (degrees): where ``|sin phi_2| <= 1``."""
PHI2_RANGE_DEG = (-30.0, 210.0)
"""Range of ``phi_2`` stated in the book (degrees)."""

ASSEMBLY_TOL = 1e-12
"""How far beyond 1 ``|sin phi_2|`` may be (rounding) before a pose is declared impossible."""

_LOCAL_AXIS = [0, 1, 2, 0, 1, 2]           # e_1, e_2, e_3, e_1, e_2, e_3 of the body before the joint
_AXIS_SIGN = [1.0, 1.0, 1.0, -1.0, -1.0, -1.0]
_EDGES = [(1, -1.0), (2, -1.0), (0, 1.0), (1, 1.0), (2, 1.0), (0, -1.0)]  # body i: (basis index, sign), (4.11)


def book_matrices(phi: Sequence[float]) -> list[np.ndarray]:
    """The transformation matrices ``A_1 .. A_5`` of (4.13) for the angles ``phi_1 .. phi_5`` (radians).

    >>> np.allclose(book_matrices([0, 0, 0, 0, 0]), np.eye(3))
    True
    """
    if len(phi) < 5:
        raise MechanismError(f"need the five angles phi_1 .. phi_5, got {len(phi)}")
    c = np.cos(np.asarray(phi[:5], float))
    s = np.sin(np.asarray(phi[:5], float))
    return [np.array([[1, 0, 0], [0, c[0], s[0]], [0, -s[0], c[0]]]),
            np.array([[c[1], 0, -s[1]], [0, 1, 0], [s[1], 0, c[1]]]),
            np.array([[c[2], s[2], 0], [-s[2], c[2], 0], [0, 0, 1]]),
            np.array([[1, 0, 0], [0, c[3], -s[3]], [0, s[3], c[3]]]),
            np.array([[c[4], 0, s[4]], [0, 1, 0], [-s[4], 0, c[4]]])]


def closure_residuals(phi: Sequence[float]) -> np.ndarray:
    """Left-hand sides of the five constraint equations (4.15)-(4.19) at ``phi_1 .. phi_5``.

    >>> bool(np.abs(closure_residuals(joint_angles(0.3 - np.pi))).max() < 1e-12)
    True
    """
    c1, c2, c3, c4, c5 = np.cos(np.asarray(phi[:5], float))
    s1, s2, s3, s4, s5 = np.sin(np.asarray(phi[:5], float))
    return np.array([
        c3 * (1 + s2 * (1 - s1)) - s3 * c1 - c5,
        s3 * (1 + s2 * (1 - s1)) + c3 * c1 - s4 * (1 - s5) - 1,
        c2 * (1 - s1) - c4 * (1 - s5),
        c5 * (-c3 * s2 * c1 + s3 * s1) + s5 * (s4 * (s3 * s2 * c1 + c3 * s1) + c4 * c2 * c1),
        c4 * (s3 * s2 * c1 + c3 * s1) - s4 * c2 * c1])


def _check_branch(branch: int) -> None:
    if branch not in (1, 2):
        raise MechanismError(f"assembly branch must be 1 (phi2 = arcsin ...) or 2 (phi2 = pi - arcsin ...), "
                             f"got {branch!r}")


def phi2_of(phi1: float, branch: int = 1) -> float:
    """``phi_2`` from (4.22), radians, on assembly branch 1 (``arcsin``) or 2 (``pi - arcsin``).

    Raises
    ------
    MechanismError
        If ``|sin phi_1 / (1 - sin phi_1)| > 1``: the chain cannot be assembled
        (``phi_1`` outside ``[-210 deg, 30 deg]`` mod 360).

    Examples
    --------
    >>> round(float(np.degrees(phi2_of(np.radians(30.0)))), 4)  # a square-root turning point
    90.0
    >>> round(float(np.degrees(phi2_of(np.radians(-90.0), branch=2))), 9)
    210.0
    """
    _check_branch(branch)
    s1 = float(np.sin(phi1))
    if s1 >= 1.0:
        raise MechanismError(f"phi1 = {np.degrees(phi1):.6g} deg: sin(phi1) = 1, (4.22) has no solution")
    s2 = s1 / (1.0 - s1)
    if abs(s2) > 1.0 + ASSEMBLY_TOL:
        raise MechanismError(f"phi1 = {np.degrees(phi1):.6g} deg cannot be assembled: (4.22) asks for "
                             f"sin(phi2) = {s2:.6g}; phi1 must lie in [-210, 30] deg (mod 360)")
    a = float(np.arcsin(np.clip(s2, -1.0, 1.0)))
    return a if branch == 1 else float(np.pi - a)


def joint_angles(phi1: float, branch: int = 1) -> np.ndarray:
    """All six joint angles ``phi_1 .. phi_6`` (radians) by (4.20) and (4.22); ``phi_6 = phi_2``."""
    p2 = phi2_of(phi1, branch)
    return np.array([phi1, p2, phi1, p2, phi1, p2], float)


def configuration_from_angles(phi: Sequence[float], edge: float = 1.0, branch: int | None = None,
                              tol: float = 1e-9) -> ChainConfiguration:
    """Pose of the chain for given ``phi_1 .. phi_5`` (radians); the cut joint 6 must close.

    The open chain 0-1-...-5 is built from (4.13) and the edge vectors of
    (4.11); the closing joint's angle ``phi_6`` is read off the rotation of
    body 5.

    Raises
    ------
    MechanismError
        If the cut joint does not close within ``tol`` (the angles violate
        (4.11) or (4.12)), or ``edge`` is not positive.
    """
    if not (np.isfinite(edge) and edge > 0):
        raise MechanismError(f"edge length must be a positive number, got {edge!r}")
    phi = np.asarray(phi, float)[:5]
    res = closure_residuals(phi)
    if np.abs(res).max() > tol:
        raise MechanismError(f"the angles do not close the chain: residuals of (4.15)-(4.19) are "
                             f"{np.array2string(res, precision=3)}")
    R = chain3d.rotations_from_book(book_matrices(phi))        # (6, 3, 3)
    pts = np.zeros((6, 3))
    x = np.zeros(3)                                             # P on body 0 (axis 6)
    for i in range(5):                                          # edges of bodies 0..4
        idx, sign = _EDGES[i]
        x = x + sign * edge * R[i][:, idx]
        pts[i] = x                                              # Q_{i+1}
    idx, sign = _EDGES[5]
    gap = x + sign * edge * R[5][:, idx]
    if np.linalg.norm(gap) > tol * edge:
        raise MechanismError(f"the vector loop (4.11) does not close: gap {np.linalg.norm(gap):.3g}")
    pts[5] = 0.0
    axes = np.array([_AXIS_SIGN[k] * R[k][:, _LOCAL_AXIS[k]] for k in range(6)])
    phi6 = float(np.arctan2(R[5][1, 0], R[5][0, 0]))            # R_5 = rotation about e3 by phi6
    phi6 = phi[1] + float(np.angle(np.exp(1j * (phi6 - phi[1]))))  # the turn nearest phi_2
    angles = np.append(phi, phi6)
    info = {"branch": branch, "edge": edge}
    return ChainConfiguration(angles, R, axes, pts, body_names=tuple(str(i) for i in range(6)),
                              joint_names=tuple(str(i) for i in range(1, 7)), name=NAME, info=info)


def configuration(phi1: float, branch: int = 1, edge: float = 1.0) -> ChainConfiguration:
    """The pose at input angle ``phi1`` (radians) on assembly ``branch`` (1 or 2).

    Raises
    ------
    MechanismError
        Outside the range where the chain can be assembled (see :func:`phi2_of`).

    Examples
    --------
    >>> cfg = configuration(0.0)
    >>> cfg.points.round(12).tolist()[:3]
    [[0.0, -1.0, 0.0], [0.0, -1.0, -1.0], [1.0, -1.0, -1.0]]
    """
    return configuration_from_angles(joint_angles(phi1, branch)[:5], edge=edge, branch=branch)


@register(NAME, "six bodies, six revolutes, two trihedrals of axes (Fig. 4.6): overconstrained, F = d = 1",
          {"grubler": 0, "generic": 0, "instantaneous": 1, "defect": 1, "finite": 1},
          "Sect. 4.2.4, (4.1), (4.20)-(4.22)")
def build_mechanism(phi1: float = np.radians(-40.0), branch: int = 1, edge: float = 1.0) -> Mechanism:
    """The mechanism (``R`` joints, body 0 fixed) at ``phi1`` (radians) on ``branch``."""
    return chain3d.to_mechanism(configuration(phi1, branch, edge))


def phi2_dot(phi1: float, phi1_dot: float, branch: int = 1) -> float:
    """Angular velocity ``dphi_2/dt`` by (4.24) (first form, valid on both branches).

    >>> round(phi2_dot(0.0, 1.0), 12)
    1.0
    """
    p2 = phi2_of(phi1, branch)
    return float(phi1_dot * np.cos(phi1) / ((1 - np.sin(phi1)) ** 2 * np.cos(p2)))


def phi2_ddot(phi1: float, phi1_dot: float, phi1_ddot: float, branch: int = 1) -> float:
    """Angular acceleration ``d^2 phi_2/dt^2`` by (4.25); on branch 2 both square roots change sign.

    >>> round(phi2_ddot(0.0, 1.0, 0.0), 12)
    2.0
    """
    _check_branch(branch)
    s1, c1 = np.sin(phi1), np.cos(phi1)
    sign = 1.0 if branch == 1 else -1.0
    root = np.sqrt(1 - 2 * s1)
    return float(sign * (phi1_ddot * c1 / ((1 - s1) * root)
                         + phi1_dot ** 2 * (2 - 2 * s1 - s1 ** 2) / ((1 - s1) * root ** 3)))


def flap_length(gamma: float, edge: float = 1.0) -> float:
    """Hinge length ``edge * tan(gamma)`` of a cardboard flap for the angle ``gamma`` (radians)."""
    if not (0 < gamma < np.pi / 2):
        raise MechanismError(f"gamma must lie strictly between 0 and 90 degrees, got {np.degrees(gamma):.6g}")
    return float(edge * np.tan(gamma))


def trihedral_check(config: ChainConfiguration, joints: Sequence[int]) -> dict[str, Any]:
    """How well three joint axes (1-based numbers, e.g. ``(1, 3, 5)``) form a trihedral.

    Returns
    -------
    dict
        ``point``: the least-squares common point of the three axes;
        ``miss``: the largest distance of an axis from it (0 if they meet in
        one point); ``cosines``: the three pairwise cosines of the axes (0 if
        mutually orthogonal).
    """
    idx = [j - 1 for j in joints]
    M = np.zeros((3, 3))
    rhs = np.zeros(3)
    for k in idx:
        u, p = config.axes[k], config.points[k]
        proj = np.eye(3) - np.outer(u, u)
        M += proj
        rhs += proj @ p
    X = np.linalg.solve(M, rhs)
    miss = max(float(np.linalg.norm(np.cross(X - config.points[k], config.axes[k]))) for k in idx)
    cos = [float(config.axes[a] @ config.axes[b]) for a, b in ((idx[0], idx[1]), (idx[1], idx[2]),
                                                              (idx[0], idx[2]))]
    return {"point": X, "miss": miss, "cosines": cos}


def _reflect_line(p: np.ndarray, u: np.ndarray, c: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    H = np.eye(3) - 2 * np.outer(n, n)
    return c + H @ (p - c), H @ u


def _line_distance(p1: np.ndarray, u1: np.ndarray, p2: np.ndarray, u2: np.ndarray) -> float:
    """Distance between two lines as unoriented lines: direction and offset differences."""
    ang = float(np.linalg.norm(np.cross(u1, u2)))
    off = float(np.linalg.norm(np.cross(p2 - p1, u1)))
    return max(ang, off)


def plane_symmetry_error(config: ChainConfiguration, pair: tuple[int, int]) -> float:
    """Deviation from the symmetry in the plane spanned by the axes ``pair`` (1-based, e.g. ``(1, 4)``).

    The plane contains both axes (they must be coplanar: intersecting or
    parallel; their skew distance enters the result).  Reflection in it must
    map the other axes onto each other: for ``(1, 4)`` axis 2 onto axis 6 and 3
    onto 5 (the axes ``j`` and ``2 a - j`` mod 6).  Returns the largest line
    mismatch (0 for exact symmetry).
    """
    a, b = pair
    ka, kb = a - 1, b - 1
    pa, ua, pb, ub = config.points[ka], config.axes[ka], config.points[kb], config.axes[kb]
    w = pb - pa
    n = np.cross(ua, ub)
    if np.linalg.norm(n) < 1e-3:              # (nearly) parallel axes: plane through both lines
        w_perp = w - (w @ ua) * ua
        n = np.cross(ua, w_perp)
        skew = abs(float(w @ np.cross(ua, ub))) / max(float(np.linalg.norm(w_perp)), 1e-300)
    else:
        skew = abs(float(w @ n)) / np.linalg.norm(n)
    n = n / np.linalg.norm(n)
    worst = skew
    for j in range(1, 7):
        if j in pair:
            continue
        partner = (2 * a - j - 1) % 6 + 1
        p, u = _reflect_line(config.points[j - 1], config.axes[j - 1], pa, n)
        worst = max(worst, _line_distance(p, u, config.points[partner - 1], config.axes[partner - 1]))
    return worst








def collisions(phi1: float, branch: int, gamma: float, edge: float = 1.0) -> list[dict[str, Any]]:
    """Colliding flap pairs at one pose (zero-thickness plates).

    See :func:`~mobilitylab.mechanisms.chains.plate_collisions`.
    """
    return chain3d.plate_collisions(configuration(phi1, branch, edge), flap_length(gamma, edge))


def motion_loop(samples: int = 241) -> list[tuple[float, int]]:
    """``(phi1, branch)`` pairs (radians) running once around the closed curve of Fig. 4.7.

    Branch 1 from ``-210`` to ``30`` degrees, then branch 2 back; the end points
    are where the branches meet (``phi_2 = 90`` degrees).
    """
    lo, hi = np.radians(PHI1_RANGE_DEG)
    grid = np.linspace(lo, hi, samples)
    return [(float(p), 1) for p in grid] + [(float(p), 2) for p in grid[::-1]]


def collision_scan(gamma: float, samples: int = 121, edge: float = 1.0) -> dict[str, Any]:
    """Collisions of the cardboard bodies around the whole motion, for one ``gamma`` (radians).

    Returns
    -------
    dict
        ``poses``: number of poses tested; ``colliding``: list of
        ``(phi1_deg, branch, body pairs)`` for the poses with a collision;
        ``pairs``: the set of colliding body pairs met.
    """
    hits = []
    pairs: set[tuple[str, str]] = set()
    poses = motion_loop(samples)
    for phi1, branch in poses:
        c = collisions(phi1, branch, gamma, edge)
        if c:
            found = sorted({x["bodies"] for x in c})
            pairs.update(found)
            hits.append((float(np.degrees(phi1)), branch, found))
    return {"poses": len(poses), "colliding": hits, "pairs": pairs}
