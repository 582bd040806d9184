"""The joint registry: one row per entry of mobilitylab.core.joints.JOINTS.

A new joint type is one registry entry plus one row in ``ROWS`` (an example of
its geometry); every test below then runs for it: counts and twist basis, the
one-line errors for a missing or a stray field, finite mobility, the moved
mechanism of the finite analysis, poles and the planar drawing.
"""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.analysis.finite import LoopModel, finite_mobility
from mobilitylab.analysis.poles import joint_poles
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.joints import GEOMETRY_FIELDS, JOINTS, MOTIONS, joint_type, names
from mobilitylab.core.kinematics import group, product_of_exponentials
from mobilitylab.core.linalg import numerical_rank
from mobilitylab.core.model import JOINT_DESCRIPTIONS, JOINT_TYPES, Joint, Mechanism

#: An example of every registry entry's geometry, in general position.
ROWS: dict[tuple[str, str], dict] = {
    ("spatial", "R"): dict(point=(0.1, 0.2, 0.3), axis=(0.0, 0.3, 1.0)),
    ("spatial", "P"): dict(axis=(0.2, 1.0, 0.4)),
    ("spatial", "H"): dict(point=(0.1, -0.2, 0.3), axis=(0.3, 0.1, 1.0), pitch=0.25),
    ("spatial", "C"): dict(point=(-0.3, 0.2, 0.1), axis=(1.0, 0.2, 0.1)),
    ("spatial", "U"): dict(point=(0.2, 0.1, -0.1), axes=[(1.0, 0.1, 0.0), (0.0, 0.2, 1.0)]),
    ("spatial", "S"): dict(point=(0.4, 0.1, 0.2)),
    ("spatial", "E"): dict(normal=(0.2, 0.1, 1.0)),
    ("spatial", "lines"): dict(lines=[{"point": (0, 0, 0), "direction": (1, 0, 0)},
                                      {"point": (0, 1, 0), "direction": (0, 0, 1)}]),
    ("spatial", "twists"): dict(twists=[[0, 0, 1, 0.1, 0, 0], [0, 0, 0, 1, 0, 0]]),
    ("planar", "R"): dict(point=(0.5, 0.2)),
    ("planar", "P"): dict(axis=(1.0, 0.5)),
    ("planar", "slot"): dict(point=(0.5, 0.2), axis=(1.0, 0.5)),
    ("planar", "twists"): dict(twists=[[1.0, 0.2, 0.3]]),
    ("spherical", "R"): dict(axis=(0.1, 0.2, 1.0), point=(0.2, 0.4, 2.0)),
    ("spherical", "twists"): dict(twists=[[0.0, 0.3, 1.0], [1.0, 0.0, 0.0]]),
}

#: Planar joint types that have no drawn symbol (a drawing of them raises a one-line error).
NOT_DRAWN = {"twists"}

ENTRIES = sorted(JOINTS)
IDS = [f"{motion}-{kind}" for motion, kind in ENTRIES]


def one_joint(motion: str, kind: str, bodies=("g", "b"), **geometry) -> Mechanism:
    return Mechanism([Joint(kind, bodies, **(geometry or ROWS[(motion, kind)]))], motion=motion)


def test_every_entry_has_a_row() -> None:
    assert set(ROWS) == set(JOINTS), "add one row to ROWS for every joint type of the registry"


def test_model_tables_come_from_the_registry() -> None:
    assert set(JOINT_TYPES) == set(MOTIONS)
    for motion in MOTIONS:
        assert list(JOINT_TYPES[motion]) == names(motion)
    assert set(JOINT_DESCRIPTIONS) == {kind for _, kind in JOINTS}


@pytest.mark.parametrize("motion, kind", ENTRIES, ids=IDS)
def test_counts_and_twist_basis(motion: str, kind: str) -> None:
    spec = joint_type(motion, kind)
    m = one_joint(motion, kind)
    pair = m.pairs[0]
    assert JOINT_TYPES[motion][kind] == spec.freedom_text
    assert pair.f == spec.nominal_freedom(m.joints[0], "j") == m.sum_f
    if spec.freedom is not None:
        assert pair.f == spec.freedom
    assert pair.twists.shape == (pair.f, MOTIONS[motion])
    assert numerical_rank(pair.twists) == pair.f
    assert spec.description and JOINT_DESCRIPTIONS[kind]


@pytest.mark.parametrize("motion, kind", ENTRIES, ids=IDS)
def test_a_missing_field_is_named(motion: str, kind: str) -> None:
    spec = joint_type(motion, kind)
    for name in spec.required:
        geometry = {k: v for k, v in ROWS[(motion, kind)].items() if k != name}
        if not geometry:
            if spec.count_field:
                with pytest.raises(MechanismError, match=f"field {name!r}"):
                    Mechanism([Joint(kind, ("g", "b"))], motion=motion)
            else:
                assert not Mechanism([Joint(kind, ("g", "b"))], motion=motion).has_geometry
            continue
        with pytest.raises(MechanismError, match=f"joint #1: missing field {name!r}"):
            Mechanism([Joint(kind, ("g", "b"), **geometry)], motion=motion)


@pytest.mark.parametrize("motion, kind", ENTRIES, ids=IDS)
def test_a_stray_field_is_named(motion: str, kind: str) -> None:
    spec = joint_type(motion, kind)
    stray = next(f for f in GEOMETRY_FIELDS if f not in spec.required and f not in spec.optional)
    geometry = dict(ROWS[(motion, kind)], **{stray: ROWS[("spatial", "R")].get(stray, [1.0, 0.0, 0.0])})
    with pytest.raises(MechanismError, match=f"joint #1: field {stray!r} is not used by a {motion} {kind!r}"):
        Mechanism([Joint(kind, ("g", "b"), **geometry)], motion=motion)


@pytest.mark.parametrize("motion, kind", ENTRIES, ids=IDS)
def test_finite_mobility_of_one_joint(motion: str, kind: str) -> None:
    m = one_joint(motion, kind)
    result = finite_mobility(m)
    spec = joint_type(motion, kind)
    if spec.finite_unavailable:
        assert result.mobility is None and spec.finite_unavailable in result.verdict
    else:
        assert result.mobility == m.pairs[0].f
    if spec.finite:
        assert LoopModel(m).nvars == m.pairs[0].f
    else:
        with pytest.raises(MechanismError, match="finite motion is not defined"):
            LoopModel(m)


def _span_equal(A: np.ndarray, B: np.ndarray) -> bool:
    return numerical_rank(A) == numerical_rank(B) == numerical_rank(np.vstack([A, B]))


@pytest.mark.parametrize("motion, kind", [e for e in ENTRIES if JOINTS[e].finite],
                         ids=[i for e, i in zip(ENTRIES, IDS) if JOINTS[e].finite])
def test_moved_mechanism_carries_the_geometry(motion: str, kind: str) -> None:
    """Two joints of the type in series; after a finite motion each joint's moved geometry gives the twists
    ``Ad(T_a exp(S_0 q_0) ... exp(S_(t-1) q_(t-1))) S_t`` of its freedoms (computed here without the registry)."""
    geometry = ROWS[(motion, kind)]
    m = Mechanism([Joint(kind, ("g", "b"), **geometry), Joint(kind, ("b", "c"), **geometry)], motion=motion)
    model = LoopModel(m)
    q = np.linspace(0.3, 0.9, model.nvars)
    moved = model.moved_mechanism(q)
    g = group(motion)
    f = m.pairs[0].f
    q1, q2 = q[:f], q[f:]
    pose_b = product_of_exponentials(m.pairs[0].twists, q1, motion)
    for pair, frame, angles in ((m.pairs[0], g.identity(), q1), (m.pairs[1], pose_b, q2)):
        S = pair.twists
        expected = np.array([g.adjoint(frame @ product_of_exponentials(S[:t], angles[:t], motion)) @ S[t]
                             for t in range(len(S))])
        got = moved.pairs[pair.index].twists
        assert _span_equal(got, expected), (pair.label, got, expected)
    assert model.col_start[1] == f


@pytest.mark.parametrize("kind", names("planar"))
def test_planar_joint_poles_and_symbols(kind: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from mobilitylab.viz.planar import JOINT_SYMBOLS, draw_planar_mechanism

    m = one_joint("planar", kind)
    poles = joint_poles(m)
    if m.pairs[0].f == 1:
        pole = poles[frozenset(("g", "b"))]
        assert pole.source == joint_type("planar", kind).pole
        w, vx, vy = m.pairs[0].twists[0]
        x, y, h = pole.h
        assert np.allclose([vx * h - w * y, vy * h + w * x], 0), "the pole has zero velocity"
    else:
        assert not poles
    if kind in NOT_DRAWN:
        with pytest.raises(MechanismError, match="cannot be drawn"):
            draw_planar_mechanism(m)
    else:
        assert kind in JOINT_SYMBOLS, f"planar joint type {kind!r} needs a symbol in viz.planar.JOINT_SYMBOLS"
        draw_planar_mechanism(m)


# The registry's own decisions, with literal expectations (messages, tolerances on both sides, twists by hand).

def _one(motion: str, kind: str, **geometry) -> Mechanism:
    return Mechanism([Joint(kind, ("g", "b"), **geometry)], motion=motion)


def _message(motion: str, kind: str, **geometry) -> str:
    with pytest.raises(MechanismError) as err:
        _one(motion, kind, **geometry)
    return str(err.value)


def test_freedom_text_of_the_counted_types():
    assert joint_type("spatial", "lines").freedom_text == "6 - number of lines"
    assert joint_type("planar", "twists").freedom_text == "number of twists"
    assert joint_type("spatial", "U").freedom_text == 2
    assert JOINT_TYPES["spherical"] == {"R": 1, "twists": "number of twists"}


def test_messages_of_the_registry():
    seven = [[(0, 0, k), (1, 0, 0)] for k in range(7)]
    assert _message("spatial", "lines", lines=seven) == ("joint #1: field 'lines' holds 7 lines, at most 6 are "
                                                         "possible")
    assert _message("planar", "twists", twists=[[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0]]) == (
        "joint #1: field 'twists' holds 4 twists, at most 3 are possible")
    assert _message("planar", "twists", twists=[[1, 0, 0], [2, 0, 0]]) == (
        "joint #1: field 'twists' holds linearly dependent twists; give a basis of the joint's freedoms")
    assert _message("spatial", "R", point=(0, 0, 0)) == (
        "joint #1: missing field 'axis' (a spatial 'R' joint needs 'point', 'axis')")
    assert _message("planar", "P", axis=(1, 0), point=(0, 0)) == (
        "joint #1: field 'point' is not used by a planar 'P' joint (it takes 'axis')")
    assert _message("spatial", "U", point=(0, 0, 0), axes=[(1, 0, 0)]) == (
        "joint #1: field 'axes' must hold exactly 2 axes, got 1")
    assert _message("spatial", "U", point=(0, 0, 0), axes=[(1, 0, 0), (-3, 0, 0)]) == (
        "joint #1: the two 'axes' of a universal joint must not be parallel")
    assert _message("spatial", "U", point=(0, 0, 0), axes=[(1, 0, 0), (0, 0, 0)]) == (
        "joint #1: field 'axes[1]' must not be the zero vector")
    assert _message("spatial", "U", point=(0, 0, 0), axes=[(0, 0, 0), (1, 0, 0)]) == (
        "joint #1: field 'axes[0]' must not be the zero vector")
    assert _message("spatial", "lines", lines=[{"point": (0, 0, 0), "direction": (1, 0, 0), "x": 1, "a": 2}]) == (
        "joint #1: field 'lines[0]' has unknown key 'a' (a line has 'point' and 'direction')")
    assert _message("spatial", "lines", lines=[{"direction": (1, 0, 0)}]) == (
        "joint #1: field 'lines[0]' is missing 'point'")
    assert _message("spatial", "lines", lines=[[(0, 0, 0), (1, 0, 0)], [(0, 0, 0)]]) == (
        "joint #1: field 'lines[1]' must be {'point': [...], 'direction': [...]}")
    assert _message("spatial", "lines", lines=[[(0, 0, 0), (0, 0, 0)]]) == (
        "joint #1: field 'lines[0].direction' must not be the zero vector")
    assert _message("spatial", "lines", lines=[[(0, 0), (1, 0, 0)]]) == (
        "joint #1: field 'lines[0].point' must have 3 coordinates, got 2 coordinates")
    assert _message("spatial", "H", point=(0, 0, 0), axis=(0, 0, 1), pitch="x") == (
        "joint #1: field 'pitch' must be a number")
    assert _message("spatial", "twists", twists=[[1, 0, 0]]) == (
        "joint #1: field 'twists[0]' must have 6 coordinates, got 3 coordinates")
    with pytest.raises(MechanismError, match=r"^joint 'A': unknown joint type \['R'\] for a planar mechanism "
                                             r"\(field 'type' must be one of 'R', 'P', 'slot', 'twists'\)$"):
        joint_type("planar", ["R"], "joint 'A'")                   # an unhashable type name
    with pytest.raises(MechanismError, match="^joint: unknown joint type 'S' for a spherical mechanism"):
        joint_type("spherical", "S")


@pytest.mark.parametrize("eps, parallel", [(1e-10, True), (1e-8, False)])
def test_universal_joint_parallel_tolerance_on_both_sides(eps, parallel):
    from mobilitylab.core.joints import PARALLEL_TOL

    assert PARALLEL_TOL == 1e-9
    geometry = dict(point=(0, 0, 0), axes=[(1, 0, 0), (1, eps, 0)])   # |u1 x u2| = eps (to 1e-20)
    if parallel:
        with pytest.raises(MechanismError, match="must not be parallel"):
            _one("spatial", "U", **geometry)
    else:
        assert _one("spatial", "U", **geometry).pairs[0].f == 2


@pytest.mark.parametrize("distance, offset, through", [
    (1.0, 0.5e-9, True), (1.0, 2e-9, False),         # near the centre the tolerance is 1e-9 (absolute)
    (1e4, 0.5e-5, True), (1e4, 2e-5, False),         # far along the axis it grows with the distance
    (0.0, 0.5e-9, True), (0.0, 2e-9, False),
])
def test_spherical_axis_through_the_centre_tolerance(distance, offset, through):
    c = np.array([1.0, -2.0, 3.0])
    p = c + distance * np.array([0.0, 0.0, 1.0]) + offset * np.array([1.0, 0.0, 0.0])
    m = lambda: Mechanism([Joint("R", ("g", "b"), axis=(0, 0, 1), point=p)], motion="spherical", center=c)  # noqa: E731
    if through:
        assert m().pairs[0].twists.tolist() == [[0.0, 0.0, 1.0]]
    else:
        with pytest.raises(MechanismError) as err:
            m()
        assert str(err.value) == (f"joint #1: the axis of a spherical R joint must pass through the centre "
                                  f"[1.0, -2.0, 3.0] (field 'point' is {offset:.3g} off it)")


def test_twists_by_hand():
    def twists(motion, kind, **g):
        return _one(motion, kind, **g).pairs[0].twists.tolist()

    assert twists("spatial", "R", point=(1, 2, 3), axis=(0, 0, 2)) == [[0, 0, 1, 2, -1, 0]]
    assert twists("spatial", "P", axis=(0, 3, 4)) == [[0, 0, 0, 0, 0.6, 0.8]]
    assert twists("spatial", "H", point=(1, 0, 0), axis=(0, 0, 1), pitch=0.5) == [[0, 0, 1, 0, -1, 0.5]]
    assert twists("spatial", "C", point=(0, 1, 0), axis=(1, 0, 0)) == [[1, 0, 0, 0, 0, -1], [0, 0, 0, 1, 0, 0]]
    assert twists("spatial", "U", point=(0, 0, 1), axes=[(1, 0, 0), (0, 2, 0)]) == [
        [1, 0, 0, 0, 1, 0], [0, 1, 0, -1, 0, 0]]
    assert twists("spatial", "S", point=(0, 0, 1)) == [
        [1, 0, 0, 0, 1, 0], [0, 1, 0, -1, 0, 0], [0, 0, 1, 0, 0, 0]]
    assert twists("planar", "R", point=(2, 1)) == [[1, 1, -2]]
    assert twists("planar", "P", axis=(3, 4)) == [[0, 0.6, 0.8]]
    assert twists("planar", "slot", point=(2, 1), axis=(0, 5)) == [[1, 1, -2], [0, 0, 1]]
    assert twists("spherical", "R", axis=(0, 4, 3)) == [[0, 0.8, 0.6]]
    assert twists("planar", "twists", twists=[[0, 3, 4]]) == [[0, 0.6, 0.8]]   # scaled to unit length


@pytest.mark.parametrize("normal", [(0, 0, 1), (0.2, 0.1, 1.0), (1, 0, 0), (0, -2, 0.1), (3, 3, 3)])
def test_planar_contact_turns_about_the_normal_and_slides_in_the_plane(normal):
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    T = _one("spatial", "E", normal=normal).pairs[0].twists
    assert np.allclose(T[0], np.r_[n, 0, 0, 0])
    for t in T[1:]:
        assert np.allclose(t[:3], 0) and np.isclose(np.linalg.norm(t[3:]), 1) and np.isclose(t[3:] @ n, 0)
    assert np.isclose(T[1, 3:] @ T[2, 3:], 0)                      # two different directions in the plane


def test_lines_joint_counts_and_twists():
    contact = _one("spatial", "lines", lines=[{"point": (0, 0, 1), "direction": (1, 0, 0)}])
    (pair,) = contact.pairs
    assert (pair.f, pair.constraints) == (5, 1)
    wrench = np.array([1.0, 0, 0, 0, 1, 0])                        # the force along x through (0, 0, 1)
    assert np.allclose(pair.twists[:, :3] @ wrench[3:] + pair.twists[:, 3:] @ wrench[:3], 0)
    six = [[(0, 0, k), (1, 0, 0)] for k in range(3)] + [[(k, 0, 0), (0, 1, 0)] for k in range(3)]
    assert _one("spatial", "lines", lines=six).sum_f == 0


def test_descriptions_take_the_first_entry_of_each_name():
    from mobilitylab.core.joints import descriptions

    d = descriptions()
    assert list(d) == ["R", "P", "H", "C", "U", "S", "E", "lines", "twists", "slot"]
    assert d["R"] == "revolute (hinge) about an axis" and d["twists"].startswith("general joint")
    assert names("spatial") == ["R", "P", "H", "C", "U", "S", "E", "lines", "twists"]


def test_moved_geometry_by_hand():
    from mobilitylab.core.joints import moved_geometry
    from mobilitylab.core.kinematics import exp_twist, exp_twist_planar, rotation

    quarter = exp_twist([0, 0, 1, 0, 0, 0], np.pi / 2)            # a quarter turn about z
    shift = exp_twist([0, 0, 0, 1, 0, 0], 2.0)                    # a shift by 2 along x

    def moved(joint, motion, frames, center=None):
        return {k: np.round(v, 12).tolist() for k, v in moved_geometry(joint, motion, frames, center).items()}

    r = Joint("R", ("a", "b"), point=(1, 0, 0), axis=(1, 0, 0))
    assert moved(r, "spatial", [quarter]) == {"point": [0, 1, 0], "axis": [0, 1, 0]}
    assert moved(r, "spatial", [shift]) == {"point": [3, 0, 0], "axis": [1, 0, 0]}
    h = Joint("H", ("a", "b"), point=(1, 0, 0), axis=(0, 0, 1), pitch=0.3)
    assert moved(h, "spatial", [shift]) == {"point": [3, 0, 0], "axis": [0, 0, 1]}          # pitch not moved
    u = Joint("U", ("a", "b"), point=(1, 0, 0), axes=[(1, 0, 0), (0, 1, 0)])
    # the point and the first axis with frames[0], the second axis with frames[1]
    assert moved(u, "spatial", [shift, quarter]) == {"point": [3, 0, 0], "axes": [[1, 0, 0], [-1, 0, 0]]}
    t = Joint("twists", ("a", "b"), twists=[[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, 0, 0]])
    # a rotation about z through the origin, carried by the shift: the axis through (2, 0, 0), v = -(2,0,0) x z
    assert moved(t, "spatial", [shift, quarter]) == {"twists": [[0, 0, 1, 0, -2, 0], [0, 0, 1, 0, 0, 0]]}
    slot = Joint("slot", ("a", "b"), point=(1, 0), axis=(1, 0))
    turn = exp_twist_planar([np.pi / 2, 0, 0])
    assert moved(slot, "planar", [np.eye(3), turn]) == {"point": [1, 0], "axis": [0, 1]}
    sph = Joint("R", ("a", "b"), axis=(1, 0, 0), point=(2, 0, 0))
    R = rotation([0, 0, 1], np.pi / 2)
    assert moved(sph, "spherical", [R], center=(1, 0, 0)) == {"point": [1, 1, 0], "axis": [0, 1, 0]}
    assert moved(Joint("R", ("a", "b"), axis=(1, 0, 0)), "spherical", [R]) == {"axis": [0, 1, 0]}   # no point


@pytest.mark.parametrize("motion, kind", ENTRIES, ids=IDS)
def test_a_bad_value_of_every_field_names_the_joint_and_the_field(motion: str, kind: str) -> None:
    for name in ROWS[(motion, kind)]:
        geometry = dict(ROWS[(motion, kind)], **{name: "bad"})
        with pytest.raises(MechanismError) as err:
            Mechanism([Joint(kind, ("g", "b"), name="J", **geometry)], motion=motion)
        assert str(err.value).startswith(f"joint 'J' (#1): field '{name}' must "), (kind, name, str(err.value))
