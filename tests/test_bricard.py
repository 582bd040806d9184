"""Tests of mobilitylab.mechanisms.bricard_trihedral: the trihedral plane-symmetric Bricard mechanism (Sect. 4.2.4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from mobilitylab.analysis.report import analyze
from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms import bricard_trihedral as b
from mobilitylab.mechanisms.chains import consistency_error
from mobilitylab.viz import bricard_trihedral as vb

phi1_in_range = st.floats(np.radians(-209.9), np.radians(29.9))
branches = st.sampled_from([1, 2])


def test_cube_configuration_is_the_cube():
    cfg = b.configuration(0.0)
    assert np.allclose(cfg.rotations, np.eye(3))
    assert np.allclose(cfg.points, [[0, -1, 0], [0, -1, -1], [1, -1, -1], [1, 0, -1], [1, 0, 0], [0, 0, 0]])
    t135, t246 = b.trihedral_check(cfg, (1, 3, 5)), b.trihedral_check(cfg, (2, 4, 6))
    assert np.allclose(t135["point"], [1, -1, 0]) and np.allclose(t246["point"], [0, 0, -1])
    assert np.allclose(t135["cosines"], 0) and np.allclose(t246["cosines"], 0)


@settings(max_examples=60)
@given(phi1_in_range, branches)
def test_motion_closes_and_keeps_its_properties(phi1, branch):
    cfg = b.configuration(phi1, branch)
    assert consistency_error(cfg) < 1e-9
    assert np.abs(b.closure_residuals(cfg.angles)).max() < 1e-9
    assert np.isclose(np.sin(cfg.angles[1]), np.sin(phi1) / (1 - np.sin(phi1)))
    assert np.isclose(cfg.angles[5], cfg.angles[1])          # phi6 = phi2 (symmetry)
    assert b.trihedral_check(cfg, (1, 3, 5))["miss"] < 1e-9
    for pair in ((1, 4), (2, 5), (3, 6)):
        assert b.plane_symmetry_error(cfg, pair) < 1e-9


@pytest.mark.parametrize("deg", [-200.0, -150.0, -90.0, -40.0, 0.0, 25.0])
@pytest.mark.parametrize("branch", [1, 2])
def test_rank_gives_f1_d1(deg, branch):
    r = analyze(b.build_mechanism(np.radians(deg), branch), only=["grubler", "instantaneous"])
    assert (r["grubler"], r["instantaneous"], r["defect"], r["rank"]) == (0, 1, 1, 5)


def test_wrong_angles_are_rejected():
    with pytest.raises(MechanismError, match="do not close"):
        b.configuration_from_angles([0.1, 0.2, 0.1, 0.2, 0.1])


@pytest.mark.parametrize("deg", [31.0, 90.0, -211.0, 100.0])
def test_outside_the_range_cannot_be_assembled(deg):
    with pytest.raises(MechanismError, match="cannot be assembled|no solution"):
        b.configuration(np.radians(deg))


def test_bad_branch_and_gamma():
    with pytest.raises(MechanismError, match="branch"):
        b.phi2_of(0.0, branch=3)
    with pytest.raises(MechanismError, match="gamma"):
        b.flap_length(np.radians(90))


def test_ranges_of_the_book():
    grid = np.radians(np.linspace(-360, 360, 72001))
    with np.errstate(divide="ignore"):
        ok = np.abs(np.sin(grid) / (1 - np.sin(grid))) <= 1
    forbidden = np.degrees(grid[~ok & (grid > 0) & (grid < np.pi)])
    # the forbidden arc is (30, 150) deg, so the allowed one is [150 - 360, 30] = [-210, 30]
    assert np.isclose(forbidden.min(), 30, atol=0.02) and np.isclose(forbidden.max(), 150, atol=0.02)
    p2 = [np.degrees(b.phi2_of(p, br)) for p, br in b.motion_loop(241)]
    assert np.isclose(min(p2), -30) and np.isclose(max(p2), 210)


@settings(max_examples=40)
@given(phi1_in_range, branches, st.floats(-2, 2), st.floats(-2, 2))
def test_velocity_and_acceleration_match_finite_differences(phi1, branch, w, a):
    assume(abs(np.cos(b.phi2_of(phi1, branch))) >= 0.3)   # near phi2 = 90 deg the derivatives blow up
    h = 1e-4
    # phi1(t) = phi1 + w t + a t^2 / 2 around t = 0
    f = [b.phi2_of(phi1 + w * t + a * t * t / 2, branch) for t in (-h, 0.0, h)]
    assert np.isclose(b.phi2_dot(phi1, w, branch), (f[2] - f[0]) / (2 * h), atol=1e-5, rtol=1e-4)
    assert np.isclose(b.phi2_ddot(phi1, w, a, branch), (f[2] - 2 * f[1] + f[0]) / h ** 2,
                      atol=2e-3, rtol=2e-3)


def test_collisions_threshold_near_30_degrees():
    # the first contact appears at phi1 = -90 deg on branch 1 and at phi1 = 30 deg
    assert b.collisions(np.radians(-90), 1, np.radians(29.5)) == []
    assert b.collisions(np.radians(-90), 1, np.radians(30.5)) != []
    scan = b.collision_scan(np.radians(29.5), samples=31)
    assert scan["colliding"] == []
    assert b.collision_scan(np.radians(40.0), samples=31)["colliding"] != []


def test_meshes_and_export(tmp_path):
    ms = vb.meshes(np.radians(-40.0), 2)
    assert len(ms) == 6
    for suffix in (".stl", ".glb"):
        p = vb.export_model(tmp_path / f"bricard{suffix}", np.radians(-40.0))
        assert p.stat().st_size > 1000
