"""Bar frameworks: Maxwell's count, the rigidity matrix and rod forces.

A planar mechanism of revolute joints in which every body carries at least two
pins is a pin-jointed truss once each body is braced by ``2 k - 3`` bars between
its ``k`` pins (:func:`framework_from_mechanism`).  Maxwell's count
``2 j - 3 - b`` (:func:`maxwell_count`) is then Grübler's (4.2), and the
Maxwell–Calladine rule ``mechanisms - self-stresses = 2 j - 3 - b``
(:func:`framework_mobility`) is its geometric version, ``F - d`` in the book's
notation.  :func:`rod_forces` turns a self-stress of the loop equations into
the axial forces of two-pin bodies (rods).

>>> from mobilitylab.mechanisms.truss import shaky_truss
>>> maxwell_count(framework_from_mechanism(shaky_truss()))
0
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import DEFAULT_RTOL, numerical_rank
from mobilitylab.core.model import Mechanism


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
    mobilitylab.core.errors.MechanismError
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
    """``b x 2j`` matrix of the bar-length rates.

    Row ``(i, k)`` has ``p_i - p_k`` at node ``i`` and ``p_k - p_i`` at ``k``.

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

    >>> from mobilitylab.mechanisms.truss import shaky_truss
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


def rod_forces(mechanism: Mechanism, stress: dict[str, np.ndarray],
               rods: Sequence[str] | None = None) -> dict[str, float]:
    """Axial forces in the two-pin bodies (rods) for a self-stress of the rank analysis.

    Parameters
    ----------
    mechanism
        A planar revolute mechanism.
    stress
        One entry of ``InstantaneousResult.self_stresses`` (:mod:`mobilitylab.analysis.instantaneous`)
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


