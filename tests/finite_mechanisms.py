"""Small mechanisms shared by the tests of ``analysis/finite`` that the catalogue does not hold."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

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
