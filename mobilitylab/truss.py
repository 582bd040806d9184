"""The shaky truss of Sect. 4.2.2 and the count for statical determinacy of trusses.

The mechanism of Fig. 4.4a of Wittenburg's *Kinematics*: a planar system of
``n = 7`` bodies and ``m = 9`` revolute joints.  Bodies 1, 2 and 3 are pinned
to the fixed body 0; rods 4 and 5 meet body 2 in one pin shared by the three
bodies 2, 4, 5 (two joints); rod 4 goes to body 1, rod 5 to body 3, and rod 6
joins bodies 1 and 3.  Grübler's formula (4.2) gives ``F = d``.  Without rod 6
the system has ``F = 1``, and rod 6 is a dependent constraint (``d = 1``)
exactly when the pole ``P_13`` lies on the line through the ends ``P_16`` and
``P_36`` of rod 6 (the three-centre theorem; :mod:`mobilitylab.poles`).
:func:`shaky_truss` places ``P_36`` on that line (``offset = 0``) or off it.

Trusses and Grübler's formula
-----------------------------
A pin-jointed truss with ``j`` pins and ``b`` bars is statically determinate
and rigid only if Maxwell's count holds: ``b = 2 j - 3`` for a free plane truss
(:func:`maxwell_count`).  A planar mechanism of revolute joints in which every
body carries at least two pins *is* such a truss once every body is braced by
``2 k - 3`` bars between its ``k`` pins (:func:`framework_from_mechanism`).
Counting ``sum k = m + j`` (a pin shared by ``p`` bodies is ``p - 1`` joints)
gives

.. math:: 2 j - 3 - b = 2 j - 3 - \\sum_\\text{bodies} (2 k - 3) = 3 (n - 1 - m) + m ,

which is Grübler's (4.2) with all ``f_i = 1`` and ``d = 0``.  The geometric
version is the Maxwell–Calladine rule ``mechanisms - self-stresses = 2 j - 3 - b``
(:func:`framework_mobility`): ``F - d`` of the book.

Examples
--------
>>> m = shaky_truss()
>>> m.n, m.m
(7, 9)
>>> from mobilitylab.grubler import grubler_of
>>> grubler_of(m), maxwell_count(framework_from_mechanism(m))
(0, 0)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .catalogue import register
from .errors import MechanismError
from .instantaneous import DEFAULT_RTOL, numerical_rank
from .model import Joint, Mechanism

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
def maxwell_count(framework: "Framework | None" = None, *, pins: int | None = None, bars: int | None = None,
                  supports: int | None = None) -> int:
    """Maxwell's count ``2 j - 3 - b`` of a plane truss (``2 j - b - r`` with ``r`` support reactions).

    Zero is necessary for a statically determinate, rigid truss; positive
    means a mechanism, negative redundant bars.  The geometry can still spoil
    it: see :func:`framework_mobility`.

    >>> maxwell_count(pins=3, bars=3)          # a triangle
    0
    >>> maxwell_count(pins=4, bars=4)          # a four-bar quadrilateral
    1
    >>> maxwell_count(pins=4, bars=5, supports=3)
    0
    """
    if framework is not None:
        pins, bars = framework.nodes.shape[0], len(framework.bars)
    if pins is None or bars is None:
        raise MechanismError("maxwell_count needs a framework, or pins and bars")
    if supports is None:
        return 2 * pins - 3 - bars
    return 2 * pins - bars - supports


@dataclass
class Framework:
    """A plane bar-and-joint framework.

    Attributes
    ----------
    nodes
        ``(j, 2)`` pin positions.
    node_names
        Joint name for every pin.
    bars
        Pairs of node indices.
    bar_bodies
        The body each bar braces (bars of one body keep it rigid).
    """

    nodes: np.ndarray
    node_names: list[str]
    bars: list[tuple[int, int]]
    bar_bodies: list[str]


def framework_from_mechanism(mechanism: Mechanism) -> Framework:
    """The truss of a planar revolute mechanism: one node per pin, ``2 k - 3`` bars per body of ``k`` pins.

    The bars of a body form its largest pin triangle plus two bars from every
    further pin to the two triangle corners that make the largest triangle
    with it (rigid, because three or more pins of one body must not all be
    collinear).

    Raises
    ------
    mobilitylab.errors.MechanismError
        For non-planar mechanisms, joints other than ``R``, a body with fewer than two pins, or a
        body with three or more collinear pins (tolerance ``1e-9`` relative to its size).
    """
    if mechanism.motion != "planar":
        raise MechanismError(f"a truss needs a planar mechanism, this one is {mechanism.motion}")
    names, pts = [], []
    pins_of: dict[str, list[int]] = {b: [] for b in mechanism.bodies}
    for idx, j in enumerate(mechanism.joints):
        if j.type != "R" or j.point is None:
            raise MechanismError(f"joint {j.name or idx + 1!r}: a truss has only revolute pins with a 'point'")
        names.append(j.name or f"#{idx + 1}")
        pts.append([float(j.point[0]), float(j.point[1])])
        for b in j.bodies:
            pins_of[b].append(idx)
    bars, owners = [], []
    for body, pins in pins_of.items():
        if len(pins) < 2:
            raise MechanismError(f"body {body!r} has {len(pins)} pin(s); a truss member needs at least 2")
        if len(pins) >= 3:
            P = np.array([pts[i] for i in pins])
            spread = P[1:] - P[0]
            size = float(np.max(np.linalg.norm(spread, axis=1)))
            if np.linalg.svd(spread, compute_uv=False)[1] <= 1e-9 * size:
                raise MechanismError(f"body {body!r}: its {len(pins)} pins are collinear, so bars between them "
                                     f"cannot brace it (the truss would be flexible where the body is not)")
        for i, k in _bracing(np.array([pts[i] for i in pins])):
            bars.append((pins[i], pins[k]))
            owners.append(body)
    return Framework(np.array(pts), names, bars, owners)


def _area2(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    return abs(float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])))


def _bracing(P: np.ndarray) -> list[tuple[int, int]]:
    """``2 k - 3`` bars that brace ``k`` pins rigidly: the largest triangle, then two bars from every
    further pin to the two triangle corners that make the largest triangle with it."""
    k = len(P)
    if k == 2:
        return [(0, 1)]
    best = max(((a, b, c) for a in range(k) for b in range(a + 1, k) for c in range(b + 1, k)),
               key=lambda t: _area2(*P[list(t)]))
    bars = [(best[0], best[1]), (best[1], best[2]), (best[0], best[2])]
    for q in range(k):
        if q in best:
            continue
        a, b = max(((best[0], best[1]), (best[1], best[2]), (best[0], best[2])),
                   key=lambda e: _area2(P[q], P[e[0]], P[e[1]]))
        bars += [(a, q), (b, q)]
    return bars


def rigidity_matrix(framework: Framework) -> np.ndarray:
    """``b x 2j`` matrix of the bar-length rates: row ``(i, k)`` has ``p_i - p_k`` at node ``i``, ``p_k - p_i`` at ``k``.

    >>> F = Framework(np.array([[0, 0], [1, 0], [0, 1.0]]), ["a", "b", "c"], [(0, 1), (1, 2), (0, 2)], ["x"] * 3)
    >>> rigidity_matrix(F).shape
    (3, 6)
    """
    X = framework.nodes
    R = np.zeros((len(framework.bars), 2 * X.shape[0]))
    for r, (i, k) in enumerate(framework.bars):
        d = X[i] - X[k]
        R[r, 2 * i:2 * i + 2] = d
        R[r, 2 * k:2 * k + 2] = -d
    return R


@dataclass
class FrameworkResult:
    """Result of :func:`framework_mobility`.

    ``mechanisms - self_stresses == maxwell`` always (Maxwell–Calladine).
    ``stresses`` holds one array of bar forces per self-stress (tension positive,
    scaled so that the largest magnitude is 1; the overall sign is arbitrary).
    """

    maxwell: int
    rank: int
    mechanisms: int
    self_stresses: int
    stresses: list[np.ndarray]


def framework_mobility(framework: Framework, rtol: float = DEFAULT_RTOL) -> FrameworkResult:
    """Infinitesimal mechanisms ``2 j - 3 - rank`` and self-stresses ``b - rank`` of a plane truss.

    The rigidity matrix is scaled by the largest node distance from the
    centroid, so the rank decision (singular values above ``rtol * s_max``)
    does not depend on units.

    >>> r = framework_mobility(framework_from_mechanism(shaky_truss()))
    >>> r.maxwell, r.mechanisms, r.self_stresses
    (0, 1, 1)
    """
    X = framework.nodes
    L = float(np.max(np.linalg.norm(X - X.mean(axis=0), axis=1))) or 1.0
    R = rigidity_matrix(framework) / L
    rank = numerical_rank(R, rtol)
    stresses = []
    if len(framework.bars) > rank:
        U, s, _ = np.linalg.svd(R)
        for y in U[:, rank:].T:
            # y^T R = 0: at every node i, sum_r y_r (p_i - p_k) = 0, so y_r is a force density and a
            # positive y_r pulls node i towards node k (tension).
            lengths = np.array([np.linalg.norm(X[i] - X[k]) for i, k in framework.bars])
            force = y * lengths                   # force = force density times bar length
            stresses.append(force / np.max(np.abs(force)))
    return FrameworkResult(maxwell=maxwell_count(framework), rank=rank, mechanisms=2 * X.shape[0] - 3 - rank,
                           self_stresses=len(framework.bars) - rank, stresses=stresses)


def rod_forces(mechanism: Mechanism, stress: dict[str, np.ndarray], rods: Sequence[str] | None = None) -> dict[str, float]:
    """Axial forces in the two-pin bodies (rods) for a self-stress of the rank analysis.

    Parameters
    ----------
    mechanism
        A planar revolute mechanism.
    stress
        One entry of ``InstantaneousResult.self_stresses`` (:mod:`mobilitylab.instantaneous`)
        (joint label -> wrench ``(fx, fy, moment)``).
    rods
        Bodies to report (default: every non-fixed body with exactly two pins).

    Returns
    -------
    dict
        Rod -> axial force, positive for tension (the pins pull the rod
        apart), in the units of ``stress`` (its overall sign is arbitrary).

    Notes
    -----
    The wrench of pair joint ``(a, b)`` is taken as the load on body ``b``
    (and its opposite on ``a``); every body is then in equilibrium, which the
    tests check.  For a rod the load at each pin lies along the rod.
    """
    pairs_of: dict[str, list[int]] = {b: [] for b in mechanism.bodies}
    for k, p in enumerate(mechanism.pairs):
        pairs_of[p.a].append(k)
        pairs_of[p.b].append(k)
    if rods is None:
        rods = [b for b in mechanism.bodies if b != mechanism.ground
                and len({mechanism.pairs[k].index for k in pairs_of[b]}) == 2]
    out = {}
    for rod in rods:
        ks = pairs_of[rod]
        pins = sorted({mechanism.pairs[k].index for k in ks})
        if len(pins) != 2:
            raise MechanismError(f"body {rod!r} is not a rod with two pins")
        ends = [np.asarray(mechanism.joints[i].point, float) for i in pins]
        axis = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
        # self-stresses are keyed by joint label, which a pin shared by three or more bodies gives to
        # all of its pairs: read the load at an end whose pin joins only two bodies
        use = [e for e, i in enumerate(pins) if len(mechanism.joints[i].bodies) == 2]
        if not use:
            raise MechanismError(f"rod {rod!r}: both pins are shared by three or more bodies, so the "
                                 f"self-stress (keyed by joint label) does not tell its pairs apart")
        e = use[0]
        k0 = next(k for k in ks if mechanism.pairs[k].index == pins[e])
        p = mechanism.pairs[k0]
        w = np.asarray(stress[p.label], float)
        force = w[:2] if p.b == rod else -w[:2]          # load on the rod at this end
        outward = -axis if e == 0 else axis              # from the other end towards this one
        out[rod] = float(force @ outward)                # pulling away from the other end = tension
    return out


def draw_rod_forces(mechanism: Mechanism, forces: dict[str, float], ax=None, *, mechanism_drawing: bool = True,
                    width: float = 6.0):
    """Draw the axial forces of :func:`rod_forces` on the mechanism: red for tension, blue for compression.

    Line widths are proportional to ``|force|`` (the largest gets ``width``
    points); every rod is labelled with its force.  Returns the axes; the
    force lines have ``gid`` ``'force:<rod>'``.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 5))
    if mechanism_drawing:
        from .drawing import draw_planar_mechanism
        draw_planar_mechanism(mechanism, ax=ax, labels=False)
    big = max((abs(f) for f in forces.values()), default=1.0) or 1.0
    pins: dict[str, list[np.ndarray]] = {}
    for j in mechanism.joints:
        for b in j.bodies:
            pins.setdefault(b, []).append(np.asarray(j.point, float))
    for rod, f in forces.items():
        if len(pins.get(rod, [])) != 2:
            raise MechanismError(f"body {rod!r} is not a rod with two pins")
        a, b = pins[rod]
        colour = "#D55E00" if f > 0 else "#0072B2"
        ax.plot([a[0], b[0]], [a[1], b[1]], color=colour, lw=max(1.0, width * abs(f) / big), alpha=0.8,
                solid_capstyle="round", gid=f"force:{rod}", zorder=4)
        mid = 0.5 * (a + b)
        kind = "tension" if f > 0 else "compression"
        normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
        ax.annotate(f"{rod}: {f:+.2f} ({kind})", mid, textcoords="offset points", xytext=tuple(14 * normal),
                    fontsize=8, color=colour, ha="center", va="center",
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    ax.set_aspect("equal")
    return ax
