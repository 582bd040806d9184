"""Grübler's formula (4.1)–(4.5) of Wittenburg's *Kinematics*, with the defect ``d``.

.. math::

    F = D\\,(n - 1 - m) + d + \\sum_{i=1}^m f_i

with ``D = 6`` for spatial mechanisms (4.1) and ``D = 3`` for planar and
spherical ones (4.2).  ``n`` counts the bodies (the fixed one included) and
``m`` the joints; ``d`` is the number of dependent constraints, which the counts
alone cannot see (they need the geometry: see :mod:`mobilitylab.analysis.instantaneous`).

Examples
--------
The planar four-bar, counted as planar and as spatial (the book's remark after
Theorem 4.1: as a spatial mechanism it needs ``d = 3`` to move):

>>> grubler(n=4, joint_freedoms=[1, 1, 1, 1], D=3)
1
>>> grubler(n=4, joint_freedoms=[1, 1, 1, 1], D=6)
-2
>>> grubler(n=4, joint_freedoms=[1, 1, 1, 1], D=6, defect=3)
1
"""

from __future__ import annotations

from typing import Sequence

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism


def grubler(n: int, joint_freedoms: Sequence[int], D: int = 6, defect: int = 0) -> int:
    """Degree of freedom by Grübler's formula (4.1) or (4.2).

    Parameters
    ----------
    n
        Number of bodies, the fixed body included.
    joint_freedoms
        The freedom ``f_i`` of every joint (``m = len(joint_freedoms)``).
    D
        6 for spatial mechanisms, 3 for planar and spherical ones.
    defect
        The number ``d`` of dependent constraints (default 0, Grübler's original).

    Returns
    -------
    int
        ``F = D (n - 1 - m) + d + sum(f_i)``.
    """
    if D not in (3, 6):
        raise MechanismError(f"D must be 6 (spatial) or 3 (planar, spherical), got {D}")
    if n < 1:
        raise MechanismError(f"a mechanism needs at least one body, got n = {n}")
    m = len(joint_freedoms)
    return D * (n - 1 - m) + int(defect) + int(sum(joint_freedoms))


def grubler_of(mechanism: Mechanism, defect: int = 0) -> int:
    """Grübler's count for a :class:`~mobilitylab.core.model.Mechanism` (shared pins expanded).

    >>> from mobilitylab.mechanisms.catalogue import build
    >>> grubler_of(build("two systems sharing the fixed body"))
    0
    """
    return grubler(mechanism.n, [p.f for p in mechanism.pairs], mechanism.D, defect)


def tree_freedom(joint_freedoms: Sequence[int]) -> int:
    """Equation (4.3): a tree (``m = n - 1``, ``d = 0``) has ``F = sum(f_i)``.

    >>> tree_freedom([1, 1, 1, 1, 1, 1])   # a six-axis robot arm
    6
    """
    return int(sum(joint_freedoms))


def simple_loop_freedom(joint_freedoms: Sequence[int], D: int = 6, defect: int = 0) -> int:
    """Equation (4.4): a simple closed chain (``m = n``) has ``F = -D + d + sum(f_i)``.

    >>> simple_loop_freedom([1] * 7)     # Theorem 4.1: seven revolutes
    1
    >>> simple_loop_freedom([1] * 4, D=3)
    1
    """
    return grubler(len(joint_freedoms), joint_freedoms, D, defect)


def mobility_one_joint_count(D: int = 6) -> int:
    """Theorem 4.1 (4.5): the number of joint variables of a simple closed chain with ``F = 1, d = 0``.

    >>> mobility_one_joint_count(6), mobility_one_joint_count(3)
    (7, 4)
    """
    if D not in (3, 6):
        raise MechanismError(f"D must be 6 or 3, got {D}")
    return D + 1
