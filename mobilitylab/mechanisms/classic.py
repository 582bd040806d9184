"""Classic mechanisms of the catalogue: four-bars, Stephenson and Sarrus, serial arms,
revolute loops, point contacts, Stewart platforms, Bennett's linkage.

Each builder is registered in :mod:`~mobilitylab.mechanisms.catalogue` with the
values that classical kinematics (or the book) states for it.

>>> from mobilitylab.mechanisms.catalogue import build
>>> build("planar four-bar").n
4
"""

from __future__ import annotations

import numpy as np

from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import register

# --------------------------------------------------------------------------- planar
FOURBAR_POINTS = [(0.0, 0.0), (0.4, 0.8), (2.1, 1.3), (2.5, 0.0)]


@register("planar four-bar", "crank, coupler and rocker on a fixed frame (the README example)",
          {"grubler": 1, "generic": 1, "instantaneous": 1, "defect": 0, "finite": 1},
          "Sect. 4.1, (4.4)")
def planar_fourbar(points: list[tuple[float, float]] | None = None) -> Mechanism:
    A, B, C, Dp = points or FOURBAR_POINTS
    return Mechanism([
        Joint("R", ("frame", "crank"), name="A", point=A),
        Joint("R", ("crank", "coupler"), name="B", point=B),
        Joint("R", ("coupler", "rocker"), name="C", point=C),
        Joint("R", ("rocker", "frame"), name="D", point=Dp)],
        motion="planar", name="planar four-bar")


@register("planar four-bar as spatial",
          "the planar four-bar counted as a spatial mechanism: four parallel revolute axes",
          {"grubler": -2, "generic": 0, "instantaneous": 1, "defect": 3},
          "Sect. 4.1, remark after Theorem 4.1")
def planar_fourbar_as_spatial(points: list[tuple[float, float]] | None = None) -> Mechanism:
    pts = points or FOURBAR_POINTS
    names = ["frame", "crank", "coupler", "rocker"]
    return Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), point=(*pts[i], 0.0), axis=(0, 0, 1))
                      for i in range(4)], name="planar four-bar as spatial")


@register("spherical four-bar", "four revolute axes through one point",
          {"grubler": 1, "generic": 1, "instantaneous": 1, "defect": 0, "finite": 1}, "Sect. 4.1")
def spherical_fourbar() -> Mechanism:
    axes = _spherical_axes()
    names = ["frame", "input", "coupler", "output"]
    return Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), axis=axes[i]) for i in range(4)],
                     motion="spherical", name="spherical four-bar")


def _spherical_axes() -> list[np.ndarray]:
    angles = [(0.0, 0.3), (0.9, 0.5), (1.9, 0.35), (3.2, 0.6)]
    return [np.array([np.cos(a) * np.sin(b), np.sin(a) * np.sin(b), np.cos(b)]) for a, b in angles]


@register("spherical four-bar as spatial", "the spherical four-bar counted as a spatial mechanism",
          {"grubler": -2, "generic": 0, "instantaneous": 1, "defect": 3},
          "Sect. 4.1, remark after Theorem 4.1")
def spherical_fourbar_as_spatial() -> Mechanism:
    axes = _spherical_axes()
    names = ["frame", "input", "coupler", "output"]
    return Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), point=(0, 0, 0), axis=axes[i])
                      for i in range(4)], name="spherical four-bar as spatial")


@register("two systems sharing the fixed body",
          "an overbraced truss (F1 = -1) and a four-bar (F2 = 1) that share only the fixed body 0",
          {"grubler": 0, "generic": 1, "instantaneous": 1, "defect": 1, "finite": 1,
           "rigid_subsystems": [["0", "a", "b", "c"]]},
          "Sect. 4.1, the warning about subsystems")
def two_systems_sharing_ground() -> Mechanism:
    P = {"0a": (0.0, 0.0), "ab": (0.5, 1.0), "b0": (1.0, 0.0), "bc": (1.5, 1.1), "c0": (2.0, 0.1),
         "0d": (4.0, 0.0), "de": (4.3, 1.0), "eg": (5.6, 1.4), "g0": (6.2, 0.0)}
    J = [("0a", "0", "a"), ("ab", "a", "b"), ("b0", "b", "0"), ("bc", "b", "c"), ("c0", "c", "0"),
         ("0d", "0", "d"), ("de", "d", "e"), ("eg", "e", "g"), ("g0", "g", "0")]
    return Mechanism([Joint("R", (x, y), name=k, point=P[k]) for k, x, y in J], motion="planar",
                     ground="0", name="two systems sharing the fixed body")


@register("Stephenson six-bar", "a six-bar with two ternary links not joined to each other",
          {"grubler": 1, "generic": 1, "instantaneous": 1, "defect": 0, "finite": 1}, "classical")
def stephenson_sixbar() -> Mechanism:
    # frame (ternary: pivots A, D, F), link 1 ternary (A, B, E), binary links 2, 3, 4, 5
    P = {"A": (0, 0), "B": (0.5, 1.2), "C": (2.0, 1.5), "D": (2.6, 0), "E": (0.9, 0.4),
         "G": (1.8, -1.0), "F": (3.5, -1.2)}
    J = [("A", "frame", "l1"), ("B", "l1", "l2"), ("C", "l2", "l3"), ("D", "l3", "frame"),
         ("E", "l1", "l4"), ("G", "l4", "l5"), ("F", "l5", "frame")]
    return Mechanism([Joint("R", (a, b), name=k, point=P[k]) for k, a, b in J], motion="planar",
                     ground="frame", name="Stephenson six-bar")


@register("parallelogram with a redundant link",
          "a parallelogram four-bar with a fifth link parallel to two of its sides",
          {"grubler": 0, "generic": 0, "instantaneous": 1, "defect": 1, "finite": 1}, "classical")
def parallelogram_redundant() -> Mechanism:
    P = {"A": (0, 0), "B": (0.6, 1.0), "C": (2.6, 1.0), "D": (2.0, 0.0), "E": (1.0, 0.0),
         "F": (1.6, 1.0)}
    J = [("A", "frame", "left"), ("B", "left", "top"), ("C", "top", "right"), ("D", "right", "frame"),
         ("E", "frame", "middle"), ("F", "middle", "top")]
    return Mechanism([Joint("R", (a, b), name=k, point=P[k]) for k, a, b in J], motion="planar",
                     ground="frame", name="parallelogram with a redundant link")


# --------------------------------------------------------------------------- spatial
def _rng_axes(seed: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(k, 3))
    axes = rng.normal(size=(k, 3))
    return pts, axes / np.linalg.norm(axes, axis=1)[:, None]


@register("serial arm (tree)", "a six-revolute robot arm, a tree: F = sum of f (4.3)",
          {"grubler": 6, "generic": 6, "instantaneous": 6, "defect": 0, "finite": 6}, "(4.3)")
def serial_arm(joints: int = 6, seed: int = 1) -> Mechanism:
    pts, axes = _rng_axes(seed, joints)
    return Mechanism([Joint("R", (f"link{i}", f"link{i + 1}"), point=pts[i], axis=axes[i])
                      for i in range(joints)], name="serial arm")


@register("revolute loop", "a simple closed chain of k revolutes with generic axes (Theorem 4.1)",
          {"grubler": 1, "generic": 1, "instantaneous": 1, "defect": 0, "finite": 1},
          "Theorem 4.1, (4.5): 7 revolutes for F = 1")
def revolute_loop(k: int = 7, seed: int = 7) -> Mechanism:
    pts, axes = _rng_axes(seed, k)
    return Mechanism([Joint("R", (f"b{i}", f"b{(i + 1) % k}"), point=pts[i], axis=axes[i])
                      for i in range(k)], name=f"{k}R loop")


def _five_point_lines(through_point: bool, seed: int = 5) -> list[dict[str, list[float]]]:
    rng = np.random.default_rng(seed)
    if through_point:
        c = np.array([0.2, 0.1, 0.3])
        return [{"point": (c + 0.0).tolist(), "direction": rng.normal(size=3).tolist()} for _ in range(5)]
    return [{"point": rng.normal(size=3).tolist(), "direction": rng.normal(size=3).tolist()}
            for _ in range(5)]


@register("five-point contact", "a body on five generic constraint lines (Sect. 4.2.1): f = 1 + d",
          {"grubler": 1, "generic": 1, "instantaneous": 1, "defect": 0}, "Sect. 4.2.1, (4.6)")
def five_point_contact() -> Mechanism:
    return Mechanism([Joint("lines", ("frame", "body"), lines=_five_point_lines(False))],
                     name="five-point contact")


@register("five lines through one point", "five constraint lines through one point: only rotations remain",
          {"grubler": 1, "generic": 1, "instantaneous": 3, "defect": 2}, "Sect. 4.2.1")
def five_lines_through_point() -> Mechanism:
    return Mechanism([Joint("lines", ("frame", "body"), lines=_five_point_lines(True))],
                     name="five lines through one point")


def _stewart_geometry() -> tuple[np.ndarray, np.ndarray]:
    base = np.array([[np.cos(a), np.sin(a), 0.0] for a in np.radians([0, 40, 120, 160, 240, 280])]) * 2.0
    top = np.array([[np.cos(a), np.sin(a), 1.5] for a in np.radians([-20, 60, 100, 180, 220, 300])])
    return base, top


def stewart(base_joint: str = "U") -> Mechanism:
    """Stewart platform: six legs, each a ``base_joint`` (``"U"`` or ``"S"``) at the base, a prismatic joint
    and a ball at the top."""
    base, top = _stewart_geometry()
    joints = []
    for i in range(6):
        d = top[i] - base[i]
        d = d / np.linalg.norm(d)
        if base_joint == "U":
            a1 = np.cross(d, [0, 0, 1.0])
            a1 /= np.linalg.norm(a1)
            joints.append(Joint("U", ("base", f"cylinder{i + 1}"), point=base[i], axes=[a1, np.cross(d, a1)]))
        else:
            joints.append(Joint("S", ("base", f"cylinder{i + 1}"), point=base[i]))
        joints.append(Joint("P", (f"cylinder{i + 1}", f"piston{i + 1}"), axis=d))
        joints.append(Joint("S", (f"piston{i + 1}", "platform"), point=top[i]))
    return Mechanism(joints, ground="base", name=f"Stewart platform ({base_joint}PS legs)")


for _legs, _what, _expected in (
        ("U", "universal joint at the base, ball at the top",
         {"grubler": 6, "generic": 6, "instantaneous": 6, "defect": 0, "idle": 0}),
        ("S", "balls at both ends: each leg spins idly",
         {"grubler": 12, "generic": 12, "instantaneous": 12, "defect": 0, "idle": 6})):
    register(f"Stewart platform ({_legs}PS legs)", f"six telescopic legs, {_what}", _expected, "classical",
             params={"base_joint": _legs})(stewart)


@register("Bennett linkage", "the overconstrained spatial 4R loop of Bennett",
          {"grubler": -2, "generic": 0, "instantaneous": 1, "defect": 3, "finite": 1}, "classical")
def bennett(a: float = 1.0, b: float = 1.6, alpha: float = 0.5, theta: float = 0.7) -> Mechanism:
    """Bennett linkage: opposite links equal, ``a / sin(alpha) = b / sin(beta)``."""
    beta = float(np.arcsin(np.clip(b * np.sin(alpha) / a, -1, 1)))
    # joint angle relation: tan(theta2/2) = sin((beta+alpha)/2)/sin((beta-alpha)/2) / tan(theta1/2),
    # and the opposite joint angles are theta3 = -theta1, theta4 = -theta2 (mod 2 pi): then the
    # product of the four Denavit-Hartenberg steps is the identity and the loop closes
    theta2 = 2 * np.arctan(np.sin((beta + alpha) / 2) / np.sin((beta - alpha) / 2) / np.tan(theta / 2))
    frames = _dh_chain([(a, alpha, theta), (b, beta, theta2), (a, alpha, -theta), (b, beta, -theta2)])
    names = ["l0", "l1", "l2", "l3"]
    return Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), point=frames[i][1], axis=frames[i][0])
                      for i in range(4)], name="Bennett linkage")


def _dh_chain(params: list[tuple[float, float, float]]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Joint axes (z_i, origin_i) of a chain given by (link length a, twist alpha, joint angle theta)."""
    T = np.eye(4)
    out = []
    for a, alpha, theta in params:
        out.append((T[:3, 2].copy(), T[:3, 3].copy()))
        ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        step = np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                         [0, sa, ca, 0], [0, 0, 0, 1.0]])
        T = T @ step
    return out


@register("Sarrus linkage", "two plates joined by two limbs of three parallel revolutes each (limbs not parallel)",
          {"grubler": 0, "generic": 0, "instantaneous": 1, "defect": 1, "finite": 1}, "classical")
def sarrus(h: float = 0.8) -> Mechanism:
    """Sarrus linkage: the top plate moves on a straight line above the bottom plate."""
    limbs = [((1.0, 0.0, 0.0), [(0, 1, 0), (0, 1.5, h), (0, 1, 2 * h)]),
             ((0.0, 1.0, 0.0), [(-1, 0, 0), (-1.5, 0, h), (-1, 0, 2 * h)])]
    joints = []
    for k, (axis, (p0, p1, p2)) in enumerate(limbs):
        joints += [Joint("R", ("bottom", f"arm{k}a"), point=p0, axis=axis),
                   Joint("R", (f"arm{k}a", f"arm{k}b"), point=p1, axis=axis),
                   Joint("R", (f"arm{k}b", "top"), point=p2, axis=axis)]
    return Mechanism(joints, ground="bottom", name="Sarrus linkage")
