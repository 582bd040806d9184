"""Tests for mobilitylab.mechanisms.tilings: the tiling, the cluster four-bar, Stachel's folding, rank analysis."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, reject, settings
from hypothesis import strategies as st

from mobilitylab.analysis.generic import generic_mobility
from mobilitylab.analysis.grubler import grubler_of
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms import tilings as T
from mobilitylab.mechanisms.catalogue import build, entries
from mobilitylab.viz import tilings as VT

Q = T.DEFAULT_QUAD


def _simple(P: np.ndarray) -> bool:
    """False for a self-intersecting quad (corners sorted by angle can still cross); nothing else is refused."""
    try:
        T.as_quad(P)
    except MechanismError as err:
        assert "opposite sides cross" in str(err)
        return False
    return True


def random_convex_quad(rng: np.random.Generator) -> np.ndarray:
    """Rejection sampling of convex, non-parallelogram quads; fails instead of looping forever."""
    for _ in range(1000):
        th = np.sort(rng.uniform(0, 2 * np.pi, 4))
        r = rng.uniform(0.6, 1.4, 4)
        P = np.column_stack([r * np.cos(th), r * np.sin(th)])
        if _simple(P) and T.is_convex(P) and not T.is_parallelogram(P) \
                and np.min(T.quad_angles(P)) > 0.35:
            return P
    raise AssertionError("no convex quad in 1000 draws")


def test_quad_validation():
    with pytest.raises(MechanismError, match="counter-clockwise"):
        T.as_quad(Q[::-1])
    with pytest.raises(MechanismError, match="cross"):
        T.as_quad([[0, 0], [1, 1], [1, 0], [0, 1]])
    with pytest.raises(MechanismError, match="positive integer"):
        T.flat_patch(Q, 0, 2)
    assert T.is_convex(Q) and not T.is_parallelogram(Q)
    assert not T.is_convex([[0, 0], [2, 0], [0.6, 0.6], [0, 2]])


def test_flat_tiling_no_gaps_no_overlaps():
    P = T.flat_patch(Q, 6, 5)
    area = 0.0
    for i in range(6):
        for j in range(5):
            quad = np.array([P[i, j], P[i + 1, j], P[i + 1, j + 1], P[i, j + 1]])
            # every tile is congruent to Q: same side lengths in the labelled order
            labels = [T.corner_label(i, j, a, b) for a, b in ((0, 0), (1, 0), (1, 1), (0, 1))]
            assert np.allclose(np.linalg.norm(quad - np.roll(quad, -1, 0), axis=1),
                               np.linalg.norm(Q[labels] - Q[np.roll(labels, -1)], axis=1))
            x, y = quad[:, 0], quad[:, 1]
            a = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
            assert a > 0                    # oriented like Q (no tile turned over)
            area += a
    # the four angles around every interior vertex fill 2 pi (no gap, no overlap)
    for i in range(1, 6):
        for j in range(1, 5):
            labs = {T.corner_label(i - 1, j - 1, 1, 1), T.corner_label(i, j - 1, 0, 1),
                    T.corner_label(i, j, 0, 0), T.corner_label(i - 1, j, 1, 0)}
            assert labs == {0, 1, 2, 3}
    qa = 0.5 * np.sum(Q[:, 0] * np.roll(Q[:, 1], -1) - np.roll(Q[:, 0], -1) * Q[:, 1])
    assert area == pytest.approx(30 * qa)


def test_translations_and_q_prime():
    t1, t2 = T.tiling_translations(Q)
    P = T.flat_patch(Q, 3, 3)
    assert np.allclose(P[1, 1], P[0, 0] + t1)           # tile (1, 1) = Q + t1
    Qp = T.q_prime(Q, side=1)                             # Q' across side A1 A2 = tile (1, 0)
    assert np.allclose(Qp[[2, 1]], P[1, :2])
    assert np.allclose(T.flat_patch(Q, 1, 1).reshape(-1, 2)[[0, 2, 3, 1]], Q)


def test_io_relation_matches_direct_closure():
    rng = np.random.default_rng(3)
    for _ in range(20):
        al = T.cluster_angles(random_convex_quad(rng))
        phi1 = rng.uniform(-1.0, 1.0)
        for mode in (1, -1):
            phis = T.cluster_solution(al, phi1, mode)          # |phi1| <= 1 closes for every such quad
            assert np.allclose(T.cluster_closure(al, phis), np.eye(3), atol=1e-10)


def test_flat_state_is_double_root():
    al = T.cluster_angles(Q)
    assert T.io_discriminant(al, 0.0) == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(T.output_angles(al, 0.0), 0.0, atol=1e-6)
    assert T.io_discriminant(al, 0.3) > 0


def test_book_sign_pattern_default_quad():
    al = T.cluster_angles(Q)
    assert np.argmax(al) == 3                                 # alpha_4 is the largest, as in Fig. 4.12b
    for phi1 in np.linspace(0.05, 1.2, 12):
        s1 = np.sign(T.cluster_solution(al, phi1, 1))
        s2 = np.sign(T.cluster_solution(al, phi1, -1))
        assert s1.tolist() == [1, 1, -1, 1]
        assert s2.tolist() == [1, -1, 1, 1]


def test_odd_crease_rule_and_book_counterexample():
    """The odd crease is the one of its opposite pair whose adjacent angles sum to less than pi."""
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(300):
        al = rng.dirichlet([3, 3, 3, 3]) * 2 * np.pi
        if al.max() >= np.pi:
            continue
        for mode in (1, -1):
            try:
                s = np.sign(T.cluster_solution(al, 0.05, mode))
            except MechanismError as err:                   # counted below: checked > 400
                assert "no closed position" in str(err)
                continue
            odd = [k for k in range(4) if s[k] != np.sign(s.sum())]
            assert len(odd) == 1
            k = odd[0]
            adj = lambda c: al[(c - 1) % 4] + al[c]           # noqa: E731
            assert adj(k) < adj((k + 2) % 4)
            checked += 1
    assert checked > 400
    al = np.radians([30.0, 100.0, 100.0, 130.0])              # alpha_4 largest, alpha_1 + alpha_4 < pi
    signs = {tuple(np.sign(T.cluster_solution(al, 0.1, m)).astype(int)) for m in (1, -1)}
    assert (1, 1, -1, 1) not in signs                          # the book's first pattern fails here


def test_nonconvex_cluster_is_locked():
    Qn = np.array([[0, 0], [2, 0], [0.8, 0.6], [0, 2]], float)
    al = T.cluster_angles(Qn)
    assert al.max() > np.pi
    for phi1 in (1e-3, 0.1, 1.0, -0.5):
        assert T.io_discriminant(al, phi1) < 0
        with pytest.raises(MechanismError, match="no closed position"):
            T.cluster_solution(al, phi1)
    assert T.io_discriminant(al, 0.0) == pytest.approx(0.0, abs=1e-12)
    r = instantaneous_mobility(T.patch_mechanism(T.flat_patch(Qn, 2, 2)))
    assert r.mobility == 2                                    # first order only (coplanar axes)


def test_half_turns_swap_cluster_tiles():
    fp = T.folded_patch(Q, 3, 3, 0.7)
    C = T.cluster_positions(Q, fp.phis)
    rho1, rho2, rho3, rho4 = fp.half_turns
    tile = lambda i, j: np.array([C[i, j], C[i + 1, j], C[i + 1, j + 1], C[i, j + 1]])  # noqa: E731
    app = lambda H, X: X @ H[:3, :3].T + H[:3, 3]  # noqa: E731
    rev = [2, 3, 0, 1]                                           # corner labels turned by 180°
    assert np.allclose(app(rho1, tile(0, 1))[rev], tile(0, 0))   # rho1: Q4 -> Q1
    assert np.allclose(app(rho2, tile(0, 0))[rev], tile(1, 0))   # rho2: Q1 -> Q2
    assert np.allclose(app(rho3, tile(1, 0))[rev], tile(1, 1))   # rho3: Q2 -> Q3
    assert np.allclose(app(rho4, tile(1, 1))[rev], tile(0, 1))   # rho4: Q3 -> Q4
    assert np.allclose(rho4 @ rho3, rho1 @ rho2)                 # (4.41)
    for H in fp.half_turns:
        assert np.allclose(H @ H, np.eye(4))


@pytest.mark.parametrize("mode", [1, -1])
def test_folded_patch_consistent_and_congruent(mode):
    for phi1 in (0.0, 0.3, 0.9):
        fp = T.folded_patch(Q, 6, 5, phi1, mode)
        assert fp.mismatch < 1e-10
        assert T.cluster_deviations(fp.vertices).max() < 1e-10
        assert T.tile_planarity(fp.vertices) < 1e-10
    flat = T.folded_patch(Q, 4, 4, 0.0).vertices
    assert np.allclose(flat[..., :2], T.flat_patch(Q, 4, 4)) and np.allclose(flat[..., 2], 0)


@settings(max_examples=15)
@given(seed=st.integers(0, 10_000), phi1=st.floats(0.05, 0.8))
def test_stachel_for_random_quads(seed, phi1):
    rng = np.random.default_rng(seed)
    P = random_convex_quad(rng)
    try:
        fp = T.folded_patch(P, 4, 4, phi1, 1)
    except MechanismError as err:                            # phi1 beyond this cluster's range: only that
        assert "no closed position" in str(err)
        reject()
    assert fp.mismatch < 1e-8
    assert T.cluster_deviations(fp.vertices).max() < 1e-8


def test_cluster_deviation_detects_noncongruence():
    V = T.perturbed_folded_patch(T.folded_patch(Q, 4, 4, 0.6).vertices, 0.05, 1)
    assert T.tile_planarity(V) < 1e-10
    assert T.cluster_deviations(V).max() > 1e-3


def test_rank_analysis_of_patches():
    for N, M in ((3, 3), (4, 3), (5, 5)):
        m = T.patch_mechanism(T.folded_patch(Q, N, M, 0.6).vertices)
        assert m.n == N * M and m.m == N * (M - 1) + M * (N - 1)
        assert grubler_of(m) == 6 * (m.n - 1) - 5 * m.m
        assert generic_mobility(m).mobility == 0
        assert instantaneous_mobility(m).mobility == 1
        flat = instantaneous_mobility(T.patch_mechanism(T.flat_patch(Q, N, M)))
        assert flat.mobility == N + M - 2
        pert = instantaneous_mobility(T.patch_mechanism(
            T.perturbed_folded_patch(T.folded_patch(Q, N, M, 0.6).vertices, 0.05, 2)))
        assert pert.mobility == 0
        pflat = instantaneous_mobility(T.patch_mechanism(T.perturbed_flat_patch(Q, N, M, 0.05, 2)))
        assert pflat.mobility == N + M - 2


def test_finite_mobility_of_folded_and_perturbed_patches():
    from mobilitylab.analysis import finite
    r = finite.finite_mobility(T.patch_mechanism(T.folded_patch(Q, 3, 3, 0.6).vertices))
    assert r.mobility == 1
    r = finite.finite_mobility(T.patch_mechanism(
        T.perturbed_folded_patch(T.folded_patch(Q, 3, 3, 0.6).vertices, 0.05, 3)))
    assert r.mobility == 0


def test_mesh_export(tmp_path):
    V = T.folded_patch(Q, 3, 2, 0.5).vertices
    mesh = VT.patch_mesh(V)
    assert mesh.faces.shape == (12, 3)
    plate = VT.patch_mesh(V, thickness=0.02)
    assert plate.faces.shape == (6 * 12, 3) and plate.is_watertight
    for suffix in ("stl", "glb"):
        path = VT.export_patch(V, str(tmp_path / f"patch.{suffix}"), thickness=0.02)
        assert (tmp_path / f"patch.{suffix}").stat().st_size > 0 and path.endswith(suffix)


def test_patch_mechanism_validation():
    with pytest.raises(MechanismError, match="shape"):
        T.patch_mechanism(np.zeros((3, 3)))
    with pytest.raises(MechanismError, match="N, M >= 2"):
        T.folded_patch(Q, 1, 3, 0.2)


@pytest.mark.parametrize("name", sorted(entries()))
def test_sparse_instantaneous_matches_dense(name):
    """The sparse path of instantaneous_mobility gives the dense path's results on the whole catalogue."""
    m = build(name)                           # every entry builds with its defaults and has its geometry
    assert m.has_geometry
    d = instantaneous_mobility(m, method="dense")
    s = instantaneous_mobility(m, method="sparse")
    assert (s.mobility, s.rank, s.defect, s.idle, s.sum_f, s.rows) == \
        (d.mobility, d.rank, d.defect, d.idle, d.sum_f, d.rows)
    assert s.motions.shape == d.motions.shape == (d.sum_f, d.mobility)
    if d.system.A.size:
        assert np.abs(d.system.A @ s.motions).max(initial=0.0) < 1e-8          # the same subspace
    assert np.linalg.matrix_rank(np.hstack([d.motions, s.motions]), 1e-8) == d.mobility


def test_sparse_path_on_larger_patches():
    rng = np.random.default_rng(5)
    for N in (6, 9):
        m = T.patch_mechanism(T.folded_patch(Q, N, N, float(rng.uniform(0.3, 0.9))).vertices)
        s = instantaneous_mobility(m, method="sparse")
        assert s.mobility == 1 == instantaneous_mobility(m, method="dense").mobility
        assert len(s.dependent_rows) == s.defect and s.system is None
    flat = T.patch_mechanism(T.flat_patch(Q, 7, 5))
    assert instantaneous_mobility(flat, method="sparse").mobility == 7 + 5 - 2
    with pytest.raises(MechanismError, match="method"):
        instantaneous_mobility(flat, method="qr")
