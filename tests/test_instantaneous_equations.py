"""The equations behind the instantaneous analysis, checked by hand: the twist scaling, the loop matrix,
the body-twist constraints, the reduced joint equations, the dense path's branches and the sparse
self-stresses one at a time (the survivors of the mutation run of ``analysis/instantaneous.py``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mobilitylab.analysis.instantaneous as inst
from mobilitylab.analysis.instantaneous import (
    SelfStresses,
    constraint_system,
    instantaneous_mobility,
    joint_equations,
    loop_system,
    reduced_equations,
    scale_vector,
)
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import numerical_rank, sparse_factor
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build

# the catalogue's planar four-bar: joints A (0, 0), B (0.4, 0.8), C (2.1, 1.3), D (2.5, 0); the centroid of
# the points is (1.25, 0.525), and A and D are farthest from it: L = sqrt(1.25^2 + 0.525^2)
FOUR_BAR_L = math.sqrt(1.838125)

# six independent lines (three through the origin, three through points 4 away): a weld
WELD = [((0, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, 1, 0)), ((0, 0, 0), (0, 0, 1)),
        ((0, 4, 0), (1, 0, 0)), ((0, 0, 4), (0, 1, 0)), ((4, 0, 0), (0, 0, 1))]


def _assert_physical(m, stresses):
    """Every stress, in (force, moment) order (planar (fx, fy, moment)), is reciprocal to the unscaled twists
    of its joint and balances every moving body; at least one component of each is 1 in size."""
    for stress in stresses:
        assert set(stress) == {p.key for p in m.pairs}
        for p in m.pairs:
            w = np.asarray(stress[p.key])
            twist_order = {"spatial": np.r_[w[3:], w[:3]], "planar": w[[2, 0, 1]], "spherical": w}[m.motion]
            assert p.twists.shape[0] == 0 or np.abs(p.twists @ twist_order).max() < 1e-9
        for body in m.bodies:
            if body != m.ground:
                tot = sum(stress[p.key] if p.b == body else -stress[p.key] for p in m.pairs if body in (p.a, p.b))
                assert np.abs(tot).max() < 1e-9
        assert max(np.abs(v).max() for v in stress.values()) == pytest.approx(1.0, abs=1e-12)


def _welded_and_free():
    """A revolute to ground (axis z through the origin), a weld, then a body on a free joint (last)."""
    rng = np.random.default_rng(0)
    lines = [(rng.normal(size=3).tolist(), rng.normal(size=3).tolist()) for _ in range(6)]
    return Mechanism([Joint("R", ("g", "a"), point=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0)),
                      Joint("lines", ("a", "w"), lines=lines), Joint("twists", ("w", "z"), twists=np.eye(6).tolist())])


# --------------------------------------------------------------------------- scale_vector
def test_scale_vector_divides_the_translations_by_the_length_scale():
    # points (0, 0, 0) and (4, 0, 0): centroid (2, 0, 0), L = 2
    spatial = Mechanism([Joint("R", ("g", "a"), point=(0, 0, 0), axis=(0, 0, 1)),
                         Joint("R", ("a", "b"), point=(4, 0, 0), axis=(0, 0, 1))])
    assert spatial.length_scale() == 2.0
    np.testing.assert_array_equal(scale_vector(spatial), [1.0, 1.0, 1.0, 0.5, 0.5, 0.5])
    # points (0, 0) and (0, 8): L = 4
    planar = Mechanism([Joint("R", ("g", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(0, 8))],
                       motion="planar")
    np.testing.assert_array_equal(scale_vector(planar), [1.0, 0.25, 0.25])
    spherical = Mechanism([Joint("R", ("g", "a"), axis=(1, 0, 0))], motion="spherical")
    np.testing.assert_array_equal(scale_vector(spherical), [1.0, 1.0, 1.0])


# --------------------------------------------------------------------------- loop_system
def test_loop_matrix_of_the_four_bar_by_hand():
    """Tree from the frame: A (frame-crank, +1), D (rocker-frame, the rocker is its first body: -1), then B;
    the chord C closes loop 1 through rocker (D) and coupler (B, A, subtracted): every joint enters with -1.
    A planar revolute at (x, y) has the twist (1, y, -x), translations divided by L."""
    s = loop_system(build("planar four-bar"))
    assert s.tree == [0, 3, 1] and s.chords == [2]
    assert s.parent == {"frame": (None, None), "crank": ("frame", 0), "rocker": ("frame", 3),
                        "coupler": ("crank", 1)}
    np.testing.assert_array_equal(s.incidence, [[-1.0, -1.0, -1.0, -1.0]])
    L = FOUR_BAR_L
    expected = -np.array([[1.0, 1.0, 1.0, 1.0],
                          [0.0, 0.8 / L, 1.3 / L, 0.0],
                          [0.0, -0.4 / L, -2.1 / L, -2.5 / L]])
    np.testing.assert_allclose(s.A, expected, rtol=1e-14, atol=0)
    np.testing.assert_allclose(s.scale, [1.0, 1 / L, 1 / L], rtol=1e-15)
    assert s.columns == [(0, 0), (1, 0), (2, 0), (3, 0)]


def test_the_first_joint_without_geometry_is_named():
    m = Mechanism([Joint("R", ("g", "a"), point=(0, 0)), Joint("R", ("a", "b")),
                   Joint("R", ("b", "g"), point=(1, 0))], motion="planar")
    message = r"^the rank analysis needs the geometry of every joint; joint #2 has none$"
    with pytest.raises(MechanismError, match=message):
        loop_system(m)
    with pytest.raises(MechanismError, match=message):
        instantaneous_mobility(m, method="dense")


# --------------------------------------------------------------------------- instantaneous_mobility, dense
def test_auto_method_is_dense_up_to_exactly_the_entry_limit(monkeypatch):
    m = build("planar four-bar")
    size = 3 * m.loops * m.sum_f                                  # 3 rows x 4 columns
    assert size == 12
    monkeypatch.setattr(inst, "DENSE_MAX_ENTRIES", size)
    assert instantaneous_mobility(m).method == "dense"
    monkeypatch.setattr(inst, "DENSE_MAX_ENTRIES", size - 1)
    assert instantaneous_mobility(m).method == "sparse"


def test_dense_self_stresses_are_computed_up_to_exactly_the_row_limit(monkeypatch):
    m = build("parallelogram with a redundant link")
    rows = 3 * m.loops
    monkeypatch.setattr(inst, "SELF_STRESS_MAX_ROWS", rows)
    r = instantaneous_mobility(m, method="dense")
    assert r.rows == rows and len(r.self_stresses) == 1
    monkeypatch.setattr(inst, "SELF_STRESS_MAX_ROWS", rows - 1)
    assert instantaneous_mobility(m, method="dense").self_stresses is None


def test_dense_path_without_self_stresses_gives_the_same_rank_and_singular_values():
    """Without self-stresses only the singular values are computed: the same as with them, and the result
    says the self-stresses were not computed (None, not an empty list)."""
    m = build("parallelogram with a redundant link")
    without = instantaneous_mobility(m, method="dense", self_stress=False)
    with_ = instantaneous_mobility(m, method="dense", self_stress=True)
    assert without.self_stresses is None and len(with_.self_stresses) == 1
    assert (without.mobility, without.defect, without.rank) == (with_.mobility, with_.defect, with_.rank) == \
        (1, 1, numerical_rank(with_.system.A))
    rows, cols = with_.system.A.shape
    assert without.singular_values.shape == (min(rows, cols),)
    np.testing.assert_allclose(without.singular_values, with_.singular_values, rtol=1e-12, atol=1e-14)
    assert len(without.dependent_rows) == 1


def test_a_tree_has_no_loop_rows_and_no_singular_values():
    m = Mechanism([Joint("R", ("g", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0))], motion="planar")
    for stress in (True, False):
        r = instantaneous_mobility(m, method="dense", self_stress=stress)
        assert (r.rows, r.rank, r.mobility, r.defect) == (0, 0, 2, 0)
        assert r.singular_values.shape == (0,) and r.dependent_rows == []
        assert r.self_stresses == ([] if stress else None)


def test_a_singular_value_at_the_cut_off_counts_as_zero():
    """A singular value counts as zero when it is at most rtol * s_max: with rtol = 1 every one is."""
    m = build("planar four-bar")
    s = instantaneous_mobility(m, method="dense").singular_values
    assert s[1] < 0.99 * s[0]                                     # the largest is a single one
    r = instantaneous_mobility(m, method="dense", rtol=1.0)
    assert (r.rank, r.mobility) == (0, 4)
    r = instantaneous_mobility(m, method="dense", rtol=0.99)
    assert (r.rank, r.mobility) == (1, 3)


def test_a_prismatic_joint_welded_back_to_ground():
    """Ground, a slider along x, two welds back to ground: a loop matrix of one column, the slider's scaled
    twist (0, 0, 0, 1/L, 0, 0) with L = 2 sqrt 3 (the weld points' centroid is (2/3, 2/3, 2/3), the points
    4 away are sqrt(12) from it), a singular value below 1.  Rank 1, no motion, Gruebler 6 * 2 - (5 + 6 + 6)
    = -5, so five self-stresses: any wrench with no force along the slide, the same in all three joints."""
    m = Mechanism([Joint("P", ("g", "a"), axis=(1, 0, 0)), Joint("lines", ("a", "b"), lines=WELD),
                   Joint("lines", ("b", "g"), lines=WELD)])
    L = 2 * math.sqrt(3)
    assert m.length_scale() == pytest.approx(L, rel=1e-15)
    for method in ("dense", "sparse"):
        r = instantaneous_mobility(m, method=method)
        assert (r.rows, r.sum_f, r.rank, r.mobility, r.grubler, r.defect) == (6, 1, 1, 0, -5, 5)
        assert len(r.self_stresses) == 5
        stresses = list(r.self_stresses)
        _assert_physical(m, stresses)
        wrenches = []
        for stress in stresses:
            w = stress["joint #1"]
            assert abs(w[0]) < 1e-12                              # no force along the slide
            assert all(np.allclose(stress[k], w, atol=1e-12) for k in ("joint #2", "joint #3"))
            wrenches.append(w)
        assert numerical_rank(np.array(wrenches)) == 5
    np.testing.assert_allclose(instantaneous_mobility(m, method="dense").singular_values, [1 / L], rtol=1e-14)


def test_spherical_self_stress_is_the_moment_normal_to_both_axes():
    """Spherical: two coaxial hinges (axis x) and one on y in a loop of three bodies; the one self-stress is a
    moment reciprocal to x and y, along z, the same in every joint (the middle body between the coaxial
    hinges spins idly)."""
    m = Mechanism([Joint("R", ("g", "a"), axis=(1, 0, 0)), Joint("R", ("a", "b"), axis=(1, 0, 0)),
                   Joint("R", ("b", "g"), axis=(0, 1, 0))], motion="spherical")
    for method in ("dense", "sparse"):
        r = instantaneous_mobility(m, method=method)
        assert (r.mobility, r.rank, r.defect, r.idle) == (1, 2, 1, 1)
        (stress,) = list(r.self_stresses)
        z = stress["joint #1"]
        assert abs(abs(z[2]) - 1.0) < 1e-12
        for k in ("joint #1", "joint #2", "joint #3"):
            np.testing.assert_allclose(stress[k], [0.0, 0.0, z[2]], atol=1e-12)


# --------------------------------------------------------------------------- constraint_system
def test_constraint_rows_of_the_four_bar_by_hand():
    """Two rows per revolute (3 - 1), three moving bodies of three columns: K is 8 x 9.  W_j is orthonormal
    and reciprocal to the scaled twist; joint j's rows hold -W_j at its first body, +W_j at its second,
    nothing at the frame."""
    m = build("planar four-bar")
    cs = constraint_system(m)
    assert cs.K.shape == (8, 9) and cs.order == ["crank", "coupler", "rocker"]
    np.testing.assert_array_equal(cs.row_joint, [0, 0, 1, 1, 2, 2, 3, 3])
    assert cs.row_joint.dtype.kind == "i"
    L = FOUR_BAR_L
    np.testing.assert_allclose(cs.scale, [1.0, 1 / L, 1 / L], rtol=1e-15)
    twists = {0: (1, 0, 0), 1: (1, 0.8 / L, -0.4 / L), 2: (1, 1.3 / L, -2.1 / L), 3: (1, 0, -2.5 / L)}
    K = cs.K.toarray()
    col = {"crank": slice(0, 3), "coupler": slice(3, 6), "rocker": slice(6, 9)}
    for j, p in enumerate(m.pairs):
        W = cs.W[j]
        assert W.shape == (2, 3)
        np.testing.assert_allclose(W @ W.T, np.eye(2), atol=1e-14)
        assert np.abs(W @ np.array(twists[j])).max() < 1e-14
        block = K[2 * j:2 * j + 2]
        expected = np.zeros((2, 9))
        for sign, body in ((-1.0, p.a), (1.0, p.b)):
            if body in col:
                expected[:, col[body]] = sign * W
        np.testing.assert_array_equal(block, expected)


def test_a_free_joint_listed_first_adds_no_constraint_rows_and_keeps_the_others():
    m = Mechanism([Joint("twists", ("g", "a"), twists=np.eye(6).tolist()),
                   Joint("R", ("a", "b"), point=(0, 0, 0), axis=(0, 0, 1)),
                   Joint("R", ("b", "g"), point=(1, 0, 0), axis=(0, 0, 1))])
    cs = constraint_system(m)
    assert cs.K.shape == (10, 12)
    np.testing.assert_array_equal(cs.row_joint, [1] * 5 + [2] * 5)
    assert [W.shape for W in cs.W] == [(0, 6), (5, 6), (5, 6)]


def test_a_body_on_a_free_joint_alone_has_no_constraint_rows():
    m = Mechanism([Joint("twists", ("g", "a"), twists=np.eye(6).tolist())])
    cs = constraint_system(m)
    assert cs.K.shape == (0, 6) and cs.K.nnz == 0
    keys = np.array([p.key for p in m.pairs])
    assert keys[cs.row_joint].shape == (0,)                       # an (empty) index array
    assert cs.row_joint.dtype.kind == "i"
    r = instantaneous_mobility(m, method="sparse")
    assert (r.mobility, r.rank) == (6, 0)
    np.testing.assert_allclose(r.motions @ r.motions.T, np.eye(6), atol=1e-12)


# --------------------------------------------------------------------------- reduced_equations
def test_reduced_equations_keep_the_rows_of_a_body_on_a_free_joint():
    """Bodies a, w, z move (18 rows); the revolute keeps 5 free components, the weld 6, the free joint none:
    11 columns, the lift from them has 6 rows per joint (18).  The revolute's twist (0, 0, 1, 0, 0, 0) has its
    largest component at wz, the basic one; the others are free."""
    m = _welded_and_free()
    red = reduced_equations(m, scale_vector(m))
    assert red.ET.shape == (18, 11) and red.lift.shape == (18, 11)
    assert red.component.tolist() == [[0, 0], [0, 1], [0, 3], [0, 4], [0, 5]] + [[1, c] for c in range(6)]
    assert np.abs(red.ET.toarray()[12:]).max() == 0.0             # the free joint carries nothing to z
    assert np.abs(red.lift.toarray()[12:]).max() == 0.0


# --------------------------------------------------------------------------- SelfStresses
@pytest.mark.parametrize("name", ["parallelogram with a redundant link", "planar four-bar as spatial"])
def test_sparse_self_stresses_by_index_are_physical_wrenches(name):
    """Asked for one at a time (no basis built yet): force-moment ordered, unscaled, in equilibrium."""
    m = build(name)
    assert m.length_scale() != pytest.approx(1.0, abs=0.1)
    r = instantaneous_mobility(m, method="sparse")
    n = len(r.self_stresses)
    assert n == instantaneous_mobility(m, method="dense").defect
    _assert_physical(m, [r.self_stresses[i] for i in range(n)])


def test_sparse_self_stresses_by_index_after_the_basis_is_built():
    m = build("planar four-bar as spatial")
    stresses = instantaneous_mobility(m, method="sparse").self_stresses
    assert stresses.basis.shape == (6 * m.m, 3)
    by_index = [stresses[i] for i in range(3)]
    _assert_physical(m, by_index)
    assert numerical_rank(np.array([np.concatenate([s[p.key] for p in m.pairs]) for s in by_index])) == 3


def test_sparse_self_stresses_slices_and_out_of_range_indices():
    m = build("planar four-bar as spatial")
    stresses = instantaneous_mobility(m, method="sparse").self_stresses
    one = [stresses[i] for i in range(3)]

    def same(a, b):
        return a.keys() == b.keys() and all(np.allclose(a[k], b[k], atol=1e-12) for k in a)

    assert len(stresses[0:2]) == 2 and all(same(x, y) for x, y in zip(stresses[0:2], one[:2]))
    assert len(stresses[::-1]) == 3 and all(same(x, y) for x, y in zip(stresses[::-1], one[::-1]))
    assert stresses[5:] == []
    for i in (3, -4):
        with pytest.raises(IndexError, match=r"^self-stress index out of range$"):
            stresses[i]


def test_self_stresses_of_the_unreduced_joint_equations():
    """SelfStresses over a factorisation of the joint equations themselves (no lift: the factor's coordinates
    are already D wrench components per joint): the dense path's number of stresses, each physical."""
    for name in ("parallelogram with a redundant link", "planar four-bar as spatial"):
        m = build(name)
        scale = scale_vector(m)
        factor = sparse_factor(joint_equations(m, scale), np.repeat(np.arange(m.m), m.D))
        stresses = SelfStresses(factor, m, scale)
        assert len(stresses) == len(instantaneous_mobility(m, method="dense").self_stresses)
        _assert_physical(m, [stresses[i] for i in range(len(stresses))])
        _assert_physical(m, list(stresses))
