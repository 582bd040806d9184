"""Screws: Plücker lines, twists, wrenches, their reciprocal product and the linear complex.

Conventions (the same as :mod:`mobilitylab.core.model`)
-------------------------------------------------------
A *line* through the point ``r`` with unit direction ``n`` has the Plücker
coordinates ``(n, r x n)`` (direction first, then its moment about the
origin).  In the book's notation (Sect. 4.2.1 of Wittenburg's *Kinematics*)
these are ``v = n`` and ``w = r x n``.

A *twist* ``(omega, v)`` is the angular velocity ``omega`` of a body and the
velocity ``v`` of the body point at the origin; a *wrench* ``(f, m)`` is a
force ``f`` and its moment ``m`` about the origin.  A unit rotation about a line
has the twist ``(n, r x n)`` and a unit force along it the wrench
``(n, r x n)``: a line, a pitch-zero twist and a pure force share one
coordinate vector.  Every screw here is a 6-vector in this order.

The *reciprocal product* of two screws ``(a1, b1)`` and ``(a2, b2)`` is

.. math:: s_1 \\circ s_2 = a_1 \\cdot b_2 + b_1 \\cdot a_2 .

For a twist and a wrench it is the power of the wrench on the twist; for two
lines it is their mutual moment, zero exactly when they meet (or are
parallel).  A point contact with normal ``n`` at ``r`` lets a body move with
the twist ``t`` exactly when ``t`` is reciprocal to the line ``(n, r x n)``.

The linear complex ``(a; b)`` of Eqs. (4.6)–(4.7)
-------------------------------------------------
The book writes the condition that the line ``(v_i; w_i)`` belongs to the linear
complex ``(a; b)`` as ``w_i . a + v_i . b = 0`` (4.6), with screw axis along
``a``, axis point ``u = a x b / a^2`` and pitch ``p = a . b / a^2`` (4.7).
Comparing with the reciprocity condition above: the complex ``(a; b)`` *is*
the twist ``(omega, v) = (a, b)`` of our convention, up to a factor.  A body on
five point contacts (or five two-ball rods) moves with the twists in the null
space of the ``5 x 6`` coefficient matrix of (4.6); its freedom is
``f = 6 - rank = 1 + d`` with ``d = 5 - rank`` the defect (:func:`linear_complex`).

Tolerances
----------
Rank decisions divide the moment parts by a length scale (default: the largest
distance of a line point from the origin, at least 1), then count singular
values above ``rtol * s_max`` with ``rtol = 1e-9`` (:data:`~mobilitylab.core.linalg.DEFAULT_RTOL`, the
same default as :mod:`mobilitylab.analysis.instantaneous`).  A twist is a pure
translation when ``|omega| <= atol * |v|`` with ``atol = 1e-12``
(:data:`TRANSLATION_ATOL`); its pitch is then ``inf``.

Examples
--------
>>> line = plucker_from_point_direction([1, 0, 0], [0, 0, 1])
>>> line
array([ 0.,  0.,  1.,  0., -1.,  0.])
>>> s = screw_axis_from_twist(twist_from_line([1, 0, 0], [0, 0, 1], pitch=0.5))
>>> s.point, s.direction, s.pitch
(array([1., 0., 0.]), array([0., 0., 1.]), 0.5)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from mobilitylab.core.checks import check_screw, check_vector3
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import DEFAULT_RTOL, null_space, rank_and_null_space

TRANSLATION_ATOL = 1e-12
"""A twist with ``|omega| <= TRANSLATION_ATOL * |v|`` is treated as a pure translation."""


def plucker_from_point_direction(point: Sequence[float], direction: Sequence[float]) -> np.ndarray:
    """Plücker coordinates ``(n, r x n)`` of the line through ``point`` along ``direction``.

    The direction is normalised, so the result is the book's ``(v; w)`` with ``|v| = 1``.

    >>> plucker_from_point_direction([0, 1, 0], [2, 0, 0])
    array([ 1.,  0.,  0.,  0.,  0., -1.])
    """
    r = check_vector3(point, "point")
    n = check_vector3(direction, "direction")
    norm = np.linalg.norm(n)
    if norm == 0:
        raise MechanismError("direction of a line must not be the zero vector")
    return twist_of_unit_line(r, n / norm)


def twist_of_unit_line(r: np.ndarray, n: np.ndarray, pitch: float = 0.0) -> np.ndarray:
    """``(n, r x n + pitch n)`` for a point ``r`` and a unit direction ``n`` that are already checked.

    The one formula behind :func:`plucker_from_point_direction` and :func:`twist_from_line`, for
    callers that have checked their input (float arrays of 3 finite numbers, ``|n| = 1``; nothing is
    checked or normalised here).  ``pitch = 0`` gives the line's Plücker coordinates; ``pitch = inf``
    is not accepted (a translation is ``(0, n)``).

    >>> twist_of_unit_line(np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]), pitch=2.0)
    array([ 1.,  0.,  0.,  2.,  0., -1.])
    """
    # r x n written out: np.cross costs ten times more for one pair of 3-vectors (a patch builds 10^4 lines)
    n0, n1, n2 = float(n[0]), float(n[1]), float(n[2])
    r0, r1, r2 = float(r[0]), float(r[1]), float(r[2])
    h = float(pitch)
    return np.array([n0, n1, n2, r1 * n2 - r2 * n1 + h * n0, r2 * n0 - r0 * n2 + h * n1,
                     r0 * n1 - r1 * n0 + h * n2]) + 0.0


def point_direction_from_plucker(line: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """The point of the line nearest the origin, and its unit direction.

    >>> p, n = point_direction_from_plucker([0, 0, 2, 0, -2, 0])
    >>> p, n
    (array([1., 0., 0.]), array([0., 0., 1.]))
    """
    s = check_screw(line, "line")
    n, m = s[:3], s[3:]
    nn = float(n @ n)
    if nn == 0:
        raise MechanismError("a line needs a non-zero direction part")
    if abs(n @ m) > 1e-9 * np.sqrt(nn) * max(np.linalg.norm(m), 1.0):
        raise MechanismError(f"not a line: direction . moment = {n @ m:.3g} must be 0 (Plücker condition)")
    return np.cross(n, m) / nn + 0.0, n / np.sqrt(nn) + 0.0


def reciprocal_product(s1: Sequence[float], s2: Sequence[float]) -> float:
    """Reciprocal product ``a1 . b2 + b1 . a2`` of two screws.

    Zero for a twist and a wrench that does no work on it, and for two lines
    that meet or are parallel.

    >>> x_axis = plucker_from_point_direction([0, 0, 0], [1, 0, 0])
    >>> reciprocal_product(x_axis, plucker_from_point_direction([0, 0, 0], [0, 1, 0]))
    0.0
    >>> reciprocal_product(x_axis, plucker_from_point_direction([0, 0, 1], [0, 1, 0]))
    -1.0
    """
    a = check_screw(s1, "s1")
    b = check_screw(s2, "s2")
    return float(a[:3] @ b[3:] + a[3:] @ b[:3])


def twist_from_line(point: Sequence[float], direction: Sequence[float], pitch: float = 0.0,
                    speed: float = 1.0) -> np.ndarray:
    """Twist of a screw motion about a line: ``speed * (n, r x n + pitch n)``.

    ``pitch`` is the advance along the axis per radian (``inf`` gives the pure
    translation ``(0, speed * n)``).

    >>> twist_from_line([0, 0, 0], [0, 0, 1], pitch=2.0)
    array([0., 0., 1., 0., 0., 2.])
    """
    line = plucker_from_point_direction(point, direction)
    n = line[:3]
    if np.isinf(pitch):
        return speed * np.concatenate([np.zeros(3), n])
    return speed * np.concatenate([n, line[3:] + float(pitch) * n])


def wrench_from_line(point: Sequence[float], direction: Sequence[float], magnitude: float = 1.0) -> np.ndarray:
    """Wrench ``magnitude * (n, r x n)`` of a force along a line (a constraint line of a contact or a rod).

    >>> wrench_from_line([0, 0, 1], [1, 0, 0])
    array([1., 0., 0., 0., 1., 0.])
    """
    return magnitude * plucker_from_point_direction(point, direction)


def planar_revolute_twist(point: Sequence[float]) -> np.ndarray:
    """Planar twist ``(1, y, -x)`` of a unit rotation about the point ``(x, y)``.

    >>> planar_revolute_twist([2.0, 1.0])
    array([ 1.,  1., -2.])
    """
    x, y = (float(c) for c in point)
    return np.array([1.0, y, -x])


def twists_reciprocal_to(wrenches: np.ndarray, rtol: float = DEFAULT_RTOL) -> np.ndarray:
    """Basis (rows) of the twists ``t = (w, v)`` with ``w . m + v . f = 0`` for every wrench ``(f, m)``.

    The number of rows is ``6 - rank(wrenches)``: this is how the book's
    five-point-contact joint gets ``f = 1 + d`` (Sect. 4.2.1).

    >>> w = np.array([wrench_from_line([0, 0, 0], [1, 0, 0])])
    >>> twists_reciprocal_to(w).shape
    (5, 6)
    """
    W = np.atleast_2d(np.asarray(wrenches, float))
    # reciprocal product as a plain dot product with (m, f)
    return null_space(np.hstack([W[:, 3:], W[:, :3]]), rtol)


@dataclass(frozen=True)
class ScrewAxis:
    """The screw of a twist: axis, pitch and rate.

    Attributes
    ----------
    point
        The point of the axis nearest the origin (the book's ``u`` of (4.7)).
    direction
        Unit direction of the axis (along ``omega``; along ``v`` for a translation).
    pitch
        Advance along the axis per radian of rotation, ``omega . v / omega^2``;
        ``inf`` for a pure translation.
    magnitude
        ``|omega|``, or ``|v|`` for a translation.
    """

    point: np.ndarray
    direction: np.ndarray
    pitch: float
    magnitude: float

    def twist(self) -> np.ndarray:
        """The twist back: ``magnitude * (n, u x n + pitch n)``."""
        return twist_from_line(self.point, self.direction, self.pitch, self.magnitude)


def screw_axis_from_twist(twist: Sequence[float], atol: float = TRANSLATION_ATOL) -> ScrewAxis:
    """Screw axis and pitch of a twist (Chasles; Eq. (4.7) with ``(a; b) = (omega, v)``).

    ``u = omega x v / omega^2`` and ``p = omega . v / omega^2``.  A pure translation
    (``|omega| <= atol |v|``) has its axis through the origin along ``v`` and
    pitch ``inf``.

    >>> s = screw_axis_from_twist([0, 0, 2, 0, -2, 1])
    >>> s.point.tolist(), s.direction.tolist(), s.pitch, s.magnitude
    ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.5, 2.0)
    >>> screw_axis_from_twist([0, 0, 0, 3, 0, 0]).pitch
    inf
    """
    t = check_screw(twist, "twist")
    w, v = t[:3], t[3:]
    ww = float(w @ w)
    vnorm = float(np.linalg.norm(v))
    if ww == 0 and vnorm == 0:
        raise MechanismError("the zero twist has no screw axis")
    if np.sqrt(ww) <= atol * vnorm:
        return ScrewAxis(np.zeros(3), v / vnorm, float("inf"), vnorm)
    return ScrewAxis(np.cross(w, v) / ww + 0.0, w / np.sqrt(ww) + 0.0, float(w @ v) / ww, float(np.sqrt(ww)))


def complex_axis(a: Sequence[float], b: Sequence[float]) -> tuple[np.ndarray, float]:
    """Eq. (4.7): the axis point ``u = a x b / a^2`` and pitch ``p = a . b / a^2`` of the complex ``(a; b)``.

    >>> complex_axis([0, 0, 1], [0, -1, 0.5])
    (array([1., 0., 0.]), 0.5)
    """
    a = check_vector3(a, "a")
    b = check_vector3(b, "b")
    aa = float(a @ a)
    if aa == 0:
        raise MechanismError("a = 0: the complex (0; b) has no finite axis (a pure translation)")
    return np.cross(a, b) / aa + 0.0, float(a @ b) / aa


def lines_matrix(lines: Sequence[Any]) -> np.ndarray:
    """Plücker coordinates (rows) of lines given as 6-vectors or ``(point, direction)`` pairs."""
    rows = []
    for k, item in enumerate(lines):
        if isinstance(item, dict):
            rows.append(plucker_from_point_direction(item["point"], item["direction"]))
        elif isinstance(item, (list, tuple)) and len(item) == 2:
            rows.append(plucker_from_point_direction(*item))
        else:
            rows.append(check_screw(item, f"lines[{k}]"))
    if not rows:
        raise MechanismError("at least one line is needed")
    return np.array(rows)


@dataclass
class LinearComplex:
    """Result of :func:`linear_complex`.

    Attributes
    ----------
    coefficients
        The ``k x 6`` coefficient matrix of (4.6): row ``i`` is ``(w_i, v_i)``
        (moment, direction), so that ``row . (a, b) = w_i . a + v_i . b``.
    rank
        Its rank.
    defect
        ``d = k - rank``, the number of dependent lines.
    freedom
        ``f = 6 - rank``; for five lines ``f = 1 + d`` (Sect. 4.2.1).
    solutions
        Orthonormal basis (rows) of the solutions ``(a; b)``: the twists the
        body can have.  For ``f = 1`` the only row is the complex of the five
        lines.
    singular_values
        Of the scaled coefficient matrix.
    """

    coefficients: np.ndarray
    rank: int
    defect: int
    freedom: int
    solutions: np.ndarray
    singular_values: np.ndarray

    @property
    def a(self) -> np.ndarray:
        """``a`` of the complex when it is unique (``f = 1``)."""
        self._need_unique()
        return self.solutions[0, :3]

    @property
    def b(self) -> np.ndarray:
        """``b`` of the complex when it is unique (``f = 1``)."""
        self._need_unique()
        return self.solutions[0, 3:]

    def _need_unique(self) -> None:
        if self.freedom != 1:
            raise MechanismError(f"the lines belong to a {self.freedom}-parameter family of complexes "
                                 f"(f = {self.freedom}); (a; b) is not unique")

    def screw_axis(self) -> ScrewAxis:
        """Axis and pitch (4.7) of the unique complex."""
        self._need_unique()
        return screw_axis_from_twist(self.solutions[0])


def linear_complex(lines: Sequence[Any], rtol: float = DEFAULT_RTOL, length: float | None = None) -> LinearComplex:
    """Solve (4.6) for the linear complexes ``(a; b)`` containing the given lines.

    Parameters
    ----------
    lines
        Lines as Plücker 6-vectors ``(n, r x n)`` or ``(point, direction)`` pairs.
    rtol
        Relative singular-value tolerance (see the module notes).
    length
        Length scale used to make moments comparable to directions; default the
        largest distance of a line from the origin (at least 1).

    Returns
    -------
    LinearComplex

    Examples
    --------
    Five lines through one point leave the three rotations about it:

    >>> rng = np.random.default_rng(0)
    >>> lc = linear_complex([([1, 2, 3], d) for d in rng.normal(size=(5, 3))])
    >>> lc.rank, lc.defect, lc.freedom
    (3, 2, 3)
    """
    L = lines_matrix(lines)
    if length is None:
        # distance |n x m| / |n|^2 of each line from the origin (rows need not have |n| = 1)
        dist = [np.linalg.norm(np.cross(row[:3], row[3:])) / max(float(row[:3] @ row[:3]), 1e-300) for row in L]
        length = max(1.0, float(max(dist)))
    C = np.hstack([L[:, 3:], L[:, :3]])            # rows (w_i, v_i)
    scaled = C.copy()
    scaled[:, :3] /= length                         # moments / length; unknowns (a * length, b)
    rank, sol, s = rank_and_null_space(scaled, rtol)
    sol[:, :3] /= length                            # back to (a, b)
    if sol.shape[0]:
        q, _ = np.linalg.qr(sol.T)
        sol = q.T[: sol.shape[0]]
        # a readable sign: make the largest component positive
        for i in range(sol.shape[0]):
            j = int(np.argmax(np.abs(sol[i])))
            if sol[i, j] < 0:
                sol[i] = -sol[i]
    return LinearComplex(coefficients=C, rank=rank, defect=L.shape[0] - rank, freedom=6 - rank,
                         solutions=sol, singular_values=s)


def helix_points(axis: ScrewAxis, start: Sequence[float], angle: float = 4 * np.pi,
                 samples: int = 200) -> np.ndarray:
    """Points of the helix that the body point ``start`` follows on the screw ``axis``.

    The point turns by ``angle`` about the axis while advancing ``pitch * angle``
    along it (for a translation, a straight segment of length ``angle``).

    >>> ax = ScrewAxis(np.zeros(3), np.array([0, 0, 1.0]), 0.5, 1.0)
    >>> pts = helix_points(ax, [1, 0, 0], angle=2 * np.pi, samples=5)
    >>> bool(np.allclose(pts[-1], [1, 0, np.pi]))
    True
    """
    x0 = check_vector3(start, "start")
    n = axis.direction
    ts = np.linspace(0.0, angle, samples)
    if np.isinf(axis.pitch):
        return x0 + ts[:, None] * n
    c = axis.point + ((x0 - axis.point) @ n) * n     # foot of the point on the axis
    r = x0 - c
    e2 = np.cross(n, r)
    return (c + np.cos(ts)[:, None] * r + np.sin(ts)[:, None] * e2 + (axis.pitch * ts)[:, None] * n)


