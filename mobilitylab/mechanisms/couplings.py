"""Shaft couplings: the plane-symmetric homokinetic coupling and Hooke's joint.

Sect. 4.2.6 of Wittenburg's *Kinematics* describes a homokinetic shaft coupling
(Fig. 4.11, not reproduced in our copy of the text): five bodies ``0 .. 4``, a
plane-symmetric closed chain ``S1 R1 S2 R2`` and a revolute ``R3``.  This module
builds it from that description:

* body 0 is the frame; shaft 1 (body 1) turns in it on the revolute ``R3``
  about its own axis, the fixed ``x`` axis (angle ``phi1``);
* shaft 2 (body 2) is joined to shaft 1 by the ball ``S1`` at the origin ``O``,
  where the two shaft axes meet; its axis is ``e2 = (cos beta, sin beta, 0)``
  (shaft angle ``beta``) and it turns about it by ``phi2``;
* shaft 1 carries the revolute ``R1`` (axis through ``p1``, direction ``u1``)
  and shaft 2 the mirror-image revolute ``R2``; the link on ``R1`` (body 3) and
  the link on ``R2`` (body 4) are joined by the ball ``S2``.

The mirror is the plane ``Sigma`` through ``O`` that bisects the angle between
the shafts, with normal ``n = (e1 + e2) / |e1 + e2|``.  Both shafts are
described in body coordinates: shaft 2's geometry is the mirror image of shaft
1's in the plane ``x = 0`` (matrix ``M0 = diag(-1, 1, 1)``), and shaft 2's
rotation is ``Rz(beta) Rx(phi2)``.  Because ``M_Sigma Rx(phi) = Rz(beta) Rx(phi) M0``,
the configuration with ``phi2 = phi1`` and equal link angles is the mirror
image of itself in ``Sigma``.  :meth:`HomokineticCoupling.trace` never assumes
this: it solves the closure ``S2`` (seen from shaft 1) ``= S2`` (seen from
shaft 2) by Newton's method and continuation, and
:meth:`HomokineticCoupling.symmetry_error` measures the symmetry afterwards.

Hooke's joint (Sect. 13.1 of the book) is given by :func:`hooke_output_angle`,
:func:`hooke_ratio` and the SymPy derivation :func:`hooke_symbolic`.  Our zero
of ``phi1``: the cross arm in yoke 1 is normal to the plane of the two shafts.

Tolerances: Newton stops when the residual (a length, the coupling has
dimensions of order 1) is below :data:`NEWTON_TOL`; a solve that does not get
there within ``maxiter`` steps raises :class:`~mobilitylab.core.errors.MechanismError`.

Examples
--------
>>> import numpy as np
>>> cp = HomokineticCoupling()
>>> beta = np.radians(30)
>>> sol = cp.trace(np.linspace(0, 2 * np.pi, 9), beta)
>>> bool(np.allclose(sol[:, 0], np.linspace(0, 2 * np.pi, 9), atol=1e-12))
True
>>> round(cp.ratio(np.pi / 2, beta, sol[2]), 12)
1.0
>>> round(float(hooke_ratio(0.0, beta)), 6), round(float(hooke_ratio(np.pi / 2, beta)), 6)
(0.866025, 1.154701)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import rotation
from mobilitylab.core.model import Joint, Mechanism

__all__ = [
    "HomokineticCoupling", "hooke_output_angle", "hooke_ratio", "hooke_symbolic", "hooke_mechanism",
    "sigma_normal", "NEWTON_TOL", "MAX_STEP",
]

NEWTON_TOL = 1e-14
"""Residual (length units) at which the closure solver stops."""

MAX_STEP = 0.05
"""Largest step (rad) of ``phi1`` between two Newton solves in :meth:`HomokineticCoupling.trace`."""

M0 = np.diag([-1.0, 1.0, 1.0])
"""Mirror in the plane ``x = 0``: maps shaft 1's body geometry onto shaft 2's."""

E1 = np.array([1.0, 0.0, 0.0])
"""The axis of shaft 1 (``x``)."""

E3 = np.array([0.0, 0.0, 1.0])
"""The axis ``z`` about which shaft 2 is tilted by the shaft angle."""


def shaft2_axis(beta: float) -> np.ndarray:
    """Unit axis ``e2 = (cos beta, sin beta, 0)`` of shaft 2 at shaft angle ``beta``."""
    return np.array([np.cos(beta), np.sin(beta), 0.0])


def sigma_normal(beta: float) -> np.ndarray:
    """Unit normal of the bisecting plane ``Sigma`` (through the origin) at shaft angle ``beta``.

    >>> sigma_normal(0.0)
    array([1., 0., 0.])
    """
    return np.array([np.cos(beta / 2), np.sin(beta / 2), 0.0])


def mirror_sigma(beta: float) -> np.ndarray:
    """Reflection matrix ``I - 2 n n^T`` in ``Sigma``."""
    n = sigma_normal(beta)
    return np.eye(3) - 2.0 * np.outer(n, n)


@dataclass(frozen=True)
class HomokineticCoupling:
    """The plane-symmetric coupling ``S1 R1 S2 R2`` + ``R3`` of Sect. 4.2.6.

    All geometry is given in shaft 1's body coordinates (those of ``phi1 = 0``),
    with the ball ``S1`` at the origin.

    Parameters
    ----------
    p1
        A point of the axis of ``R1``.
    u1
        Direction of ``R1`` (normalised); it has an ``x`` component, so ``R1``
        and its mirror ``R2`` meet in ``Sigma`` (the book's point ``A``).
    s0
        Position of the ball ``S2`` when the link angle is zero; it lies in the
        plane ``x = 0``, which is ``Sigma`` for straight shafts.
    bearing
        Distance of the bearings from ``O`` (for drawing and the frame joints).

    Notes
    -----
    The default dimensions allow full turns of ``phi1`` for shaft angles up to
    about 45° (the closure Jacobian stays regular; see the tests).
    """

    p1: tuple[float, float, float] = (-1.0, 1.0, 0.0)
    u1: tuple[float, float, float] = (float(np.sin(0.6)), 0.0, float(np.cos(0.6)))
    s0: tuple[float, float, float] = (0.0, 2.0, 0.6)
    bearing: float = 2.5

    def __post_init__(self) -> None:
        p1 = np.asarray(self.p1, float)
        u1 = np.asarray(self.u1, float)
        s0 = np.asarray(self.s0, float)
        for name, v in (("p1", p1), ("u1", u1), ("s0", s0)):
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise MechanismError(f"field {name!r} must be 3 finite numbers")
        if np.linalg.norm(u1) == 0:
            raise MechanismError("field 'u1' must not be the zero vector")
        if abs(s0[0]) > 1e-12:
            raise MechanismError("field 's0' must lie in the plane x = 0 (the plane Sigma of straight shafts)")
        if np.linalg.norm(np.cross(s0 - p1, u1)) < 1e-9:
            raise MechanismError("field 's0' lies on the axis of R1: the link would not move S2")

    # ---------------------------------------------------------------- geometry
    @property
    def _p(self) -> np.ndarray:
        return np.asarray(self.p1, float)

    @property
    def _u(self) -> np.ndarray:
        u = np.asarray(self.u1, float)
        return u / np.linalg.norm(u)

    @property
    def _s(self) -> np.ndarray:
        return np.asarray(self.s0, float)

    def ball_from_shaft1(self, phi1: float, theta3: float) -> np.ndarray:
        """World position of ``S2`` carried by shaft 1 and link 3."""
        p, u, s = self._p, self._u, self._s
        return rotation(E1, phi1) @ (p + rotation(u, theta3) @ (s - p))

    def ball_from_shaft2(self, phi2: float, beta: float, theta4: float) -> np.ndarray:
        """World position of ``S2`` carried by shaft 2 and link 4 (mirror-image geometry)."""
        q, v, s = M0 @ self._p, M0 @ self._u, M0 @ self._s
        return rotation(E3, beta) @ rotation(E1, phi2) @ (q + rotation(v, -theta4) @ (s - q))

    def residual(self, phi1: float, beta: float, x: Sequence[float]) -> np.ndarray:
        """Closure residual for the unknowns ``x = (phi2, theta3, theta4)`` (shaft 2 held at ``beta``)."""
        phi2, t3, t4 = x
        return self.ball_from_shaft1(phi1, t3) - self.ball_from_shaft2(phi2, beta, t4)

    def jacobian(self, phi1: float, beta: float, x: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """Exact derivatives of :meth:`residual`: ``(d/dx (3x3), d/dphi1 (3,))``."""
        phi2, t3, t4 = x
        p, u = self._p, self._u
        q, v = M0 @ p, M0 @ u
        b1 = self.ball_from_shaft1(phi1, t3)
        b2 = self.ball_from_shaft2(phi2, beta, t4)
        e2 = shaft2_axis(beta)
        R2 = rotation(E3, beta) @ rotation(E1, phi2)
        d_phi1 = np.cross(E1, b1)
        d_t3 = np.cross(rotation(E1, phi1) @ u, b1 - rotation(E1, phi1) @ p)
        d_phi2 = -np.cross(e2, b2)
        d_t4 = np.cross(R2 @ v, b2 - R2 @ q)      # -(-v) x (...)
        return np.column_stack([d_phi2, d_t3, d_t4]), d_phi1

    def solve(self, phi1: float, beta: float, guess: Sequence[float], maxiter: int = 50) -> np.ndarray:
        """Newton's method for the closure from ``guess``; raises if it does not converge."""
        x = np.array(guess, float)
        for _ in range(maxiter):
            r = self.residual(phi1, beta, x)
            if np.linalg.norm(r) <= NEWTON_TOL:
                return x
            J, _ = self.jacobian(phi1, beta, x)
            x = x - np.linalg.solve(J, r)
        if np.linalg.norm(self.residual(phi1, beta, x)) <= 10 * NEWTON_TOL:
            return x
        raise MechanismError(f"the closure did not converge at phi1 = {phi1:.4g}, beta = {beta:.4g} "
                             f"(residual {np.linalg.norm(self.residual(phi1, beta, x)):.3g})")

    def trace(self, phi1s: Sequence[float], beta: float, guess: Sequence[float] = (0.0, 0.0, 0.0),
              substeps: int = 4) -> np.ndarray:
        """Follow the closure over the inputs ``phi1s`` at shaft angle ``beta``.

        Starts from ``guess`` with straight shafts (``beta = 0``, ``phi1 = phi1s[0]``),
        bends shaft 2 to ``beta`` in small steps, then steps through ``phi1s``
        (at least ``substeps`` Newton solves between two inputs, and steps of
        at most :data:`MAX_STEP` rad).  Nothing assumes symmetry.  Returns an
        array of rows ``(phi2, theta3, theta4)``.
        """
        phi1s = np.asarray(phi1s, float)
        x = np.array(guess, float)
        for b in np.linspace(0.0, beta, 16):
            x = self.solve(phi1s[0], b, x)
        out = [x]
        for a, b in zip(phi1s[:-1], phi1s[1:]):
            k = max(substeps, int(np.ceil(abs(b - a) / MAX_STEP)))
            for t in np.linspace(a, b, k + 1)[1:]:
                x = self.solve(t, beta, x)
            out.append(x)
        return np.array(out)

    def ratio(self, phi1: float, beta: float, x: Sequence[float]) -> float:
        """``dphi2/dphi1`` by implicit differentiation of the closure at a solution ``x``."""
        J, d1 = self.jacobian(phi1, beta, x)
        return float(-np.linalg.solve(J, d1)[0])

    def condition(self, phi1: float, beta: float, x: Sequence[float]) -> float:
        """Smallest singular value of the closure Jacobian (0 at a branch point)."""
        J, _ = self.jacobian(phi1, beta, x)
        return float(np.linalg.svd(J, compute_uv=False)[-1])

    # ---------------------------------------------------------------- bodies
    def transforms(self, phi1: float, beta: float, x: Sequence[float]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """World pose ``(R, t)`` (``world = R @ body + t``) of bodies ``"1" .. "4"``.

        Body coordinates: the shafts' as above; link 3 in shaft 1's reference
        coordinates, link 4 in shaft 2's (mirror image of link 3's).
        """
        phi2, t3, t4 = x
        p, u = self._p, self._u
        q, v = M0 @ p, M0 @ u
        R1 = rotation(E1, phi1)
        R2 = rotation(E3, beta) @ rotation(E1, phi2)
        L3 = R1 @ rotation(u, t3)
        L4 = R2 @ rotation(v, -t4)
        return {"1": (R1, np.zeros(3)), "2": (R2, np.zeros(3)),
                "3": (L3, R1 @ p - L3 @ p), "4": (L4, R2 @ q - L4 @ q)}

    def body_points(self) -> dict[str, np.ndarray]:
        """Sample points of each body in its body coordinates (shaft 2 and link 4 mirrored)."""
        p, u, s = self._p, self._u, self._s
        shaft1 = np.array([[-self.bearing, 0, 0], [0, 0, 0], [p[0], 0, 0], p, p + 0.4 * u, p - 0.4 * u])
        link3 = np.array([p, s, p + 0.2 * u])
        return {"1": shaft1, "2": shaft1 @ M0, "3": link3, "4": link3 @ M0}

    def symmetry_error(self, phi1: float, beta: float, x: Sequence[float]) -> float:
        """Largest distance between a point of body 1 (3) mirrored in ``Sigma`` and its image on body 2 (4).

        Zero (to rounding) means the whole chain is symmetric in ``Sigma``;
        ``S2`` in ``Sigma`` is included (its distance from the plane).
        """
        T = self.transforms(phi1, beta, x)
        M = mirror_sigma(beta)
        pts = self.body_points()
        err = 0.0
        for a, b in (("1", "2"), ("3", "4")):
            Ra, ta = T[a]
            Rb, tb = T[b]
            ya = pts[a]
            mirrored = (M @ (ya @ Ra.T + ta).T).T
            image = (ya @ M0) @ Rb.T + tb
            err = max(err, float(np.max(np.linalg.norm(mirrored - image, axis=1))))
        ball = self.ball_from_shaft1(phi1, x[1])
        return max(err, abs(float(sigma_normal(beta) @ ball)))

    def point_A(self, phi1: float, beta: float, x: Sequence[float]) -> np.ndarray:
        """The book's point ``A``: the common point of the axes ``R1`` and ``R2`` (least-squares)."""
        R1, t1 = self.transforms(phi1, beta, x)["1"]
        R2, t2 = self.transforms(phi1, beta, x)["2"]
        pa, ua = R1 @ self._p, R1 @ self._u
        pb, ub = R2 @ (M0 @ self._p), R2 @ (M0 @ self._u)
        A = np.column_stack([ua, -ub])
        s, *_ = np.linalg.lstsq(A, pb - pa, rcond=None)
        return 0.5 * (pa + s[0] * ua + pb + s[1] * ub)

    # ---------------------------------------------------------------- mechanism
    def mechanism(self, phi1: float, beta: float, x: Sequence[float], held: str | None = None) -> Mechanism:
        """The coupling as a :class:`~mobilitylab.core.model.Mechanism` at one configuration.

        Parameters
        ----------
        phi1, beta, x
            Input angle, shaft angle and a closure solution ``(phi2, theta3, theta4)``.
        held
            ``None``: shaft 2 free (``F = 3``).  ``"bearing"``: shaft 2 also turns
            in a bearing ``R4`` of the frame along ``e2`` (its direction held;
            the ball ``S1`` is kept, so three constraints are dependent).
            ``"bearing only"``: as ``"bearing"`` with the now redundant ball
            ``S1`` removed.
        """
        if held not in (None, "bearing", "bearing only"):
            raise MechanismError(f"held must be None, 'bearing' or 'bearing only', got {held!r}")
        T = self.transforms(phi1, beta, x)
        R1, _ = T["1"]
        R2, _ = T["2"]
        e2 = shaft2_axis(beta)
        ball = self.ball_from_shaft1(phi1, x[1])
        joints = [Joint("R", ("0", "1"), name="R3", point=[-self.bearing, 0, 0], axis=E1),
                  Joint("S", ("1", "2"), name="S1", point=[0.0, 0.0, 0.0]),
                  Joint("R", ("1", "3"), name="R1", point=R1 @ self._p, axis=R1 @ self._u),
                  Joint("S", ("3", "4"), name="S2", point=ball),
                  Joint("R", ("2", "4"), name="R2", point=R2 @ (M0 @ self._p), axis=R2 @ (M0 @ self._u))]
        if held:
            joints.append(Joint("R", ("0", "2"), name="R4", point=self.bearing * e2, axis=e2))
            if held == "bearing only":
                joints = [j for j in joints if j.name != "S1"]
        label = {None: "", "bearing": ", shaft 2 held", "bearing only": ", shaft 2 held, no ball S1"}[held]
        return Mechanism(joints, ground="0", bodies=["0", "1", "2", "3", "4"],
                         name=f"homokinetic shaft coupling{label}")


# --------------------------------------------------------------------------- Hooke's joint
def hooke_output_angle(phi1: Any, beta: float) -> np.ndarray:
    """Output angle of Hooke's joint, continuous in ``phi1``: ``tan phi2 = cos(beta) tan phi1``.

    Zero of ``phi1``: the cross arm in yoke 1 is normal to the plane of the
    shafts; ``phi2`` is measured about shaft 2's axis from the same position.

    >>> float(hooke_output_angle(2 * np.pi, 0.5)) == 2 * np.pi
    True
    """
    p = np.asarray(phi1, float)
    cb = np.cos(beta)
    s, c = np.sin(p), np.cos(p)
    return p + np.arctan2((cb - 1.0) * s * c, c * c + cb * s * s)


def hooke_ratio(phi1: Any, beta: float) -> np.ndarray:
    """Velocity ratio ``dphi2/dphi1 = cos(beta) / (1 - sin^2(beta) sin^2(phi1))`` of Hooke's joint."""
    p = np.asarray(phi1, float)
    return np.cos(beta) / (1.0 - np.sin(beta) ** 2 * np.sin(p) ** 2)


def hooke_symbolic() -> dict[str, Any]:
    """Derive Hooke's joint with SymPy from the right angle of the cross.

    The arm of the cross in yoke 1 is ``a = Rx(phi1) e_z``; the arm in yoke 2 is
    ``b = cos(phi2) b0 + sin(phi2) e_z`` with ``b0 = (-sin beta, cos beta, 0)``
    normal to shaft 2.  The cross keeps them perpendicular: ``a . b = 0``.

    Returns
    -------
    dict
        ``constraint`` (``a . b``), ``tan_phi2`` (solved), ``ratio`` (``dphi2/dphi1``
        simplified), ``quarter_turn`` (the integral of the ratio over a quarter turn,
        with ``c = cos(beta) > 0``), ``mean`` (its mean over a full turn, 1) and
        ``symbols`` (``phi1, phi2, beta``).

    >>> d = hooke_symbolic()
    >>> d["tan_phi2"], d["mean"]
    (cos(beta)*tan(phi1), 1)
    """
    import sympy as sp

    phi1, phi2, beta = sp.symbols("phi1 phi2 beta", real=True)
    a = sp.Matrix([0, -sp.sin(phi1), sp.cos(phi1)])
    b0 = sp.Matrix([-sp.sin(beta), sp.cos(beta), 0])
    b = sp.cos(phi2) * b0 + sp.sin(phi2) * sp.Matrix([0, 0, 1])
    constraint = sp.expand(a.dot(b))
    t = sp.symbols("t")
    # divide by cos(phi1) cos(phi2) and write tan(phi2) = t
    reduced = sp.expand(constraint / (sp.cos(phi1) * sp.cos(phi2))).subs(sp.sin(phi2), t * sp.cos(phi2))
    (sol,) = sp.solve(reduced, t)
    tan_phi2 = sp.simplify(sol.subs(sp.sin(phi1), sp.tan(phi1) * sp.cos(phi1)))
    ratio = sp.simplify(sp.diff(sp.atan(tan_phi2), phi1))
    ratio = sp.trigsimp(ratio)
    # mean over a turn: on each quarter turn put t = tan(phi1); then ratio * dphi1 = c dt / (1 + c^2 t^2)
    c = sp.symbols("c", positive=True)
    quarter = sp.integrate(c / (1 + c**2 * t**2), (t, 0, sp.oo))
    mean = sp.simplify(4 * quarter / (2 * sp.pi))
    return {"constraint": constraint, "tan_phi2": tan_phi2, "ratio": ratio, "quarter_turn": quarter,
            "mean": mean, "symbols": (phi1, phi2, beta)}


def hooke_mechanism(phi1: float, beta: float, held: bool = True) -> Mechanism:
    """Hooke's joint as a spatial mechanism: frame, shaft 1, cross, shaft 2 (four revolutes through ``O``).

    With ``held`` shaft 2 turns in a bearing of the frame (a spherical
    four-bar: Grübler's count is ``-2``, three constraints are dependent,
    ``F = 1``); without it shaft 2 is free (``F = 3``).
    """
    phi2 = float(hooke_output_angle(phi1, beta))
    e2 = shaft2_axis(beta)
    a = rotation(E1, phi1) @ np.array([0.0, 0.0, 1.0])
    b = np.cos(phi2) * np.array([-np.sin(beta), np.cos(beta), 0.0]) + np.sin(phi2) * np.array([0, 0, 1.0])
    O = np.zeros(3)
    joints = [Joint("R", ("frame", "shaft 1"), name="bearing 1", point=O, axis=E1),
              Joint("R", ("shaft 1", "cross"), name="yoke 1", point=O, axis=a),
              Joint("R", ("cross", "shaft 2"), name="yoke 2", point=O, axis=b)]
    if held:
        joints.append(Joint("R", ("shaft 2", "frame"), name="bearing 2", point=O, axis=e2))
    return Mechanism(joints, ground="frame", name="Hooke's joint" + (", shaft 2 held" if held else ""))


# --------------------------------------------------------------------------- drawing


# --------------------------------------------------------------------------- catalogue
def _register() -> None:
    from mobilitylab.mechanisms.catalogue import register

    beta, phi1 = float(np.radians(30.0)), 1.0

    def configuration() -> tuple[HomokineticCoupling, np.ndarray]:
        cp = HomokineticCoupling()
        return cp, cp.trace([0.0, phi1], beta)[-1]

    @register("homokinetic shaft coupling",
              "plane-symmetric closed chain S1 R1 S2 R2 with shaft 1 on R3; shaft 2 free (shaft angle 30°)",
              {"grubler": 3, "generic": 3, "instantaneous": 3, "defect": 0, "finite": 3}, "Sect. 4.2.6, (4.4)")
    def homokinetic() -> Mechanism:
        cp, x = configuration()
        return cp.mechanism(phi1, beta, x)

    @register("homokinetic shaft coupling, shaft 2 held",
              "the homokinetic coupling with shaft 2 in a bearing of the frame (ball S1 kept)",
              {"grubler": -2, "instantaneous": 1, "defect": 3, "finite": 1}, "Sect. 4.2.6, property (B)")
    def homokinetic_held() -> Mechanism:
        cp, x = configuration()
        return cp.mechanism(phi1, beta, x, held="bearing")

    @register("Hooke's joint, shaft 2 held", "frame, two shafts and the cross: four revolutes through one point",
              {"grubler": -2, "instantaneous": 1, "defect": 3, "finite": 1}, "Sect. 4.2.6 and Sect. 13.1")
    def hooke_held() -> Mechanism:
        return hooke_mechanism(phi1, beta, held=True)


_register()
