"""A platform on rods with ball joints at both ends (Fig. 4.2 of Wittenburg's *Kinematics*, Sect. 4.2.1).

Each rod keeps the distance of its two ball centres, so at first order it is
one constraint line (the rod axis): the platform moves with the twists
reciprocal to all rod axes, i.e. the linear complexes ``(a; b)`` of (4.6)
(:func:`mobilitylab.core.screws.linear_complex`).  Two models of the same device:

* :func:`platform_on_lines`: one ``lines`` joint between frame and platform
  (``n = 2``, ``m = 1``): ``f = 1 + d``.
* :func:`platform_on_rods`: the rods as bodies with spherical joints at both ends
  (``n = 7``, ``m = 10`` for five rods): Grübler's ``F' = 6 + d``, five of which
  are idle spins of the rods about their axes, so the platform has ``1 + d``.
  This model also has a finite motion (:mod:`mobilitylab.analysis.finite`).

Arrangements (:func:`platform_geometry`): ``'generic'`` (``d = 0``),
``'through point'`` (the five rod lines through one point, ``d = 2``),
``'two lines'`` (every rod line meets the same two skew lines, ``d = 1``),
``'complex'`` (six rods whose lines belong to one linear complex: shaky),
``'six generic'`` (six rods, rigid).

:func:`platform_step` solves the rod-length equations for a small finite
displacement, to compare with the screw of (4.6)–(4.7).

Examples
--------
>>> base, top = platform_geometry("generic")
>>> platform_complex(base, top).freedom
1
>>> platform_complex(*platform_geometry("through point")).defect
2
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import exp_twist
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.core.screws import (
    DEFAULT_RTOL,
    LinearComplex,
    ScrewAxis,
    linear_complex,
    screw_axis_from_twist,
)
from mobilitylab.mechanisms.catalogue import register

ARRANGEMENTS = ("generic", "through point", "two lines", "complex", "six generic")
"""Names accepted by :func:`platform_geometry`."""

#: Height of the platform's ball centres above the frame's (z = 0).
PLATFORM_HEIGHT = 1.5

#: The two skew lines of the ``'two lines'`` arrangement, as (point, direction).
TWO_LINES = ((np.array([0.0, 0.0, -2.0]), np.array([1.0, 0.0, 0.0])),
             (np.array([0.0, 0.0, 4.0]), np.array([0.0, 1.0, 0.0])))

#: The common point of the rod lines of the ``'through point'`` arrangement.
COMMON_POINT = np.array([0.1, -0.2, 3.0])

#: Axis point, direction and pitch of the complex of the ``'complex'`` arrangement.
COMPLEX_SCREW = (np.array([0.3, 0.2, 0.0]), np.array([0.0, 0.0, 1.0]), 0.4)


def _ring(k: int, radius: float, z: float, phase: float, rng: np.random.Generator, jitter: float) -> np.ndarray:
    ang = phase + 2 * np.pi * np.arange(k) / k + jitter * rng.normal(size=k)
    r = radius * (1 + 0.5 * jitter * rng.normal(size=k))
    return np.column_stack([r * np.cos(ang), r * np.sin(ang), np.full(k, z)])


def platform_geometry(arrangement: str = "generic", seed: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Ball centres on the frame (``base``, at ``z = 0``) and on the platform (``top``) for one arrangement.

    Parameters
    ----------
    arrangement
        One of :data:`ARRANGEMENTS`.
    seed
        Seed of the small random perturbations that keep the geometry generic
        apart from the special property asked for.

    Returns
    -------
    base, top
        ``(k, 3)`` arrays, ``k = 5`` rods (6 for ``'complex'`` and ``'six generic'``).
    """
    if arrangement not in ARRANGEMENTS:
        raise MechanismError(f"arrangement must be one of {', '.join(map(repr, ARRANGEMENTS))}, "
                             f"got {arrangement!r}")
    rng = np.random.default_rng(seed)
    h = PLATFORM_HEIGHT
    if arrangement == "generic" or arrangement == "six generic":
        k = 5 if arrangement == "generic" else 6
        base = _ring(k, 2.0, 0.0, 0.0, rng, 0.15)
        top = _ring(k, 1.0, h, 0.9, rng, 0.15)
        return base, top
    if arrangement == "through point":
        base = _ring(5, 2.0, 0.0, 0.0, rng, 0.15)
        s = h / COMMON_POINT[2]
        top = base + s * (COMMON_POINT - base)               # on the line from the base point to the common point
        return base, top
    if arrangement == "two lines":
        (p1, d1), (p2, d2) = TWO_LINES
        t1 = np.array([-2.5, -1.0, 0.5, 2.0, 3.0]) + 0.2 * rng.normal(size=5)
        t2 = np.array([2.0, -3.0, 3.5, -1.5, 0.5]) + 0.2 * rng.normal(size=5)
        base, top = [], []
        for a, b in zip(t1, t2):
            x1, x2 = p1 + a * d1, p2 + b * d2
            for z, out in ((0.0, base), (h, top)):
                out.append(x1 + (z - x1[2]) / (x2[2] - x1[2]) * (x2 - x1))
        return np.array(base), np.array(top)
    # 'complex': six rods perpendicular to the helices of one screw (the lines of its linear complex)
    c, e, p = COMPLEX_SCREW
    base = _ring(6, 2.0, 0.0, 0.0, rng, 0.15)
    wish = _ring(6, 1.0, h, 0.9, rng, 0.15) - base        # roughly where the rods should go
    top = []
    for b, d in zip(base, wish):
        tangent = np.cross(e, b - c) + p * e                 # velocity of the point b in the screw motion
        tangent /= np.linalg.norm(tangent)
        n = d - (d @ tangent) * tangent                      # perpendicular to the helix through b
        top.append(b + (h / n[2]) * n)
    return base, np.array(top)


def rod_lines(base: np.ndarray, top: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The rod axes as ``(point, direction)`` pairs (from the frame's ball to the platform's)."""
    base, top = check_rod_ends(base, top)
    return [(b, t - b) for b, t in zip(base, top)]


def check_rod_ends(base: Any, top: Any) -> tuple[np.ndarray, np.ndarray]:
    base = np.asarray(base, float)
    top = np.asarray(top, float)
    if base.ndim != 2 or base.shape[1] != 3 or base.shape != top.shape:
        raise MechanismError(f"base and top must be (k, 3) arrays of equal shape, got {base.shape} and {top.shape}")
    if not (np.all(np.isfinite(base)) and np.all(np.isfinite(top))):
        raise MechanismError("base and top must be finite")
    lengths = np.linalg.norm(top - base, axis=1)
    if np.any(lengths == 0):
        raise MechanismError(f"rod {int(np.argmin(lengths)) + 1} has zero length")
    return base, top


def platform_complex(base: np.ndarray, top: np.ndarray, rtol: float = DEFAULT_RTOL) -> LinearComplex:
    """The linear complexes ``(a; b)`` of (4.6) containing the rod axes; ``freedom`` is the platform's ``f``."""
    return linear_complex(rod_lines(base, top), rtol=rtol)


def platform_on_lines(base: np.ndarray, top: np.ndarray, name: str = "platform on rods (lines)") -> Mechanism:
    """Frame and platform joined by one ``lines`` joint: ``n = 2``, ``m = 1``, ``f = 6 - k`` nominally."""
    lines = [{"point": b.tolist(), "direction": d.tolist()} for b, d in rod_lines(base, top)]
    return Mechanism([Joint("lines", ("frame", "platform"), name="rods", lines=lines)], ground="frame", name=name)


def platform_on_rods(base: np.ndarray, top: np.ndarray, name: str = "platform on rods (bodies)") -> Mechanism:
    """The rods as bodies: ``frame -S- rod_i -S- platform`` for every rod (``n = k + 2``, ``m = 2 k``)."""
    base, top = check_rod_ends(base, top)
    joints = []
    for i, (b, t) in enumerate(zip(base, top), start=1):
        joints.append(Joint("S", ("frame", f"rod{i}"), name=f"B{i}", point=b.tolist()))
        joints.append(Joint("S", (f"rod{i}", "platform"), name=f"T{i}", point=t.tolist()))
    return Mechanism(joints, ground="frame", name=name)


@dataclass
class PlatformStep:
    """Result of :func:`platform_step`.

    Attributes
    ----------
    xi
        Exponential coordinates ``(omega, v)`` of the displacement found
        (``exp`` of this twist moves the platform).
    pose
        The 4 x 4 pose of the platform after the step.
    screw
        The screw axis and pitch of the finite displacement (of ``xi``).
    residual
        Largest rod-length error after the step.
    iterations
        Newton iterations used.
    """

    xi: np.ndarray
    pose: np.ndarray
    screw: ScrewAxis
    residual: float
    iterations: int


def platform_step(base: np.ndarray, top: np.ndarray, direction: Sequence[float], step: float,
                  tol: float = 1e-13, max_iter: int = 30) -> PlatformStep:
    """Move a five-rod platform a finite step, keeping every rod length: Newton's method on the rod equations.

    The unknown is the displacement ``xi`` (exponential coordinates, our twist
    convention); the equations are ``|exp(xi) t_i - b_i|^2 = l_i^2`` for the five
    rods and ``s . xi = step`` with ``s = direction / |direction|``, which fixes
    how far to go.

    Parameters
    ----------
    base, top
        Ball centres (five rods).
    direction
        A twist roughly along the motion (the screw of (4.6) is the natural choice).
    step
        Size of the step (radians, for a unit-rotation screw).
    tol
        Stop when the largest squared-length error (divided by the square of
        the platform size) is below this.
    max_iter
        Raise if not converged after this many iterations.

    Returns
    -------
    PlatformStep
    """
    base, top = check_rod_ends(base, top)
    if base.shape[0] != 5:
        raise MechanismError(f"platform_step needs exactly five rods (one degree of freedom), got {base.shape[0]}")
    s = np.asarray(direction, float)
    s = s / np.linalg.norm(s)
    L2 = np.sum((top - base) ** 2, axis=1)
    scale = max(1.0, float(np.max(np.linalg.norm(top, axis=1)))) ** 2
    xi = step * s

    def equations(x: np.ndarray) -> np.ndarray:
        T = exp_twist(x)
        moved = top @ T[:3, :3].T + T[:3, 3]
        return np.concatenate([(np.sum((moved - base) ** 2, axis=1) - L2) / scale, [s @ x - step]])

    for it in range(1, max_iter + 1):
        g = equations(xi)
        if np.max(np.abs(g)) < tol:
            break
        J = np.zeros((6, 6))
        h = 1e-7
        for k in range(6):
            e = np.zeros(6)
            e[k] = h
            J[:, k] = (equations(xi + e) - equations(xi - e)) / (2 * h)
        xi = xi - np.linalg.solve(J, g)
    else:
        raise MechanismError(f"platform_step did not converge in {max_iter} iterations (step too large?)")
    T = exp_twist(xi)
    moved = top @ T[:3, :3].T + T[:3, 3]
    res = float(np.max(np.abs(np.linalg.norm(moved - base, axis=1) - np.sqrt(L2))))
    return PlatformStep(xi=xi, pose=T, screw=screw_axis_from_twist(xi), residual=res, iterations=it)




# --------------------------------------------------------------------------- wheel suspension (Fig. 4.3)
def wheel_suspension_geometry() -> dict[str, Any]:
    """A schematic five-link wheel suspension (after Fig. 4.3): car-body balls, carrier balls, wheel.

    The wheel carrier (the platform) holds the wheel hub; four links locate it,
    the fifth is the steering tie rod whose car-body ball is moved by the
    steering gear (held fixed here).  Units: metres, ``x`` forward, ``y`` to the
    left (outboard), ``z`` up.

    Returns
    -------
    dict
        ``body`` and ``carrier`` ``(5, 3)`` arrays, ``names`` of the rods,
        ``hub`` centre, ``wheel_radius`` and ``wheel_axis``.
    """
    carrier = np.array([[0.08, 0.70, 0.52], [-0.10, 0.70, 0.50],     # upper links
                        [0.14, 0.72, 0.12], [-0.16, 0.73, 0.10],     # lower links
                        [-0.15, 0.70, 0.30]])                        # tie rod
    body = np.array([[0.30, 0.28, 0.55], [-0.25, 0.30, 0.47],
                     [0.40, 0.22, 0.15], [-0.05, 0.18, 0.06],
                     [-0.17, 0.25, 0.28]])
    return {"body": body, "carrier": carrier,
            "names": ["upper front link", "upper rear link", "lower front link", "lower rear link", "tie rod"],
            "hub": np.array([0.0, 0.80, 0.30]), "wheel_radius": 0.31, "wheel_axis": np.array([0.0, 1.0, 0.0])}




# --------------------------------------------------------------------------- catalogue
@register("five-rod platform", "Fig. 4.2: platform on five generic rods, rods counted as bodies (n = 7, m = 10)",
          {"grubler": 6, "generic": 6, "instantaneous": 6, "defect": 0, "idle": 5, "finite": 6},
          "Sect. 4.2.1: F' = 6 + d, platform F = F' - 5 = 1 + d")
def five_rod_platform(arrangement: str = "generic") -> Mechanism:
    return platform_on_rods(*platform_geometry(arrangement), name=f"five-rod platform ({arrangement})")


register("five-rod platform, rods through one point", "the five rod axes pass through one point: d = 2",
         {"grubler": 6, "generic": 6, "instantaneous": 8, "defect": 2, "idle": 5}, "Sect. 4.2.1",
         params={"arrangement": "through point"})(five_rod_platform)
register("five-rod platform, rods meeting two lines", "every rod axis meets the same two skew lines: d = 1",
         {"grubler": 6, "generic": 6, "instantaneous": 7, "defect": 1, "idle": 5}, "Sect. 4.2.1 (computed)",
         params={"arrangement": "two lines"})(five_rod_platform)


@register("six-rod platform in a linear complex",
          "six rods whose axes belong to one linear complex: the platform is shaky (F = 1 at this position only)",
          {"grubler": 6, "generic": 6, "instantaneous": 7, "defect": 1, "idle": 6, "finite": 6},
          "Sect. 4.2.1, last paragraph")
def six_rod_platform_complex() -> Mechanism:
    return platform_on_rods(*platform_geometry("complex"), name="six-rod platform in a linear complex")
