"""Rank-based (instantaneous) mobility, defect, dependent rows, self-stresses, idle freedoms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_mechanisms import random_body_bar

from mobilitylab.analysis.instantaneous import instantaneous_mobility, loop_system
from mobilitylab.core.linalg import DEFAULT_RTOL, numerical_rank
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build, entries


def test_planar_fourbar_as_spatial_dependent_rows_are_the_out_of_plane_ones():
    r = instantaneous_mobility(build("planar four-bar as spatial"))
    assert [row.split(": ")[1] for row in r.dependent_rows] == ["wx", "wy", "vz"]
    assert r.grubler == -2 and r.defect == 3


def test_self_stress_is_reciprocal_to_every_joint_and_balances_every_body():
    m = build("parallelogram with a redundant link")
    r = instantaneous_mobility(m)
    assert r.defect == 1 and len(r.self_stresses) == 1
    stress = r.self_stresses[0]
    for p in m.pairs:
        fx, fy, mz = stress[p.label]
        # planar pairing with twists (w, vx, vy): moment*w + fx*vx + fy*vy = 0
        for t in p.twists:
            assert abs(mz * t[0] + fx * t[1] + fy * t[2]) < 1e-9
    # body equilibrium: sum of the wrenches of the joints at each body vanishes (with signs)
    for body in m.bodies:
        total = np.zeros(3)
        for p in m.pairs:
            if p.b == body:
                total += stress[p.label]
            elif p.a == body:
                total -= stress[p.label]
        assert np.allclose(total, 0, atol=1e-9)


def test_loop_matrix_rows_and_columns():
    m = build("two systems sharing the fixed body")
    s = loop_system(m)
    assert s.A.shape == (3 * m.loops, m.sum_f)
    assert len(s.row_names) == s.A.shape[0]


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_rank_decisions_do_not_depend_on_units(scale):
    pts = [(0, 0), (0.4, 0.8), (2.1, 1.3), (2.5, 0)]
    names = ["f", "c", "k", "r"]
    m = Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), point=(*np.multiply(pts[i], scale), 0.0),
                         axis=(0, 0, 1)) for i in range(4)])
    r = instantaneous_mobility(m)
    assert (r.mobility, r.defect) == (1, 3)


def test_collinear_bars_are_infinitesimally_mobile():
    m = Mechanism([Joint("R", ("0", "1"), point=(0, 0)), Joint("R", ("1", "2"), point=(1, 0)),
                   Joint("R", ("2", "0"), point=(2, 0))], motion="planar")
    assert instantaneous_mobility(m).mobility == 1
    bent = Mechanism([Joint("R", ("0", "1"), point=(0, 0)), Joint("R", ("1", "2"), point=(1, 0.1)),
                      Joint("R", ("2", "0"), point=(2, 0))], motion="planar")
    assert instantaneous_mobility(bent).mobility == 0


def test_five_lines_through_a_point_and_generic_lines():
    assert instantaneous_mobility(build("five-point contact")).mobility == 1
    r = instantaneous_mobility(build("five lines through one point"))
    assert (r.mobility, r.defect) == (3, 2)


def test_rod_between_two_balls_spins_idly():
    m = Mechanism([Joint("S", ("frame", "rod"), point=(0, 0, 0)),
                   Joint("S", ("rod", "frame2"), point=(1, 0, 0)),
                   Joint("R", ("frame2", "frame"), point=(0, 5, 0), axis=(0, 0, 1))])
    r = instantaneous_mobility(m)
    assert r.idle == 1 and r.idle_bodies == {"rod": 1}


@settings(max_examples=25)
@given(st.integers(0, 10_000), st.sampled_from(["spatial", "planar"]))
def test_mobility_does_not_depend_on_which_body_is_fixed(seed, motion):
    # the book (Sect. 4.1): F is independent of the choice of the fixed body
    rng = np.random.default_rng(seed)
    m = random_body_bar(rng, int(rng.integers(2, 7)), int(rng.integers(0, 6)), motion)
    values = {instantaneous_mobility(m.with_ground(b)).mobility for b in m.bodies}
    assert len(values) == 1


def test_numerical_rank_tolerance_is_relative():
    M = np.diag([1.0, 1e-6, 1e-12])
    assert numerical_rank(M) == 2
    assert numerical_rank(M * 1e8) == 2
    assert numerical_rank(M, rtol=1e-3) == 1
    assert DEFAULT_RTOL == 1e-9


def test_self_stress_of_a_shared_pin_keeps_both_pairs():
    # a pin shared by three bodies is two joints; each carries its own force
    m = Mechanism([Joint("R", ("0", "1"), point=(0, 0)), Joint("R", ("1", "2", "3"), name="P", point=(1, 0)),
                   Joint("R", ("2", "0"), point=(2, 0.5)), Joint("R", ("3", "0"), point=(2, -0.5)),
                   Joint("R", ("2", "3"), point=(2.5, 0))], motion="planar")
    r = instantaneous_mobility(m)
    assert r.grubler == -3 and r.mobility == 0 and len(r.self_stresses) == 3
    assert len({p.key for p in m.pairs}) == m.m
    for stress in r.self_stresses:
        assert {"joint 'P' (#2) [1-2]", "joint 'P' (#2) [1-3]"} <= set(stress)
        # body 1 is held by two joints only (to 0 and the pin): its two wrenches balance, and
        # body 2's pin force differs from body 3's in general
        assert np.allclose(stress["joint #1"], stress["joint 'P' (#2) [1-2]"] + stress["joint 'P' (#2) [1-3]"])


# --------------------------------------------------------------------------- sparse path = dense path
import scipy.sparse as sps  # noqa: E402

from mobilitylab.analysis.instantaneous import joint_equations, scale_vector  # noqa: E402
from mobilitylab.core.linalg import sparse_factor  # noqa: E402


def _same(m):
    d = instantaneous_mobility(m, method="dense", self_stress=True)
    s = instantaneous_mobility(m, method="sparse")
    assert (s.mobility, s.rank, s.defect, s.idle, s.sum_f, s.rows, s.grubler) == \
        (d.mobility, d.rank, d.defect, d.idle, d.sum_f, d.rows, d.grubler)
    assert s.idle_bodies == d.idle_bodies
    assert len(s.self_stresses) == len(d.self_stresses) == len(s.dependent_rows) == len(d.dependent_rows)
    assert s.motions.shape == d.motions.shape
    if d.mobility and d.system.A.size:
        assert np.abs(d.system.A @ s.motions).max() < 1e-8                      # the same subspace
    return d, s


@pytest.mark.parametrize("name", [n for n, e in entries().items()])
def test_sparse_path_gives_the_dense_results_on_the_catalogue(name):
    m = entries()[name].builder()
    assert m.has_geometry, f"catalogue entry {name!r} lost its geometry"
    _same(m)


@settings(max_examples=40)
@given(st.integers(0, 10_000), st.sampled_from(["spatial", "planar"]))
def test_sparse_path_gives_the_dense_results_on_random_mechanisms(seed, motion):
    rng = np.random.default_rng(seed)
    m = random_body_bar(rng, int(rng.integers(2, 9)), int(rng.integers(0, 9)), motion)
    _same(m)


def _check_stresses(m, stresses):
    """Every stress is reciprocal to its joint's twists and balances every moving body."""
    scale = scale_vector(m)
    for stress in stresses:
        for p in m.pairs:
            w = stress[p.key]
            if m.motion == "spatial":
                w = np.concatenate([w[3:], w[:3]])
            elif m.motion == "planar":
                w = w[[2, 0, 1]]
            assert np.abs(p.twists @ w).max() < 1e-8
        for body in m.bodies:
            if body == m.ground:
                continue
            tot = sum((stress[p.key] if p.b == body else -stress[p.key])
                      for p in m.pairs if body in (p.a, p.b))
            assert np.abs(tot).max() < 1e-8
    del scale


def test_sparse_self_stresses_and_dependent_rows_are_right():
    for name in ("parallelogram with a redundant link", "planar four-bar as spatial"):
        m = build(name)
        s = instantaneous_mobility(m, method="sparse")
        _check_stresses(m, s.self_stresses)
        # the named joint-equation rows depend on the others: removing them keeps the rank
        E = joint_equations(m, scale_vector(m)).T.toarray()
        names = [f"{p.key}: {c}" for p in m.pairs for c in
                 {"spatial": ["wx", "wy", "wz", "vx", "vy", "vz"], "planar": ["w", "vx", "vy"]}[m.motion]]
        keep = [i for i, nm in enumerate(names) if nm not in set(s.dependent_rows)]
        assert numerical_rank(E[keep]) == numerical_rank(E) == len(keep)
    r = instantaneous_mobility(build("parallelogram with a redundant link"), method="sparse")
    assert len(r.self_stresses) == 1 and len(r.self_stresses[-1]) == build("parallelogram with a redundant link").m
    with pytest.raises(IndexError):
        r.self_stresses[1]


def test_sparse_stresses_of_a_random_overbraced_framework():
    rng = np.random.default_rng(3)
    m = random_body_bar(rng, 7, 8, "planar")
    s = instantaneous_mobility(m, method="sparse")
    assert len(s.self_stresses) == s.defect
    _check_stresses(m, s.self_stresses)


@settings(max_examples=60)
@given(st.integers(0, 10_000), st.booleans(), st.booleans())
def test_sparse_factor_rank_and_null_space_match_the_svd(seed, pivot, supernodal):
    rng = np.random.default_rng(seed)
    m, n = (int(x) for x in rng.integers(1, 25, size=2))
    A = sps.random(m, n, density=0.25, random_state=rng).toarray()
    if m > 2:
        A[-1] = A[0] + A[1]                  # a dependent row
    if n > 2:
        A[:, -1] = A[:, 0] - 2 * A[:, 1]     # a dependent column
    groups = np.unique(np.sort(rng.integers(0, max(1, n // 2), size=n)), return_inverse=True)[1]
    f = sparse_factor(sps.csr_matrix(A * 10.0 ** rng.integers(-4, 5)), groups, pivot_columns=pivot,
                      supernodal=supernodal)
    r = numerical_rank(A)
    N = f.null_space()
    assert f.rank == r and N.shape == (n, n - r)
    if N.size:
        assert np.abs(A @ N).max() < 1e-8 * max(1.0, np.abs(A).max()) and numerical_rank(N) == n - r
    assert np.allclose(f.null_space(sparse=True).toarray(), N)
    if pivot:
        assert len(f.pivots) == r and numerical_rank(A[:, f.pivots]) == r


def _idle_reference(m, rtol=DEFAULT_RTOL):
    """The idle count by the definition, one group at a time with dense ranks (small mechanisms)."""
    from mobilitylab.analysis.instantaneous import _intersection_basis
    scale = scale_vector(m)
    inc = {b: [k for k, p in enumerate(m.pairs) if b in (p.a, p.b)] for b in m.bodies}
    groups = [(b,) for b in m.bodies if b != m.ground and len(inc[b]) >= 2]
    two = [b for b in m.bodies if b != m.ground and len(inc[b]) == 2]
    # runs of two-joint bodies of a serial chain (bodies in order)
    run = [b for b in m.bodies if b in two]
    groups += [tuple(run[i:j]) for i in range(len(run)) for j in range(i + 2, min(len(run), i + 8) + 1)]
    cols = [(k, t) for k, p in enumerate(m.pairs) for t in range(p.twists.shape[0])]
    vecs = []
    for g in groups:
        ends = [k for b in g for k in inc[b] if not (m.pairs[k].a in g and m.pairs[k].b in g)]
        for t in _intersection_basis([m.pairs[k].twists * scale for k in ends], m.D, rtol):
            q = np.zeros(len(cols))
            for k in ends:
                rel = t if m.pairs[k].b in g else -t
                idx = [c for c, (kk, _) in enumerate(cols) if kk == k]
                q[idx] = np.linalg.lstsq((m.pairs[k].twists * scale).T, rel, rcond=None)[0]
            vecs.append(q)
    return numerical_rank(np.array(vecs)) if vecs else 0


@pytest.mark.parametrize("n", [2, 3, 5, 9, 12])
def test_idle_of_a_chain_of_ball_joints_matches_the_definition(n):
    rng = np.random.default_rng(n)
    m = Mechanism([Joint("S", (f"b{i}", f"b{i + 1}"), point=rng.normal(size=3)) for i in range(n)]
                  + [Joint("R", (f"b{n}", "b0"), point=rng.normal(size=3), axis=rng.normal(size=3))])
    assert instantaneous_mobility(m).idle == _idle_reference(m)


def test_idle_search_of_a_long_chain_is_linear():
    # 20,000 planar revolutes in a chain: no idle group, found without a dense search
    m = Mechanism([Joint("R", (f"b{i}", f"b{i + 1}"), point=(float(i), float(i % 3))) for i in range(20_000)],
                  motion="planar")
    r = instantaneous_mobility(m)
    assert (r.mobility, r.idle) == (20_000, 0)


def test_sparse_motions_that_contradict_the_rank_are_refused(monkeypatch):
    """If the body-twist elimination loses a direction, `motions` raises instead of returning a short basis."""
    import mobilitylab.core.linalg as linalg
    from mobilitylab.core.errors import MechanismError

    r = instantaneous_mobility(build("planar four-bar"), method="sparse")
    assert r.motions.shape[1] == r.mobility == 1
    real = linalg.SparseFactor.null_space

    def short(self, *args, **kwargs):
        basis = real(self, *args, **kwargs)
        return basis[:, :-1]

    monkeypatch.setattr(linalg.SparseFactor, "null_space", short)
    r = instantaneous_mobility(build("planar four-bar"), method="sparse")
    with pytest.raises(MechanismError, match="found 0 first-order motions where the rank gives 1"):
        r.motions


def test_supernodes_merge_chains_of_the_elimination_tree_and_keep_the_results():
    """A grid's groups merge into far fewer steps, each step after the steps below it, same rank."""
    from mobilitylab.core.linalg import elimination_order, supernodes

    rng = np.random.default_rng(5)
    K = 12
    edges = [(i * K + j, i * K + j + 1) for i in range(K) for j in range(K - 1)]
    edges += [(i * K + j, (i + 1) * K + j) for i in range(K - 1) for j in range(K)]
    rows, cols, vals = [], [], []
    for r, (u, v) in enumerate(edges):              # a 2-D grid of 3-column groups, one row per edge
        for g in (u, v):
            rows += [r] * 3
            cols += [3 * g, 3 * g + 1, 3 * g + 2]
            vals += list(rng.standard_normal(3))
    M = sps.csr_matrix((vals, (rows, cols)), shape=(len(edges), 3 * K * K))
    groups = np.repeat(np.arange(K * K), 3)
    new, order = supernodes(M, groups)
    assert len(np.unique(new)) < K * K / 2 and sorted(order.tolist()) == list(range(len(np.unique(new))))
    # every old group lies in one new group
    assert all(len(np.unique(new[groups == g])) == 1 for g in range(K * K))
    # the given order is the one refined: a group of the order's last step is in the last new step
    last = elimination_order(M, groups)[-1]
    assert new[groups == last][0] == order[-1]
    plain = sparse_factor(M, groups, pivot_columns=True)
    merged = sparse_factor(M, groups, pivot_columns=True, supernodal=True)
    assert merged.rank == plain.rank == numerical_rank(M.toarray())
    assert len(merged.steps) == len(np.unique(new)) < len(plain.steps)
    assert numerical_rank(M.toarray()[:, merged.pivots]) == merged.rank == len(merged.pivots)
    N = merged.null_space()
    assert N.shape[1] == M.shape[1] - merged.rank and np.abs(M @ N).max() < 1e-10


@settings(max_examples=30)
@given(st.integers(0, 10_000), st.sampled_from(["spatial", "planar"]))
def test_reduced_equations_have_the_self_stresses_and_name_dependent_rows_of_the_joint_equations(seed, motion):
    """The reduced matrix's left null space, lifted, is that of the joint equations; the rows the sparse
    path names as dependent are rows of the joint equations whose removal keeps the rank."""
    from mobilitylab.analysis.instantaneous import COMPONENTS, reduced_equations

    rng = np.random.default_rng(seed)
    m = random_body_bar(rng, int(rng.integers(2, 8)), int(rng.integers(0, 8)), motion)
    scale = scale_vector(m)
    E = joint_equations(m, scale).T.toarray()
    red = reduced_equations(m, scale)
    R = red.ET.toarray()
    s = R.shape[1] - numerical_rank(R)
    assert s == E.shape[0] - numerical_rank(E)                      # the same number of self-stresses
    f = sparse_factor(red.ET, red.component[:, 0], pivot_columns=True, supernodal=True)
    Y = red.lift @ f.null_space()                                   # lifted: wrenches of the joints
    assert Y.shape[1] == s and (s == 0 or np.abs(Y.T @ E).max() < 1e-8 * max(1.0, np.abs(Y).max()))
    assert s == 0 or numerical_rank(Y) == s
    comp = COMPONENTS[m.motion]
    names = [f"{p.key}: {c}" for p in m.pairs for c in comp]
    r = instantaneous_mobility(m, method="sparse")
    assert len(r.dependent_rows) == s == len(set(r.dependent_rows))
    keep = [i for i, nm in enumerate(names) if nm not in set(r.dependent_rows)]
    assert numerical_rank(E[keep]) == numerical_rank(E) == len(keep)


def test_loop_rows_are_named_from_loop_one():
    assert loop_system(build("planar four-bar")).row_names == [
        f"loop 1 (closed by joint 'C' (#3)): {c}" for c in ("w", "vx", "vy")]


def test_sparse_self_stresses_by_index_are_independent_and_scaled_to_one():
    """Three self-stresses (the dense path's count) asked for one at a time before any iteration:
    independent, the largest component of each exactly 1, negative indices from the end."""
    m = build("planar four-bar as spatial")
    r = instantaneous_mobility(m, method="sparse")
    assert r.method == "sparse"
    dense = instantaneous_mobility(m, method="dense")
    n = len(dense.self_stresses)
    assert n == 3 == len(r.self_stresses)
    one_by_one = [r.self_stresses[i] for i in range(n)]
    vectors = np.array([np.concatenate([s[p.key] for p in m.pairs]) for s in one_by_one])
    assert numerical_rank(vectors) == n
    for s in one_by_one + list(dense.self_stresses):
        assert max(np.abs(v).max() for v in s.values()) == pytest.approx(1.0, abs=1e-12)
    last = instantaneous_mobility(m, method="sparse").self_stresses[-1]
    assert all(np.allclose(last[k], one_by_one[-1][k]) for k in last)


def test_joint_equations_hold_for_a_body_turning_about_its_joint():
    """One revolute: the body's twist equals the joint's scaled twist times the rate, t_a - S^T q = 0."""
    from mobilitylab.analysis.instantaneous import joint_equations, scale_vector

    m = Mechanism([Joint("R", ("g", "a"), point=(1.0, 2.0))], motion="planar")
    scale = scale_vector(m)
    E = joint_equations(m, scale).T.toarray()                 # (3 equations, 3 body twist + 1 rate)
    x = np.concatenate([m.pairs[0].twists[0] * scale, [1.0]])
    assert E.shape == (3, 4) and np.abs(E @ x).max() < 1e-12
    assert np.abs(E @ np.concatenate([m.pairs[0].twists[0] * scale, [-1.0]])).max() > 0.1


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_a_welded_joint_and_a_free_joint(method):
    """A revolute to ground, a weld (six lines, f = 0), then a body on a free joint (six twists, f = 6),
    listed last: a tree, so mobility 1 + 6 = 7; the welded pair turns about the revolute with the last
    body standing still (one idle freedom)."""
    rng = np.random.default_rng(0)
    lines = [(rng.normal(size=3).tolist(), rng.normal(size=3).tolist()) for _ in range(6)]
    m = Mechanism([Joint("R", ("g", "a"), point=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0)),
                   Joint("lines", ("a", "w"), lines=lines), Joint("twists", ("w", "z"), twists=np.eye(6).tolist())])
    r = instantaneous_mobility(m, method=method)
    assert (r.mobility, r.rank, r.defect, r.idle) == (7, 0, 0, 1)
    assert r.motions.shape == (7, 7) and numerical_rank(r.motions) == 7


def test_idle_count_does_not_depend_on_the_order_the_joints_are_listed():
    """A chain of ball joints listed from its middle: the runs of two-joint bodies are the same."""
    rng = np.random.default_rng(4)
    n = 7
    joints = [Joint("S", (f"b{i}", f"b{i + 1}"), point=rng.normal(size=3)) for i in range(n)]
    joints.append(Joint("R", (f"b{n}", "b0"), point=rng.normal(size=3), axis=rng.normal(size=3)))
    natural = instantaneous_mobility(Mechanism(joints)).idle
    middle = instantaneous_mobility(Mechanism(joints[3:] + joints[:3], ground="b0")).idle
    assert natural == middle == _idle_reference(Mechanism(joints))


def test_method_choice_and_forwarded_options(monkeypatch):
    import mobilitylab.analysis.instantaneous as inst
    from mobilitylab.core.errors import MechanismError

    m = build("planar four-bar")
    with pytest.raises(MechanismError, match="method must be 'auto', 'dense' or 'sparse', got 'qr'"):
        instantaneous_mobility(m, method="qr")
    assert instantaneous_mobility(m).method == "dense"
    monkeypatch.setattr(inst, "DENSE_MAX_ENTRIES", 3 * m.loops * m.sum_f - 1)     # just below this loop matrix
    r = instantaneous_mobility(m)
    assert r.method == "sparse" and r.mobility == 1
    assert instantaneous_mobility(m, method="sparse", self_stress=False).self_stresses is None


def test_dense_spatial_self_stresses_are_force_moment_pairs():
    m = build("planar four-bar as spatial")
    _check_stresses(m, instantaneous_mobility(m, method="dense").self_stresses)


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_a_weld_in_a_loop_of_two_parallel_hinges(method):
    """Ground, two bodies welded together (six lines), hinged to ground on two distinct parallel axes: no
    motion; Gruebler 6 (3 - 1) - (5 + 6 + 5) = -4, so four self-stresses (defect 4)."""
    rng = np.random.default_rng(1)
    lines = [(rng.normal(size=3).tolist(), rng.normal(size=3).tolist()) for _ in range(6)]
    m = Mechanism([Joint("R", ("g", "a"), point=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0)),
                   Joint("lines", ("a", "w"), lines=lines),
                   Joint("R", ("w", "g"), point=(1.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0))])
    r = instantaneous_mobility(m, method=method)
    assert (r.mobility, r.grubler, r.defect, len(r.self_stresses)) == (0, -4, 4, 4)
