"""The shaky truss of Sect. 4.2.2 and the count for statical determinacy of trusses.

The mechanism of Fig. 4.4a of Wittenburg's *Kinematics*: a planar system of
``n = 7`` bodies and ``m = 9`` revolute joints.  Bodies 1, 2 and 3 are pinned
to the fixed body 0; rods 4 and 5 meet body 2 in one pin shared by the three
bodies 2, 4, 5 (two joints); rod 4 goes to body 1, rod 5 to body 3, and rod 6
joins bodies 1 and 3.  Grübler's formula (4.2) gives ``F = d``.  Without rod 6
the system has ``F = 1``, and rod 6 is a dependent constraint (``d = 1``)
exactly when the pole ``P_13`` lies on the line through the ends ``P_16`` and
``P_36`` of rod 6 (the three-centre theorem; :mod:`mobilitylab.analysis.poles`).
:func:`shaky_truss` places ``P_36`` on that line (``offset = 0``) or off it.

Trusses and Grübler's formula
-----------------------------
A pin-jointed truss with ``j`` pins and ``b`` bars is statically determinate
and rigid only if Maxwell's count holds: ``b = 2 j - 3`` for a free plane truss
(:func:`~mobilitylab.analysis.framework.maxwell_count`).  A planar mechanism of revolute joints in which every
body carries at least two pins *is* such a truss once every body is braced by
``2 k - 3`` bars between its ``k`` pins (:func:`~mobilitylab.analysis.framework.framework_from_mechanism`).
Counting ``sum k = m + j`` (a pin shared by ``p`` bodies is ``p - 1`` joints)
gives

.. math:: 2 j - 3 - b = 2 j - 3 - \\sum_\\text{bodies} (2 k - 3) = 3 (n - 1 - m) + m ,

which is Grübler's (4.2) with all ``f_i = 1`` and ``d = 0``.  The geometric
version is the Maxwell–Calladine rule ``mechanisms - self-stresses = 2 j - 3 - b``
(:func:`~mobilitylab.analysis.framework.framework_mobility`): ``F - d`` of the book.

Examples
--------
>>> from mobilitylab.analysis.framework import framework_from_mechanism, maxwell_count
>>> m = shaky_truss()
>>> m.n, m.m
(7, 9)
>>> from mobilitylab.analysis.grubler import grubler_of
>>> grubler_of(m), maxwell_count(framework_from_mechanism(m))
(0, 0)
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import register

#: Joint points of the shaky truss, except ``P36`` (computed by :func:`shaky_truss`).
TRUSS_POINTS: dict[str, tuple[float, float]] = {
    "P10": (0.0, 0.0), "P20": (2.6, -0.5), "P30": (5.0, 0.0),
    "P14": (1.4, 2.4), "P245": (2.3, 3.3), "P35": (4.5, 2.3), "P16": (1.4, 0.8),
}

#: The abscissa of ``P36`` on the line ``P16 P13``.
TRUSS_P36_X = 6.0


def _meet(a: Sequence[float], b: Sequence[float], c: Sequence[float], d: Sequence[float]) -> np.ndarray:
    """Homogeneous intersection of the lines ``ab`` and ``cd``."""
    h = lambda p: np.array([p[0], p[1], 1.0])  # noqa: E731
    return np.cross(np.cross(h(a), h(b)), np.cross(h(c), h(d)))


def truss_poles(points: dict[str, Sequence[float]] | None = None) -> dict[str, np.ndarray]:
    """The poles ``P12``, ``P23`` and ``P13`` of the truss without rod 6, constructed as in the book.

    ``P12`` = ``P10P20`` meets ``P14P24``; ``P23`` = ``P20P30`` meets ``P25P35``;
    ``P13`` = ``P10P30`` meets ``P12P23``.  Homogeneous coordinates (``w = 0`` at infinity).

    >>> p13 = truss_poles()["P13"]
    >>> [round(float(c), 3) + 0.0 for c in p13 / p13[2]]
    [-3.789, 0.0, 1.0]
    """
    P = dict(TRUSS_POINTS if points is None else points)
    p12 = _meet(P["P10"], P["P20"], P["P14"], P["P245"])
    p23 = _meet(P["P20"], P["P30"], P["P245"], P["P35"])
    h = lambda p: np.array([p[0], p[1], 1.0])  # noqa: E731
    p13 = np.cross(np.cross(h(P["P10"]), h(P["P30"])), np.cross(p12, p23))
    return {"P12": p12, "P23": p23, "P13": p13}


def shaky_p36(points: dict[str, Sequence[float]] | None = None, x: float = TRUSS_P36_X) -> np.ndarray:
    """The point of abscissa ``x`` on the line ``P16 P13``: where ``P36`` makes the truss shaky."""
    P = dict(TRUSS_POINTS if points is None else points)
    p16 = np.asarray(P["P16"], float)
    p13 = truss_poles(P)["P13"]
    if abs(p13[2]) < 1e-12 * np.linalg.norm(p13):
        d = p13[:2] / np.linalg.norm(p13[:2])            # P13 at infinity: the line is parallel to d
    else:
        d = p13[:2] / p13[2] - p16
    if abs(d[0]) < 1e-12:
        raise MechanismError("the line P16 P13 is vertical: choose P36 by y instead")
    return p16 + (x - p16[0]) / d[0] * d


def shaky_truss(offset: float = 0.0, points: dict[str, Sequence[float]] | None = None,
                rod6: bool = True) -> Mechanism:
    """The truss of Fig. 4.4a: 7 bodies, named ``'0'`` to ``'6'``, and 9 revolute joints.

    Parameters
    ----------
    offset
        Distance by which ``P36`` is moved off the line ``P16 P13``, at right
        angles to it (0: shaky, ``F = 1`` at this position only).
    points
        Joint points (default :data:`TRUSS_POINTS`); ``P36`` is always computed.
    rod6
        ``False`` gives Fig. 4.4b, the truss without rod 6 (``F = 1``).

    Returns
    -------
    Mechanism
        Joints named after their points (``'P245'`` is the pin shared by bodies 2, 4, 5).
    """
    P = {k: tuple(float(c) for c in v) for k, v in (TRUSS_POINTS if points is None else points).items()}
    missing = set(TRUSS_POINTS) - set(P)
    if missing:
        raise MechanismError(f"points: missing {sorted(missing)[0]!r}")
    p36 = shaky_p36(P)
    if offset:
        d = p36 - np.asarray(P["P16"])
        normal = np.array([-d[1], d[0]]) / np.linalg.norm(d)
        p36 = p36 + offset * normal
    joints = [
        Joint("R", ("0", "1"), name="P10", point=P["P10"]),
        Joint("R", ("0", "2"), name="P20", point=P["P20"]),
        Joint("R", ("0", "3"), name="P30", point=P["P30"]),
        Joint("R", ("1", "4"), name="P14", point=P["P14"]),
        Joint("R", ("2", "4", "5"), name="P245", point=P["P245"]),
        Joint("R", ("3", "5"), name="P35", point=P["P35"]),
    ]
    if rod6:
        joints += [Joint("R", ("1", "6"), name="P16", point=P["P16"]),
                   Joint("R", ("6", "3"), name="P36", point=tuple(p36))]
    name = "shaky truss" if not offset else "shaky truss, P36 moved"
    if not rod6:
        name = "shaky truss without rod 6"
    return Mechanism(joints, motion="planar", ground="0", name=name,
                     bodies=[str(k) for k in range(7 if rod6 else 6)])


@register("shaky truss", "Fig. 4.4a: 7 bodies, 9 revolute joints; P13 on the line P16-P36 (shaky)",
          {"grubler": 0, "generic": 0, "instantaneous": 1, "defect": 1, "finite": 0},
          "Sect. 4.2.2")
def _shaky_truss_entry() -> Mechanism:
    return shaky_truss()


@register("shaky truss, P36 moved", "the truss of Fig. 4.4a with P36 moved off the line P16-P13: rigid",
          {"grubler": 0, "generic": 0, "instantaneous": 0, "defect": 0, "finite": 0},
          "Sect. 4.2.2")
def _moved_truss_entry(offset: float = 0.3) -> Mechanism:
    return shaky_truss(offset=offset)


@register("shaky truss without rod 6", "Fig. 4.4b: the truss of Fig. 4.4a with rod 6 removed",
          {"grubler": 1, "generic": 1, "instantaneous": 1, "defect": 0, "finite": 1},
          "Sect. 4.2.2")
def _truss_without_rod6_entry() -> Mechanism:
    return shaky_truss(rod6=False)


# --------------------------------------------------------------------------- trusses


















