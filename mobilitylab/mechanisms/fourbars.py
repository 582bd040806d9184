"""A closed chain of four coplanar four-bars (Sect. 4.2.3 of Wittenburg's *Kinematics*).

Four shaded bodies ``1 .. 4`` form a ring; each neighbouring pair is joined by
two rods, i.e. by a planar four-bar that acts as a joint of freedom one
(Fig. 4.5 of the book, not reproduced in our copy).  Our labelling:

* body 1 is fixed; the ``x, y`` system is body 1's;
* four-bar 1 joins body 1 to body 2, four-bar 2 body 2 to body 3, four-bar 3
  body 1 to body 4, four-bar 4 body 3 to body 4;
* in four-bar ``i`` the body nearer to body 1 carries the *fixed link* of length
  ``l`` (its two pivots ``O``, ``Q``), the rod from ``O`` is the *crank*
  ``r1`` with input angle ``phi_i`` (measured in that body from ``O -> Q``), the
  rod from ``Q`` is the *rocker* ``r2`` with output angle ``psi``, and the
  pivots on the far body form the *coupler* ``a``;
* four-bar 4 is cut: its rods ``P1 P2`` (length ``l4``) and ``P3 P4``
  (length ``a4``), with ``P1, P3`` on body 3 and ``P2, P4`` on body 4, give
  the two constraints (4.8).

:func:`output_angle` is (4.9)-(4.10); :func:`output_angle_symbolic` derives it
from the loop equation with SymPy (as Sect. 17 of the book does).

Tolerances: :data:`IDENTICAL_TOL` (relative) decides that the two constraint
functions are identical (``F = 2``); :data:`ROOT_TOL` is the residual (squared
length) at which Newton's method stops.

Examples
--------
>>> import numpy as np
>>> chain = FourFourBars.generic()
>>> ref = chain.reference()
>>> f1, f2 = chain.constraints(ref["phi1"], ref["phi2"], ref["phi3"], ref["modes"])
>>> bool(abs(f1) < 1e-12 and abs(f2) < 1e-12)
True
>>> m = chain.mechanism(ref["phi1"], ref["phi2"], ref["phi3"], ref["modes"])
>>> m.n, m.m
(12, 16)
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import numerical_rank
from mobilitylab.core.model import Joint, Mechanism

__all__ = ["output_angle", "output_angle_symbolic", "FourBar", "FourFourBars", "IDENTICAL_TOL", "ROOT_TOL"]

IDENTICAL_TOL = 1e-10
"""Relative size of ``f1 - f2`` below which the constraints (4.8) count as identical."""

ROOT_TOL = 1e-13
"""Residual (squared lengths, dimensions of order 1) at which Newton's method stops."""


def output_angle(phi: Any, l: float, r1: float, a: float, r2: float, k: int) -> np.ndarray:
    """Output angle ``psi_k`` of a four-bar by (4.9)-(4.10); NaN where it cannot be assembled.

    Fixed link ``l`` from ``O = (0, 0)`` to ``Q = (l, 0)``, crank ``r1`` at ``O``
    with input angle ``phi``, rocker ``r2`` at ``Q`` with output angle ``psi``,
    coupler ``a``.

    >>> psi = output_angle(np.pi / 2, 2.0, 1.0, 2.0, 1.0, 1)     # a parallelogram
    >>> round(float(psi), 12), round(float(output_angle(np.pi / 2, 2.0, 1.0, 2.0, 1.0, 2)), 12)
    (1.570796326795, -2.498091544797)
    """
    if k not in (1, 2):
        raise MechanismError(f"the assembly mode k must be 1 or 2, got {k!r}")
    phi = np.asarray(phi, float)
    A = 2 * r2 * (l - r1 * np.cos(phi))
    B = -2 * r1 * r2 * np.sin(phi)
    C = 2 * r1 * l * np.cos(phi) - (r1**2 + l**2 + r2**2 - a**2)
    disc = A**2 + B**2 - C**2
    root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    sgn = (-1) ** k
    den = A**2 + B**2          # zero only for a degenerate four-bar (r2 = 0, or l = r1 at phi = 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_psi = (A * C + sgn * B * root) / den
        sin_psi = (B * C - sgn * A * root) / den
    return np.arctan2(sin_psi, cos_psi)


def output_angle_symbolic() -> dict[str, Any]:
    """Derive (4.9)-(4.10) with SymPy from the loop equation of the four-bar.

    The loop ``r1 e(phi) + a e(chi) = l e_x + r2 e(psi)`` is squared after
    isolating the coupler: ``|l e_x + r2 e(psi) - r1 e(phi)|^2 = a^2``, which is
    linear in ``cos psi, sin psi``: ``A cos psi + B sin psi = C``.  Solving it with
    ``cos^2 + sin^2 = 1`` gives two roots.

    Returns
    -------
    dict
        ``A, B, C`` (SymPy expressions), ``solutions`` (two ``(cos psi, sin psi)``
        pairs from SymPy) and ``book`` (the two pairs of (4.9), ``k = 1, 2``),
        ``symbols``.

    >>> d = output_angle_symbolic()
    >>> d["B"]
    -2*r1*r2*sin(phi)
    """
    import sympy as sp

    l, r1, a, r2 = sp.symbols("l r1 a r2", positive=True)
    phi, psi = sp.symbols("phi psi", real=True)
    c, s = sp.symbols("c s", real=True)
    vx = l + r2 * c - r1 * sp.cos(phi)
    vy = r2 * s - r1 * sp.sin(phi)
    loop = sp.expand(vx**2 + vy**2 - a**2).subs(s**2, 1 - c**2)
    loop = sp.expand(loop)
    A = sp.factor(loop.coeff(c))
    B = sp.factor(loop.coeff(s))
    C = sp.expand(-(loop - loop.coeff(c) * c - loop.coeff(s) * s))
    # two roots of A c + B s = C, c^2 + s^2 = 1
    Asym, Bsym, Csym = sp.symbols("A B C", real=True)
    sols = sp.solve([Asym * c + Bsym * s - Csym, c**2 + s**2 - 1], [c, s], dict=True)
    solutions = [(sp.simplify(d[c]), sp.simplify(d[s])) for d in sols]
    root = sp.sqrt(Asym**2 + Bsym**2 - Csym**2)
    book = [((Asym * Csym + (-1) ** k * Bsym * root) / (Asym**2 + Bsym**2),
             (Bsym * Csym - (-1) ** k * Asym * root) / (Asym**2 + Bsym**2)) for k in (1, 2)]
    return {"A": A, "B": B, "C": C, "loop": loop, "solutions": solutions, "book": book,
            "symbols": {"l": l, "r1": r1, "a": a, "r2": r2, "phi": phi, "A": Asym, "B": Bsym, "C": Csym}}


def _rot(theta: Any) -> tuple[np.ndarray, np.ndarray]:
    return np.cos(theta), np.sin(theta)


def _apply(pose: tuple[Any, Any, Any], p: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """World coordinates of the body point ``p`` for the pose ``(theta, tx, ty)`` (broadcasting)."""
    th, tx, ty = pose
    c, s = _rot(th)
    return c * p[0] - s * p[1] + tx, s * p[0] + c * p[1] + ty


def _compose(outer: tuple[Any, Any, Any], inner: tuple[Any, Any, Any]) -> tuple[Any, Any, Any]:
    x, y = _apply(outer, (inner[1], inner[2]))
    return outer[0] + inner[0], x, y


@dataclass(frozen=True)
class FourBar:
    """One four-bar joint between a near body ``G`` and a far body ``H``, from a reference drawing.

    Points are the pivot coordinates at the reference configuration, where
    every body's coordinates are the world coordinates: ``O, Q`` on ``G``
    (the fixed link), ``Oc, Qc`` on ``H`` (the ends of the crank ``O Oc`` and of
    the rocker ``Q Qc``).
    """

    name: str
    near: str
    far: str
    O: tuple[float, float]
    Q: tuple[float, float]
    Oc: tuple[float, float]
    Qc: tuple[float, float]

    @property
    def lengths(self) -> dict[str, float]:
        """``l, r1, a, r2`` of the four-bar."""
        d = lambda p, q: float(np.hypot(q[0] - p[0], q[1] - p[1]))  # noqa: E731
        return {"l": d(self.O, self.Q), "r1": d(self.O, self.Oc), "a": d(self.Oc, self.Qc),
                "r2": d(self.Q, self.Qc)}

    @property
    def gamma(self) -> float:
        """Direction of the fixed link ``O -> Q`` in ``G``'s coordinates."""
        return float(np.arctan2(self.Q[1] - self.O[1], self.Q[0] - self.O[0]))

    def reference_input(self) -> float:
        """Input angle ``phi`` at the reference drawing."""
        return float(np.arctan2(self.Oc[1] - self.O[1], self.Oc[0] - self.O[0]) - self.gamma)

    def reference_mode(self) -> int:
        """The assembly mode ``k`` of the reference drawing."""
        L = self.lengths
        psi_ref = np.arctan2(self.Qc[1] - self.Q[1], self.Qc[0] - self.Q[0]) - self.gamma
        errs = [abs(np.angle(np.exp(1j * (output_angle(self.reference_input(), L["l"], L["r1"], L["a"],
                                                          L["r2"], k) - psi_ref)))) for k in (1, 2)]
        return 1 + int(np.argmin(errs))

    def far_pose(self, phi: Any, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose ``(theta, tx, ty)`` of the far body in the near body's coordinates (NaN if impossible)."""
        L = self.lengths
        psi = output_angle(phi, L["l"], L["r1"], L["a"], L["r2"], k)
        g = self.gamma
        oc = (self.O[0] + L["r1"] * np.cos(g + phi), self.O[1] + L["r1"] * np.sin(g + phi))
        qc = (self.Q[0] + L["r2"] * np.cos(g + psi), self.Q[1] + L["r2"] * np.sin(g + psi))
        ang_now = np.arctan2(qc[1] - oc[1], qc[0] - oc[0])
        ang_ref = np.arctan2(self.Qc[1] - self.Oc[1], self.Qc[0] - self.Oc[0])
        th = ang_now - ang_ref
        c, s = _rot(th)
        tx = oc[0] - (c * self.Oc[0] - s * self.Oc[1])
        ty = oc[1] - (s * self.Oc[0] + c * self.Oc[1])
        return th, tx, ty


@dataclass
class FourFourBars:
    """The ring of bodies 1-2-3-4 joined by four-bars 1, 2, 3 and the cut four-bar 4.

    Parameters
    ----------
    fourbars
        Four-bars 1, 2, 3 (:class:`FourBar`, joining bodies 1-2, 2-3, 1-4).
    P
        ``P1, P3`` on body 3 and ``P2, P4`` on body 4 at the reference drawing;
        the rods ``P1 P2`` and ``P3 P4`` of four-bar 4 have the lengths ``l4``
        and ``a4`` of that drawing.
    name
        A name for reports.
    """

    fourbars: tuple[FourBar, FourBar, FourBar]
    P: dict[str, tuple[float, float]]
    name: str = "chain of four planar four-bars"
    bodies: tuple[str, ...] = field(default=("1", "2", "3", "4"))

    def __post_init__(self) -> None:
        expected = [("1", "2"), ("2", "3"), ("1", "4")]
        for fb, (g, h) in zip(self.fourbars, expected):
            if (fb.near, fb.far) != (g, h):
                raise MechanismError(f"four-bar {fb.name!r} must join body {g} to body {h}, "
                                     f"not {fb.near} to {fb.far}")
        missing = {"P1", "P2", "P3", "P4"} - set(self.P)
        if missing:
            raise MechanismError(f"field 'P' is missing {sorted(missing)[0]!r}")

    # ------------------------------------------------------------ examples
    @classmethod
    def generic(cls) -> "FourFourBars":
        """Dimensions without special relations (the chapter's main example)."""
        return cls((FourBar("1", "1", "2", (3.13, -0.06), (4.18, 0.42), (3.7, 1.65), (4.29, 1.63)),
                    FourBar("2", "2", "3", (4.33, 3.02), (5.03, 4.16), (3.56, 3.72), (3.94, 4.86)),
                    FourBar("3", "1", "4", (0.98, 0.12), (-0.08, 0.72), (0.75, 1.63), (-0.5, 1.44))),
                   {"P1": (1.23, 4.71), "P3": (0.81, 3.46), "P2": (-0.3, 4.44), "P4": (0.0, 3.16)})

    @classmethod
    def parallelograms(cls) -> "FourFourBars":
        """Every four-bar a parallelogram: in the parallelogram modes all bodies only translate."""
        return cls((FourBar("1", "1", "2", (3.0, 0.0), (4.2, 0.3), (3.6, 1.4), (4.8, 1.7)),
                    FourBar("2", "2", "3", (4.4, 3.0), (4.9, 4.0), (3.4, 3.7), (3.9, 4.7)),
                    FourBar("3", "1", "4", (1.0, 0.0), (0.0, 0.4), (0.6, 1.3), (-0.4, 1.7))),
                   {"P1": (1.2, 4.6), "P3": (0.9, 3.4), "P2": (-0.3, 4.2), "P4": (-0.6, 3.0)},
                   name="chain of four parallelogram four-bars")

    # ------------------------------------------------------------ kinematics
    @property
    def rod_lengths(self) -> dict[str, float]:
        """``l4 = |P1 P2|`` and ``a4 = |P3 P4|`` (the cut rods of four-bar 4)."""
        P = self.P
        return {"l4": float(np.hypot(P["P2"][0] - P["P1"][0], P["P2"][1] - P["P1"][1])),
                "a4": float(np.hypot(P["P4"][0] - P["P3"][0], P["P4"][1] - P["P3"][1]))}

    @staticmethod
    def combinations() -> list[tuple[int, int, int]]:
        """All assembly modes ``(k1, k2, k3)`` of four-bars 1, 2, 3."""
        return list(itertools.product((1, 2), repeat=3))

    def poses(self, phi1: Any, phi2: Any, phi3: Any, modes: Sequence[int]) -> dict[str, tuple]:
        """World poses ``(theta, tx, ty)`` of bodies 2, 3, 4 (body 1 is fixed)."""
        fb1, fb2, fb3 = self.fourbars
        k1, k2, k3 = modes
        p2 = fb1.far_pose(phi1, k1)
        p3 = _compose(p2, fb2.far_pose(phi2, k2))
        p4 = fb3.far_pose(phi3, k3)
        return {"1": (0.0, 0.0, 0.0), "2": p2, "3": p3, "4": p4}

    def points(self, phi1: Any, phi2: Any, phi3: Any, modes: Sequence[int]) -> dict[str, tuple]:
        """``x, y`` coordinates of ``P1 .. P4``: ``P1, P3`` depend on ``phi1, phi2``, ``P2, P4`` on ``phi3``."""
        ps = self.poses(phi1, phi2, phi3, modes)
        return {"P1": _apply(ps["3"], self.P["P1"]), "P3": _apply(ps["3"], self.P["P3"]),
                "P2": _apply(ps["4"], self.P["P2"]), "P4": _apply(ps["4"], self.P["P4"])}

    def constraints(self, phi1: Any, phi2: Any, phi3: Any, modes: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
        """The two constraints (4.8) ``(f1, f2)``: zero when four-bar 4 closes."""
        P = self.points(phi1, phi2, phi3, modes)
        L = self.rod_lengths
        f1 = (P["P2"][0] - P["P1"][0]) ** 2 + (P["P2"][1] - P["P1"][1]) ** 2 - L["l4"] ** 2
        f2 = (P["P4"][0] - P["P3"][0]) ** 2 + (P["P4"][1] - P["P3"][1]) ** 2 - L["a4"] ** 2
        return f1, f2

    def reference(self) -> dict[str, Any]:
        """Input angles and modes of the reference drawing (a closed configuration)."""
        fb1, fb2, fb3 = self.fourbars
        return {"phi1": fb1.reference_input(), "phi2": fb2.reference_input(), "phi3": fb3.reference_input(),
                "modes": (fb1.reference_mode(), fb2.reference_mode(), fb3.reference_mode())}

    def reference_mechanism(self) -> Mechanism:
        """The 12-body model (:meth:`mechanism`) at the :meth:`reference` configuration.

        >>> FourFourBars.generic().reference_mechanism().m
        16
        """
        r = self.reference()
        return self.mechanism(r["phi1"], r["phi2"], r["phi3"], r["modes"])

    def jacobian(self, phi1: float, phi2: float, phi3: float, modes: Sequence[int],
                 h: float = 1e-6) -> np.ndarray:
        """``d(f1, f2)/d(phi1, phi2, phi3)`` by central differences (step ``h``)."""
        J = np.zeros((2, 3))
        x = np.array([phi1, phi2, phi3], float)
        for i in range(3):
            d = np.zeros(3)
            d[i] = h
            fp = np.array(self.constraints(*(x + d), modes))
            fm = np.array(self.constraints(*(x - d), modes))
            J[:, i] = (fp - fm) / (2 * h)
        return J

    def newton(self, phi1: float, phi2: float, phi3: float, modes: Sequence[int],
               maxiter: int = 30) -> tuple[float, float] | None:
        """Solve (4.8) for ``phi2, phi3`` at fixed ``phi1`` from a guess; None if it fails."""
        x = np.array([phi2, phi3], float)
        for _ in range(maxiter):
            f = np.array(self.constraints(phi1, x[0], x[1], modes))
            if not np.all(np.isfinite(f)):
                return None
            if np.max(np.abs(f)) < ROOT_TOL:
                return float(x[0]), float(x[1])
            J = self.jacobian(phi1, x[0], x[1], modes)[:, 1:]
            if not np.all(np.isfinite(J)):
                return None
            step = np.linalg.lstsq(J, f, rcond=None)[0]
            x = x - step
        f = np.array(self.constraints(phi1, x[0], x[1], modes))
        return (float(x[0]), float(x[1])) if np.all(np.isfinite(f)) and np.max(np.abs(f)) < 1e3 * ROOT_TOL \
            else None

    def solve(self, modes: Sequence[int], phi1s: Sequence[float], grid: int = 90) -> dict[str, Any]:
        """All real solutions of (4.8) over the inputs ``phi1s`` for one combination of modes.

        For every ``phi1`` the constraints are sampled on a ``grid x grid`` net of
        ``(phi2, phi3)``.  A cell where ``|f1 - f2| <= IDENTICAL_TOL * max|f1|`` at
        all four corners is *identical*: there the two constraints coincide and
        the roots of ``f1`` along ``phi3`` are collected (they form curves for a
        fixed ``phi1``: ``F = 2``).  In every other cell where both ``f1`` and
        ``f2`` change sign, a root is polished by Newton's method (isolated roots
        for a fixed ``phi1``: ``F = 1``).

        Returns
        -------
        dict
            ``points``: array of rows ``(phi1, phi2, phi3)``; ``identical``: bool
            per row, True where the two constraints coincide; ``phi1_with_solution``:
            the inputs that have at least one solution.
        """
        t = np.linspace(-np.pi, np.pi, grid, endpoint=False)
        h = t[1] - t[0]
        T2, T3 = np.meshgrid(t, t, indexing="ij")
        rows, same, with_sol = [], [], []
        for p1 in np.asarray(phi1s, float):
            f1, f2 = self.constraints(p1, T2, T3, modes)
            if not np.any(np.isfinite(f1)):
                continue
            scale = float(np.nanmax(np.abs(f1)))
            close = np.abs(f1 - f2) <= IDENTICAL_TOL * scale            # NaN compares False
            ident = close & np.roll(close, -1, 0) & np.roll(close, -1, 1) & np.roll(np.roll(close, -1, 0), -1, 1)
            # identical cells: roots of f1 along phi3 (secant steps, vectorized)
            a, b = f1, np.roll(f1, -1, 1)
            ii, jj = np.nonzero(ident & (a * b < 0))
            if ii.size:
                x2 = t[ii]
                x3 = t[jj] + h * a[ii, jj] / (a[ii, jj] - b[ii, jj])
                for _ in range(4):
                    g0 = self.constraints(p1, x2, x3, modes)[0]
                    g1 = self.constraints(p1, x2, x3 + 1e-7, modes)[0]
                    x3 = x3 - g0 * 1e-7 / (g1 - g0)
                ok = np.abs(self.constraints(p1, x2, x3, modes)[0]) < 1e-9
                ident_pts = [(float(u), float(np.angle(np.exp(1j * v)))) for u, v in zip(x2[ok], x3[ok])]
            else:
                ident_pts = []
            # other cells: isolated roots of both constraints (vectorized Newton from the cell centres)
            ii, jj = np.nonzero(_sign_change(f1) & _sign_change(f2) & ~ident)
            found: list[tuple[float, float]] = []
            if ii.size:
                x2, x3 = self._newton_many(p1, t[ii] + 0.5 * h, t[jj] + 0.5 * h, modes)
                for u, v in zip(x2, x3):
                    r = (float(np.angle(np.exp(1j * u))), float(np.angle(np.exp(1j * v))))
                    if all(np.hypot(*np.angle(np.exp(1j * (np.array(r) - np.array(q))))) > 1e-6
                           for q in found):
                        found.append(r)
            for r in found:
                rows.append((p1, *r))
                same.append(False)
            for r in ident_pts:
                rows.append((p1, *r))
                same.append(True)
            if found or ident_pts:
                with_sol.append(p1)
        return {"points": np.array(rows).reshape(-1, 3), "identical": np.array(same, bool),
                "phi1_with_solution": np.array(with_sol)}

    def _newton_many(self, phi1: float, x2: np.ndarray, x3: np.ndarray, modes: Sequence[int],
                     iterations: int = 12, h: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
        """Newton's method for (4.8) from many guesses at once; returns the converged ones."""
        x2 = np.array(x2, float)
        x3 = np.array(x3, float)
        with np.errstate(invalid="ignore", divide="ignore"):
            for _ in range(iterations):
                f1, f2 = self.constraints(phi1, x2, x3, modes)
                a1, a2 = self.constraints(phi1, x2 + h, x3, modes)
                b1, b2 = self.constraints(phi1, x2, x3 + h, modes)
                j11, j12, j21, j22 = (a1 - f1) / h, (b1 - f1) / h, (a2 - f2) / h, (b2 - f2) / h
                det = j11 * j22 - j12 * j21
                x2 = x2 - (j22 * f1 - j12 * f2) / det
                x3 = x3 - (-j21 * f1 + j11 * f2) / det
            f1, f2 = self.constraints(phi1, x2, x3, modes)
        ok = np.isfinite(f1) & np.isfinite(f2) & (np.abs(f1) < 1e-11) & (np.abs(f2) < 1e-11)
        return x2[ok], x3[ok]

    def local_mobility(self, phi1: float, phi2: float, phi3: float, modes: Sequence[int],
                       rtol: float = 1e-6) -> int:
        """``3 - rank d(f1, f2)/d(phi1, phi2, phi3)`` at a solution (rank by SVD, relative ``rtol``)."""
        return 3 - numerical_rank(self.jacobian(phi1, phi2, phi3, modes), rtol)

    # ------------------------------------------------------------ mechanisms
    def _pivots(self, phi1: float, phi2: float, phi3: float, modes: Sequence[int]) -> dict[str, tuple]:
        """World positions of all pivots: ``(fb, 'O' | 'Q' | 'Oc' | 'Qc')`` and ``'P1' .. 'P4'``."""
        ps = self.poses(phi1, phi2, phi3, modes)
        out: dict[Any, tuple] = {}
        for fb in self.fourbars:
            for key in ("O", "Q"):
                out[(fb.name, key)] = tuple(float(v) for v in _apply(ps[fb.near], getattr(fb, key)))
            for key in ("Oc", "Qc"):
                out[(fb.name, key)] = tuple(float(v) for v in _apply(ps[fb.far], getattr(fb, key)))
        for key, body in (("P1", "3"), ("P3", "3"), ("P2", "4"), ("P4", "4")):
            out[key] = tuple(float(v) for v in _apply(ps[body], self.P[key]))
        if not all(np.all(np.isfinite(v)) for v in out.values()):
            raise MechanismError("the chain cannot be assembled at these angles and modes")
        return out

    def mechanism(self, phi1: float, phi2: float, phi3: float, modes: Sequence[int]) -> Mechanism:
        """The 12-body, 16-revolute model (4 bodies + 8 rods) at a configuration.

        Raises :class:`~mobilitylab.core.errors.MechanismError` if four-bar 4 does not
        close there (rod lengths off by more than ``1e-6``).
        """
        f = self.constraints(phi1, phi2, phi3, modes)
        if not np.all(np.isfinite(f)) or max(abs(float(v)) for v in f) > 1e-6:
            raise MechanismError(f"four-bar 4 does not close at phi = ({phi1:.4g}, {phi2:.4g}, {phi3:.4g}), "
                                 f"modes {tuple(modes)}: (4.8) residuals {f[0]:.3g}, {f[1]:.3g}")
        X = self._pivots(phi1, phi2, phi3, modes)
        joints = []
        for fb in self.fourbars:
            for end, tip, rod in (("O", "Oc", "crank"), ("Q", "Qc", "rocker")):
                body = f"rod {fb.name}{rod[0]}"
                joints.append(Joint("R", (fb.near, body), name=f"{fb.name}{end}", point=X[(fb.name, end)]))
                joints.append(Joint("R", (body, fb.far), name=f"{fb.name}{tip}", point=X[(fb.name, tip)]))
        for a, b, rod in (("P1", "P2", "rod l4"), ("P3", "P4", "rod a4")):
            joints.append(Joint("R", ("3", rod), name=a, point=X[a]))
            joints.append(Joint("R", (rod, "4"), name=b, point=X[b]))
        return Mechanism(joints, motion="planar", ground="1", name=self.name)

    def joint_mechanism(self, phi1: float, phi2: float, phi3: float, modes: Sequence[int]) -> Mechanism:
        """The 4-body model: each four-bar is one joint of freedom one (planar ``twists`` joint).

        Its twist is the relative motion of the far body allowed by the two rods
        (a rotation about the crossing point of the rods, the instantaneous
        centre, or a translation if the rods are parallel).
        """
        X = self._pivots(phi1, phi2, phi3, modes)
        spec = [(fb.name, fb.near, fb.far, (X[(fb.name, "O")], X[(fb.name, "Oc")]),
                 (X[(fb.name, "Q")], X[(fb.name, "Qc")])) for fb in self.fourbars]
        spec.append(("4", "3", "4", (X["P1"], X["P2"]), (X["P3"], X["P4"])))
        joints = []
        for name, g, h, rod_a, rod_b in spec:
            rows = []
            for base, tip in (rod_a, rod_b):
                d = np.subtract(tip, base)
                rows.append([d[1] * tip[0] - d[0] * tip[1], d[0], d[1]])
            _, _, vt = np.linalg.svd(np.array(rows))
            twist = vt[-1]
            joints.append(Joint("twists", (g, h), name=f"four-bar {name}", twists=[twist]))
        return Mechanism(joints, motion="planar", ground="1", name=self.name + " (4 bodies, 4 joints)")

    def draw(self, ax: Any, phi1: float, phi2: float, phi3: float, modes: Sequence[int]) -> None:
        """Draw bodies (filled polygons of their pivots) and rods at a configuration."""
        X = self._pivots(phi1, phi2, phi3, modes)
        owners: dict[str, list] = {b: [] for b in self.bodies}
        for fb in self.fourbars:
            owners[fb.near] += [X[(fb.name, "O")], X[(fb.name, "Q")]]
            owners[fb.far] += [X[(fb.name, "Oc")], X[(fb.name, "Qc")]]
            for a, b in (("O", "Oc"), ("Q", "Qc")):
                ax.plot(*np.array([X[(fb.name, a)], X[(fb.name, b)]]).T, "k-", lw=1.5)
        owners["3"] += [X["P1"], X["P3"]]
        owners["4"] += [X["P2"], X["P4"]]
        for a, b in (("P1", "P2"), ("P3", "P4")):
            ax.plot(*np.array([X[a], X[b]]).T, "k--", lw=1.5)
        colors = {"1": "0.6", "2": "#1f77b4", "3": "#ff7f0e", "4": "#2ca02c"}
        for body, pts in owners.items():
            P = np.array(pts)
            c = P.mean(axis=0)
            order = np.argsort(np.arctan2(P[:, 1] - c[1], P[:, 0] - c[0]))
            ax.fill(*P[order].T, color=colors[body], alpha=0.45, lw=0)
            ax.text(*c, body, ha="center", va="center", fontsize=10, weight="bold")
        allp = np.array(list(X.values()))
        ax.plot(*allp.T, "ko", ms=3)
        for key in ("P1", "P2", "P3", "P4"):
            ax.annotate(key, X[key], textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.set_aspect("equal")


def _sign_change(f: np.ndarray) -> np.ndarray:
    """Cells ``(i, j)`` of a periodic grid where ``f`` takes both signs at the four corners."""
    corners = np.stack([f, np.roll(f, -1, 0), np.roll(f, -1, 1), np.roll(np.roll(f, -1, 0), -1, 1)])
    ok = np.all(np.isfinite(corners), axis=0)
    filled = np.where(np.isfinite(corners), corners, 0.0)
    return ok & (filled.min(axis=0) < 0) & (filled.max(axis=0) > 0)


# --------------------------------------------------------------------------- catalogue
def _register() -> None:
    from mobilitylab.mechanisms.catalogue import register

    @register("chain of four planar four-bars",
              "four bodies in a ring joined by four four-bars: 12 bodies, 16 revolutes (Fig. 4.5)",
              {"grubler": 1, "generic": 1, "instantaneous": 1, "defect": 0, "finite": 1}, "Sect. 4.2.3, (4.2)")
    def chain() -> Mechanism:
        return FourFourBars.generic().reference_mechanism()

    @register("chain of four parallelogram four-bars",
              "the ring of four four-bars with parallelograms: the bodies only translate, the rotations are dependent",
              {"grubler": 1, "generic": 1, "instantaneous": 2, "defect": 1, "finite": 2}, "Sect. 4.2.3, F = 2")
    def parallelogram_chain() -> Mechanism:
        return FourFourBars.parallelograms().reference_mechanism()


_register()
