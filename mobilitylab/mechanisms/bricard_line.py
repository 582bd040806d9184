"""The line-symmetric Bricard mechanism of Sect. 4.2.5 (Wittenburg, *Kinematics*, Figs. 4.8-4.10).

Six identical bodies ``0 .. 5`` (body 0 fixed) form a closed chain of six
revolute joints; the two joint axes of every body are orthogonal and
intersect.  In the reference position (all angles zero, Fig. 4.8) the axes
are edges of a unit cube and all body bases ``e^i`` are parallel.

Conventions (the book's, eq. (4.28))
------------------------------------
* ``e^i = A_i e^(i-1)``; joint ``i`` carries the basis vector ``e_1`` (joints
  1, 3), ``e_3`` (joints 2, 5) or ``e_2`` (joints 4, 6) of its bodies
  (``AXIS_BASIS``);
* ``phi_1, phi_2, phi_4`` are right-handed, ``phi_3, phi_5, phi_6``
  left-handed about that basis vector (``HANDEDNESS``);
* the corner of body ``i`` (where its two axes meet) is ``Q_i``; the closure
  (4.26) walks ``Q_0 -> Q_1 -> ... -> Q_5 -> Q_0`` along unit edges,
  ``Q_i - Q_(i-1) = sign * e^(i-1)_a`` (``EDGE_TERMS``).

In a ``ChainConfiguration`` (``mobilitylab.mechanisms.chains``) every joint angle is
right-handed about ``axes[k]``; the left-handed joints therefore get the
reversed basis vector as axis, so that ``config.angles`` are the book's
``phi_i`` exactly.  Joint ``i`` passes through ``Q_(i-1)`` (``points[i-1]``).

Tolerances
----------
``REAL_TOL`` decides whether the square root of (4.37) is real (a
negative radicand above ``-REAL_TOL`` is taken as zero, at the bounds);
``SINGULAR_TOL`` is the smallest ``|1 - c1 s2|`` for which (4.34) is used
(below it, at ``phi1 = 0`` on branch 1 and ``phi1 = pi`` on branch 2, the
angle ``phi3`` is taken from (4.38)).  Closure residuals of solved
configurations are of order ``1e-15``.

Examples
--------
>>> cfg = solve(0.3, branch=2)
>>> bool(closure_error(cfg.angles) < 1e-12)
True
>>> from mobilitylab.analysis.report import analyze
>>> r = analyze(mechanism(0.3, 2), only=["grubler", "instantaneous"])
>>> r["grubler"], r["instantaneous"], r["defect"]
(0, 1, 1)
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism
from mobilitylab.mechanisms.catalogue import register
from mobilitylab.mechanisms.chains import ChainConfiguration, plate_collisions, to_mechanism

__all__ = [
    "AXIS_BASIS", "HANDEDNESS", "EDGE_TERMS", "PHI1_MIN", "PHI1_MAX", "PHI2_AT_BOUNDS",
    "SECOND_CONFIGURATION", "RIGID_POSITION", "book_matrix", "radicand", "phi2_branch", "phi3_from",
    "joint_angles", "closure_residual", "closure_error", "configuration", "solve", "mechanism", "phi2_rate",
    "symmetry_line", "symmetry_error", "reversed_residual", "reversed_configuration", "rigid_positions",
    "continue_motion", "body_plates", "collisions",
]

AXIS_BASIS = (0, 2, 0, 1, 2, 1)
"""Index (0-based) of the basis vector along joint ``i = 1..6`` (e1, e3, e1, e2, e3, e2)."""

HANDEDNESS = (1, 1, -1, 1, -1, -1)
"""+1 where the book's ``phi_i`` is right-handed about that basis vector, -1 where left-handed."""

EDGE_TERMS = ((0, 1), (2, 1), (0, -1), (1, -1), (2, -1), (1, 1))
"""Terms of (4.26); body ``i`` contributes ``sign * e^i_a`` (basis index ``a``, sign)."""

REAL_TOL = 1e-12
"""Radicands of (4.37) in ``[-REAL_TOL, 0)`` are taken as 0 (phi1 at a bound)."""

SINGULAR_TOL = 1e-9
"""Below this ``|1 - c1 s2|`` (4.34) is 0/0 and phi3 comes from (4.38)."""

PHI1_MIN = float(np.arcsin((1 - np.sqrt(3)) / 2))
"""Lower bound of phi1 in radians (about -21.47 deg), where ``s1 = (1 - sqrt 3) / 2``."""

PHI1_MAX = float(np.pi - PHI1_MIN)
"""Upper bound of phi1 (radians, about 201.47 deg)."""

PHI2_AT_BOUNDS = float(np.arccos(np.sqrt(3) - 1))
"""``|phi2|`` at the bounds (about 42.94 deg), where ``c2 = sqrt 3 - 1``."""

SECOND_CONFIGURATION = np.radians([0.0, 90.0, -90.0, 0.0, 90.0, 90.0])
"""The book's angles of Fig. 4.10a (phi1 = phi4 = 0, phi3 = -pi/2, phi2 = phi5 = phi6 = pi/2)."""


# --------------------------------------------------------------------------- the book's matrices
def book_matrix(i: int, phi: float) -> np.ndarray:
    """The matrix ``A_i`` of (4.28) (``e^i = A_i e^(i-1)``, body 0 = body 6).

    >>> np.round(book_matrix(2, np.pi / 2), 12)
    array([[ 0.,  1.,  0.],
           [-1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    if i not in range(1, 7):
        raise MechanismError(f"joint number must be 1..6, got {i!r}")
    c, s = np.cos(phi), np.sin(phi)
    a = AXIS_BASIS[i - 1]
    h = HANDEDNESS[i - 1]
    # right-handed rotation by h*phi about basis vector a, as a change of basis
    b, d = (a + 1) % 3, (a + 2) % 3
    M = np.eye(3)
    M[b, b] = M[d, d] = c
    M[b, d] = h * s
    M[d, b] = -h * s
    return M


def _reversal(i: int) -> np.ndarray:
    """Half-turn about the basis vector after joint ``i``'s own: it reverses the joint axis."""
    a = AXIS_BASIS[i - 1]
    F = -np.eye(3)
    F[(a + 1) % 3, (a + 1) % 3] = 1.0
    return F


def _frames(phi: Sequence[float], reversed_joint: int | None = None
            ) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """Body rotations (columns = basis of body i in the fixed frame), corners, loop rotation."""
    phi = np.asarray(phi, float)
    if phi.shape != (6,):
        raise MechanismError(f"need 6 joint angles, got shape {phi.shape}")
    M = np.eye(3)
    rots = [np.eye(3)]
    corners = [np.zeros(3)]
    for i in range(1, 7):
        A = book_matrix(i, phi[i - 1])
        if reversed_joint == i:
            A = A @ _reversal(i)
        a, sign = EDGE_TERMS[i - 1]
        step = 0.0 if reversed_joint == i else sign * rots[-1][:, a]
        M = A @ M
        if i < 6:
            rots.append(M.T.copy())
            corners.append(corners[-1] + step)
        else:
            closing = corners[-1] + step
    return rots, np.array(corners), np.concatenate([(M - np.eye(3)).ravel(), closing])


def closure_residual(phi: Sequence[float], reversed_joint: int | None = None) -> np.ndarray:
    """The 12 loop-closure residuals: ``A_6 ... A_1 - I`` (9, from (4.27)) and (4.26) (3).

    With ``reversed_joint = j`` joint ``j`` is re-closed with its axis reversed
    (see :func:`reversed_residual`).

    >>> float(np.abs(closure_residual(np.zeros(6))).max())
    0.0
    """
    return _frames(phi, reversed_joint)[2]


def closure_error(phi: Sequence[float], reversed_joint: int | None = None) -> float:
    """Largest absolute closure residual (0 for an assembled configuration).

    >>> closure_error(SECOND_CONFIGURATION) < 1e-15
    True
    """
    return float(np.abs(closure_residual(phi, reversed_joint)).max())


# --------------------------------------------------------------------------- the solution (4.30)-(4.38)
def radicand(phi1: float) -> float:
    """``1 + 2 s1 (1 - s1)``, the radicand of (4.37); negative where the mechanism cannot be assembled.

    >>> round(radicand(PHI1_MIN), 12)
    0.0
    """
    s1 = np.sin(phi1)
    return float(1 + 2 * s1 * (1 - s1))


def phi2_branch(phi1: float, branch: int) -> float:
    """phi2 on assembly branch ``k = branch`` from (4.37) (radians).

    Raises
    ------
    mobilitylab.core.errors.MechanismError
        If ``branch`` is not 1 or 2, or if phi1 lies outside
        ``[PHI1_MIN, PHI1_MAX]`` (mod 2 pi), where phi2 is not real.

    Examples
    --------
    >>> [round(float(np.degrees(phi2_branch(0.0, k))), 9) for k in (1, 2)]
    [90.0, 0.0]
    """
    if branch not in (1, 2):
        raise MechanismError(f"assembly branch must be 1 or 2, got {branch!r}")
    r = radicand(phi1)
    if r < -REAL_TOL:
        raise MechanismError(f"phi1 = {np.degrees(phi1):.2f} deg is outside "
                             f"[{np.degrees(PHI1_MIN):.2f}, {np.degrees(PHI1_MAX):.2f}] deg: "
                             "phi2 is not real, the chain cannot be assembled")
    root = np.sqrt(max(r, 0.0))
    s1, c1 = np.sin(phi1), np.cos(phi1)
    sign = (-1) ** branch
    c2 = (1 - s1 + sign * c1 * root) / (1 + c1 ** 2)
    s2 = (c1 * (1 - s1) - sign * root) / (1 + c1 ** 2)
    return float(np.arctan2(s2, c2))


def phi3_from(phi1: float, phi2: float, other_phi2: float | None = None) -> float:
    """phi3 from (4.34); where ``1 - c1 s2`` vanishes, from (4.38) with the other branch's phi2.

    >>> round(float(np.degrees(phi3_from(np.radians(30), phi2_branch(np.radians(30), 2)))), 3)
    18.686
    """
    s1, c1, s2, c2 = np.sin(phi1), np.cos(phi1), np.sin(phi2), np.cos(phi2)
    den = 1 - c1 * s2
    if abs(den) > SINGULAR_TOL:
        return float(np.arctan2(s1 * c2 / den, (c1 - s2) / den))
    if other_phi2 is None:
        raise MechanismError("(4.34) is 0/0 here (1 - c1 s2 = 0): pass the other branch's phi2 for (4.38)")
    return float(other_phi2 - np.pi / 2)


def joint_angles(phi1: float, branch: int = 2) -> np.ndarray:
    """All six joint angles (radians) at ``phi1`` on ``branch``: (4.37), (4.34)/(4.38), (4.32).

    >>> (np.round(np.degrees(joint_angles(0.0, 1)), 9) + 0.0).tolist()
    [0.0, 90.0, -90.0, 0.0, 90.0, 90.0]
    """
    phi2 = phi2_branch(phi1, branch)
    phi3 = phi3_from(phi1, phi2, phi2_branch(phi1, 3 - branch))
    return np.array([phi1, phi2, phi3, -phi1, phi2, -phi3], float)


def phi2_rate(phi1: float, branch: int, form: str = "closed") -> float:
    """``d phi2 / d phi1`` on ``branch``, (4.39): ``form="ratio"`` (first line) or ``"closed"`` (second).

    >>> a, b = phi2_rate(0.4, 1, "ratio"), phi2_rate(0.4, 1, "closed")
    >>> bool(abs(a - b) < 1e-12)
    True
    """
    s1, c1 = np.sin(phi1), np.cos(phi1)
    if form == "ratio":
        p2 = phi2_branch(phi1, branch)
        s2, c2 = np.sin(p2), np.cos(p2)
        return float((s1 * s2 - c1) / (c1 * c2 - s2))
    if form == "closed":
        root = np.sqrt(radicand(phi1))
        return float(-((-1) ** branch * c1 * (2 - s1) + s1 * root) / ((1 + c1 ** 2) * root))
    raise MechanismError(f"form must be 'ratio' or 'closed', got {form!r}")


# --------------------------------------------------------------------------- configurations
def configuration(phi: Sequence[float], *, reversed_joint: int | None = None, name: str = "",
                  check: float | None = 1e-9, info: dict[str, Any] | None = None) -> ChainConfiguration:
    """The chain at joint angles ``phi`` (the book's phi_1..phi_6, radians).

    Parameters
    ----------
    phi
        Six joint angles.
    reversed_joint
        Joint re-closed with reversed axis orientation (Fig. 4.10b), or None.
    name
        Name of the configuration.
    check
        If not None, raise :class:`~mobilitylab.core.errors.MechanismError` when :func:`closure_error`
        exceeds it (the angles do not close the loop).
    info
        Extra data stored in ``config.info``.

    Examples
    --------
    >>> configuration(np.zeros(6)).points[:3].tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0]]
    """
    rots, corners, res = _frames(phi, reversed_joint)
    err = float(np.abs(res).max())
    if check is not None and err > check:
        raise MechanismError(f"these joint angles do not close the loop (closure error {err:.3g} > {check:g})")
    axes = np.array([HANDEDNESS[i] * rots[i][:, AXIS_BASIS[i]] for i in range(6)])
    # with a reversed joint its angle is no longer a rotation about the axis: ``angles`` keeps the
    # book's phi and ``info["reversed_joint"]`` records the reversal
    data = {"closure_error": err, "reversed_joint": reversed_joint, **(info or {})}
    return ChainConfiguration(np.asarray(phi, float), np.array(rots), axes, corners.copy(),
                              name=name or "line-symmetric Bricard mechanism", info=data)


def solve(phi1: float, branch: int = 2) -> ChainConfiguration:
    """The assembled chain at ``phi1`` (radians) on branch ``k = 1, 2`` of (4.37).

    Branch 2 holds the cube position of Fig. 4.8 at phi1 = 0, branch 1 the
    second configuration of Fig. 4.10a.

    Raises
    ------
    mobilitylab.core.errors.MechanismError
        Outside ``[PHI1_MIN, PHI1_MAX]``: "cannot be assembled".
    """
    return configuration(joint_angles(phi1, branch), info={"branch": branch, "phi1": float(phi1)},
                         name=f"line-symmetric Bricard mechanism (branch {branch})")


def mechanism(phi1: float = 0.3, branch: int = 2) -> Mechanism:
    """The mechanism (six R joints, body 0 fixed) at ``phi1`` on ``branch``.

    Give it to :func:`~mobilitylab.analysis.report.analyze`.
    """
    return to_mechanism(solve(phi1, branch))


# --------------------------------------------------------------------------- line symmetry
def symmetry_line(config: ChainConfiguration) -> tuple[np.ndarray, np.ndarray]:
    """Point and unit direction of the line whose half-turn should carry corner ``Q_i`` to ``Q_(i+3)``.

    The midpoints of ``Q_i Q_(i+3)`` lie on the line and the line is
    orthogonal to every ``Q_(i+3) - Q_i``.

    In the cube position it is the diagonal of the bottom square through P,
    lifted by half an edge (Sect. 4.2.5):

    >>> p, d = symmetry_line(configuration(np.zeros(6)))
    >>> (np.round(np.abs(d), 12) == np.round(np.sqrt(0.5), 12)).tolist()
    [True, True, False]
    >>> float(np.round(np.linalg.norm(np.cross(p - [0, 0, 0.5], d)), 12))
    0.0
    """
    Q = config.points
    diffs = np.array([Q[i + 3] - Q[i] for i in range(3)])
    mids = np.array([(Q[i + 3] + Q[i]) / 2 for i in range(3)])
    _, _, vt = np.linalg.svd(diffs)
    d = vt[-1]
    return mids.mean(axis=0), d / np.linalg.norm(d)


def symmetry_error(config: ChainConfiguration) -> float:
    """How far the half-turn about :func:`symmetry_line` is from carrying axis ``i`` onto axis ``i+3``.

    The largest of: the distances of the images of the corners ``Q_i`` from
    ``Q_(i+3)`` (both ways) and the angles (radians) between the image of axis
    ``i`` and the line of axis ``i+3``.  Zero for a line-symmetric chain.

    >>> symmetry_error(solve(1.0, 1)) < 1e-12
    True
    """
    c, d = symmetry_line(config)
    R = 2 * np.outer(d, d) - np.eye(3)
    worst = 0.0
    for i in range(6):
        j = (i + 3) % 6
        worst = max(worst, float(np.linalg.norm(c + R @ (config.points[i] - c) - config.points[j])))
        u = R @ config.axes[i]
        worst = max(worst, float(np.linalg.norm(np.cross(u, config.axes[j]))))
    return worst


# --------------------------------------------------------------------------- re-closing reversed (Fig. 4.10b)
def reversed_residual(phi: Sequence[float], joint: int) -> np.ndarray:
    """Closure residuals with joint ``joint`` re-closed so that its axis vectors are opposite.

    Formulation: the relative rotation of joint ``j`` becomes ``A_j F_j`` with
    ``F_j`` a half-turn about a basis vector orthogonal to the joint axis
    (``F_j`` reverses the axis; the other choice of ``F_j`` only shifts
    ``phi_j`` by pi), and the two bodies keep sharing the *hinge segment*:
    body ``j``'s edge along the axis, now pointing the other way, must cover
    the same unit segment as body ``j - 1``'s, so the corners ``Q_(j-1)`` and
    ``Q_j`` coincide and the term ``j`` of (4.26) drops out.  Six unknowns,
    six independent equations: only isolated solutions are expected.
    """
    if joint not in range(1, 7):
        raise MechanismError(f"joint number must be 1..6, got {joint!r}")
    return closure_residual(phi, reversed_joint=joint)


def reversed_configuration(phi: Sequence[float], joint: int, check: float | None = 1e-9) -> ChainConfiguration:
    """The chain with joint ``joint`` reversed (see :func:`reversed_residual`) at angles ``phi``."""
    return configuration(phi, reversed_joint=joint, check=check,
                         name=f"line-symmetric Bricard, joint {joint} reversed")


def rigid_positions(joint: int = 1, starts: int = 200, seed: int = 0, tol: float = 1e-10) -> np.ndarray:
    """All distinct solutions of :func:`reversed_residual` found from ``starts`` random starts.

    Gauss-Newton (``scipy.optimize.least_squares``) from uniformly random
    angles, seeded; a solution counts if its residual is below ``tol``, and two
    solutions are the same if every angle agrees within 1e-6 rad (mod 2 pi).

    Returns
    -------
    numpy.ndarray
        Shape ``(s, 6)``, angles in ``(-pi, pi]``, sorted.
    """
    from scipy.optimize import least_squares

    rng = np.random.default_rng(seed)
    found: list[np.ndarray] = []
    for _ in range(starts):
        r = least_squares(reversed_residual, rng.uniform(-np.pi, np.pi, 6), args=(joint,),
                          xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.abs(reversed_residual(r.x, joint)).max() < tol:
            x = np.angle(np.exp(1j * r.x))
            x[np.isclose(x, -np.pi, atol=1e-9)] = np.pi
            if not any(np.abs(np.angle(np.exp(1j * (x - y)))).max() < 1e-6 for y in found):
                found.append(x)
    return np.array(sorted(found, key=lambda v: tuple(np.round(v, 6)))).reshape(-1, 6)


RIGID_POSITION = np.radians([30.0, 0.0, -30.0, -90.0, -60.0, 90.0])
"""A solution of :func:`reversed_residual` for joint 1, found by :func:`rigid_positions` (exact)."""


# --------------------------------------------------------------------------- numerical continuation
def continue_motion(phi: Sequence[float], steps: int = 400, h: float = 0.02, direction: int = 1,
                    reversed_joint: int | None = None) -> np.ndarray:
    """Follow the motion from ``phi`` by predictor-corrector continuation, independent of (4.32)-(4.37).

    Predictor: a step ``h`` (radians, Euclidean in angle space) along the
    null vector of the 12 x 6 Jacobian of :func:`closure_residual` (finite
    differences, step 1e-7), oriented like the previous step; corrector:
    Gauss-Newton back onto the loop with the pseudo-inverse of the five
    largest singular values (residual below 1e-13).  Stops early if
    the Jacobian has more than one null vector (rank test, singular values
    below 1e-6 of the largest).

    Returns
    -------
    numpy.ndarray
        Shape ``(steps + 1, 6)``: the angles along the path.
    """
    x = np.asarray(phi, float).copy()
    path = [x.copy()]
    prev = None

    def jac(y: np.ndarray) -> np.ndarray:
        f0 = closure_residual(y, reversed_joint)
        J = np.empty((12, 6))
        for k in range(6):
            e = np.zeros(6)
            e[k] = 1e-7
            J[:, k] = (closure_residual(y + e, reversed_joint) - f0) / 1e-7
        return J

    for _ in range(steps):
        J = jac(x)
        _, s, vt = np.linalg.svd(J)
        if s[-2] < 1e-6 * s[0]:
            break
        t = vt[-1]
        if prev is None:
            t = t * (direction if t[0] >= 0 else -direction)
        elif t @ prev < 0:
            t = -t
        y = x + h * t
        for _ in range(20):
            f = closure_residual(y, reversed_joint)
            if np.abs(f).max() < 1e-13:
                break
            u, sv, w = np.linalg.svd(jac(y), full_matrices=False)
            # pseudo-inverse without the (near-)null direction along the motion
            y = y - w[:5].T @ ((u[:, :5].T @ f) / sv[:5])
        prev = t
        x = y
        path.append(x.copy())
    return np.array(path)


# --------------------------------------------------------------------------- cardboard bodies
def body_plates(config: ChainConfiguration, leg: float = 0.5) -> np.ndarray:
    """One right-triangular cardboard plate per body, at its corner ``Q_i``.

    The legs (length ``leg``, a fraction of the unit edge) run along the two
    joint axes of the body towards the neighbouring corners; with the
    default 0.5 the two bodies at a joint cover the two halves of their
    common hinge edge, like the knuckles of a door hinge.  (The plates of
    ``mobilitylab.mechanisms.chains.body_plates`` hang on the common perpendicular
    of the two axes, which is a single point here.)

    Returns
    -------
    numpy.ndarray
        Shape ``(6, 3, 3)``: body, vertex (corner first), coordinate.

    Examples
    --------
    >>> body_plates(configuration(np.zeros(6)))[1].tolist()
    [[1.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.5]]
    """
    if not (np.isfinite(leg) and 0 < leg <= 1):
        raise MechanismError(f"leg must be a number in (0, 1], got {leg!r}")
    Q = config.points
    rev = config.info.get("reversed_joint")
    out = np.empty((6, 3, 3))
    for b in range(6):
        # body b carries 0-based joints b-1 (incoming) and b (outgoing); edge vectors in the fixed frame:
        a_in, s_in = EDGE_TERMS[(b - 1) % 6]
        rots = config.rotations
        back = -s_in * rots[(b - 1) % 6][:, a_in]   # from Q_b towards Q_(b-1), as seen by body b-1
        if rev is not None and rev == (b % 6 if b else 6):
            back = -back                         # reversed hinge: body b's incoming edge points away
        a_out, s_out = EDGE_TERMS[b]
        fwd = s_out * rots[b][:, a_out]
        out[b] = [Q[b], Q[b] + leg * back, Q[b] + leg * fwd]
    return out


def collisions(config: ChainConfiguration, leg: float = 0.5) -> list[dict[str, Any]]:
    """Colliding plate pairs at one pose (:func:`~mobilitylab.mechanisms.chains.plate_collisions`, these plates).

    Neighbouring plates may touch along their common hinge; any other common
    point is a collision.

    >>> collisions(solve(0.2))
    []
    """
    return plate_collisions(config, plates=body_plates(config, leg)[:, None])


# --------------------------------------------------------------------------- catalogue
_EXPECTED_MOBILE = {"grubler": 0, "generic": 0, "instantaneous": 1, "defect": 1, "finite": 1}


@register("line-symmetric Bricard mechanism",
          "six identical bodies with orthogonal intersecting axes, line-symmetric (Fig. 4.8); "
          "parameters phi1 (radians) and branch k = 1, 2 of (4.37)",
          _EXPECTED_MOBILE, "Sect. 4.2.5, (4.26)-(4.39): F = d = 1")
def _line_bricard(phi1: float = 0.3, branch: int = 2) -> Mechanism:
    return mechanism(phi1, branch)


@register("line-symmetric Bricard, second configuration",
          "the line-symmetric Bricard mechanism in the second configuration of Fig. 4.10a "
          "(phi1 = phi4 = 0, phi3 = -pi/2, phi2 = phi5 = phi6 = pi/2)",
          _EXPECTED_MOBILE, "Sect. 4.2.5, Fig. 4.10a")
def _line_bricard_second() -> Mechanism:
    return to_mechanism(configuration(SECOND_CONFIGURATION, name="line-symmetric Bricard (Fig. 4.10a)"))


@register("line-symmetric Bricard, rigid position",
          "joint 1 re-closed with reversed axis orientation: an isolated, rigid position (Fig. 4.10b)",
          {"grubler": 0, "generic": 0, "instantaneous": 0, "defect": 0, "finite": 0},
          "Sect. 4.2.5, Fig. 4.10b")
def _line_bricard_rigid() -> Mechanism:
    return to_mechanism(reversed_configuration(RIGID_POSITION, 1))
