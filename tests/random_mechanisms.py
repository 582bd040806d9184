"""Random mechanism generators shared by the tests (seeded by the caller)."""

from __future__ import annotations

import numpy as np

from mobilitylab.core.model import Joint, Mechanism


def random_connected_pairs(rng: np.random.Generator, n: int, extra: int) -> list[tuple[int, int]]:
    """A random simple connected graph on n vertices: a random tree plus ``extra`` more edges."""
    pairs = [(int(rng.integers(0, k)), k) for k in range(1, n)]
    have = {frozenset(p) for p in pairs}
    candidates = [(a, b) for a in range(n) for b in range(a + 1, n) if frozenset((a, b)) not in have]
    rng.shuffle(candidates)
    pairs += candidates[:extra]
    return pairs


def random_body_bar(rng: np.random.Generator, n: int, extra: int, motion: str = "spatial") -> Mechanism:
    """Random mechanism whose joints are generic: 'lines' (spatial) or generic 'twists'."""
    D = 6 if motion == "spatial" else 3
    joints = []
    for a, b in random_connected_pairs(rng, n, extra):
        c = int(rng.integers(1, D))           # constraints of this joint
        if motion == "spatial":
            lines = [{"point": rng.normal(size=3).tolist(), "direction": rng.normal(size=3).tolist()}
                     for _ in range(c)]
            joints.append(Joint("lines", (f"b{a}", f"b{b}"), lines=lines))
        else:
            joints.append(Joint("twists", (f"b{a}", f"b{b}"), twists=rng.normal(size=(D - c, D)).tolist()))
    return Mechanism(joints, motion=motion, ground="b0")
