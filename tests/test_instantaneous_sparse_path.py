"""The sparse path and the idle-freedom search, piece by piece: hand-made inputs with known answers."""

from __future__ import annotations

import numpy as np
import pytest

import mobilitylab.core.linalg as linalg
from mobilitylab.analysis.instantaneous import (
    _block_rank,
    _complements,
    _free_components,
    _idle_rank,
    _intersection_basis,
    _projectors,
    _Screen,
    instantaneous_mobility,
)
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


# --------------------------------------------------------------------------- the sparse path itself
def test_sparse_path_names_the_first_joint_without_geometry():
    m = Mechanism([Joint("R", ("g", "a"), point=(0.0, 0.0)), Joint("R", ("a", "b")), Joint("R", ("b", "g"))],
                  motion="planar")
    assert not m.has_geometry
    with pytest.raises(MechanismError) as err:
        instantaneous_mobility(m, method="sparse")
    assert str(err.value) == "the rank analysis needs the geometry of every joint; joint #2 has none"


def test_sparse_factorisations_are_supernodal_grouped_by_joint_and_by_body(monkeypatch):
    """The planar four-bar: the joint equations are factorised grouped by joint (two free wrench
    components each), the body-twist constraints grouped by body (three twist components each), both
    supernodal and at the rtol asked for."""
    calls = []
    real = linalg.sparse_factor

    def spy(M, groups=None, rtol=linalg.DEFAULT_RTOL, **kw):
        calls.append((None if groups is None else np.asarray(groups).tolist(), rtol, kw))
        return real(M, groups, rtol, **kw)

    monkeypatch.setattr(linalg, "sparse_factor", spy)
    r = instantaneous_mobility(build("planar four-bar"), rtol=2e-9, method="sparse")
    assert r.motions.shape == (4, 1)
    assert calls == [([0, 0, 1, 1, 2, 2, 3, 3], 2e-9, {"pivot_columns": True, "supernodal": True}),
                     ([0, 0, 0, 1, 1, 1, 2, 2, 2], 2e-9, {"supernodal": True})]


def test_sparse_motions_are_an_orthonormal_basis_of_the_dense_motions():
    m = build("planar four-bar as spatial")
    s = instantaneous_mobility(m, method="sparse").motions
    d = instantaneous_mobility(m, method="dense")
    assert s.shape == (4, 1)
    assert np.allclose(s.T @ s, np.eye(1), atol=1e-12)
    assert np.abs(d.system.A @ s).max() < 1e-10
    m = build("Stewart platform (SPS legs)")
    s = instantaneous_mobility(m, method="sparse").motions
    assert s.shape[1] == 12 and np.allclose(s.T @ s, np.eye(12), atol=1e-10)


def _near_coaxial_rod(d):
    """A rod held by two planar revolutes ``d`` apart, closed to the frame through a third body."""
    return Mechanism([Joint("R", ("g", "rod"), point=(0.0, 0.0)), Joint("R", ("rod", "c"), point=(d, 0.0)),
                      Joint("R", ("c", "g"), point=(1.0, 1.0))], motion="planar")


def test_sparse_motions_use_the_rtol_asked_for():
    """Revolutes 1e-4 apart: a motion at rtol 1e-3 (the two count as one), none at the default."""
    m = _near_coaxial_rod(1e-4)
    assert instantaneous_mobility(m, method="sparse").mobility == 0
    r = instantaneous_mobility(m, rtol=1e-3, method="sparse")
    assert r.mobility == 1 and r.motions.shape == (3, 1)
    assert np.abs(instantaneous_mobility(m, rtol=1e-3, method="dense").system.A @ r.motions).max() < 1e-3


# --------------------------------------------------------------------------- idle freedoms
def _rods_and_legs():
    """A frame ``g`` and a top body ``top`` (held also by a revolute), tied by: a rod between two balls,
    two telescopic legs (ball, cylinder, prismatic, piston, ball), and a second rod listed last.  Bodies
    in order: g, rod, top, cylA, cylB, pisB, pisA, rod2."""
    rng = np.random.default_rng(7)
    p = {k: rng.normal(size=3) for k in ("g-rod", "rod-top", "g-cylA", "g-cylB", "cylA-pisA", "cylB-pisB",
                                          "pisA-top", "pisB-top", "g-rod2", "rod2-top")}

    def leg_axis(a, b):
        return p[b] - p[a]

    return Mechanism([
        Joint("S", ("g", "rod"), point=p["g-rod"]), Joint("S", ("rod", "top"), point=p["rod-top"]),
        Joint("S", ("g", "cylA"), point=p["g-cylA"]), Joint("S", ("g", "cylB"), point=p["g-cylB"]),
        Joint("P", ("cylB", "pisB"), axis=leg_axis("g-cylB", "pisB-top")),
        Joint("P", ("cylA", "pisA"), axis=leg_axis("g-cylA", "pisA-top")),
        Joint("S", ("pisA", "top"), point=p["pisA-top"]), Joint("S", ("pisB", "top"), point=p["pisB-top"]),
        Joint("R", ("top", "g"), point=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0)),
        Joint("S", ("g", "rod2"), point=p["g-rod2"]), Joint("S", ("rod2", "top"), point=p["rod2-top"]),
    ])


def test_idle_groups_of_rods_and_telescopic_legs_are_found_once_and_listed_singles_first():
    """Each rod spins about the line of its balls, each leg (cylinder + piston, a run of two-joint
    bodies) about the line of its end balls: four independent idle freedoms.  Listed: the single bodies
    by body order, then the runs by their first body (cylA before cylB), each run once, named in order."""
    m = _rods_and_legs()
    assert m.bodies == ["g", "rod", "top", "cylA", "cylB", "pisB", "pisA", "rod2"]
    for method in ("dense", "sparse"):
        r = instantaneous_mobility(m, method=method)
        assert r.idle == 4
        assert list(r.idle_bodies.items()) == [("rod", 1), ("rod2", 1), ("cylA + pisA", 1), ("cylB + pisB", 1)]


def test_idle_groups_of_a_long_ball_chain_have_at_most_eight_bodies():
    """Ten balls b0-b1-...-b10, closed by a revolute b10-b0: every body b1..b9 spins about the line of
    its two balls, and so does every run of 2 to 8 consecutive ones (never 9); b10 (ball and revolute)
    does not."""
    rng = np.random.default_rng(10)
    n = 10
    m = Mechanism([Joint("S", (f"b{i}", f"b{i + 1}"), point=rng.normal(size=3)) for i in range(n)]
                  + [Joint("R", (f"b{n}", "b0"), point=rng.normal(size=3), axis=rng.normal(size=3))])
    r = instantaneous_mobility(m)
    singles = [f"b{i}" for i in range(1, n)]
    runs = [" + ".join(f"b{k}" for k in range(i, j + 1)) for i in range(1, n) for j in range(i + 1, min(i + 8, n))]
    assert list(r.idle_bodies) == singles + runs
    assert set(r.idle_bodies.values()) == {1}
    assert max(len(k.split(" + ")) for k in r.idle_bodies) == 8


def test_a_near_coaxial_rod_is_idle_exactly_when_the_rank_says_it_moves():
    """Revolutes 1e-4 apart: at rtol 1e-3 the rank counts them as one (mobility 1) and the rod's turn is
    idle; at the default rtol neither."""
    m = _near_coaxial_rod(1e-4)
    loose = instantaneous_mobility(m, rtol=1e-3)
    assert (loose.mobility, loose.idle, loose.idle_bodies) == (1, 1, {"rod": 1})
    tight = instantaneous_mobility(m)
    assert (tight.mobility, tight.idle, tight.idle_bodies) == (0, 0, {})


# --------------------------------------------------------------------------- _Screen
def _planar_revolute_spans(points):
    return [np.array([[1.0, y, -x]]) for x, y in points]


def test_screen_finds_a_group_in_the_second_batch_once():
    """20,001 groups, all of two revolutes at different points but the last (both at the origin): the
    last one, in the second batch of 20,000, is the only candidate, found once."""
    P = _projectors(_planar_revolute_spans([(0.0, 0.0), (1.0, 0.0), (0.0, 0.0)]), 3)
    ends = np.tile([0, 1], (20_001, 1))
    ends[20_000] = [0, 2]
    screen = _Screen(P, 3, 1e-9)
    screen(ends, lambda r: ((0, r), (r,)))
    assert screen.candidates == [((0, 20_000), (20_000,), [0, 2])]


def _diag_screen(diags, ends, rtol):
    P = np.array([np.diag(d) for d in diags], float)
    screen = _Screen(P, 3, rtol)
    screen(np.array(ends), lambda r: ((0, r), (r,)))
    return [c[1][0] for c in screen.candidates]


def test_screen_bounds_are_inclusive_and_relative_to_the_largest_singular_value():
    """Symmetric blocks diag(t, 1, 1): the summed block's smallest eigenvalue is the sum of the t's, and
    the stacked blocks' singular values are exact, so each bound can be met exactly."""
    # one end, t = 1e-12: eigenvalue 1e-12 passes the screen (at most 1e-12 * 1), singular value 1e-12 is
    # at most rtol * max(1, 1) with rtol = 1e-12: a common twist
    assert _diag_screen([(1e-12, 1, 1)], [[0]], 1e-12) == [0]
    # two ends, t = 1e-12 each: eigenvalue 2e-12 = 1e-12 * e passes; the exact test then decides
    assert _diag_screen([(1e-12, 1, 1)], [[0, 0]], 1e-9) == [0]
    assert _diag_screen([(1e-12, 1, 1)], [[0, 0]], 1e-13) == []        # s_min 1.4e-12 > 1.4e-13
    # two ends, t = 4e-13: eigenvalue 8e-13, below 1e-12 * 2
    assert _diag_screen([(4e-13, 1, 1)], [[0, 0]], 1e-9) == [0]
    # s_max = sqrt(2) scales the bound: s_min = sqrt(2) 1e-13 against rtol sqrt(2)
    assert _diag_screen([(1e-13, 1, 1)], [[0, 0]], 1.2e-13) == [0]
    assert _diag_screen([(1e-13, 1, 1)], [[0, 0]], 0.8e-13) == []


# --------------------------------------------------------------------------- _intersection_basis
def test_intersection_of_a_plane_with_itself_at_zero_tolerance():
    S = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    basis = _intersection_basis([S, S], 3, 0.0)
    assert basis.shape == (2, 3) and np.allclose(np.abs(basis @ basis.T), np.eye(2)) and not basis[:, 2].any()


@pytest.mark.parametrize("c, rows", [(1.2, 2), (1.7, 1)])
def test_intersection_of_two_planes_at_a_small_angle(c, rows):
    """Planes {e1, e2} and {e1, (0, cos a, sin a)}: the stacked projectors have the singular values
    sqrt(1 + cos a), sqrt(1 - cos a), 0.  With sqrt(1 - cos a) = c rtol the planes count as one when
    c rtol <= rtol sqrt(1 + cos a) (c < sqrt 2), else they meet in the line e1."""
    rtol = 1e-3
    cos = 1.0 - (c * rtol) ** 2
    S1 = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    S2 = np.array([[1.0, 0.0, 0.0], [0.0, cos, np.sqrt(1.0 - cos * cos)]])
    basis = _intersection_basis([S1, S2], 3, rtol)
    assert basis.shape == (rows, 3)
    if rows == 1:
        assert np.allclose(np.abs(basis[0]), [1.0, 0.0, 0.0])


# --------------------------------------------------------------------------- _block_rank
def _br(entries, shape, rtol=1e-9):
    rows, cols, vals = (np.array(x) for x in zip(*entries)) if entries else (np.zeros(0, int),) * 2 + (np.zeros(0),)
    return _block_rank(rows.astype(int), cols.astype(int), vals.astype(float), shape, rtol)


def test_block_rank_of_small_matrices():
    assert _br([], (0, 3)) == 0                                   # no rows
    assert _br([], (2, 3)) == 0                                   # rows without entries
    assert _br([(0, 0, 0.0)], (1, 1)) == 0                        # only a zero
    assert _br([(0, 0, 1.0), (1, 1, 1.0)], (2, 2)) == 2           # the identity
    assert _br([(0, 0, 1.0)], (2, 3)) == 1                        # an empty last row and columns
    assert _br([(0, 0, 1.0), (1, 1, 0.5)], (2, 2), rtol=0.5) == 1  # 0.5 is at most 0.5 * 1: zero
    assert _br([(0, 0, 4.0), (1, 1, 2.0)], (2, 2), rtol=0.6) == 1  # 2 <= 0.6 * 4
    assert _br([(0, 0, 1.0), (0, 1, 1.0), (1, 0, 1.0), (1, 1, 1.0), (2, 2, 3.0)], (3, 3)) == 2


# --------------------------------------------------------------------------- _idle_rank
def test_idle_rank_skips_groups_without_a_common_twist():
    """Body 1 between revolutes at (0, 0) and (1, 0): nothing in common; body 2 between two revolutes at
    (2, 0): it turns about that point, one idle freedom on the rates of joints 2 and 3."""
    spans = _planar_revolute_spans([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 0.0)])
    columns = [(k, 0) for k in range(4)]
    pb = np.array([1, 0, 2, 0])
    bodies = ["g", "b1", "b2"]
    both = [((0, 1), (1,), [0, 1]), ((0, 2), (2,), [2, 3])]
    assert _idle_rank(list(both), spans, columns, pb, bodies, 3, 1e-9) == (1, {"b2": 1})
    assert _idle_rank(both[:1], spans, columns, pb, bodies, 3, 1e-9) == (0, {})


# --------------------------------------------------------------------------- _complements, _free_components
@pytest.mark.parametrize("S, kept", [
    ([[1.0, 0, 0], [0, 1e-12, 0]], 1),      # 1e-12 is at most 1e-12 * max(1, 1): round-off
    ([[1.0, 0, 0], [0, 1.5e-12, 0]], 2),
    ([[4.0, 0, 0], [0, 2e-12, 0]], 1),      # the cut grows with s_max: 2e-12 <= 4e-12
])
def test_complements_and_free_components_cut_round_off_twists_alike(S, kept):
    """A second twist at the 1e-12 level of the first: counted as a freedom only above
    ``1e-12 * max(s_max, 1)``; both the constraint rows and the free wrench components follow."""
    S = np.array(S)
    W = _complements([S], 3)[0]
    assert W.shape == (3 - kept, 3) and np.allclose(W @ W.T, np.eye(3 - kept)) and not W[:, 0].any()
    [(ks, T, N)] = _free_components([S], 3)
    assert ks.tolist() == [0] and T.shape == (1, 3, 3 - kept)
    assert np.abs(S[:kept] @ T[0]).max() == 0.0                    # reciprocal to the kept twists
    assert N[0].tolist() == [1, 2][kept - 1:]


def test_free_components_of_round_off_twists_leave_every_component_free():
    [(ks, T, N)] = _free_components([np.array([[1e-13, 0.0, 0.0], [0.0, 1e-13, 0.0]])], 3)
    assert T[0].tolist() == np.eye(3).tolist() and N[0].tolist() == [0, 1, 2]


def test_free_components_batch_the_one_twist_joints_together():
    """Three one-twist joints in one vectorised batch (basic component: the largest), then each joint
    with two twists in a batch of its own; a zero twist constrains nothing."""
    spans = [np.array([[0.2, -0.8, 0.4]]), np.array([[1.0, 0.0, 2.0]]), np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
             np.array([[0.5, 0.0, 0.1]]), np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])]
    out = _free_components(spans, 3)
    assert [b[0].tolist() for b in out] == [[0, 1, 3], [2], [4]]
    ks, T, N = out[0]
    assert N.tolist() == [[0, 2], [0, 1], [1, 2]]
    assert np.allclose(T[0], [[1.0, 0.0], [0.25, 0.5], [0.0, 1.0]])
    for k, t in zip(ks, T):
        assert np.abs(spans[k] @ t).max() < 1e-15
    [(ks, T, N)] = _free_components([np.zeros((1, 3))], 3)
    assert T[0].tolist() == np.eye(3).tolist() and N[0].tolist() == [0, 1, 2]


def test_free_components_of_a_two_twist_joint_pivot_on_its_columns():
    """Twists (0.7, 0, -1) and (-1.5, -1.6, 0.1): a column-pivoted QR of them takes column 0 (norm 1.655,
    against 1.6 and 1.005), then column 2 (left over 1.43 / 1.655 against 1.12 / 1.655 for column 1), so
    component 1 is the free one; an orthonormal basis of the same plane would pivot on columns 1 and 2."""
    S = np.array([[0.7, 0.0, -1.0], [-1.5, -1.6, 0.1]])
    [(ks, T, N)] = _free_components([S], 3)
    assert N.tolist() == [[1]]
    y0 = -1.6 / 1.43
    assert np.allclose(T[0, :, 0], [y0, 1.0, 0.7 * y0])
    assert np.abs(S @ T[0]).max() < 1e-15


def test_free_components_of_one_twist_joints_with_a_zero_twist():
    """A zero twist among one-twist joints: each is done alone, the zero one leaves every component free."""
    out = _free_components([np.array([[0.0, 2.0, 1.0]]), np.zeros((1, 3))], 3)
    assert [b[0].tolist() for b in out] == [[0], [1]]
    assert out[0][2].tolist() == [[0, 2]] and np.allclose(out[0][1][0], [[1.0, 0.0], [0.0, -0.5], [0.0, 1.0]])
    assert out[1][1][0].tolist() == np.eye(3).tolist() and out[1][2].tolist() == [[0, 1, 2]]
