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
