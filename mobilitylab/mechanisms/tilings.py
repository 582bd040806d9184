"""Mobile tilings of congruent quadrilaterals (Sect. 4.2.7 of Wittenburg's *Kinematics*).

A convex quadrilateral ``Q`` that is not a parallelogram tiles the plane by the
180° rotations (half-turns) about the midpoints of its sides (Fig. 4.12a).  With
the tiles as rigid bodies and the sides as revolute joints the tiling is a
mechanism of one degree of freedom, although Grübler's count is very negative
(Kokotsakis :cite:`kokotsakis1932`; proof by Stachel :cite:`stachel2009`).

Conventions
-----------
The corners of ``Q`` are ``A0, A1, A2, A3`` counter-clockwise.  A patch of
``N x M`` tiles is indexed like a square grid: tile ``(i, j)`` has the corners
``P[i, j], P[i+1, j], P[i+1, j+1], P[i, j+1]`` of the vertex array ``P`` of
shape ``(N+1, M+1, 2 or 3)``.  Tile ``(0, 0)`` is ``Q`` itself; a tile with
``i + j`` even is a translate of ``Q`` by ``(i+j)/2 t1 + (j-i)/2 t2`` with the
diagonals ``t1 = A2 - A0`` and ``t2 = A3 - A1``; a tile with ``i + j`` odd is a
half-turn image of one, with its corner labels turned by 180° (local corner
``(a, b)`` carries the label of corner ``(1-a, 1-b)`` of ``Q``).

*Cluster 1* is the vertex ``P[1, 1]`` with the tiles ``Q1 = (0, 0)``,
``Q2 = (1, 0)``, ``Q3 = (1, 1)``, ``Q4 = (0, 1)`` (counter-clockwise) and the
axes ``n1`` (between ``Q4`` and ``Q1``, pointing along ``P[0,1] - P[1,1]``),
``n2`` (``Q1``/``Q2``), ``n3`` (``Q2``/``Q3``), ``n4`` (``Q3``/``Q4``), all
pointing away from the vertex.  ``alpha_i`` is the angle of ``Q_i`` at the
vertex; they are the angles of ``Q`` at ``A2, A1, A0, A3``.  ``phi_i`` is the
rotation of ``Q_i`` relative to ``Q_(i-1)`` about ``n_i`` (right-hand rule,
``phi_i = 0`` flat), as in the book.

Tolerances
----------
:data:`CONVEX_TOL` (radians) decides convexity; closure solutions are accepted
when the cosine of the input-output equation is within :data:`CLOSURE_TOL`
of the interval ``[-1, 1]``.

Examples
--------
>>> Q = DEFAULT_QUAD
>>> cl = cluster_angles(Q)
>>> round(float(sum(cl)), 12) == round(2 * np.pi, 12)
True
>>> phi = cluster_solution(cl, 0.5, mode=1)
>>> bool(abs(phi[0] - 0.5) < 1e-12)
True
>>> P = folded_patch(Q, 3, 3, 0.5).vertices
>>> P.shape
(4, 4, 3)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import rotation
from mobilitylab.core.linalg import unit
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import register

DEFAULT_QUAD = np.array([[0.0, 0.0], [1.2, 0.0], [1.0, 1.0], [0.1, 0.8]])
"""A convex, non-parallelogram quadrilateral whose largest angle is at ``A3``
(so that ``alpha_4`` of cluster 1 is the largest, as in Fig. 4.12b)."""

CONVEX_TOL = 1e-9
"""Angles within this many radians of 0 or pi count as degenerate."""

CLOSURE_TOL = 1e-9
"""Slack on ``|cos| <= 1`` when the closure equation of a cluster is solved."""


# --------------------------------------------------------------------------- the flat tiling
def as_quad(Q: Sequence[Sequence[float]]) -> np.ndarray:
    """Check a quadrilateral: 4 distinct corners in the plane, counter-clockwise.

    Returns the corners as a ``(4, 2)`` array.  Raises
    :class:`~mobilitylab.core.errors.MechanismError` for a wrong shape, a clockwise
    or self-intersecting quadrilateral.

    >>> as_quad([[0, 0], [1, 0], [1, 1]])
    Traceback (most recent call last):
    ...
    mobilitylab.core.errors.MechanismError: quadrilateral: needs 4 corners with 2 coordinates, got shape (3, 2)
    """
    A = np.asarray(Q, dtype=float)
    if A.shape != (4, 2):
        raise MechanismError(f"quadrilateral: needs 4 corners with 2 coordinates, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise MechanismError("quadrilateral: a corner has a non-finite coordinate")
    # self-intersection: the two pairs of opposite sides must not cross
    for a, b in ((0, 2), (1, 3)):
        if _segments_cross(A[a], A[(a + 1) % 4], A[b], A[(b + 1) % 4]):
            raise MechanismError("quadrilateral: opposite sides cross (self-intersecting)")
    area2 = sum(A[k, 0] * A[(k + 1) % 4, 1] - A[(k + 1) % 4, 0] * A[k, 1] for k in range(4))
    if area2 <= 0:
        raise MechanismError("quadrilateral: corners must be counter-clockwise (positive area)")
    return A


def _segments_cross(p, q, r, s) -> bool:
    def orient(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    return (orient(p, q, r) * orient(p, q, s) < 0) and (orient(r, s, p) * orient(r, s, q) < 0)


def quad_angles(Q: Sequence[Sequence[float]]) -> np.ndarray:
    """Interior angles at ``A0 .. A3`` (radians; a reflex angle exceeds pi).

    >>> np.degrees(quad_angles([[0, 0], [1, 0], [1, 1], [0, 1]])).round(6).tolist()
    [90.0, 90.0, 90.0, 90.0]
    """
    A = as_quad(Q)
    out = np.empty(4)
    for k in range(4):
        u = A[(k + 1) % 4] - A[k]
        v = A[(k - 1) % 4] - A[k]
        ang = np.arctan2(u[0] * v[1] - u[1] * v[0], u @ v)   # from u to v, counter-clockwise
        out[k] = ang % (2 * np.pi)
    return out


def is_convex(Q: Sequence[Sequence[float]], tol: float = CONVEX_TOL) -> bool:
    """True if every interior angle lies in ``(tol, pi - tol)``.

    >>> is_convex(DEFAULT_QUAD), is_convex([[0, 0], [2, 0], [0.5, 0.5], [0, 2]])
    (True, False)
    """
    a = quad_angles(Q)
    return bool(np.all((a > tol) & (a < np.pi - tol)))


def is_parallelogram(Q: Sequence[Sequence[float]], tol: float = 1e-12) -> bool:
    """True if the diagonals of ``Q`` bisect each other (``A0 + A2 = A1 + A3``).

    >>> is_parallelogram([[0, 0], [2, 0], [3, 1], [1, 1]]), is_parallelogram(DEFAULT_QUAD)
    (True, False)
    """
    A = as_quad(Q)
    scale = max(1.0, float(np.max(np.abs(A))))
    return bool(np.linalg.norm(A[0] + A[2] - A[1] - A[3]) <= tol * scale)


def half_turn_2d(point: np.ndarray, center: np.ndarray) -> np.ndarray:
    """The plane 180° rotation about ``center``: ``2 center - point``.

    >>> half_turn_2d(np.array([1.0, 0.0]), np.array([0.5, 0.5])).tolist()
    [0.0, 1.0]
    """
    return 2 * np.asarray(center, float) - np.asarray(point, float)


def tiling_translations(Q: Sequence[Sequence[float]]) -> tuple[np.ndarray, np.ndarray]:
    """The translations ``t1 = A2 - A0`` and ``t2 = A3 - A1`` (the diagonals of ``Q``).

    They are products of two half-turns: the half-turns ``h_k`` about the
    midpoints ``M_k`` of the sides ``A_k A_(k+1)`` give ``h_1 h_0 = 2 (M_1 - M_0) = t1``
    and ``h_2 h_1 = 2 (M_2 - M_1) = t2``.

    >>> t1, t2 = tiling_translations([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> t1.tolist(), t2.tolist()
    ([1.0, 1.0], [-1.0, 1.0])
    """
    A = as_quad(Q)
    return A[2] - A[0], A[3] - A[1]


def q_prime(Q: Sequence[Sequence[float]], side: int = 1) -> np.ndarray:
    """``Q'``: the half-turn image of ``Q`` about the midpoint of side ``A_side A_(side+1)``.

    Corner ``k`` of the result is the image of ``A_k``.  ``Q`` and ``Q'`` form
    the hexagon whose translates by ``t1`` and ``t2`` fill the plane.

    >>> q_prime([[0, 0], [1, 0], [1, 1], [0, 1]], side=1).tolist()
    [[2.0, 1.0], [1.0, 1.0], [1.0, 0.0], [2.0, 0.0]]
    """
    A = as_quad(Q)
    mid = (A[side % 4] + A[(side + 1) % 4]) / 2
    return half_turn_2d(A, mid)


def flat_patch(Q: Sequence[Sequence[float]], N: int, M: int) -> np.ndarray:
    """Vertices ``P`` (shape ``(N+1, M+1, 2)``) of the flat ``N x M`` patch of the tiling of ``Q``.

    See the module conventions; tile ``(0, 0)`` is ``Q``.

    >>> P = flat_patch(DEFAULT_QUAD, 2, 1)
    >>> np.allclose(P[:2, :2].reshape(-1, 2)[[0, 2, 3, 1]], DEFAULT_QUAD)
    True
    """
    A = as_quad(Q)
    _check_size(N, M)
    t1, t2 = tiling_translations(A)
    P = np.empty((N + 1, M + 1, 2))
    for i in range(N + 1):
        for j in range(M + 1):
            if (i + j) % 2 == 0:           # lower-left corner of an even tile
                P[i, j] = A[0] + (i + j) // 2 * t1 + (j - i) // 2 * t2
            else:                          # lower-right corner of the even tile (i-1, j)
                P[i, j] = A[1] + (i - 1 + j) // 2 * t1 + (j - i + 1) // 2 * t2
    return P


def _check_size(N: int, M: int) -> None:
    for name, v in (("N", N), ("M", M)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise MechanismError(f"patch size {name} must be a positive integer, got {v!r}")


# Q-corner label (index into A0..A3) of the local corner (a, b) of an even tile.
_LABEL = {(0, 0): 0, (1, 0): 1, (1, 1): 2, (0, 1): 3}


def corner_label(i: int, j: int, a: int, b: int) -> int:
    """Which corner ``A_k`` of ``Q`` the local corner ``(a, b)`` of tile ``(i, j)`` is (``k``).

    >>> corner_label(0, 0, 1, 1), corner_label(1, 0, 0, 1)
    (2, 1)
    """
    if (i + j) % 2:
        a, b = 1 - a, 1 - b
    return _LABEL[(a, b)]


def cluster_angles(Q: Sequence[Sequence[float]]) -> np.ndarray:
    """``(alpha_1, .., alpha_4)`` of cluster 1: the angles of ``Q`` at ``A2, A1, A0, A3``.

    >>> np.degrees(cluster_angles(DEFAULT_QUAD)).round(2).tolist()
    [88.78, 78.69, 82.87, 109.65]
    """
    a = quad_angles(Q)
    return a[[2, 1, 0, 3]]


def cluster_axes(alphas: Sequence[float]) -> np.ndarray:
    """Flat unit axes ``n1 .. n4`` (rows) of a four-fold vertex, ``n1`` along x, counter-clockwise.

    ``n_(i+1)`` makes the angle ``alpha_i`` with ``n_i``.

    >>> cluster_axes([np.pi / 2] * 4).round(12).tolist()[1]
    [0.0, 1.0, 0.0]
    """
    al = np.asarray(alphas, float)
    theta = np.concatenate([[0.0], np.cumsum(al[:3])])
    return np.column_stack([np.cos(theta), np.sin(theta), np.zeros(4)])


# --------------------------------------------------------------------------- the spherical four-bar
def _angle_about(R: np.ndarray, u: np.ndarray) -> float:
    """The angle of the rotation ``R`` about the unit axis ``u`` (``R`` must fix ``u``)."""
    helper = np.eye(3)[int(np.argmin(np.abs(u)))]
    v = np.cross(u, helper)
    v /= np.linalg.norm(v)
    Rv = R @ v
    return float(np.arctan2(np.cross(u, v) @ Rv, v @ Rv))


def io_coefficients(alphas: Sequence[float], phi1: float) -> tuple[float, float, float]:
    """Coefficients of the input-output equation ``A cos(phi4) + B sin(phi4) + C = 0``.

    With ``Q4`` held fixed, ``Q1`` turns by ``phi1`` about ``n1`` and ``Q3`` by
    ``-phi4`` about ``n4``; the coupler ``Q2`` closes the loop if the angle
    between the moved axes ``n2`` and ``n3`` is ``alpha_2``.  The closed forms
    (derived with SymPy in the chapter on tilings) are

    .. math::

        A &= -\\sin\\alpha_3\\,(\\sin\\alpha_1 \\cos\\alpha_4 \\cos\\varphi_1
              + \\cos\\alpha_1 \\sin\\alpha_4), \\qquad
        B = \\sin\\alpha_1 \\sin\\alpha_3 \\sin\\varphi_1, \\\\
        C &= \\cos\\alpha_1 \\cos\\alpha_3 \\cos\\alpha_4
              - \\sin\\alpha_1 \\sin\\alpha_4 \\cos\\alpha_3 \\cos\\varphi_1 - \\cos\\alpha_2 .

    Returns
    -------
    A, B, C : float

    In the flat state (``phi1 = 0``) the equation has the double root ``phi4 = 0``:

    >>> A, B, C = io_coefficients(cluster_angles(DEFAULT_QUAD), 0.0)
    >>> round(B, 12), round(A + C, 12), round(A * A + B * B - C * C, 12)
    (0.0, 0.0, 0.0)
    """
    a1, a2, a3, a4 = (float(x) for x in alphas)
    s1, c1, s3, c3, s4, c4 = np.sin(a1), np.cos(a1), np.sin(a3), np.cos(a3), np.sin(a4), np.cos(a4)
    A = -s3 * (s1 * c4 * np.cos(phi1) + c1 * s4)
    B = s1 * s3 * np.sin(phi1)
    C = c1 * c3 * c4 - s1 * s4 * c3 * np.cos(phi1) - np.cos(a2)
    return float(A), float(B), float(C)


def io_discriminant(alphas: Sequence[float], phi1: float) -> float:
    """``A^2 + B^2 - C^2``: real closures ``phi4`` exist only where it is ``>= 0``.

    >>> bool(io_discriminant(cluster_angles(DEFAULT_QUAD), 0.4) > 0)
    True
    """
    A, B, C = io_coefficients(alphas, phi1)
    return A * A + B * B - C * C


def output_angles(alphas: Sequence[float], phi1: float, tol: float = CLOSURE_TOL) -> np.ndarray:
    """The two solutions ``phi4`` (mode ``+1``, mode ``-1``) for the input ``phi1``.

    ``phi4 = atan2(B, A) + mode * arccos(-C / sqrt(A^2 + B^2))``, wrapped to
    ``(-pi, pi]``.  Raises :class:`~mobilitylab.core.errors.MechanismError` if the
    cluster cannot close for this ``phi1`` (then ``|C| > sqrt(A^2 + B^2)``).

    >>> output_angles(cluster_angles(DEFAULT_QUAD), 0.3).round(4).tolist()
    [1.5179, 0.0336]
    """
    A, B, C = io_coefficients(alphas, phi1)
    r = np.hypot(A, B)
    if r == 0.0:
        raise MechanismError("cluster: the output angle is undetermined (degenerate input-output equation)")
    x = -C / r
    if abs(x) > 1 + tol:
        raise MechanismError(f"cluster: no closed position for phi1 = {phi1:.6g} "
                             f"(|cos| = {abs(x):.6g} > 1)")
    x = min(1.0, max(-1.0, x))
    base = np.arctan2(B, A)
    sols = [base + s * np.arccos(x) for s in (1, -1)]
    return np.array([_wrap(s) for s in sols])


def _wrap(x: float) -> float:
    y = (x + np.pi) % (2 * np.pi) - np.pi
    return float(np.pi if y == -np.pi else y)


def cluster_solution(alphas: Sequence[float], phi1: float, mode: int = 1,
                     tol: float = CLOSURE_TOL) -> np.ndarray:
    """``(phi1, phi2, phi3, phi4)`` of the cluster in the given mode (``+1`` or ``-1``).

    ``phi2`` and ``phi3`` follow from the orientation of ``Q2``, which must carry
    the moved axes ``n2`` and ``n3``.  The result satisfies the loop closure
    ``R(n1, phi1) R(n2, phi2) R(n3, phi3) R(n4, phi4) = I`` (flat axes).

    >>> phi = cluster_solution(cluster_angles(DEFAULT_QUAD), 0.5, mode=1)
    >>> bool(np.allclose(cluster_closure(cluster_angles(DEFAULT_QUAD), phi), np.eye(3)))
    True
    """
    if mode not in (1, -1):
        raise MechanismError(f"cluster: mode must be +1 or -1, got {mode!r}")
    al = np.asarray(alphas, float)
    phi4 = output_angles(al, phi1, tol)[0 if mode == 1 else 1]
    n = cluster_axes(al)
    R1 = rotation(n[0], phi1)              # Q1 relative to Q4
    R3 = rotation(n[3], -phi4)             # Q3 relative to Q4
    # Q2 maps its flat axes n2, n3 to R1 n2, R3 n3: fit with the frames (x, y, x cross y)
    def frame(x, y):
        e1 = x / np.linalg.norm(x)
        e3 = np.cross(x, y)
        e3 /= np.linalg.norm(e3)
        return np.column_stack([e1, np.cross(e3, e1), e3])
    R2 = frame(R1 @ n[1], R3 @ n[2]) @ frame(n[1], n[2]).T
    phi2 = _angle_about(R1.T @ R2, n[1])
    phi3 = _angle_about(R2.T @ R3, n[2])
    return np.array([phi1, phi2, phi3, phi4])


def cluster_closure(alphas: Sequence[float], phis: Sequence[float]) -> np.ndarray:
    """The loop product ``R(n1, phi1) R(n2, phi2) R(n3, phi3) R(n4, phi4)`` (identity when closed)."""
    n = cluster_axes(alphas)
    R = np.eye(3)
    for k in range(4):
        R = R @ rotation(n[k], phis[k])
    return R


# --------------------------------------------------------------------------- folding (Stachel)
def half_turn(r1: np.ndarray, r2: np.ndarray, r3: np.ndarray, phi: float) -> np.ndarray:
    """The half-turn (4.42)-(4.43) as a 4x4 homogeneous matrix.

    ``r1, r2`` are the ends of the common edge of two tiles (``r1`` the centre
    of the cluster), ``r3`` a further corner of the tile that stays (``Q4``
    for ``rho_1``), ``phi`` the angle of the other tile relative to it about
    ``n = (r2 - r1)/|r2 - r1|``.  The axis runs through the edge midpoint
    ``r_A`` along ``n = e sin(phi/2) - n1 x e cos(phi/2)`` and
    ``r* = 2 r_A - r + 2 n n.(r - r_A)``.

    >>> H = half_turn(np.zeros(3), np.array([1.0, 0, 0]), np.array([0.0, 1, 0]), 0.0)
    >>> (H @ [0.0, 1.0, 0.0, 1.0]).round(12).tolist()
    [1.0, -1.0, 0.0, 1.0]
    """
    r1, r2, r3 = (np.asarray(x, float) for x in (r1, r2, r3))
    rA = (r1 + r2) / 2
    n1 = (r2 - r1) / np.linalg.norm(r2 - r1)
    rho = r3 - r1
    e = rho - n1 * (n1 @ rho)
    e /= np.linalg.norm(e)
    n = e * np.sin(phi / 2) - np.cross(n1, e) * np.cos(phi / 2)
    L = 2 * np.outer(n, n) - np.eye(3)
    H = np.eye(4)
    H[:3, :3] = L
    H[:3, 3] = 2 * rA - 2 * n * (n @ rA)
    return H


def _apply(H: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return pts @ H[:3, :3].T + H[:3, 3]


@dataclass
class FoldedPatch:
    """A folded ``N x M`` patch (see :func:`folded_patch`).

    Attributes
    ----------
    vertices
        ``(N+1, M+1, 3)`` folded vertex positions (mean over the tiles that share a vertex).
    phis
        ``(phi1, phi2, phi3, phi4)`` of cluster 1.
    tile_maps
        ``(N, M, 4, 4)`` isometry of every tile, applied to tile ``(0, 0)`` (``Q1``).
    mismatch
        Largest distance between the copies of one vertex given by different
        tiles: Stachel's theorem says it is zero (up to rounding).
    half_turns
        The half-turns ``rho_1 .. rho_4`` of cluster 1 (4x4 matrices).
    """

    vertices: np.ndarray
    phis: np.ndarray
    tile_maps: np.ndarray
    mismatch: float
    half_turns: list[np.ndarray]
    Q: np.ndarray
    mode: int


def cluster_positions(Q: Sequence[Sequence[float]], phis: Sequence[float]) -> np.ndarray:
    """Folded 3x3 vertices of cluster 1 (``Q1`` fixed in its flat position), shape ``(3, 3, 3)``."""
    P = np.concatenate([flat_patch(Q, 2, 2), np.zeros((3, 3, 1))], axis=2)
    O = P[1, 1]
    n = [unit(P[0, 1] - O), unit(P[1, 0] - O), unit(P[2, 1] - O), unit(P[1, 2] - O)]
    R2 = rotation(n[1], phis[1])
    R3 = R2 @ rotation(n[2], phis[2])
    R4 = rotation(n[0], -phis[0])
    maps = {(0, 0): np.eye(3), (1, 0): R2, (1, 1): R3, (0, 1): R4}
    out = np.empty_like(P)
    for (ti, tj), R in maps.items():
        for a in (0, 1):
            for b in (0, 1):
                out[ti + a, tj + b] = O + R @ (P[ti + a, tj + b] - O)
    return out




def folded_patch(Q: Sequence[Sequence[float]], N: int, M: int, phi1: float, mode: int = 1) -> FoldedPatch:
    """Fold the ``N x M`` patch for the input angle ``phi1`` (Stachel's construction).

    Cluster 1 is folded as the spherical four-bar (:func:`cluster_solution`).
    Its half-turns ``rho_1 .. rho_4`` (4.42)-(4.43) generate every other tile:
    the four sides of ``Q1`` have the half-turns ``rho_2`` (right, shared with
    ``Q2``), ``rho_1`` (top, shared with ``Q4``), ``rho_2 rho_3 rho_2`` (bottom)
    and ``rho_1 rho_4 rho_1`` (left), and the tile reached from tile ``g Q1``
    across its side of label ``k`` is ``g H_k Q1`` (the labels of odd tiles are
    turned by 180°).  This is the group behind the proof; that the result does
    not depend on the path is (4.41), and :attr:`FoldedPatch.mismatch` checks it.

    Parameters
    ----------
    Q
        Convex quadrilateral (counter-clockwise corners).
    N, M
        Patch size in tiles (``N, M >= 2`` for a fold; a 1-wide patch is a chain).
    phi1
        Fold angle ``phi_1`` of cluster 1 (radians).
    mode
        ``+1`` or ``-1``: the branch of the cluster (:func:`output_angles`).
    """
    A = as_quad(Q)
    _check_size(N, M)
    if N < 2 or M < 2:
        raise MechanismError("folded_patch: needs N, M >= 2 (cluster 1 is the vertex of four tiles)")
    phis = cluster_solution(cluster_angles(A), phi1, mode)
    C = cluster_positions(A, phis)
    O = C[1, 1]
    # rho_i via (4.42)-(4.43): edge O -> far end, third corner of Q_(i-1), angle phi_i
    rho1 = half_turn(O, C[0, 1], C[0, 2], phis[0])   # Q4 -> Q1, edge n1, Q4 corner P[0,2]
    rho2 = half_turn(O, C[1, 0], C[0, 0], phis[1])   # Q1 -> Q2, edge n2, Q1 corner P[0,0]
    rho3 = half_turn(O, C[2, 1], C[2, 0], phis[2])   # Q2 -> Q3, edge n3, Q2 corner P[2,0]
    rho4 = half_turn(O, C[1, 2], C[2, 2], phis[3])   # Q3 -> Q4, edge n4, Q3 corner P[2,2]
    side_map = {"right": rho2, "top": rho1, "bottom": rho2 @ rho3 @ rho2, "left": rho1 @ rho4 @ rho1}
    flip = {"right": "left", "left": "right", "top": "bottom", "bottom": "top"}
    maps = np.empty((N, M, 4, 4))
    maps[0, 0] = np.eye(4)

    def H(i: int, j: int, side: str) -> np.ndarray:
        return side_map[side if (i + j) % 2 == 0 else flip[side]]

    for i in range(N):
        if i > 0:
            maps[i, 0] = maps[i - 1, 0] @ H(i - 1, 0, "right")
        for j in range(1, M):
            maps[i, j] = maps[i, j - 1] @ H(i, j - 1, "top")
    base = np.concatenate([flat_patch(A, 1, 1), np.zeros((2, 2, 1))], axis=2)   # Q1's corners
    copies: dict[tuple[int, int], list[np.ndarray]] = {}
    for i in range(N):
        for j in range(M):
            for a in (0, 1):
                for b in (0, 1):
                    src = (a, b) if (i + j) % 2 == 0 else (1 - a, 1 - b)
                    p = _apply(maps[i, j], base[src][None, :])[0]
                    copies.setdefault((i + a, j + b), []).append(p)
    V = np.empty((N + 1, M + 1, 3))
    mismatch = 0.0
    for (i, j), ps in copies.items():
        ps = np.array(ps)
        V[i, j] = ps.mean(axis=0)
        mismatch = max(mismatch, float(np.max(np.linalg.norm(ps - V[i, j], axis=1))))
    return FoldedPatch(vertices=V, phis=phis, tile_maps=maps, mismatch=mismatch,
                       half_turns=[rho1, rho2, rho3, rho4], Q=A, mode=mode)


def _kabsch_deviation(X: np.ndarray, Y: np.ndarray) -> float:
    """Largest point distance after the best proper rigid motion taking ``X`` onto ``Y``."""
    cx, cy = X.mean(axis=0), Y.mean(axis=0)
    U, _, Vt = np.linalg.svd((X - cx).T @ (Y - cy))
    d = np.sign(np.linalg.det(U @ Vt))
    R = (U @ np.diag([1, 1, d]) @ Vt).T
    return float(np.max(np.linalg.norm((X - cx) @ R.T - (Y - cy), axis=1)))


def cluster_deviations(vertices: np.ndarray) -> np.ndarray:
    """For every interior vertex, the deviation of its cluster from cluster 1 (array ``(N-1, M-1)``).

    Clusters around vertices with ``i + j`` odd carry the corner labels of
    cluster 1 turned by 180°, so their 3x3 vertex blocks are compared reversed.
    Congruence means a proper rigid motion maps the 9 vertices (with labels)
    onto those of cluster 1: the deviation is the largest residual distance.
    """
    V = np.asarray(vertices, float)
    if V.shape[-1] == 2:
        V = np.concatenate([V, np.zeros(V.shape[:2] + (1,))], axis=2)
    ref = V[0:3, 0:3].reshape(-1, 3)
    N, M = V.shape[0] - 1, V.shape[1] - 1
    out = np.zeros((N - 1, M - 1))
    for i in range(1, N):
        for j in range(1, M):
            block = V[i - 1:i + 2, j - 1:j + 2]
            if (i + j) % 2:
                block = block[::-1, ::-1]
            out[i - 1, j - 1] = _kabsch_deviation(block.reshape(-1, 3), ref)
    return out


# --------------------------------------------------------------------------- mechanisms and meshes
def tile_name(i: int, j: int) -> str:
    """Body name of tile ``(i, j)``: ``'T3_1'``."""
    return f"T{i}_{j}"


def patch_mechanism(vertices: np.ndarray, name: str = "tiling patch") -> Mechanism:
    """Spatial mechanism of a quad patch: tiles are bodies, shared sides are revolute joints.

    ``vertices`` has shape ``(N+1, M+1, 2 or 3)``; tile ``(0, 0)`` is the fixed
    body.  Every joint's axis is its side, through the side's midpoint.

    >>> m = patch_mechanism(folded_patch(DEFAULT_QUAD, 3, 3, 0.6).vertices)
    >>> m.n, m.m, m.loops
    (9, 12, 4)
    """
    V = np.asarray(vertices, float)
    if V.ndim != 3 or V.shape[2] not in (2, 3) or V.shape[0] < 2 or V.shape[1] < 2:
        raise MechanismError(f"patch: vertices must have shape (N+1, M+1, 2 or 3), got {V.shape}")
    if V.shape[2] == 2:
        V = np.concatenate([V, np.zeros(V.shape[:2] + (1,))], axis=2)
    N, M = V.shape[0] - 1, V.shape[1] - 1
    joints = []
    for i in range(N):
        for j in range(M):
            if i + 1 < N:      # side x = i+1 shared by (i, j) and (i+1, j)
                p, q = V[i + 1, j], V[i + 1, j + 1]
                joints.append(Joint("R", (tile_name(i, j), tile_name(i + 1, j)),
                                    name=f"x{i + 1}_{j}", point=(p + q) / 2, axis=q - p))
            if j + 1 < M:      # side y = j+1 shared by (i, j) and (i, j+1)
                p, q = V[i, j + 1], V[i + 1, j + 1]
                joints.append(Joint("R", (tile_name(i, j), tile_name(i, j + 1)),
                                    name=f"y{i}_{j + 1}", point=(p + q) / 2, axis=q - p))
    if not joints:
        raise MechanismError("patch: a single tile has no joints")
    return Mechanism(joints, ground=tile_name(0, 0), name=name)


def perturbed_flat_patch(Q: Sequence[Sequence[float]], N: int, M: int, amplitude: float = 0.05,
                         seed: int = 0) -> np.ndarray:
    """The flat patch with every vertex moved at random in the plane (tiles no longer congruent).

    ``amplitude`` is relative to the size of ``Q``; the random generator is seeded.
    """
    P = flat_patch(Q, N, M)
    size = float(np.max(np.ptp(as_quad(Q), axis=0)))
    rng = np.random.default_rng(seed)
    return P + amplitude * size * rng.uniform(-1, 1, size=P.shape)


def perturbed_folded_patch(vertices: np.ndarray, amplitude: float = 0.05, seed: int = 0) -> np.ndarray:
    """A folded patch moved at random while every tile stays planar (a generic planar-quad mesh).

    The vertices of the first row and column move freely; every other vertex
    ``P[i+1, j+1]`` moves at random and is then projected into the plane of
    ``P[i, j], P[i+1, j], P[i, j+1]``, so each tile remains a plane quadrilateral.
    The tiles are no longer congruent: the mesh is a folded state of some
    quadrilateral mesh, not of a tiling.
    """
    V = np.array(vertices, float)
    size = float(np.max(np.ptp(V.reshape(-1, 3), axis=0)))
    rng = np.random.default_rng(seed)
    noise = amplitude * size / max(V.shape[0], V.shape[1]) * rng.uniform(-1, 1, size=V.shape)
    W = V + noise
    for i in range(V.shape[0] - 1):
        for j in range(V.shape[1] - 1):
            a, b, c = W[i, j], W[i + 1, j], W[i, j + 1]
            nrm = unit(np.cross(b - a, c - a))
            W[i + 1, j + 1] -= nrm * ((W[i + 1, j + 1] - a) @ nrm)
    return W


def tile_planarity(vertices: np.ndarray) -> float:
    """Largest distance of a tile's fourth corner from the plane of its other three."""
    V = np.asarray(vertices, float)
    worst = 0.0
    for i in range(V.shape[0] - 1):
        for j in range(V.shape[1] - 1):
            a, b, c, d = V[i, j], V[i + 1, j], V[i, j + 1], V[i + 1, j + 1]
            worst = max(worst, abs(float((d - a) @ unit(np.cross(b - a, c - a)))))
    return worst






# --------------------------------------------------------------------------- catalogue
@register("mobile tiling 3x3", "3 x 3 tiles of a convex non-parallelogram quadrilateral, folded (phi1 = 0.6), "
          "tiles as bodies and sides as revolute joints",
          {"grubler": -12, "generic": 0, "instantaneous": 1, "defect": 13, "finite": 1},
          "Sect. 4.2.7 (Kokotsakis, Stachel)")
def mobile_tiling(N: int = 3, M: int = 3, phi1: float = 0.6, mode: int = 1,
                  Q: Sequence[Sequence[float]] | None = None) -> Mechanism:
    """Catalogue builder: the folded ``N x M`` patch of the tiling of ``Q`` as a spatial mechanism."""
    Q = DEFAULT_QUAD if Q is None else Q
    fp = folded_patch(Q, N, M, phi1, mode)
    return patch_mechanism(fp.vertices, name=f"mobile tiling {N}x{M}")


@register("perturbed folded quad mesh 3x3",
          "the folded 3 x 3 tiling patch moved at random with every tile kept planar "
          "(tiles no longer congruent): rigid",
          {"grubler": -12, "generic": 0, "instantaneous": 0, "defect": 12, "finite": 0},
          "Sect. 4.2.7 (the congruence is what makes the tiling move)")
def perturbed_quad_mesh(N: int = 3, M: int = 3, phi1: float = 0.6, amplitude: float = 0.05,
                        seed: int = 3) -> Mechanism:
    """Catalogue builder: a generic folded planar-quad mesh of the same size (rigid)."""
    V = perturbed_folded_patch(folded_patch(DEFAULT_QUAD, N, M, phi1).vertices, amplitude, seed)
    return patch_mechanism(V, name=f"perturbed folded quad mesh {N}x{M}")
