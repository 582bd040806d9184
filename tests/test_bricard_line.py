"""Tests of mobilitylab.mechanisms.bricard_line (line-symmetric Bricard mechanism, Sect. 4.2.5)."""

import numpy as np
import pytest
from scipy.optimize import brentq

from mobilitylab.analysis.report import analyze
from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms import bricard_line as bl
from mobilitylab.viz import bricard_line as vbl

RNG = np.random.default_rng(425)
PHI1 = RNG.uniform(bl.PHI1_MIN + 1e-6, bl.PHI1_MAX - 1e-6, 25)


def wrap(a):
    return np.angle(np.exp(1j * np.asarray(a)))


@pytest.mark.parametrize("branch", [1, 2])
def test_branches_close_the_loop_and_obey_432(branch):
    for p1 in PHI1:
        phi = bl.joint_angles(p1, branch)
        assert bl.closure_error(phi) < 1e-12
        assert np.allclose(wrap(phi[3:] - [-phi[0], phi[1], -phi[2]]), 0, atol=1e-12)   # (4.32)
        s1, c1, s2, c2, s3, c3 = np.sin(phi[0]), np.cos(phi[0]), np.sin(phi[1]), np.cos(phi[1]), \
            np.sin(phi[2]), np.cos(phi[2])
        assert abs(c2 + c1 * s2 - (1 - s1)) < 1e-12                                       # (4.35)
        assert abs(c2 - c3 * s2 - (1 + s3)) < 1e-12 and abs(c3 - s2 * s3 - (c1 - s1 * s2)) < 1e-12


def test_relation_438_between_branches():
    for p1 in PHI1:
        a, b = bl.joint_angles(p1, 1), bl.joint_angles(p1, 2)
        assert abs(wrap(a[2] - (b[1] - np.pi / 2))) < 1e-9
        assert abs(wrap(b[2] - (a[1] - np.pi / 2))) < 1e-9


def test_bounds():
    # the book's bounds -21.5 deg and 201.5 deg, and the radicand of (4.37) changes sign exactly there
    assert round(np.degrees(bl.PHI1_MIN), 1) == -21.5 and round(np.degrees(bl.PHI1_MAX), 1) == 201.5
    assert abs(bl.radicand(bl.PHI1_MIN)) < 1e-12 and abs(bl.radicand(bl.PHI1_MAX)) < 1e-12
    assert bl.radicand(bl.PHI1_MIN - 1e-6) < 0 < bl.radicand(bl.PHI1_MIN + 1e-6)
    assert bl.radicand(bl.PHI1_MAX + 1e-6) < 0 < bl.radicand(bl.PHI1_MAX - 1e-6)
    root = brentq(bl.radicand, np.radians(-90), np.radians(0), xtol=1e-15)     # a root found, not the formula
    assert root == pytest.approx(bl.PHI1_MIN, abs=1e-12)
    assert bl.radicand(np.radians(90)) == pytest.approx(1.0)                  # s1 = 1: 1 + 2 * 1 * 0
    assert bl.radicand(0.0) == pytest.approx(1.0) and bl.radicand(np.radians(-90)) == pytest.approx(-3.0)
    lo = np.degrees([bl.phi2_branch(bl.PHI1_MIN, k) for k in (1, 2)])
    hi = np.degrees([bl.phi2_branch(bl.PHI1_MAX, k) for k in (1, 2)])
    assert np.allclose(lo, 42.94, atol=0.01) and np.allclose(hi, -42.94, atol=0.01)
    assert np.isclose(np.cos(np.radians(lo[0])), np.sqrt(3) - 1)
    for bad in (np.radians(-30), np.radians(210), np.radians(-90)):
        with pytest.raises(MechanismError, match="cannot be assembled"):
            bl.solve(bad, 1)
    with pytest.raises(MechanismError, match="branch"):
        bl.phi2_branch(0.1, 3)


@pytest.mark.parametrize("branch", [1, 2])
def test_rates_439_match_finite_differences(branch):
    h = 1e-6
    inside = PHI1[(np.abs(PHI1 - bl.PHI1_MIN) > 0.05) & (np.abs(PHI1 - bl.PHI1_MAX) > 0.05)]
    assert len(inside) >= 20                   # away from the turning points, where the rate blows up
    for p1 in inside:
        fd = wrap(bl.phi2_branch(p1 + h, branch) - bl.phi2_branch(p1 - h, branch)) / (2 * h)
        assert abs(bl.phi2_rate(p1, branch, "ratio") - fd) < 1e-5 * max(1, abs(fd))
        assert abs(bl.phi2_rate(p1, branch, "closed") - fd) < 1e-5 * max(1, abs(fd))


def test_book_matrices_and_second_configuration():
    assert np.allclose(bl.book_matrix(1, 0.3), [[1, 0, 0], [0, np.cos(0.3), np.sin(0.3)],
                                                [0, -np.sin(0.3), np.cos(0.3)]])
    assert np.allclose(bl.book_matrix(6, 0.3), [[np.cos(0.3), 0, np.sin(0.3)], [0, 1, 0],
                                                [-np.sin(0.3), 0, np.cos(0.3)]])
    assert np.allclose(bl.joint_angles(0.0, 1), bl.SECOND_CONFIGURATION)
    assert np.allclose(bl.joint_angles(0.0, 2), 0)
    assert bl.closure_error(bl.SECOND_CONFIGURATION) < 1e-15
    wrong = bl.SECOND_CONFIGURATION.copy()
    wrong[5] = -wrong[5]
    assert bl.closure_error(wrong) > 0.5
    with pytest.raises(MechanismError, match="do not close"):
        bl.configuration(wrong)


def test_chain_configuration_angles_are_right_handed_about_axes():
    from mobilitylab.mechanisms.chains import consistency_error
    for p1 in PHI1[:5]:
        assert consistency_error(bl.solve(p1, 1)) < 1e-12


@pytest.mark.parametrize("branch", [1, 2])
def test_line_symmetry_along_the_motion(branch):
    for p1 in PHI1:
        assert bl.symmetry_error(bl.solve(p1, branch)) < 1e-9
    # a chain that is closed but not symmetric: the reversed-joint position
    assert bl.symmetry_error(bl.reversed_configuration(bl.RIGID_POSITION, 1)) > 1e-3


@pytest.mark.parametrize("branch", [1, 2])
def test_rank_and_finite_mobility(branch):
    for p1 in PHI1[:6]:
        r = analyze(bl.mechanism(p1, branch))
        assert (r["grubler"], r["instantaneous"], r["defect"]) == (0, 1, 1)
        assert r["finite"] == 1


def test_reversed_reclosing_is_rigid_and_isolated():
    assert bl.closure_error(bl.RIGID_POSITION, reversed_joint=1) < 1e-14
    assert bl.closure_error(bl.RIGID_POSITION) > 0.1      # not a position of the original chain
    sols = bl.rigid_positions(1, starts=80, seed=3)
    assert len(sols) == 8
    assert any(np.allclose(wrap(s - bl.RIGID_POSITION), 0, atol=1e-8) for s in sols)
    for s in sols[:3]:
        r = analyze(bl.to_mechanism(bl.reversed_configuration(s, 1)), only=["instantaneous"])
        assert r["instantaneous"] == 0


def test_continuation_reaches_the_second_configuration():
    path = bl.continue_motion(np.zeros(6), steps=130, h=0.03, direction=-1)
    assert max(bl.closure_error(p) for p in path) < 1e-12
    assert np.degrees(path[:, 0].min()) == pytest.approx(np.degrees(bl.PHI1_MIN), abs=0.05)
    gap = np.abs(wrap(path - bl.SECOND_CONFIGURATION)).max(axis=1).min()
    assert gap < 0.03


def test_meshes_and_export(tmp_path):
    cfg = bl.solve(0.4, 1)
    meshes = vbl.body_meshes(cfg)
    assert len(meshes) == 6 and all(m.is_watertight for m in meshes)
    plates = bl.body_plates(cfg)
    for b in range(6):    # the plate legs lie on the two joint axes of the body
        for v, k in ((plates[b, 1], (b - 1) % 6), (plates[b, 2], b)):
            assert np.linalg.norm(np.cross(v - cfg.points[k], cfg.axes[k])) < 1e-12
    for suffix in (".stl", ".glb"):
        assert vbl.export_meshes(tmp_path / f"m{suffix}", cfg).stat().st_size > 1000
    with pytest.raises(MechanismError):
        vbl.export_meshes(tmp_path / "m.xyz", cfg)


def test_renderer_frames():
    r = vbl.LineBricardRenderer()
    r(10.0, 1)
    assert "φ2 =" in r.text.get_text() and r.warning.get_text() == ""
    r(-40.0, 2)
    assert "cannot be assembled here" in r.warning.get_text() and r.text.get_text() == ""
    r(100.0, 2)
    assert r.warning.get_text() == "" and all(p.get_visible() for p in r.polys)
