"""Small mechanisms (and hand-built sparse Jacobians) shared by the tests of ``analysis/finite`` that the catalogue
does not hold."""

from __future__ import annotations

from collections.abc import Sequence
from types import SimpleNamespace

import numpy as np
import scipy.sparse as sps

from mobilitylab.analysis.finite._numerics import _Scaled
from mobilitylab.analysis.finite._sparse import SparseJacobian
from mobilitylab.core.model import Joint, Mechanism


def osculating_trammel(theta: float = 0.25, lam: float = 0.05, length: float = 2.0,
                       arm: Sequence[float] | None = None) -> Mechanism:
    """An elliptic trammel (a rod of ``length`` sliding on the two axes, at angle ``theta``) whose tracing
    point, at ``lam`` of the rod (ellipse semi-axes ``(1 - lam) L`` and ``lam L``), is pinned to a link from
    the centre of curvature of its ellipse, of the length of the radius of curvature.

    The link's circle osculates the ellipse, so the one flex is second order (the second-order form
    vanishes) but is stopped at third order by the change of curvature: shaky, rank 5 of 6 rows. ``arm``
    (a point) adds a body pinned to the link there, a joint on no loop.
    """
    p, q = (1 - lam) * length, lam * length
    A, B = (length * np.cos(theta), 0.0), (0.0, length * np.sin(theta))
    C = (p * np.cos(theta), q * np.sin(theta))
    K = ((p * p - q * q) / p * np.cos(theta) ** 3, (q * q - p * p) / q * np.sin(theta) ** 3)
    joints = [Joint("P", ("frame", "s1"), axis=(1, 0)), Joint("R", ("s1", "rod"), point=A),
              Joint("P", ("frame", "s2"), axis=(0, 1)), Joint("R", ("s2", "rod"), point=B),
              Joint("R", ("rod", "link"), point=C), Joint("R", ("link", "frame"), point=K)]
    if arm is not None:
        joints.append(Joint("R", ("link", "arm"), point=tuple(arm)))
    return Mechanism(joints, motion="planar")


def two_bars(eps: float = 0.0, arm: bool = False) -> Mechanism:
    """Two bars pinned end to end between the fixed points (0, 0) and (2, 0), the middle pin at (1, eps).

    Straight (``eps = 0``): one flex, the middle pin moving across, with a definite second-order form (the bars
    would have to stretch): shaky. ``arm`` adds a bar pinned to the frame alone at (4, 1), a joint on no loop.
    """
    joints = [Joint("R", ("frame", "bar1"), point=(0, 0)), Joint("R", ("bar1", "bar2"), point=(1, eps)),
              Joint("R", ("bar2", "frame"), point=(2, 0))]
    if arm:
        joints.append(Joint("R", ("frame", "arm"), point=(4, 1)))
    return Mechanism(joints, motion="planar")


def three_bars() -> Mechanism:
    """The straight two bars, and a third bar from their middle pin (1, 0) to the fixed point (3, 0)."""
    return Mechanism([Joint("R", ("frame", "bar1"), point=(0, 0)), Joint("R", ("bar1", "bar2"), point=(1, 0)),
                      Joint("R", ("bar2", "frame"), point=(2, 0)), Joint("R", ("bar2", "bar3"), point=(1, 0)),
                      Joint("R", ("bar3", "frame"), point=(3, 0))], motion="planar")


def change_point_fourbar() -> Mechanism:
    """Ground 2, crank 1, coupler 2, rocker 1, folded flat along the x axis: two flexes, two branches cross."""
    P = [(0, 0), (1, 0), (3, 0), (2, 0)]
    names = ("frame", "crank", "coupler", "rocker")
    return Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), point=P[i]) for i in range(4)], motion="planar")


def generic_fourbar(arm: bool = False) -> Mechanism:
    """A four-bar in general position (mobile, constant rank); ``arm`` adds a bar pinned to the frame at (4, 1)."""
    joints = [Joint("R", ("frame", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(0, 1)),
              Joint("R", ("b", "c"), point=(2, 1.5)), Joint("R", ("c", "frame"), point=(3, 0))]
    if arm:
        joints.append(Joint("R", ("frame", "arm"), point=(4, 1)))
    return Mechanism(joints, motion="planar")


def dense_message(bodies: int, variables: int, equations: int, limit: str) -> str:
    """The "unavailable" reason of a loop part above ``MAX_DENSE_ENTRIES`` on the dense path."""
    return (f"the loop part of {bodies} bodies has {variables} joint variables and {equations} loop equations: its "
            f"dense analysis would exceed {limit} numbers")


def hand_jacobian(Jd: np.ndarray, owner: SimpleNamespace | None = None, *,
                  power: np.ndarray | None = None) -> SparseJacobian:
    """A :class:`~mobilitylab.analysis.finite._sparse.SparseJacobian` of the matrix ``Jd`` with no body velocities
    (``nxi = 0``): the incidence form is ``J`` itself (no tree rows) and the weighted normal matrix ``J^T J``, so
    every kernel result has a dense reference.  ``owner`` holds the factorisation orders and the warm vector of the
    ``s_max`` estimate (a fresh one, with ``power`` as that vector, by default)."""
    Jm = sps.csr_matrix(np.asarray(Jd, dtype=float))
    n = Jm.shape[1]
    owner = owner if owner is not None else SimpleNamespace(_perm={}, _power=power)
    return SparseJacobian(lambda: (Jm, sps.csr_matrix((0, n)), Jm), Jm.shape, 0, owner)


class TwoVariableModel(_Scaled):
    """A stand-in for the scaled model in two variables ``x = (x0, x1)``: ``rows(x)`` gives the residual and
    the Jacobian; every configuration it is evaluated at is kept in ``calls``.  The model's
    ``second_derivative(w)`` (``w`` in joint units, ``q = vs * x``) is ``-g2 (w0 / vs0)^2`` for the first
    row, the one of ``x1 - g(x0)`` with ``g''(0) = g2``, and ``extra`` for the other rows.  The linear
    algebra (``step``, ``rank_null``, ``rank``, ``min_norm``) is the dense path's."""

    def __init__(self, rows, g2=0.0, extra=(), vs=(1.0, 1.0)):
        self.rows, self.calls = rows, []
        self.vs = np.array(vs, float)

        def second_derivative(w):
            return np.array([-g2 * (w[0] / self.vs[0]) ** 2, *extra])

        self.model = SimpleNamespace(nvars=2, second_derivative=second_derivative)

    def eval(self, x):
        self.calls.append(np.array(x, float))
        r, J = self.rows(np.asarray(x, float))
        return np.array(r, float), np.array(J, float)
