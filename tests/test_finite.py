"""Tests of mobilitylab.analysis.finite: loop closure model, second-order test, finite mobility and motions."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from finite_mechanisms import osculating_trammel

from mobilitylab.analysis import finite as finite_mod
from mobilitylab.analysis.finite import LoopModel, finite_mobility, finite_motion
from mobilitylab.analysis.instantaneous import instantaneous_mobility, loop_system
from mobilitylab.analysis.report import analyze, report
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import group
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build, entries

ROOT = Path(__file__).resolve().parents[1]
SHAKY = "shaky"


# --------------------------------------------------------------------------- mechanisms built here
def planar(joints, **kw):
    return Mechanism([Joint("R", (a, b), point=p) for a, b, p in joints], motion="planar", **kw)


def two_bars(middle=(1.0, 0.0)):
    """Two bars pinned end to end between the fixed points (0, 0) and (2, 0)."""
    return planar([("frame", "bar1", (0, 0)), ("bar1", "bar2", middle), ("bar2", "frame", (2, 0))])


def triangles(lengths):
    """A fixed triangle and a moving one joined by three parallel (vertical) bars."""
    base = [(0.0, 0.0), (1.0, 0.5), (3.0, -0.2)]
    J = []
    for i, (g, l) in enumerate(zip(base, lengths)):
        J += [("frame", f"bar{i}", g), (f"bar{i}", "top", (g[0], g[1] + l))]
    return planar(J)


def six_r(axes):
    bodies = [str(i) for i in range(6)]
    return Mechanism([Joint("R", (bodies[i], bodies[(i + 1) % 6]), name=f"joint {i + 1}", point=p, axis=u)
                      for i, (p, u) in enumerate(axes)], ground="0")


def trihedral_bricard():
    """Sect. 4.2.4 in the cube configuration (unit cube, P at the origin): the chain of
    body edges (4.11) is -e2, -e3, e1, e2, e3, -e1; joint i turns about e1, e2, e3, e1, e2, e3;
    phi4 and phi5 count positive for left-handed turns, so their axes point along -e1, -e2."""
    return six_r([((0, -1, 0), (1, 0, 0)), ((0, -1, -1), (0, 1, 0)), ((1, -1, -1), (0, 0, 1)),
                  ((1, 0, -1), (-1, 0, 0)), ((1, 0, 0), (0, -1, 0)), ((0, 0, 0), (0, 0, 1))])


def line_symmetric_bricard():
    """Sect. 4.2.5 in the cube configuration: edges (4.26) e1, e3, -e1, -e2, -e3, e2 are the
    joint axes (4.28), phi3, phi5, phi6 counted positive for left-handed turns."""
    return six_r([((0, 0, 0), (1, 0, 0)), ((1, 0, 0), (0, 0, 1)), ((1, 0, 1), (-1, 0, 0)),
                  ((0, 0, 1), (0, 1, 0)), ((0, -1, 1), (0, 0, -1)), ((0, -1, 0), (0, -1, 0))])


def generic_six_r(seed=11):
    rng = np.random.default_rng(seed)
    return six_r([(rng.normal(size=3), rng.normal(size=3)) for _ in range(6)])


def catalogue_with_geometry():
    out = []
    for name, e in entries().items():
        m = e.builder()
        assert m.has_geometry, f"catalogue entry {name!r} lost its geometry"
        if not any(j.type == "lines" for j in m.joints):      # point contacts: finite is unavailable
            out.append(name)
    assert len(out) >= 25
    return out


# --------------------------------------------------------------------------- the loop model
@pytest.mark.parametrize("name", catalogue_with_geometry())
def test_jacobian_at_zero_is_the_instantaneous_loop_matrix(name):
    m = build(name)
    model = LoopModel(m)
    A = loop_system(m).A
    J = model.jacobian(np.zeros(model.nvars))
    assert J.shape == A.shape
    assert np.allclose(J, A, atol=1e-12)
    # and the residual's own derivative (central differences) agrees
    h = 1e-6
    fd = np.column_stack([(model.residual(h * e) - model.residual(-h * e)) / (2 * h)
                          for e in np.eye(model.nvars)])
    assert np.allclose(fd, A, atol=1e-7)


@pytest.mark.parametrize("m", [trihedral_bricard(), build("Stewart platform (UPS legs)"), triangles((1, 2, 1.5)),
                               build("spherical four-bar")], ids=["bricard", "stewart", "triangles", "spherical"])
def test_jacobian_is_the_velocity_of_the_loop_poses_anywhere(m):
    """Away from the closed configurations, the Jacobian is d(E) E^-1 (fixed-frame velocity)."""
    model = LoopModel(m)
    g = group(m.motion)
    rng = np.random.default_rng(2)
    q = 0.3 * rng.normal(size=model.nvars)
    J = model.jacobian(q)
    h = 1e-6
    T = model._evaluate(q, jacobian=False)
    for i in range(model.nvars):
        dq = np.zeros(model.nvars)
        dq[i] = h
        col = []
        for l, c in enumerate(model.chords):
            p = m.pairs[c]
            E = {}
            for s in (1, -1):
                _, _, poses, joints = model._evaluate(q + s * dq, jacobian=False)
                E[s] = poses[p.b] @ g.inverse(poses[p.a] @ joints[c][0])
            col.append(model.scale * g.log(E[1] @ g.inverse(E[-1])) / (2 * h))
        assert np.allclose(np.concatenate(col), J[:, i], atol=1e-6)
    assert T[0].shape == (model.nrows,)


@pytest.mark.parametrize("m", [build("Bennett linkage"), two_bars(), triangles((1, 2, 1.5)), trihedral_bricard(),
                               build("Stewart platform (UPS legs)"), build("spherical four-bar as spatial")],
                         ids=["bennett", "two bars", "triangles", "bricard", "stewart", "spherical"])
def test_second_derivative_matches_finite_differences(m):
    model = LoopModel(m)
    rng = np.random.default_rng(8)
    for _ in range(3):
        v = rng.normal(size=model.nvars)
        h = 1e-3
        fd = (model.residual(h * v) + model.residual(-h * v)) / h ** 2
        H = model.second_derivative(v)
        assert np.allclose(fd, H, atol=1e-4 * max(1.0, np.abs(H).max()))
    # the forms on a subspace reproduce the second derivative along any of its vectors
    V = rng.normal(size=(model.nvars, 3))
    S = model.second_order_forms(V)
    a = rng.normal(size=3)
    assert np.allclose(np.einsum("rab,a,b->r", S, a, a), model.second_derivative(V @ a), atol=1e-12)
    assert np.allclose(S, S.transpose(0, 2, 1))


def test_lines_joints_have_no_configuration_model():
    with pytest.raises(MechanismError, match="contact surfaces"):
        LoopModel(build("five-point contact"))


def test_no_geometry_is_an_error():
    m = Mechanism([Joint("R", ("a", "b")), Joint("R", ("b", "c")), Joint("R", ("c", "a"))], motion="planar")
    with pytest.raises(MechanismError, match="geometry"):
        finite_mobility(m)


# --------------------------------------------------------------------------- known results
@pytest.mark.parametrize("m", [build("planar four-bar"), build("Bennett linkage"), build("Sarrus linkage"),
                               trihedral_bricard(), line_symmetric_bricard(), triangles((1, 1, 1)),
                               build("revolute loop"), build("two systems sharing the fixed body"),
                               build("parallelogram with a redundant link"), build("planar four-bar as spatial")],
                         ids=["four-bar", "bennett", "sarrus", "trihedral bricard", "line-symmetric bricard",
                              "equal parallel bars", "7R", "two systems", "parallelogram", "four-bar spatial"])
def test_mobile_with_one_freedom(m):
    r = finite_mobility(m)
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 1, "mobile")
    assert all(k == r.rank for k in r.path_ranks) and len(r.path_ranks) >= 1


def test_overconstrained_ones_are_decided_by_continuation_not_by_regularity():
    for m in (build("Bennett linkage"), build("Sarrus linkage"), trihedral_bricard()):
        r = finite_mobility(m)
        assert r.method == "slicing and continuation"
        assert np.allclose(r.second_order_forms, 0, atol=1e-10)
        assert len(r.path_ranks) == 1 + 1 + 4        # start, slice solution, four continuation steps


def test_generic_six_r_is_rigid():
    r = finite_mobility(generic_six_r())
    assert (r.instantaneous, r.mobility, r.verdict) == (0, 0, "rigid")


def test_collinear_bars_are_shaky_and_bent_bars_rigid():
    r = finite_mobility(two_bars())
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, SHAKY)
    assert r.method == "second order (prestress stable)" and r.prestress_margin > 0.1
    r = finite_mobility(two_bars(middle=(1.0, 0.4)))
    assert (r.instantaneous, r.mobility, r.verdict) == (0, 0, "rigid")


def test_parallel_bars_of_different_lengths_are_shaky():
    r = finite_mobility(triangles((1.0, 2.0, 1.5)))
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, SHAKY)
    r = finite_mobility(triangles((1.0, 1.0, 1.0)))
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 1, "mobile")


@pytest.mark.parametrize("m, expected", [(two_bars(), 0), (triangles((1.0, 2.0, 1.5)), 0),
                                         (triangles((1.0, 1.0, 1.0)), 1), (build("Bennett linkage"), 1)],
                         ids=["two bars", "unequal bars", "equal bars", "bennett"])
def test_slicing_alone_agrees_with_the_second_order_test(monkeypatch, m, expected):
    monkeypatch.setattr(finite_mod._second_order, "_prestress", lambda Qs, rng: (-1.0, None))
    r = finite_mobility(m)
    assert r.method == "slicing and continuation"
    assert r.mobility == expected
    assert any(s["found"] for s in r.slices) == (expected > 0)


def test_serial_arm_tree():
    r = finite_mobility(build("serial arm (tree)"))
    assert (r.instantaneous, r.mobility, r.verdict) == (6, 6, "mobile")


def test_flat_parallelogram_is_a_bifurcation():
    """All four pins on a line: two first-order motions, but only one-parameter branches."""
    m = planar([("frame", "l1", (0, 0)), ("l1", "l2", (1, 0)), ("l2", "l3", (3, 0)), ("l3", "frame", (2, 0))])
    r = finite_mobility(m)
    assert (r.instantaneous, r.mobility, r.verdict) == (2, 1, "singular")
    assert max(r.path_ranks) > r.rank


def test_four_bar_next_to_collinear_bars_is_partly_shaky():
    m = planar([("frame", "c", (0, 0)), ("c", "k", (0.4, 0.8)), ("k", "r", (2.1, 1.3)), ("r", "frame", (2.5, 0)),
                ("frame", "b1", (5, 0)), ("b1", "b2", (6, 0)), ("b2", "frame", (7, 0))])
    r = finite_mobility(m)
    assert (r.instantaneous, r.mobility, r.verdict) == (2, 1, "singular")


def test_lines_are_unavailable():
    r = finite_mobility(build("five-point contact"))
    assert r.mobility is None and r.verdict.startswith("unavailable") and "contact surfaces" in r.verdict
    assert r.instantaneous == 1
    out = analyze(build("five-point contact"))
    assert out["finite"] is None and out["verdict"].startswith("unavailable")


def test_analyze_reports_finite_and_verdict():
    out = analyze(two_bars(), only=["finite"])
    assert out["finite"] == 0 and out["verdict"] == SHAKY


# --------------------------------------------------------------------------- the command line
def mechanism_file(path, motion, joints):
    path.write_text(json.dumps({"motion": motion, "joints": joints}))
    return path


def cli_json(path):
    proc = subprocess.run([sys.executable, "-m", "mobilitylab", "analyze", str(path), "--json"],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_cli_shaky_and_rigid_bars(tmp_path):
    straight = mechanism_file(tmp_path / "straight.json", "planar", [
        {"type": "R", "bodies": ["frame", "bar1"], "point": [0, 0]},
        {"type": "R", "bodies": ["bar1", "bar2"], "point": [1, 0]},
        {"type": "R", "bodies": ["bar2", "frame"], "point": [2, 0]}])
    out = cli_json(straight)
    assert (out["instantaneous"], out["finite"], out["verdict"]) == (1, 0, SHAKY)
    bent = mechanism_file(tmp_path / "bent.json", "planar", [
        {"type": "R", "bodies": ["frame", "bar1"], "point": [0, 0]},
        {"type": "R", "bodies": ["bar1", "bar2"], "point": [1, 0.3]},
        {"type": "R", "bodies": ["bar2", "frame"], "point": [2, 0]}])
    out = cli_json(bent)
    assert (out["instantaneous"], out["finite"], out["verdict"]) == (0, 0, "rigid")


def test_cli_triangles_and_bennett(tmp_path):
    for lengths, expected in [((1, 2, 1.5), (1, 0, SHAKY)), ((1, 1, 1), (1, 1, "mobile"))]:
        base = [(0.0, 0.0), (1.0, 0.5), (3.0, -0.2)]
        joints = []
        for i, (g, l) in enumerate(zip(base, lengths)):
            joints += [{"type": "R", "bodies": ["frame", f"bar{i}"], "point": list(g)},
                       {"type": "R", "bodies": [f"bar{i}", "top"], "point": [g[0], g[1] + l]}]
        out = cli_json(mechanism_file(tmp_path / f"tri{lengths[1]}.json", "planar", joints))
        assert (out["instantaneous"], out["finite"], out["verdict"]) == expected
    m = build("Bennett linkage")
    joints = [{"type": "R", "bodies": list(j.bodies), "point": np.asarray(j.point).tolist(),
               "axis": np.asarray(j.axis).tolist()} for j in m.joints]
    out = cli_json(mechanism_file(tmp_path / "bennett.json", "spatial", joints))
    assert (out["grubler"], out["instantaneous"], out["finite"], out["verdict"]) == (-2, 1, 1, "mobile")


# --------------------------------------------------------------------------- finite motions
def test_bennett_motion_keeps_bennetts_angle_relations():
    """Along the motion theta3 = -theta1, theta4 = -theta2 and tan(t1/2) tan(t2/2) stays constant."""
    m = build("Bennett linkage")
    path = finite_motion(m, steps=30, step=0.05)
    assert path.stopped is None and len(path) == 31
    q = path.q
    assert np.allclose(q[:, 2], -q[:, 0], atol=1e-9) and np.allclose(q[:, 3], -q[:, 1], atol=1e-9)
    alpha, theta, a, b = 0.5, 0.7, 1.0, 1.6
    beta = np.arcsin(b * np.sin(alpha) / a)
    theta2 = 2 * np.arctan(np.sin((beta + alpha) / 2) / np.sin((beta - alpha) / 2) / np.tan(theta / 2))
    k = np.tan((theta + q[:, 0]) / 2) * np.tan((theta2 + q[:, 1]) / 2)
    assert np.allclose(k, k[0], rtol=1e-9)
    assert path.distance() == pytest.approx(30 * 0.05, rel=1e-6)
    assert abs(q[-1, 0]) > 0.3                                   # a finite motion, not a wiggle
    assert set(path.mobilities) == {1} and max(path.residuals) < 1e-8


def test_trihedral_bricard_motion_follows_the_book():
    path = finite_motion(trihedral_bricard(), steps=12, step=0.05)
    q = path.q
    assert path.stopped is None
    # (4.20) and (4.22)
    assert np.allclose(q[:, 2], q[:, 0], atol=1e-9) and np.allclose(q[:, 4], q[:, 0], atol=1e-9)
    assert np.allclose(q[:, 3], q[:, 1], atol=1e-9)
    assert np.allclose(np.sin(q[:, 1]), np.sin(q[:, 0]) / (1 - np.sin(q[:, 0])), atol=1e-9)


def test_line_symmetric_bricard_motion_follows_the_book():
    path = finite_motion(line_symmetric_bricard(), steps=12, step=0.05)
    q = path.q
    c1, s1, c2, s2 = np.cos(q[:, 0]), np.sin(q[:, 0]), np.cos(q[:, 1]), np.sin(q[:, 1])
    assert np.allclose(q[:, 3], -q[:, 0], atol=1e-9)           # (4.32)
    assert np.allclose(q[:, 4], q[:, 1], atol=1e-9)
    assert np.allclose(q[:, 5], -q[:, 2], atol=1e-9)
    assert np.allclose(c2 + c1 * s2, 1 - s1, atol=1e-9)         # (4.35)
    c3 = (c1 - s2) / (1 - c1 * s2)                              # (4.34)
    assert np.allclose(np.cos(q[:, 2]), c3, atol=1e-9)


def test_moved_four_bar_keeps_its_link_lengths():
    m = build("planar four-bar")
    path = finite_motion(m, steps=20, step=0.05)
    assert path.stopped is None
    pts0 = np.array([j.point for j in m.joints], float)
    lengths0 = np.linalg.norm(np.roll(pts0, -1, axis=0) - pts0, axis=1)
    moved = path.mechanism(20)
    pts = np.array([j.point for j in moved.joints], float)
    assert np.allclose(np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1), lengths0, atol=1e-9)
    assert np.allclose(pts[[0, 3]], pts0[[0, 3]])               # the frame pivots stay
    assert not np.allclose(pts[1], pts0[1], atol=1e-2)          # the crank pin moved
    poses = path.poses(20)
    assert np.allclose(poses["frame"], np.eye(3))
    # the coupler's pose carries its reference pins to the moved ones
    for k in (1, 2):
        assert np.allclose((poses["coupler"] @ [*pts0[k], 1.0])[:2], pts[k], atol=1e-9)


@pytest.mark.parametrize("m", [build("Bennett linkage"), build("Sarrus linkage"), trihedral_bricard(),
                               build("Stewart platform (UPS legs)"), build("spherical four-bar")],
                         ids=["bennett", "sarrus", "bricard", "stewart", "spherical"])
def test_moved_mechanism_has_the_moved_twists(m):
    """The loop matrix of the moved mechanism is the model's Jacobian there (unscaled)."""
    path = finite_motion(m, steps=6, step=0.05)
    assert path.stopped is None
    model = path.model
    moved = path.mechanism(len(path) - 1)
    J = model.jacobian(path.q[-1])
    sys_ = loop_system(moved)
    D = m.D
    unscale_J = np.tile(model.scale, len(model.chords))[:, None]
    unscale_A = np.tile(sys_.scale, len(model.chords))[:, None]
    Ju, Au = J / unscale_J, sys_.A / unscale_A
    for k, p in enumerate(m.pairs):
        cols = [i for i, (kk, _) in enumerate(model.columns) if kk == k]
        if m.joints[p.index].type == "S":
            # a moved ball joint is given by its point: same freedoms, another basis
            coef = np.linalg.lstsq(Ju[:, cols], Au[:, cols], rcond=None)[0]
            assert np.allclose(Ju[:, cols] @ coef, Au[:, cols], atol=1e-8)
        else:
            assert np.allclose(Ju[:, cols], Au[:, cols], atol=1e-8), p.label
    inst = instantaneous_mobility(moved)
    assert inst.mobility == path.mobilities[-1]
    assert D in (3, 6)


def test_sarrus_top_plate_moves_on_a_straight_line():
    m = build("Sarrus linkage")
    path = finite_motion(m, steps=10, step=0.05)
    tops = np.array([path.poses(i)["top"] for i in range(len(path))])
    assert np.allclose(tops[:, :3, :3], np.eye(3), atol=1e-9)   # pure translation
    d = tops[:, :3, 3]
    assert np.allclose(d[:, :2], 0, atol=1e-9) and abs(d[-1, 2]) > 0.05


def test_shaky_motion_stops_at_once_and_rigid_has_none():
    path = finite_motion(two_bars())
    assert len(path) == 1 and "no assembled configuration" in path.stopped
    path = finite_motion(two_bars(middle=(1, 0.5)))
    assert len(path) == 1 and "rigid" in path.stopped


def test_motion_direction():
    m = build("planar four-bar")
    fwd = finite_motion(m, steps=3, step=0.05)
    back = finite_motion(m, steps=3, step=0.05, direction=-fwd.q[1])
    assert np.allclose(back.q[1], -fwd.q[1], atol=1e-3)
    with pytest.raises(MechanismError, match="4 joint variables"):
        finite_motion(m, direction=[1, 0])


def test_slides_are_measured_in_length_scales():
    """A slider-crank, scaled by 100: the same angles, slides 100 times longer."""
    def slider_crank(s):
        return Mechanism([Joint("R", ("frame", "crank"), point=(0, 0)),
                          Joint("R", ("crank", "rod"), point=(0.3 * s, 0.4 * s)),
                          Joint("R", ("rod", "slider"), point=(1.2 * s, 0)),
                          Joint("P", ("slider", "frame"), axis=(1, 0))], motion="planar")
    p1 = finite_motion(slider_crank(1.0), steps=5, step=0.05)
    p100 = finite_motion(slider_crank(100.0), steps=5, step=0.05)
    assert np.allclose(p100.q[:, :3], p1.q[:, :3], atol=1e-9)
    assert np.allclose(p100.q[:, 3], 100 * p1.q[:, 3], atol=1e-7)
    assert finite_mobility(slider_crank(100.0)).mobility == 1


# --------------------------------------------------------------------------- bifurcations: the tangent cone
def flat_tiling(N, Q=None):
    from mobilitylab.mechanisms import tilings as T
    return T.patch_mechanism(T.flat_patch(T.DEFAULT_QUAD if Q is None else Q, N, N))


NONCONVEX_QUAD = np.array([[0.0, 0.0], [2.0, 0.0], [0.8, 0.6], [0.0, 2.0]])


@pytest.mark.parametrize("N", [2, 3, 4])
def test_flat_tiling_is_a_bifurcation_of_mobility_one(N):
    """The folded family passes through the flat state (phi1 -> 0): finite mobility 1."""
    r = finite_mobility(flat_tiling(N))
    assert (r.instantaneous, r.mobility, r.verdict) == (2 * N - 2, 1, "singular")
    assert r.method == "slicing and continuation"
    assert max(r.path_ranks) > r.rank                    # the rank rises off the flat state
    assert max(s["k"] for s in r.slices if s["found"]) == 1


def test_flat_tiling_3x3_is_found_along_the_tangent_cone():
    """With the seed 1 the random slices of dimension 1 miss the branch; a second-order flex finds it."""
    r = finite_mobility(flat_tiling(3), seed=1)
    ones = [s for s in r.slices if s["k"] == 1]
    assert not any(s["found"] for s in ones if not s.get("tangent_cone"))
    hit = [s for s in ones if s.get("tangent_cone") and s["found"]]
    assert len(hit) == 1 and hit[0]["residual"] < 1e-12 and 0.02 <= hit[0]["distance"] < 0.03
    assert len(r.path_ranks) == 1 + 1 + 4 and len(set(r.path_ranks[1:])) == 1
    assert max(r.path_residuals) < 1e-12


@pytest.mark.parametrize("seed", range(4))
def test_flat_and_folded_at_zero_agree(seed):
    from mobilitylab.mechanisms import tilings as T
    flat = finite_mobility(flat_tiling(3), seed=seed)
    fold0 = finite_mobility(T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, 3, 3, 0.0).vertices), seed=seed)
    assert (flat.instantaneous, flat.mobility, flat.verdict) == (fold0.instantaneous, fold0.mobility,
                                                                 fold0.verdict) == (4, 1, "singular")


def test_folded_tiling_stays_mobile():
    from mobilitylab.mechanisms import tilings as T
    for N in (3, 4):
        r = finite_mobility(T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, N, N, 0.6).vertices))
        assert (r.instantaneous, r.mobility, r.verdict) == (1, 1, "mobile")
        assert not any(s.get("tangent_cone") for s in r.slices)


def test_tangent_cone_of_the_flat_cluster_has_the_two_modes():
    """The flat vertex of four tiles: the cone is two lines (the two folding modes), both real."""
    m = flat_tiling(2)
    model = LoopModel(m)
    r = finite_mobility(m)
    Qs = r.second_order_forms
    S2 = model.second_order_forms(r.flexes)                 # no slides: x = q
    cone = finite_mod._tangent_cone(Qs, float(np.linalg.norm(S2.reshape(S2.shape[0], -1), axis=1).max()),
                                    np.random.default_rng(0))
    assert len(cone) == 2
    for a, res in cone:
        assert res <= finite_mod.CONE_TOL
        assert np.allclose(np.einsum("jab,a,b->j", Qs, a, a), 0, atol=1e-12)


def test_nonconvex_cluster_cannot_move():
    r = finite_mobility(flat_tiling(2, NONCONVEX_QUAD))
    assert (r.instantaneous, r.mobility, r.verdict) == (2, 0, SHAKY)


@pytest.mark.parametrize("m", [flat_tiling(2, NONCONVEX_QUAD), two_bars(), triangles((1.0, 2.0, 1.5))],
                         ids=["nonconvex cluster", "two bars", "unequal bars"])
def test_false_second_order_flexes_do_not_extend(monkeypatch, m):
    """Without the prestress test, and with every direction passed off as second order, the
    corrections along them must still fail: these mechanisms have no configuration nearby."""
    monkeypatch.setattr(finite_mod._second_order, "_prestress", lambda Qs, rng: (-1.0, None))
    r = finite_mobility(m)
    assert (r.mobility, r.verdict) == (0, SHAKY)
    assert not any(s.get("tangent_cone") for s in r.slices)          # the true cone is empty
    assert any("no second-order flex" in n for n in r.notes)

    def every_direction(Qs, size, rng):
        F = Qs.shape[1]
        A = np.vstack([np.eye(F), rng.normal(size=(4, F))])
        return [(a / np.linalg.norm(a), 0.0) for a in A]

    monkeypatch.setattr(finite_mod._second_order, "_tangent_cone", every_direction)
    r = finite_mobility(m)
    assert (r.mobility, r.verdict) == (0, SHAKY)
    cone = [s for s in r.slices if s.get("tangent_cone")]
    assert cone and not any(s["found"] for s in cone)


def test_second_order_flex_with_a_third_order_obstruction_is_shaky():
    m = osculating_trammel()
    r = finite_mobility(m)
    assert np.abs(r.second_order_forms).max() < 1e-12        # second order does not decide
    assert r.method == "slicing and continuation"
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, SHAKY)
    cone = [s for s in r.slices if s.get("tangent_cone")]
    assert len(cone) == 2 and not any(s["found"] for s in cone)  # +v and -v tried, neither extends
    # the circle about the centre of the ellipse (lam = 1/2) is a real motion
    r = finite_mobility(osculating_trammel(lam=0.5))
    assert r.mobility == 1


def trammel(theta, lam, length=2.0, rod=True):
    """The elliptic trammel at the bar angle ``theta``, tracing point at the fraction ``lam`` of the bar
    from the slider on the x axis; with ``rod``, the tracing point is pinned to a bar from the frame at
    the centre of curvature of its ellipse, computed here from the derivatives of the parametrisation
    ``c(t) = ((1 - lam) L cos t, lam L sin t)`` (independently of :func:`osculating_trammel`)."""
    a, b = (1 - lam) * length, lam * length
    c = np.array([a * np.cos(theta), b * np.sin(theta)])
    d1 = np.array([-a * np.sin(theta), b * np.cos(theta)])
    d2 = -c
    cross = d1[0] * d2[1] - d1[1] * d2[0]
    centre = c + (d1 @ d1) / cross * np.array([-d1[1], d1[0]])     # c + (1/kappa) * unit normal
    joints = [Joint("P", ("frame", "s1"), axis=(1, 0)), Joint("R", ("s1", "bar"), point=(length * np.cos(theta), 0)),
              Joint("P", ("frame", "s2"), axis=(0, 1)), Joint("R", ("s2", "bar"), point=(0, length * np.sin(theta)))]
    if rod:
        joints += [Joint("R", ("bar", "rod"), point=tuple(c)), Joint("R", ("rod", "frame"), point=tuple(centre))]
    return Mechanism(joints, motion="planar")


def test_trammel_centre_of_curvature():
    for theta, lam in [(0.1, 0.7), (0.25, 0.05), (0.6, 0.35)]:
        mine = trammel(theta, lam).joints[-1].point
        other = osculating_trammel(theta, lam).joints[-1].point
        assert np.allclose(mine, other, atol=1e-12)


@pytest.mark.parametrize("theta, lam", [(0.1, 0.7), (0.2, 0.8), (0.1, 0.3), (0.3, 0.7), (0.5, 0.2), (1.0, 0.4)])
def test_osculating_trammel_with_a_tiny_obstruction_is_shaky(theta, lam):
    """At (0.1, 0.7) and (0.2, 0.8) the residual on a slice at distance h is only ~5e-9, below the
    acceptance threshold: the slice hit must be confirmed (h / 2 and a continuation) and is not."""
    r = finite_mobility(trammel(theta, lam))
    assert np.abs(r.second_order_forms).max() < 1e-12
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, SHAKY)
    assert not any(s["found"] for s in r.slices)
    if (theta, lam) == (0.1, 0.7):
        hits = [s for s in r.slices if s.get("why") and not s.get("tangent_cone")]
        assert hits and all(s["residual"] < 10 * finite_mod.DEFAULT_RTOL for s in hits)
        assert all("continuation" in s["why"] for s in hits)


@pytest.mark.parametrize("theta, lam", [(0.1, 0.7), (0.5, 0.2)])
def test_plain_trammel_is_mobile(theta, lam):
    r = finite_mobility(trammel(theta, lam, rod=False))
    assert (r.instantaneous, r.mobility, r.verdict, r.method) == (1, 1, "mobile", "regular")


def test_trammel_with_the_rod_from_the_centre_of_a_circle_is_mobile_by_a_confirmed_slice():
    """lam = 1/2: the point traces a circle about the origin, the extra rod is redundant (self-stress,
    second-order forms zero) and the ordinary slice hit passes the confirmation."""
    r = finite_mobility(trammel(0.3, 0.5))
    assert (r.instantaneous, r.mobility, r.verdict, r.method) == (1, 1, "mobile", "slicing and continuation")
    hits = [s for s in r.slices if s["found"]]
    assert len(hits) == 1 and hits[0]["why"] is None and not hits[0].get("tangent_cone")


# --------------------------------------------------------------------------- issue 11: one vocabulary, evidence
from mobilitylab.analysis.finite import VERDICTS  # noqa: E402
from mobilitylab.mechanisms.platform import platform_geometry, platform_on_rods  # noqa: E402


def test_platform_on_six_generic_rods_is_rigid_with_six_idle_spins():
    m = platform_on_rods(*platform_geometry("six generic"))
    out = analyze(m)
    assert (out["instantaneous"], out["idle"], out["finite"]) == (6, 6, 6)
    assert (out["verdict"], out["finite_without_idle"], out["finite_idle"]) == ("rigid", 0, 6)
    assert "rigid" in report(out) and "0 without the 6 idle" in report(out)


def test_six_rods_in_a_linear_complex_are_shaky_not_singular():
    out = analyze(build("six-rod platform in a linear complex"))
    assert (out["instantaneous"], out["idle"], out["finite"], out["finite_without_idle"]) == (7, 6, 6, 0)
    assert out["verdict"] == "shaky"


def test_twists_joints_have_no_finite_mobility_and_say_why():
    m = Mechanism([Joint("twists", ("g", "a"), twists=[[1, 0, 0]]), Joint("R", ("a", "b"), point=(1, 0)),
                   Joint("R", ("b", "g"), point=(2, 1))], motion="planar")
    r = finite_mobility(m)
    assert r.mobility is None and r.verdict.startswith("unavailable: 'twists' joints state first-order")
    assert r.evidence["argument"] == "none"


@pytest.mark.parametrize("name", sorted(n for n, e in entries().items() if "finite" in e.expected))
def test_verdict_never_contradicts_the_numbers(name):
    out = analyze(entries()[name].builder())
    assert out["finite"] is not None, out["verdict"]          # the entry states a finite mobility
    assert out["verdict"] in VERDICTS
    F1, f1 = out["instantaneous"] - out["idle"], out["finite_without_idle"]
    assert f1 == out["finite"] - out["idle"]
    expected = ("rigid" if F1 == 0 else "shaky" if f1 == 0 else "mobile" if f1 == F1 and out["verdict"] == "mobile"
                else "singular")
    assert out["verdict"] == expected, (name, out["verdict"], F1, f1)
    assert out["finite_evidence"]["argument"]
    json.dumps(out)                                          # JSON-ready, evidence included


def test_evidence_names_its_argument():
    e = analyze(build("Bennett linkage"))["finite_evidence"]
    assert e["argument"] == "traced arc" and e["steps"] >= 1 and e["length"] > 0 and e["largest_residual"] < 1e-8
    assert analyze(build("planar four-bar"))["finite_evidence"]["argument"].startswith("constant rank")
    straight = planar([("frame", "b1", (0, 0)), ("b1", "b2", (1, 0)), ("b2", "frame", (2, 0))])
    e = analyze(straight)["finite_evidence"]
    assert e["argument"] == "prestress stability" and e["smallest_eigenvalue"] > 0 and len(e["stress"]) == 1
    flat = analyze(build("chain of four parallelogram four-bars"))
    assert flat["finite_evidence"]["argument"]
    assert "evidence: " in report(analyze(build("Bennett linkage")))


def test_tree_and_bridges_need_no_loop_analysis():
    chain = Mechanism([Joint("R", (f"b{i}", f"b{i + 1}"), point=(i, 0)) for i in range(30)], motion="planar")
    r = finite_mobility(chain)
    assert (r.mobility, r.verdict, r.method, r.evidence["argument"]) == (30, "mobile", "no loops", "no loops")
    # a four-bar hanging from a tree of five joints
    joints = [Joint("R", (f"t{i}", f"t{i + 1}"), point=(i, 0)) for i in range(5)]
    joints += [Joint("R", ("t5", "c"), point=(5, 0)), Joint("R", ("c", "k"), point=(5.4, 0.8)),
               Joint("R", ("k", "r"), point=(7.1, 1.3)), Joint("R", ("r", "t5"), point=(7.5, 0))]
    r = finite_mobility(Mechanism(joints, motion="planar", ground="t0"))
    assert (r.mobility, r.verdict, r.evidence["free_joint_freedoms"]) == (6, "mobile", 5)


def test_twenty_thousand_joint_chain_fully_analysed_under_one_gigabyte(tmp_path):
    import subprocess
    import sys

    n = 20_000
    data = {"motion": "planar", "joints": [{"type": "R", "bodies": [f"b{i}", f"b{i + 1}"], "point": [i % 100, i // 100]}
                                           for i in range(n)]}
    p = tmp_path / "chain.json"
    p.write_text(json.dumps(data))
    code = ("import resource, subprocess, sys, json\n"
            "proc = subprocess.run([sys.executable, '-m', 'mobilitylab', 'analyze', sys.argv[1], '--json'],"
            " capture_output=True, text=True, timeout=600)\n"
            "print(json.dumps({'rc': proc.returncode, 'err': proc.stderr[-500:], 'out': proc.stdout,"
            " 'rss_kb': resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}))\n")
    res = json.loads(subprocess.run([sys.executable, "-c", code, str(p)], capture_output=True, text=True,
                                    timeout=900).stdout)
    assert res["rc"] == 0, res["err"]
    out = json.loads(res["out"])
    assert (out["generic"], out["instantaneous"], out["finite"], out["verdict"]) == (n, n, n, "mobile")
    assert res["rss_kb"] < 1024 * 1024, res["rss_kb"]           # the documented budget: 1 GB


# The numerics of the finite analysis (``_numerics``) on their own: the rank cut-off, the minimum-norm step, the
# Gauss-Newton corrector's exits and the continuation's stops (written for the mutation run of 2026-12-18).

class _Flat:
    """A two-variable stand-in for the scaled model: residual ``[x0^2]`` (a double root on the line x0 = 0), the
    parabola ``x1 = 25 x0^2``, or a constant residual 1 with a zero Jacobian (nothing assembles anywhere)."""

    sparse = False

    def __init__(self, kind):
        from mobilitylab.analysis.finite._numerics import _Scaled

        self.kind, self.step = kind, lambda J, M, rhs: _Scaled.step(self, J, M, rhs)
        self.model = type("M", (), {"nvars": 2})()

    def eval(self, x):
        if self.kind == "double root":
            return np.array([x[0] ** 2]), np.array([[2 * x[0], 0.0]])
        if self.kind == "parabola":
            return np.array([x[1] - 25 * x[0] ** 2]), np.array([[-50 * x[0], 1.0]])
        return np.array([1.0]), np.zeros((1, 2))

    def rank_null(self, J, rtol, hint=None):
        from mobilitylab.analysis.finite._numerics import _Scaled

        return _Scaled.rank_null(self, J, rtol)

    def rank(self, J, rtol, hint=None):
        from mobilitylab.core.linalg import numerical_rank

        return numerical_rank(J, rtol)


def test_svd_rank_cut_off_and_shapes():
    from mobilitylab.analysis.finite._numerics import _svd_rank

    J = np.array([[1.0, 0], [0, 1e-9], [0, 0]])
    assert _svd_rank(J, 1e-9)[0] == 1 and _svd_rank(J, 0.99e-9)[0] == 2           # s > rtol * s_max counts
    assert _svd_rank(np.array([[1.0, 0], [0, 0]]), 1e-9)[0] == 1
    assert _svd_rank(np.zeros((2, 2)), 1e-9)[0] == 0 and _svd_rank(np.array([[3.0, 4.0]]), 1e-9)[0] == 1
    rank, U, s, Vt = _svd_rank(np.ones((3, 2)), 1e-9)
    assert (rank, U.shape, Vt.shape) == (1, (3, 2), (2, 2)) and s.tolist() == pytest.approx([np.sqrt(6), 0])
    assert _svd_rank(np.ones((3, 2)), 1e-9, left=True)[1].shape == (3, 3)         # the full U for the left null space
    assert _svd_rank(np.ones((2, 3)), 1e-9)[3].shape == (3, 3)                    # Vt complete for a wide J


def test_lstsq_is_the_minimum_norm_step_with_a_relative_cut_off_of_1e_12():
    from mobilitylab.analysis.finite._numerics import _lstsq

    assert _lstsq(np.array([[1.0, 1.0]]), np.array([2.0])).tolist() == pytest.approx([1, 1])
    assert _lstsq(np.array([[1.0, 0], [0, 1e-13]]), np.array([1.0, 1.0])).tolist() == pytest.approx([1, 0])
    assert _lstsq(np.array([[1.0, 0], [0, 1e-11]]), np.array([1.0, 1.0])).tolist() == pytest.approx([1, 1e11])


def _four_bar_numerics():
    from mobilitylab.analysis.finite._numerics import _Scaled

    sm = _Scaled(LoopModel(build("planar four-bar")))
    rank, N = sm.rank_null(sm.eval(np.zeros(4))[1], 1e-9)
    assert rank == 3 and N.shape == (4, 1)
    return sm, N[:, 0]


def test_gauss_newton_corrector_exits():
    from mobilitylab.analysis.finite._numerics import _correct

    sm, t = _four_bar_numerics()
    # at the assembled start no step is taken: converged after 0 iterations with residual 0
    ok, x, res, it = _correct(sm, np.zeros(4), t[:, None], np.array([0.0]), 1e-8, np.inf)
    assert (ok, x.tolist(), res, it) == (True, [0, 0, 0, 0], 0.0, 0)
    # off the configuration curve, on the slice t.x = 0.05: back on the curve, on the slice, residual <= tol
    y = 0.05 * t + 0.01
    ok, x, res, it = _correct(sm, y, t[:, None], np.array([t @ y]), 1e-8, np.inf)
    assert ok and 1 <= it <= 10 and res <= 1e-8 and abs(t @ x - t @ y) < 1e-12
    assert np.linalg.norm(sm.eval(x)[0]) == pytest.approx(res, abs=1e-15)
    # nothing assembles: the residual stays 1, so after 6 steps without halving in 3 it stagnates
    ok, x, res, it = _correct(_Flat("nothing"), np.zeros(2), np.array([[1.0], [0.0]]), np.array([0.0]), 1e-8, np.inf)
    assert (ok, res, it) == (False, 1.0, 6)
    ok, x, res, it = _correct(sm, y, t[:, None], np.array([t @ y]), 1e-8, radius=1e-3)    # outside the radius
    assert (ok, it) == (False, 0) and res > 1e-8
    # a double root converges only linearly (rate 1/2): given up after MAX_NEWTON steps, residual 4^-40
    ok, x, res, it = _correct(_Flat("double root"), np.array([1.0, 0.0]), np.array([[0.0], [1.0]]), np.array([0.0]),
                              1e-30, np.inf)
    assert (ok, it) == (False, finite_mod.MAX_NEWTON) and res == pytest.approx(0.25 ** 40, rel=1e-6)
    assert x.tolist() == pytest.approx([0.5 ** 40, 0.0], rel=1e-6)


def test_continuation_steps_and_stops():
    from mobilitylab.analysis.finite._numerics import _continue

    sm, t = _four_bar_numerics()
    for h in (0.05, 1e-4):
        xs, ranks, res, stopped = _continue(sm, np.zeros(4), t, 5, h, 1e-9, 1e-8)
        assert stopped is None and len(xs) == 6 and ranks == [3] * 6 and len(res) == 6 and res[0] == 0.0, h
        steps = [float(np.linalg.norm(b - a)) for a, b in zip(xs, xs[1:])]
        assert all(abs(d - h) < 1e-4 * h for d in steps), (h, steps)                # pseudo-arclength steps of h
        assert (xs[1] - xs[0]) @ t > 0 and all(r <= 1e-8 for r in res), h           # forward along t, assembled
        assert all(np.linalg.norm(sm.eval(x)[0]) <= 1e-8 for x in xs), h
    # a direction with no first-order part: stopped at once
    other = np.linalg.svd(t[None, :])[2][1]
    xs, ranks, res, stopped = _continue(sm, np.zeros(4), other, 5, 0.05, 1e-9, 1e-8)
    assert (len(xs), ranks, stopped) == (1, [3], "the direction of motion left the space of first-order motions")
    # a rigid triangle has no first-order motion
    tri = _Scaled_of(Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
                                Joint("R", ("b", "f"), point=(0, 1))], motion="planar"))
    xs, ranks, res, stopped = _continue(tri, np.zeros(3), np.ones(3), 5, 0.05, 1e-9, 1e-8)
    assert (len(xs), ranks, stopped) == (1, [3], "no first-order motion at this configuration")
    # nothing assembles ahead: five halvings of the step, then stopped
    xs, ranks, res, stopped = _continue(_Flat("nothing"), np.zeros(2), np.array([1.0, 0]), 5, 0.05, 1e-9, 1e-8)
    assert (len(xs), ranks, res, stopped) == (1, [0], [1.0], "the corrector found no assembled configuration ahead")


def _Scaled_of(m):
    from mobilitylab.analysis.finite._numerics import _Scaled

    return _Scaled(LoopModel(m))


def test_continuation_halves_a_step_whose_correction_is_not_below_half_the_step():
    """On the parabola x1 = 25 x0^2 from the origin along (1, 0), the corrector moves the predictor (h, 0) by 25 h^2:
    0.0625 for h = 0.05 and 0.015625 for 0.025 (not below h / 2), 0.00390625 for 0.0125 (accepted)."""
    from mobilitylab.analysis.finite._numerics import _continue

    xs, ranks, res, stopped = _continue(_Flat("parabola"), np.zeros(2), np.array([1.0, 0]), 1, 0.05, 1e-9, 1e-8)
    assert stopped is None and len(xs) == 2 and ranks == [1, 1]
    assert xs[1].tolist() == pytest.approx([0.0125, 0.00390625], abs=1e-12)


def test_finite_motion_by_hand():
    """The path's bookkeeping (written for the mutation run of 2026-12-18): the default direction's sign, the
    direction given in joint units, the relative cut-off of its projection, the rigid and the loop-free cases."""
    m = build("planar four-bar")
    path = finite_motion(m, steps=2, step=0.05)
    assert len(path) == 3 and path.labels == LoopModel(m).labels and path.step == 0.05
    assert path.ranks == [3, 3, 3] and path.mobilities == [1, 1, 1] and path.residuals[0] == 0.0
    d1 = path.q[1]
    assert d1[np.argmax(np.abs(d1))] > 0                                   # the largest entry of the flex is positive
    assert path.distance() == pytest.approx(0.1, rel=1e-3)
    model = LoopModel(m)
    flex = np.linalg.svd(model.jacobian(np.zeros(4)))[2][3]
    orth = np.linalg.svd(flex[None, :])[2][1]
    for d, ok in [(1e-8 * flex, True), (1e-10 * flex, False),             # |d| < 1: the cut-off is 1e-9 absolute
                  (1e6 * orth + 1e-2 * flex, True), (1e6 * orth + 1e-4 * flex, False)]:   # else 1e-9 |d|
        if ok:
            assert len(finite_motion(m, steps=1, step=0.05, direction=d)) == 2
        else:
            with pytest.raises(MechanismError, match=r"^direction is not a first-order motion of the mechanism "
                                                     r"\(its projection onto the flexes is zero\)$"):
                finite_motion(m, steps=1, direction=d)
    with pytest.raises(MechanismError, match=r"^direction must have 4 joint variables \(.*\), got shape \(2,\)$"):
        finite_motion(m, direction=[1, 0])
    # an open R-R-P chain, length scale 25: the direction (0, 1 rad, 25 lengths) is (0, 1, 1) in dimensionless
    # variables, so the first step of 0.05 is 0.05 (0, 1, 1) / sqrt(2), the slide times 25
    rrp = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(30, 40)),
                     Joint("P", ("b", "c"), axis=(1, 0))], motion="planar")
    assert LoopModel(rrp).var_scale.tolist() == [1, 1, 25]
    p = finite_motion(rrp, steps=1, step=0.05, direction=[0, 1, 25])
    assert np.allclose(p.q[1], [0, 0.05 / np.sqrt(2), 25 * 0.05 / np.sqrt(2)], atol=1e-12)
    assert p.distance() == pytest.approx(0.05, rel=1e-12)                  # dimensionless: slides in length scales
    # rigid: one configuration; no loops: the first joint turns by the step
    tri = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
                     Joint("R", ("b", "f"), point=(0, 1))], motion="planar")
    rigid = finite_motion(tri, step=0.05)
    assert (rigid.q.tolist(), rigid.ranks, rigid.mobilities, rigid.residuals, rigid.step, rigid.stopped) == (
        [[0, 0, 0]], [3], [0], [0.0], 0.05, "no first-order motion (rigid)")
    chain = finite_motion(Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0))],
                                    motion="planar"), steps=2, step=0.05)
    assert np.allclose(chain.q, [[0, 0], [0.05, 0], [0.1, 0]], atol=1e-12) and chain.mobilities == [2, 2, 2]


def test_prestress_and_tangent_cone_by_hand():
    """The second-order helpers on 2 x 2 forms (written for the mutation run of 2026-12-18)."""
    from mobilitylab.analysis.finite._second_order import _prestress, _tangent_cone

    val, w = _prestress(np.array([np.eye(2)]), np.random.default_rng(0))
    assert (val, w.tolist()) == (1.0, [1.0])                              # w = 1: the form itself, eigenvalues 1
    # diag(w1 - w2, 3 w2 - w1) on the unit circle: the smallest eigenvalue is largest at w = (2, 1) / sqrt(5)
    val, w = _prestress(np.array([np.diag([1.0, -1]), np.diag([-1.0, 3])]), np.random.default_rng(0))
    assert 1 / np.sqrt(5) - 1e-3 < val <= 1 / np.sqrt(5) + 1e-12
    assert np.allclose(w, np.array([2, 1]) / np.sqrt(5), atol=1e-2)
    # a0^2 - a1^2 = 0: the two diagonals, once each up to sign, best first, objective 0
    cone = _tangent_cone(np.array([np.diag([1.0, -1])]), 1.0, np.random.default_rng(0))
    assert len(cone) == 2 and all(res <= finite_mod.CONE_TOL for _, res in cone)
    assert sorted(round(abs(a[0] * a[1]), 9) for a, _ in cone) == [0.5, 0.5]
    assert abs(float(cone[0][0] @ cone[1][0])) < 1e-9                     # the two diagonals, not one twice
    assert _tangent_cone(np.array([np.eye(2)]), 1.0, np.random.default_rng(0)) == []
    # the objective |Q(a, a)| / size is 1e-3 / size for 1e-3 I: above CONE_TOL = 1e-8 at size 1e4, below it at 1e6,
    # where every direction counts (each start is kept unless it is within 1e-6 of an earlier one)
    assert finite_mod.CONE_TOL == 1e-8
    assert _tangent_cone(np.array([1e-3 * np.eye(2)]), 1e4, np.random.default_rng(0)) == []
    every = _tangent_cone(np.array([1e-3 * np.eye(2)]), 1e6, np.random.default_rng(0))
    assert len(every) > 2 and all(res == pytest.approx(1e-9) for _, res in every)


def test_tangent_cone_of_many_forms_samples_their_eigenvector_starts():
    """20 forms on 21 flexes (20 * 21 > 400 eigenvector starts, so a sample of them is used): whatever it returns
    is a unit direction where every form vanishes to CONE_TOL, relative to the size."""
    from mobilitylab.analysis.finite._second_order import _tangent_cone

    rng = np.random.default_rng(3)
    B = rng.normal(size=(20, 21, 21))
    Qs = B + B.transpose(0, 2, 1)
    size = float(max(np.linalg.norm(Q) for Q in Qs))
    cone = _tangent_cone(Qs, size, np.random.default_rng(0))
    for a, res in cone:
        g = np.einsum("jab,a,b->j", Qs, a, a) / size
        assert abs(np.linalg.norm(a) - 1) < 1e-12 and np.linalg.norm(g) == pytest.approx(res, abs=1e-15)
        assert res <= finite_mod.CONE_TOL
    assert len(cone) >= 1
    assert len(cone) == len({tuple(np.round(np.sign(a[0]) * a, 6)) for a, _ in cone})      # distinct up to sign
    # with the first row and column of every form zero, e1 is a zero of all of them (and here the only one found)
    Qs[:, 0, :] = 0
    Qs[:, :, 0] = 0
    cone = _tangent_cone(Qs, size, np.random.default_rng(0))
    assert len(cone) == 1 and np.allclose(np.abs(cone[0][0]), np.eye(21)[0], atol=1e-9)
