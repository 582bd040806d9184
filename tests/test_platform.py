"""Tests of mobilitylab.mechanisms.platform: the platform on rods of Fig. 4.2 and its special arrangements."""

import numpy as np
import pytest

from mobilitylab.analysis.grubler import grubler_of
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.analysis.poles import body_twists
from mobilitylab.analysis.report import analyze
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.screws import plucker_from_point_direction, reciprocal_product
from mobilitylab.mechanisms.catalogue import build
from mobilitylab.mechanisms.platform import (
    ARRANGEMENTS,
    COMMON_POINT,
    TWO_LINES,
    platform_complex,
    platform_geometry,
    platform_on_lines,
    platform_on_rods,
    platform_step,
    rod_lines,
    wheel_suspension_geometry,
)
from mobilitylab.viz.platform import draw_platform, draw_wheel_suspension

# f of the platform (first order) for each arrangement, and the defect of (4.6)
EXPECTED = {"generic": (1, 0), "through point": (3, 2), "two lines": (2, 1), "complex": (1, 1), "six generic": (0, 0)}


@pytest.mark.parametrize("arrangement", ARRANGEMENTS)
def test_three_models_agree(arrangement):
    base, top = platform_geometry(arrangement)
    f, d = EXPECTED[arrangement]
    lc = platform_complex(base, top)
    assert (lc.freedom, lc.defect) == (f, d)
    lines = instantaneous_mobility(platform_on_lines(base, top))
    assert lines.mobility == f
    rods = instantaneous_mobility(platform_on_rods(base, top))
    k = len(base)
    assert rods.idle == k                                    # every rod spins about its axis
    assert rods.mobility - rods.idle == f                    # F = F' - k
    assert grubler_of(platform_on_rods(base, top)) == 6 * (k + 2 - 1 - 2 * k) + 3 * 2 * k


def test_book_count_five_rods():
    m = build("five-rod platform")
    assert (m.n, m.m) == (7, 10)                             # n = 7, m = 10 spherical joints
    assert grubler_of(m) == 6                                # F' = 6 + d with d = 0


def test_special_geometry_is_special():
    base, top = platform_geometry("through point")
    for p, d in rod_lines(base, top):
        assert np.linalg.norm(np.cross(COMMON_POINT - p, d)) < 1e-12 * np.linalg.norm(d)
    base, top = platform_geometry("two lines")
    for p, d in rod_lines(base, top):
        for q, e in TWO_LINES:
            assert abs(reciprocal_product(plucker_from_point_direction(p, d),
                                          plucker_from_point_direction(q, e))) < 1e-12


def test_complex_equals_platform_twist():
    """(a; b) of (4.6) is the platform's twist (omega, v) in the rods-as-bodies model."""
    base, top = platform_geometry("generic")
    s = platform_complex(base, top).solutions[0]
    m = platform_on_rods(base, top)
    r = instantaneous_mobility(m)
    twists = np.array([body_twists(m, r.motions[:, c])["platform"] for c in range(r.motions.shape[1])])
    # the platform twists span exactly the line of s
    assert np.linalg.matrix_rank(twists, tol=1e-9 * np.abs(twists).max()) == 1
    t = twists[np.argmax(np.linalg.norm(twists, axis=1))]
    t = t / np.linalg.norm(t)
    assert np.isclose(abs(t @ s), 1.0)


def test_small_step_is_the_screw():
    base, top = platform_geometry("generic")
    lc = platform_complex(base, top)
    s = lc.solutions[0]
    errors = []
    for eps in (1e-2, 1e-3, 1e-4):
        st = platform_step(base, top, s, eps)
        assert st.residual < 1e-12
        errors.append(np.linalg.norm(st.xi / eps - s))
    # first-order agreement: the error shrinks in proportion to the step
    assert errors[1] < 0.2 * errors[0] and errors[2] < 0.2 * errors[1]
    assert errors[2] < 1e-3
    # Chasles from the pose itself (not (4.7)): rotation axis n and angle of R, pitch d.n / angle,
    # axis points c with (I - R) c = d - (d.n) n; it must be the axis (4.7) of the complex
    st = platform_step(base, top, s, 1e-4)
    R, d = st.pose[:3, :3], st.pose[:3, 3]
    n = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    angle = np.arctan2(np.linalg.norm(n) / 2, (np.trace(R) - 1) / 2)
    n /= np.linalg.norm(n)
    c = np.linalg.lstsq(np.eye(3) - R, d - (d @ n) * n, rcond=None)[0]
    axis = lc.screw_axis()
    assert abs(abs(n @ axis.direction) - 1) < 1e-6
    assert np.isclose((d @ n) / angle, axis.pitch, rtol=1e-3, atol=1e-6)
    assert np.linalg.norm(np.cross(c - axis.point, axis.direction)) < 1e-3 * (1 + np.linalg.norm(c))


@pytest.mark.parametrize("arrangement", ["through point", "two lines"])
def test_special_five_rod_platforms_still_move_finitely(arrangement):
    """d > 0 only at first order: the platform still has a finite motion (finite 6 = 5 spins + 1)."""
    r = analyze(platform_on_rods(*platform_geometry(arrangement)), only=["finite", "idle"])
    assert r["finite"] - r["idle"] == 1


def test_six_rods():
    r = analyze(build("six-rod platform in a linear complex"), only=["instantaneous", "idle", "finite"])
    assert (r["instantaneous"] - r["idle"], r["finite"] - r["idle"]) == (1, 0)      # shaky: 1 at first order, 0
    base, top = platform_geometry("complex")
    assert platform_complex(base, top).freedom == 1
    base, top = platform_geometry("six generic")
    assert platform_complex(base, top).freedom == 0


def test_wheel_suspension_has_one_freedom():
    g = wheel_suspension_geometry()
    lc = platform_complex(g["body"], g["carrier"])
    assert lc.freedom == 1
    assert np.isfinite(lc.screw_axis().pitch)


def test_errors():
    with pytest.raises(MechanismError, match="arrangement"):
        platform_geometry("nonsense")
    with pytest.raises(MechanismError, match="zero length"):
        platform_on_rods(np.zeros((5, 3)), np.zeros((5, 3)))
    base, top = platform_geometry("six generic")
    with pytest.raises(MechanismError, match="five rods"):
        platform_step(base, top, np.ones(6), 1e-3)


def test_drawings():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    base, top = platform_geometry("generic")
    ax = draw_platform(base, top, screw=platform_complex(base, top).screw_axis())
    assert len(ax.lines) >= 5 + 1 + 2
    ax = draw_wheel_suspension()
    assert len(ax.lines) >= 5
    plt.close("all")
