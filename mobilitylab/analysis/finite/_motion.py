"""Finite motions followed by continuation (:func:`finite_motion`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from mobilitylab.analysis.finite import DEFAULT_MOTION_STEP, RESIDUAL_FACTOR
from mobilitylab.analysis.finite._model import LoopModel
from mobilitylab.analysis.finite._numerics import _continue, _Scaled, _svd_rank
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import DEFAULT_RTOL
from mobilitylab.core.model import Mechanism


@dataclass
class MotionPath:
    """A finite motion found by continuation (:func:`finite_motion`).

    Attributes
    ----------
    model
        The :class:`LoopModel` (variables, labels).
    q
        Joint variables per configuration, shape ``(len(path), nvars)``; row 0 is
        the given configuration (all zero).  Radians for turns, lengths for slides.
    ranks, mobilities
        Rank of the loop Jacobian and instantaneous mobility ``nvars - rank``
        at every configuration.
    residuals
        Scaled loop residual at every configuration.
    step
        Step length used (dimensionless).
    stopped
        Why the continuation stopped early, or ``None``.
    """

    model: LoopModel
    q: np.ndarray
    ranks: list[int]
    mobilities: list[int]
    residuals: list[float]
    step: float
    stopped: str | None = None

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def labels(self) -> list[str]:
        """Names of the joint variables (columns of :attr:`q`)."""
        return self.model.labels

    def poses(self, i: int) -> dict[str, np.ndarray]:
        """Pose of every body at configuration ``i`` (see :meth:`LoopModel.poses`)."""
        return self.model.poses(self.q[i])

    def mechanism(self, i: int) -> Mechanism:
        """The mechanism moved to configuration ``i`` (joint points and axes in the fixed frame)."""
        return self.model.moved_mechanism(self.q[i])

    def distance(self) -> float:
        """Length of the path in the dimensionless variables."""
        x = self.q / self.model.var_scale[None, :]
        return float(np.sum(np.linalg.norm(np.diff(x, axis=0), axis=1)))


def finite_motion(mechanism: Mechanism, steps: int = 20, step: float = DEFAULT_MOTION_STEP,
                  direction: Sequence[float] | None = None, rtol: float = DEFAULT_RTOL) -> MotionPath:
    """Follow a finite motion of ``mechanism`` from its given configuration.

    Predictor-corrector continuation: a step of length ``step`` along the
    current first-order motion (the one closest to the previous direction), then
    Gauss-Newton back onto the assembled configurations within the hyperplane
    orthogonal to the step (pseudo-arclength).  A failed correction halves the
    step, at most four times; then the path ends and :attr:`MotionPath.stopped`
    says why (a shaky configuration stops at once).

    Parameters
    ----------
    mechanism
        A mechanism with the geometry of every joint (no ``lines`` joints).
    steps
        Number of steps.
    step
        Step length in dimensionless variables (radians; slides in length scales).
    direction
        Initial direction in joint variables (radians and lengths, one per
        column of :attr:`LoopModel.columns`); projected onto the first-order
        motions.  Default: the first flex, signed so its largest entry is positive.
    rtol
        Rank tolerance; configurations are assembled to ``RESIDUAL_FACTOR * rtol``.

    Returns
    -------
    MotionPath

    Examples
    --------
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> path = finite_motion(build("Bennett linkage"), steps=10, step=0.05)
    >>> len(path), path.stopped, set(path.mobilities)
    (11, None, {1})
    >>> m = path.mechanism(10)
    >>> from mobilitylab.analysis.instantaneous import instantaneous_mobility
    >>> instantaneous_mobility(m).mobility
    1
    """
    model = LoopModel(mechanism)
    sm = _Scaled(model)
    n = model.nvars
    x0 = np.zeros(n)
    _, J0 = sm.eval(x0)
    r0, _, _, Vt = _svd_rank(J0, rtol) if J0.size else (0, None, None, np.eye(n))
    V = Vt[r0:].T
    tol = RESIDUAL_FACTOR * rtol
    if V.shape[1] == 0:
        return MotionPath(model, x0[None, :].copy(), [r0], [n - r0], [0.0], step,
                          "no first-order motion (rigid)")
    if direction is None:
        t = V[:, 0].copy()
        if t[np.argmax(np.abs(t))] < 0:
            t = -t
    else:
        d = np.asarray(direction, float)
        if d.shape != (n,):
            raise MechanismError(f"direction must have {n} joint variables ({', '.join(model.labels)}), "
                                 f"got shape {d.shape}")
        d = d / model.var_scale
        t = V @ (V.T @ d)
        if np.linalg.norm(t) < 1e-9 * max(1.0, float(np.linalg.norm(d))):
            raise MechanismError("direction is not a first-order motion of the mechanism "
                                 "(its projection onto the flexes is zero)")
    xs, ranks, res, stopped = _continue(sm, x0, t, steps, step, rtol, tol)
    q = np.array(xs) * model.var_scale[None, :]
    return MotionPath(model, q, ranks, [n - r for r in ranks], res, step, stopped)

