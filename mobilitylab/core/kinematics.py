"""Finite rigid-body kinematics: rotations, exponentials of twists, adjoints, products of exponentials.

The twist convention is the library's (:mod:`mobilitylab.core.model`): a twist
``(w, v)`` is the angular velocity ``w`` together with the velocity ``v`` of the
body point that passes through the origin of the fixed frame.  A unit twist
turned through the joint variable ``theta`` gives a finite displacement, the
*exponential* of the twist.  Displacements are written as homogeneous matrices
acting on fixed-frame points (``p' = R p + t``):

=========== ============================ =========================================
motion      twist                        displacement
=========== ============================ =========================================
spatial     ``(wx, wy, wz, vx, vy, vz)`` 4 x 4 homogeneous matrix
planar      ``(w, vx, vy)``              3 x 3 homogeneous matrix of the plane
spherical   ``(wx, wy, wz)``             3 x 3 rotation about the fixed centre
=========== ============================ =========================================

A chain of joints whose unit twists ``S_1, ..., S_k`` are given in the fixed
frame at the reference configuration (all joint variables zero) carries its
last body to the pose

.. math:: T(\\theta) = e^{[S_1]\\theta_1} e^{[S_2]\\theta_2} \\cdots e^{[S_k]\\theta_k}

(the *product of exponentials*; each factor is taken about the reference
position of its axis, the factors to its left then carry it along).  This is
the finite counterpart of the sum of joint twists in Sect. 4.2.1 of
Wittenburg's book, and :mod:`mobilitylab.analysis.finite` builds its loop closure
equations from it.

Examples
--------
A quarter turn about the ``z`` axis through the point ``(1, 0, 0)`` carries
the origin to ``(1, -1, 0)``:

>>> import numpy as np
>>> from mobilitylab.core.screws import twist_from_line
>>> T = exp_twist(twist_from_line([1, 0, 0], [0, 0, 1]), np.pi / 2)
>>> np.round(T @ [0, 0, 0, 1], 12) + 0.0
array([ 1., -1.,  0.,  1.])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError

_SMALL = 1e-8
"""Below this angle (rad) the series expansions replace the closed forms."""


# --------------------------------------------------------------------------- rotations
def skew(w: Sequence[float]) -> np.ndarray:
    """The matrix ``[w]`` with ``[w] x = w x x`` (cross product).

    >>> skew([1, 2, 3]) @ np.array([4, 5, 6]) - np.cross([1, 2, 3], [4, 5, 6])
    array([0., 0., 0.])
    """
    x, y, z = (float(c) for c in w)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rotation(axis: Sequence[float], angle: float) -> np.ndarray:
    """Rotation matrix for a right-handed turn through ``angle`` about ``axis`` (Rodrigues).

    ``R = I + sin(angle) [u] + (1 - cos(angle)) [u]^2`` with ``u`` the unit axis.

    Parameters
    ----------
    axis
        Direction of the axis (need not be a unit vector, must not be zero).
    angle
        Angle in radians.

    Returns
    -------
    numpy.ndarray
        The 3 x 3 rotation matrix.

    Examples
    --------
    >>> np.round(rotation([0, 0, 1], np.pi / 2) @ [1, 0, 0], 12) + 0.0
    array([0., 1., 0.])
    """
    u = np.asarray(axis, float)
    norm = float(np.linalg.norm(u))
    if norm == 0.0:
        raise MechanismError("rotation: the axis must not be the zero vector")
    K = skew(u / norm)
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """The rotation vector ``angle * axis`` of a rotation matrix (inverse of :func:`rotation`).

    The angle is in ``[0, pi]``.

    >>> v = rotation_vector(rotation([1, 2, 2], 0.3))
    >>> np.round(v, 12)
    array([0.1, 0.2, 0.2])
    """
    R = np.asarray(R, float)
    c = (np.trace(R) - 1.0) / 2.0
    c = min(1.0, max(-1.0, c))
    angle = float(np.arccos(c))
    axial = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2.0
    if angle < 1e-4:
        # sin(angle)/angle = 1 - angle^2/6 + ...; axial = sin(angle) * axis
        return axial * (1.0 + angle * angle / 6.0)
    if np.pi - angle > 1e-4:
        return axial * (angle / np.sin(angle))
    # close to a half turn: the axis from the symmetric part, the sign from the axial vector
    S = (R + R.T) / 2.0 - c * np.eye(3)
    k = int(np.argmax(np.diag(S)))
    u = S[:, k] / np.sqrt(max(S[k, k], 1e-300))
    u /= np.linalg.norm(u)
    if np.dot(u, axial) < 0:
        u = -u
    return angle * u


# --------------------------------------------------------------------------- spatial
def exp_twist(twist: Sequence[float], theta: float = 1.0) -> np.ndarray:
    """Homogeneous 4 x 4 displacement ``exp([S] theta)`` of the spatial twist ``S = (w, v)``.

    * ``w = 0``: a translation by ``v * theta``;
    * ``w != 0``: a screw motion about the axis of the twist, turning through
      ``|w| theta`` and advancing by ``h |w| theta`` along it, where
      ``h = w . v / |w|^2`` is the pitch (``h = 0``: a revolute twist
      ``(u, r x u)``; a helical joint ``(u, r x u + h u)``).

    Parameters
    ----------
    twist
        ``(wx, wy, wz, vx, vy, vz)``, ``v`` being the velocity of the body point
        at the origin.  Need not be unit: ``exp_twist(S, t) == exp_twist(t * S, 1)``.
    theta
        Joint variable (radians for ``w != 0``, length for a translation).

    Returns
    -------
    numpy.ndarray

    Examples
    --------
    Half a turn of a helical joint of pitch 0.1 about the ``z`` axis:

    >>> T = exp_twist([0, 0, 1, 0, 0, 0.1], np.pi)
    >>> np.round(T @ [1, 0, 0, 1], 12) + 0.0
    array([-1.        ,  0.        ,  0.31415927,  1.        ])
    >>> exp_twist([0, 0, 0, 1, 0, 0], 2.0)[:3, 3]
    array([2., 0., 0.])
    """
    S = np.asarray(twist, float)
    if S.shape != (6,):
        raise MechanismError(f"exp_twist: a spatial twist has 6 coordinates, got shape {S.shape}")
    w = S[:3] * theta
    v = S[3:] * theta
    a = float(np.linalg.norm(w))
    T = np.eye(4)
    W = skew(w)
    W2 = W @ W
    if a < _SMALL:
        T[:3, :3] = np.eye(3) + W + 0.5 * W2
        T[:3, 3] = v + 0.5 * (W @ v) + (W2 @ v) / 6.0
        return T
    s, vers = np.sin(a), 2.0 * np.sin(a / 2.0) ** 2        # vers = 1 - cos(a), without its cancellation
    T[:3, :3] = np.eye(3) + (s / a) * W + (vers / a ** 2) * W2
    V = np.eye(3) + (vers / a ** 2) * W + ((a - s) / a ** 3) * W2
    T[:3, 3] = V @ v
    return T


def log_pose(T: np.ndarray) -> np.ndarray:
    """The twist ``(w, v)`` with ``exp_twist((w, v), 1) == T`` (spatial; rotation angle at most pi).

    >>> S = np.array([0.1, -0.2, 0.3, 0.5, 0.4, -0.7])
    >>> np.allclose(log_pose(exp_twist(S)), S)
    True
    """
    T = np.asarray(T, float)
    w = rotation_vector(T[:3, :3])
    a = float(np.linalg.norm(w))
    W = skew(w)
    if a < 1e-4:
        coef = 1.0 / 12.0 + a * a / 720.0
    else:
        # a sin(a) / (2 (1 - cos a)) = (a/2) / tan(a/2), without the cancellation of 1 - cos(a)
        coef = (1.0 - (a / 2.0) / np.tan(a / 2.0)) / a ** 2
    Vinv = np.eye(3) - 0.5 * W + coef * (W @ W)
    return np.concatenate([w, Vinv @ T[:3, 3]])


def inverse_pose(T: np.ndarray) -> np.ndarray:
    """Inverse of a homogeneous displacement (4 x 4, or planar 3 x 3).

    For a spherical displacement (a rotation matrix) use the transpose, or
    :meth:`MotionGroup.inverse`.

    >>> T = exp_twist([0, 0, 1, 1, 0, 0], 0.4)
    >>> np.allclose(inverse_pose(T) @ T, np.eye(4))
    True
    """
    T = np.asarray(T, float)
    n = T.shape[0]
    R = T[:n - 1, :n - 1]
    out = np.eye(n)
    out[:n - 1, :n - 1] = R.T
    out[:n - 1, n - 1] = -R.T @ T[:n - 1, n - 1]
    return out


def adjoint(T: np.ndarray) -> np.ndarray:
    """The 6 x 6 matrix that carries a twist ``(w, v)`` along with the displacement ``T``.

    ``Ad_T (w, v) = (R w, R v + t x R w)``: the twist of an axis that ``T``
    has moved, in the fixed frame, so that
    ``exp_twist(Ad_T S) == T exp_twist(S) T^-1``.

    >>> T = exp_twist([0.3, 0.1, -0.2, 1.0, 0.0, 0.5])
    >>> S = np.array([0.0, 0.0, 1.0, 0.2, -0.1, 0.0])
    >>> np.allclose(exp_twist(adjoint(T) @ S), T @ exp_twist(S) @ inverse_pose(T))
    True
    """
    T = np.asarray(T, float)
    R, t = T[:3, :3], T[:3, 3]
    Ad = np.zeros((6, 6))
    Ad[:3, :3] = R
    Ad[3:, 3:] = R
    Ad[3:, :3] = skew(t) @ R
    return Ad


def bracket(s1: Sequence[float], s2: Sequence[float]) -> np.ndarray:
    """Lie bracket of two spatial twists, ``(w1 x w2, w1 x v2 - w2 x v1)``.

    It is the twist of the matrix commutator ``[S1][S2] - [S2][S1]`` and gives
    the second-order term of a product of exponentials,
    ``log(exp(a S1) exp(b S2)) = a S1 + b S2 + (a b / 2) [S1, S2] + ...``.

    >>> bracket([0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0])
    array([0., 0., 0., 0., 1., 0.])
    """
    a = np.asarray(s1, float)
    b = np.asarray(s2, float)
    return np.concatenate([np.cross(a[:3], b[:3]), np.cross(a[:3], b[3:]) - np.cross(b[:3], a[3:])])


# --------------------------------------------------------------------------- planar
def exp_twist_planar(twist: Sequence[float], theta: float = 1.0) -> np.ndarray:
    """Homogeneous 3 x 3 displacement of the planar twist ``(w, vx, vy)`` through ``theta``.

    ``w = 0`` gives the translation ``theta (vx, vy)``; otherwise a turn through
    ``w theta`` about the pole ``(-vy, vx) / w`` (the point of zero velocity).

    >>> from mobilitylab.core.screws import planar_revolute_twist
    >>> T = exp_twist_planar(planar_revolute_twist([1, 0]), np.pi / 2)
    >>> np.round(T @ [0, 0, 1], 12) + 0.0
    array([ 1., -1.,  1.])
    """
    S = np.asarray(twist, float)
    if S.shape != (3,):
        raise MechanismError(f"exp_twist_planar: a planar twist has 3 coordinates, got shape {S.shape}")
    a = S[0] * theta
    v = S[1:] * theta
    c, s = np.cos(a), np.sin(a)
    if abs(a) < _SMALL:
        sa, ca = 1.0 - a * a / 6.0, a / 2.0
    else:
        sa, ca = s / a, 2.0 * np.sin(a / 2.0) ** 2 / a        # 2 sin^2(a/2) = 1 - cos(a), without cancellation
    T = np.eye(3)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:2, 2] = [sa * v[0] - ca * v[1], ca * v[0] + sa * v[1]]
    return T


def log_pose_planar(T: np.ndarray) -> np.ndarray:
    """The planar twist ``(w, vx, vy)`` whose exponential is ``T`` (``|w| <= pi``).

    >>> np.allclose(log_pose_planar(exp_twist_planar([0.7, 0.2, -1.0])), [0.7, 0.2, -1.0])
    True
    """
    T = np.asarray(T, float)
    a = float(np.arctan2(T[1, 0], T[0, 0]))
    if abs(a) < 1e-4:
        sa, ca = 1.0 - a * a / 6.0, a / 2.0 - a ** 3 / 24.0
    else:
        sa, ca = np.sin(a) / a, 2.0 * np.sin(a / 2.0) ** 2 / a    # 2 sin^2(a/2) = 1 - cos(a), without cancellation
    det = sa * sa + ca * ca
    px, py = T[0, 2], T[1, 2]
    return np.array([a, (sa * px + ca * py) / det, (-ca * px + sa * py) / det])


def adjoint_planar(T: np.ndarray) -> np.ndarray:
    """3 x 3 adjoint of a planar displacement: ``(w, v) -> (w, R v + w (ty, -tx))``.

    >>> T = exp_twist_planar([0.4, 1.0, 0.3])
    >>> S = np.array([1.0, 0.5, -0.2])
    >>> np.allclose(exp_twist_planar(adjoint_planar(T) @ S), T @ exp_twist_planar(S) @ inverse_pose(T))
    True
    """
    T = np.asarray(T, float)
    Ad = np.zeros((3, 3))
    Ad[0, 0] = 1.0
    Ad[1:, 1:] = T[:2, :2]
    Ad[1, 0] = T[1, 2]
    Ad[2, 0] = -T[0, 2]
    return Ad


def bracket_planar(s1: Sequence[float], s2: Sequence[float]) -> np.ndarray:
    """Lie bracket of planar twists, ``(0, w2 vy1 - w1 vy2, w1 vx2 - w2 vx1)``.

    >>> bracket_planar([1, 0, 0], [0, 1, 0])
    array([0., 0., 1.])
    """
    a = np.asarray(s1, float)
    b = np.asarray(s2, float)
    return np.array([0.0, b[0] * a[2] - a[0] * b[2], a[0] * b[1] - b[0] * a[1]])


# --------------------------------------------------------------------------- spherical
def exp_twist_spherical(twist: Sequence[float], theta: float = 1.0) -> np.ndarray:
    """3 x 3 rotation about the fixed centre for the spherical twist (angular velocity) ``w``.

    >>> np.allclose(exp_twist_spherical([0, 0, 2.0], 0.25), rotation([0, 0, 1], 0.5))
    True
    """
    w = np.asarray(twist, float) * theta
    if w.shape != (3,):
        raise MechanismError(f"exp_twist_spherical: a spherical twist has 3 coordinates, got shape {w.shape}")
    a = float(np.linalg.norm(w))
    if a < _SMALL:
        W = skew(w)
        return np.eye(3) + W + 0.5 * (W @ W)
    return rotation(w, a)


def _spherical_adjoint(R: np.ndarray) -> np.ndarray:
    return np.asarray(R, float).copy()


# --------------------------------------------------------------------------- the three groups
@dataclass(frozen=True)
class MotionGroup:
    """The displacement group of one motion type, with its exponential, logarithm and adjoint.

    Attributes
    ----------
    motion
        ``"spatial"``, ``"planar"`` or ``"spherical"``.
    D
        Dimension of a twist.
    size
        Size of the square matrix representing a displacement.
    exp, log, adjoint, bracket
        The functions of this module for that motion.
    """

    motion: str
    D: int
    size: int
    exp: Callable[..., np.ndarray]
    log: Callable[[np.ndarray], np.ndarray]
    adjoint: Callable[[np.ndarray], np.ndarray]
    bracket: Callable[[Sequence[float], Sequence[float]], np.ndarray]

    def identity(self) -> np.ndarray:
        """The identity displacement."""
        return np.eye(self.size)

    def inverse(self, T: np.ndarray) -> np.ndarray:
        """Inverse displacement."""
        if self.motion == "spherical":
            return np.asarray(T, float).T.copy()
        return inverse_pose(T)


GROUPS: dict[str, MotionGroup] = {
    "spatial": MotionGroup("spatial", 6, 4, exp_twist, log_pose, adjoint, bracket),
    "planar": MotionGroup("planar", 3, 3, exp_twist_planar, log_pose_planar, adjoint_planar, bracket_planar),
    "spherical": MotionGroup("spherical", 3, 3, exp_twist_spherical, rotation_vector, _spherical_adjoint,
                             lambda a, b: np.cross(np.asarray(a, float), np.asarray(b, float))),
}
"""The :class:`MotionGroup` of each motion type of :data:`mobilitylab.core.joints.MOTIONS`."""


def group(motion: str) -> MotionGroup:
    """The :class:`MotionGroup` for ``motion``.

    >>> group("planar").D, group("spatial").size
    (3, 4)
    """
    try:
        return GROUPS[motion]
    except KeyError:
        raise MechanismError(f"unknown motion {motion!r} (choose from {', '.join(GROUPS)})") from None


def product_of_exponentials(twists: Sequence[Sequence[float]], angles: Sequence[float],
                            motion: str = "spatial") -> np.ndarray:
    """``exp(S_1 q_1) exp(S_2 q_2) ... exp(S_k q_k)`` for twists given at the reference configuration.

    Parameters
    ----------
    twists
        ``k`` twists (rows), in the fixed frame with every joint variable zero.
    angles
        The ``k`` joint variables.
    motion
        Chooses the group: spatial (4 x 4), planar (3 x 3 homogeneous) or
        spherical (3 x 3 rotation).

    Returns
    -------
    numpy.ndarray
        The displacement of the last body of the chain.

    Examples
    --------
    A planar two-link arm with unit links, both joints at a quarter turn:

    >>> from mobilitylab.core.screws import planar_revolute_twist
    >>> S = [planar_revolute_twist([0, 0]), planar_revolute_twist([1, 0])]
    >>> T = product_of_exponentials(S, [np.pi / 2, np.pi / 2], motion="planar")
    >>> np.round(T @ [2, 0, 1], 12) + 0.0
    array([-1.,  1.,  1.])
    """
    g = group(motion)
    twists = [np.asarray(t, float) for t in twists]
    angles = np.asarray(angles, float).ravel()
    if len(twists) != len(angles):
        raise MechanismError(f"product_of_exponentials: {len(twists)} twists but {len(angles)} angles")
    T = g.identity()
    for S, q in zip(twists, angles):
        T = T @ g.exp(S, float(q))
    return T


def pose_from_twists(twists: Sequence[Sequence[float]], angles: Sequence[float],
                     motion: str | None = None) -> np.ndarray:
    """Pose of the last body of a serial chain: the product of exponentials.

    Like :func:`product_of_exponentials`, but the motion can be inferred from
    the length of the twists (6: spatial; 3 needs ``motion``, since planar and
    spherical twists both have 3 coordinates).

    >>> from mobilitylab.core.screws import twist_from_line
    >>> T = pose_from_twists([twist_from_line([0, 0, 0], [0, 0, 1])], [np.pi])
    >>> np.round(T[:3, :3], 12) + 0.0
    array([[-1.,  0.,  0.],
           [ 0., -1.,  0.],
           [ 0.,  0.,  1.]])
    """
    rows = [np.asarray(t, float) for t in twists]
    if motion is None:
        if rows and all(r.shape == (6,) for r in rows):
            motion = "spatial"
        else:
            raise MechanismError("pose_from_twists: give motion='planar' or 'spherical' for 3-coordinate twists")
    return product_of_exponentials(rows, angles, motion)


def transform_point(T: np.ndarray, point: Sequence[float], motion: str = "spatial",
                    center: Sequence[float] | None = None) -> np.ndarray:
    """Where the displacement ``T`` carries a point (spherical: about ``center``, default the origin).

    >>> transform_point(exp_twist_planar([0, 1.0, 2.0]), [1, 1], motion="planar")
    array([2., 3.])
    """
    p = np.asarray(point, float)
    T = np.asarray(T, float)
    if motion == "spherical":
        c = np.zeros(3) if center is None else np.asarray(center, float)
        return c + T @ (p - c)
    n = T.shape[0] - 1
    return T[:n, :n] @ p + T[:n, n]


def transform_direction(T: np.ndarray, direction: Sequence[float], motion: str = "spatial") -> np.ndarray:
    """The rotated direction ``R d`` (no translation).

    >>> np.round(transform_direction(exp_twist_planar([np.pi / 2, 0, 0]), [1, 0], "planar"), 12) + 0.0
    array([0., 1.])
    """
    T = np.asarray(T, float)
    d = np.asarray(direction, float)
    if motion == "spherical":
        return T @ d
    n = T.shape[0] - 1
    return T[:n, :n] @ d
