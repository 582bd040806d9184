"""Tests of mobilitylab.mechanisms.chains: configurations, mechanisms, plates, meshes, collisions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from mobilitylab.analysis.report import analyze
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import rotation
from mobilitylab.mechanisms.chains import (
    ChainConfiguration,
    body_plates,
    common_perpendicular,
    consistency_error,
    plate_collisions,
    rotations_from_book,
    to_mechanism,
    triangle_distance,
    triangle_intersection,
)
from mobilitylab.viz.chains import ChainRenderer
from mobilitylab.viz.meshes import chain_meshes, export_meshes


def random_chain(seed: int, n: int = 5) -> ChainConfiguration:
    """An open serial chain of random revolute joints closed by a last joint.

    The rotations are built with scipy's ``Rotation.from_rotvec`` and the closing
    joint read back with ``as_rotvec``, not with ``core.kinematics.rotation``, so that
    :func:`consistency_error` (which uses it) is checked against another method.
    """
    rng = np.random.default_rng(seed)
    local_axes = rng.normal(size=(n, 3))
    local_axes /= np.linalg.norm(local_axes, axis=1)[:, None]
    angles = rng.uniform(-np.pi, np.pi, n)
    rotations = [np.eye(3)]
    axes = []
    for k in range(n - 1):
        u = rotations[-1] @ local_axes[k]
        axes.append(u)
        rotations.append(Rotation.from_rotvec(angles[k] * u).as_matrix() @ rotations[-1])
    # last joint: the rotation of body 0 relative to body n-1 (fixed frame), as axis-angle
    w = Rotation.from_matrix(rotations[-1].T).as_rotvec()
    axes.append(w / np.linalg.norm(w))
    angles[-1] = np.linalg.norm(w)
    return ChainConfiguration(angles, np.array(rotations), np.array(axes), rng.normal(size=(n, 3)))


def test_rotations_from_book_products():
    rng = np.random.default_rng(3)
    mats = [rotation(rng.normal(size=3), rng.normal()) for _ in range(4)]
    rots = rotations_from_book(mats)
    assert np.allclose(rots[0], np.eye(3))
    assert np.allclose(rots[4], (mats[3] @ mats[2] @ mats[1] @ mats[0]).T)


@pytest.mark.parametrize("seed", range(5))
def test_random_chain_is_consistent(seed):
    cfg = random_chain(seed)
    assert consistency_error(cfg) < 1e-9


def test_consistency_error_detects_a_wrong_angle():
    cfg = random_chain(11)
    bad = ChainConfiguration(cfg.angles + np.array([0, 0.01, 0, 0, 0]), cfg.rotations, cfg.axes, cfg.points)
    assert consistency_error(bad) > 1e-3


def test_validation_messages():
    good = ChainConfiguration.from_axes([[0, 0, 1]] * 3, [[0, 0, 0]] * 3)
    with pytest.raises(MechanismError, match="'axes' must have shape"):
        ChainConfiguration(good.angles, good.rotations, good.axes[:2], good.points)
    with pytest.raises(MechanismError, match="zero vector"):
        ChainConfiguration(good.angles, good.rotations, np.zeros((3, 3)), good.points)
    with pytest.raises(MechanismError, match="not a rotation"):
        ChainConfiguration(good.angles, good.rotations * 2, good.axes, good.points)
    with pytest.raises(MechanismError, match="non-finite"):
        ChainConfiguration(good.angles, good.rotations, good.axes, good.points * np.nan)
    with pytest.raises(MechanismError, match="distinct"):
        ChainConfiguration(good.angles, good.rotations, good.axes, good.points, body_names=("a", "a", "b"))


def test_to_mechanism_planar_fourbar_as_spatial():
    cfg = ChainConfiguration.from_axes([[0, 0, 1]] * 4, [[0, 0, 0], [1, 0, 0], [1.2, 1, 0], [0, 1, 0]])
    r = analyze(to_mechanism(cfg), only=["grubler", "instantaneous"])
    assert (r["grubler"], r["instantaneous"], r["defect"]) == (-2, 1, 3)


def test_to_mechanism_generic_7r_loop_has_f1():
    cfg = random_chain(5, n=7)
    r = analyze(to_mechanism(cfg), only=["instantaneous"])
    assert r["instantaneous"] == 1 and r["defect"] == 0


@settings(max_examples=40)
@given(st.integers(0, 10_000))
def test_common_perpendicular_is_perpendicular(seed):
    rng = np.random.default_rng(seed)
    p1, u1, p2, u2 = rng.normal(size=(4, 3))
    F1, F2 = common_perpendicular(p1, u1, p2, u2)
    d = F2 - F1
    assert abs(d @ u1) < 1e-7 * max(1, np.linalg.norm(d)) * np.linalg.norm(u1)
    assert abs(d @ u2) < 1e-7 * max(1, np.linalg.norm(d)) * np.linalg.norm(u2)
    assert np.linalg.norm(np.cross(F1 - p1, u1)) < 1e-7
    assert np.linalg.norm(np.cross(F2 - p2, u2)) < 1e-7


def test_body_plates_lie_on_the_axes():
    cfg = ChainConfiguration.from_axes([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 0, 0], [0, 0, 1], [1, 1, 2]])
    plates = body_plates(cfg, [0.3, 0.4, 0.5])
    for b in range(3):
        a, c = cfg.body_joints(b)
        hinge_a = plates[b, 0, :2]
        hinge_c = plates[b, 1, 1:]
        for k, hinge in ((a, hinge_a), (c, hinge_c)):
            for x in hinge:
                assert np.linalg.norm(np.cross(x - cfg.points[k], cfg.axes[k])) < 1e-12


def _hull_distance(t1: np.ndarray, t2: np.ndarray) -> float:
    """Distance of two triangles as a convex program over barycentric weights (scipy's SLSQP)."""
    def f(z):
        return float(np.sum((z[:3] @ t1 - z[3:] @ t2) ** 2))

    cons = [{"type": "eq", "fun": lambda z: z[:3].sum() - 1}, {"type": "eq", "fun": lambda z: z[3:].sum() - 1}]
    best = np.inf
    for start in (np.full(6, 1 / 3), np.r_[1, 0, 0, 0, 1, 0], np.r_[0, 0, 1, 1, 0, 0]):
        res = minimize(f, start, method="SLSQP", bounds=[(0, 1)] * 6, constraints=cons,
                       options={"ftol": 1e-15, "maxiter": 500})
        best = min(best, f(np.clip(res.x, 0, 1)))
    return float(np.sqrt(max(best, 0.0)))


@settings(max_examples=40)
@given(st.integers(0, 10_000))
def test_triangle_distance_matches_sampling_and_optimisation(seed):
    """Two-sided: no sampled pair of points is closer, and a convex solver finds the same minimum."""
    rng = np.random.default_rng(seed)
    t1 = rng.normal(size=(3, 3))
    t2 = rng.normal(size=(3, 3)) + rng.normal(size=3) * 2
    d = triangle_distance(t1, t2)
    w = rng.dirichlet(np.ones(3), size=400)
    sampled = np.linalg.norm((w @ t1)[:, None] - (w @ t2)[None], axis=2).min()
    assert d <= sampled + 1e-9
    assert d == pytest.approx(_hull_distance(t1, t2), abs=1e-5)


def test_triangle_distance_by_hand():
    t1 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.]])
    assert triangle_distance(t1, t1 + [0, 0, 0.3]) == pytest.approx(0.3)            # parallel faces
    assert triangle_distance(t1, t1 + [2, 0, 0]) == pytest.approx(1.0)               # vertex (2,0) to (1,0)
    edge = np.array([[1, 1, -1], [1, 1, 1], [3, 3, 0.]])                             # crosses above (0.5, 0.5)
    assert triangle_distance(t1, edge) == pytest.approx(np.sqrt(0.5))
    assert triangle_distance(t1, t1 + [0.2, 0.2, 0]) == 0.0                          # overlapping


def test_triangle_intersection_cases():
    t1 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.]])
    assert triangle_intersection(t1, t1 + [0, 0, 1]) is None
    # sharing one edge, at an angle: the common set is that edge
    t2 = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 1.]])
    P, Q = triangle_intersection(t1, t2)
    assert np.isclose(np.linalg.norm(Q - P), 1.0)
    # coplanar overlapping
    assert triangle_intersection(t1, t1 + [0.2, 0.2, 0]) is not None


def test_plate_collisions_square_versus_bow_tie():
    # four parallel vertical hinges: the bodies are vertical walls between them
    square = ChainConfiguration.from_axes([[0, 0, 1]] * 4, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    assert plate_collisions(square, 0.5) == []
    # crossing walls (a bow tie): bodies 0 and 2 cut through each other
    bow = ChainConfiguration.from_axes([[0, 0, 1]] * 4, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])
    hits = plate_collisions(bow, 0.5)
    assert {c["bodies"] for c in hits} == {("0", "2")}
    assert all(c["length"] > 0.1 for c in hits)


def test_meshes_and_export(tmp_path):
    cfg = random_chain(2, n=6)
    meshes = chain_meshes(cfg, 0.4)
    assert len(meshes) == 6 and all(len(m.faces) == 16 for m in meshes)
    for suffix in (".stl", ".glb"):
        p = export_meshes(tmp_path / f"model{suffix}", cfg, 0.4)
        assert p.exists() and p.stat().st_size > 500
    with pytest.raises(MechanismError, match="cannot export"):
        export_meshes(tmp_path / "model.xyz", cfg)
    with pytest.raises(MechanismError, match="thickness"):
        chain_meshes(cfg, 0.4, thickness=-1)


def test_renderer_reuses_figure_and_reports_failure():
    cfgs = {0: random_chain(1), 1: random_chain(2)}

    def solve(i):
        if i == 2:
            raise MechanismError("no real solution")
        return None if i == 3 else cfgs[i]

    r = ChainRenderer(solve, flap=0.3)
    f0 = r(i=0)
    f1 = r(i=1)
    assert f0 is f1
    assert "joint angles" in r.text.get_text()
    r(i=2)
    assert "cannot be assembled here" in r.warning.get_text() and "no real solution" in r.warning.get_text()
    r(i=3)
    assert "cannot be assembled here" in r.warning.get_text()
    r(i=0)
    assert r.warning.get_text() == "" and all(c.get_visible() for c in r.artists["bodies"])
    f1.canvas.draw()
