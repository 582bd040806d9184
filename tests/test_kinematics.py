"""Tests of mobilitylab.core.kinematics: exponentials, logarithms, adjoints, products of exponentials."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import (
    GROUPS,
    adjoint,
    adjoint_planar,
    bracket,
    bracket_planar,
    exp_twist,
    exp_twist_planar,
    exp_twist_spherical,
    group,
    inverse_pose,
    log_pose,
    log_pose_planar,
    pose_from_twists,
    product_of_exponentials,
    rotation,
    rotation_vector,
    skew,
    transform_point,
)
from mobilitylab.core.screws import planar_revolute_twist, twist_from_line

finite = st.floats(-3, 3, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(finite, finite, finite).map(np.array)
vec6 = st.tuples(*[finite] * 6).map(np.array)


def hat6(S):
    """4 x 4 matrix of a spatial twist (w, v): [[w]x, v; 0, 0]."""
    M = np.zeros((4, 4))
    M[:3, :3] = skew(S[:3])
    M[:3, 3] = S[3:]
    return M


def expm(M, terms=60):
    """Matrix exponential by its series (reference for small matrices)."""
    out = np.eye(M.shape[0])
    term = np.eye(M.shape[0])
    for k in range(1, terms):
        term = term @ M / k
        out = out + term
    return out


@settings(max_examples=60)
@given(vec3, st.floats(-6, 6))
def test_rotation_is_orthogonal_and_fixes_its_axis(axis, angle):
    assume(np.linalg.norm(axis) >= 1e-3)
    R = rotation(axis, angle)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(R @ axis, axis, atol=1e-10)


def test_rotation_sense_is_right_handed():
    assert np.allclose(rotation([0, 0, 1], np.pi / 2) @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(rotation([1, 0, 0], np.pi / 2) @ [0, 1, 0], [0, 0, 1])


def test_rotation_rejects_zero_axis():
    with pytest.raises(MechanismError, match="zero vector"):
        rotation([0, 0, 0], 1.0)


@settings(max_examples=60)
@given(vec3)
def test_rotation_vector_inverts_rotation(w):
    a = np.linalg.norm(w)
    if a > np.pi - 1e-3:
        w = w / a * (np.pi - 1e-3) if a > 0 else w
    R = rotation(w, np.linalg.norm(w)) if np.linalg.norm(w) > 0 else np.eye(3)
    assert np.allclose(rotation_vector(R), w, atol=1e-9)


def test_rotation_vector_near_half_turn():
    for angle in (np.pi, np.pi - 1e-6):
        R = rotation([1, 2, 3], angle)
        v = rotation_vector(R)
        assert np.isclose(np.linalg.norm(v), angle)
        assert np.allclose(rotation(v, np.linalg.norm(v)), R, atol=1e-9)


@settings(max_examples=60)
@given(vec6, st.floats(-2, 2))
def test_exp_twist_matches_matrix_exponential(S, theta):
    assert np.allclose(exp_twist(S, theta), expm(hat6(S) * theta), atol=1e-8)


def test_exp_twist_pure_translation_and_pitch():
    assert np.allclose(exp_twist([0, 0, 0, 0, 2, 0], 1.5)[:3, 3], [0, 3, 0])
    # helical: one full turn of pitch h advances 2 pi h along the axis and returns the points' angle
    T = exp_twist(np.concatenate([[0, 0, 1], np.cross([1, 1, 0], [0, 0, 1]) + 0.25 * np.array([0, 0, 1])]),
                  2 * np.pi)
    assert np.allclose(T[:3, :3], np.eye(3), atol=1e-12)
    assert np.allclose(T[:3, 3], [0, 0, 2 * np.pi * 0.25])


def test_revolute_twist_fixes_its_axis_points():
    p, u = np.array([1.0, -2.0, 0.5]), np.array([0.0, 0.6, 0.8])
    T = exp_twist(twist_from_line(p, u), 1.1)
    for point in (p, p + 3 * u):
        assert np.allclose(transform_point(T, point), point)


@settings(max_examples=60)
@given(vec6)
def test_log_inverts_exp(S):
    if np.linalg.norm(S[:3]) > np.pi - 1e-3:
        S = S.copy()
        S[:3] *= (np.pi - 1e-3) / np.linalg.norm(S[:3])
    assert np.allclose(log_pose(exp_twist(S)), S, atol=1e-8)


@settings(max_examples=40)
@given(vec6, vec6)
def test_adjoint_conjugates_exponentials(A, S):
    T = exp_twist(A)
    assert np.allclose(exp_twist(adjoint(T) @ S), T @ exp_twist(S) @ inverse_pose(T), atol=1e-8)
    assert np.allclose(adjoint(inverse_pose(T)), np.linalg.inv(adjoint(T)), atol=1e-8)


@settings(max_examples=40)
@given(vec6, vec6)
def test_bracket_is_the_matrix_commutator(A, B):
    C = hat6(A) @ hat6(B) - hat6(B) @ hat6(A)
    assert np.allclose(hat6(bracket(A, B)), C, atol=1e-12)


def test_bch_second_order_term():
    rng = np.random.default_rng(3)
    A, B = rng.normal(size=6), rng.normal(size=6)
    t = 1e-3
    lhs = log_pose(exp_twist(A, t) @ exp_twist(B, t))
    assert np.allclose(lhs, t * (A + B) + t * t / 2 * bracket(A, B), atol=1e-8)


def embed_planar(S):
    w, vx, vy = S
    return np.array([0, 0, w, vx, vy, 0.0])


@settings(max_examples=60)
@given(finite, finite, finite, st.floats(-2, 2))
def test_planar_is_the_spatial_motion_in_the_plane(w, vx, vy, theta):
    S = np.array([w, vx, vy])
    T3 = exp_twist_planar(S, theta)
    T4 = exp_twist(embed_planar(S), theta)
    assert np.allclose(T3[:2, :2], T4[:2, :2], atol=1e-9)
    assert np.allclose(T3[:2, 2], T4[:2, 3], atol=1e-9)
    if abs(w * theta) < np.pi - 1e-3:
        assert np.allclose(log_pose_planar(T3), S * theta, atol=1e-8)


def test_planar_adjoint_and_bracket_match_spatial():
    rng = np.random.default_rng(4)
    for _ in range(10):
        A, S = rng.normal(size=3), rng.normal(size=3)
        T3 = exp_twist_planar(A)
        full = adjoint(exp_twist(embed_planar(A))) @ embed_planar(S)
        assert np.allclose(embed_planar(adjoint_planar(T3) @ S), full)
        assert np.allclose(embed_planar(bracket_planar(A, S)), bracket(embed_planar(A), embed_planar(S)))


def test_planar_revolute_turns_about_its_point():
    T = exp_twist_planar(planar_revolute_twist([2.0, 1.0]), 0.8)
    assert np.allclose(transform_point(T, [2.0, 1.0], "planar"), [2.0, 1.0])


def test_spherical_exponential_is_a_rotation():
    assert np.allclose(exp_twist_spherical([0.3, -0.2, 0.5], 2.0), rotation([0.3, -0.2, 0.5], 2 * np.sqrt(0.38)))
    c = np.array([1.0, 2.0, 3.0])
    R = exp_twist_spherical([0, 0, 1.0], np.pi / 2)
    assert np.allclose(transform_point(R, c + [1, 0, 0], "spherical", c), c + [0, 1, 0])


def test_product_of_exponentials_two_link_arm():
    S = [twist_from_line([0, 0, 0], [0, 0, 1]), twist_from_line([1, 0, 0], [0, 0, 1])]
    for q1, q2 in [(0.3, -0.4), (1.0, 2.0)]:
        T = product_of_exponentials(S, [q1, q2])
        tip = transform_point(T, [2.0, 0, 0])
        expected = [np.cos(q1) + np.cos(q1 + q2), np.sin(q1) + np.sin(q1 + q2), 0]
        assert np.allclose(tip, expected)
        assert np.allclose(pose_from_twists(S, [q1, q2]), T)


def test_pose_from_twists_needs_motion_for_three_coordinates():
    with pytest.raises(MechanismError, match="motion"):
        pose_from_twists([[1, 0, 0]], [0.1])
    T = pose_from_twists([[1, 0, 0]], [0.1], motion="planar")
    assert T.shape == (3, 3)


def test_product_length_mismatch_and_unknown_motion():
    with pytest.raises(MechanismError, match="2 twists but 1 angles"):
        product_of_exponentials([[0, 0, 1, 0, 0, 0]] * 2, [0.1])
    with pytest.raises(MechanismError, match="unknown motion"):
        group("wobbly")


@pytest.mark.parametrize("motion", sorted(GROUPS))
def test_groups_inverse(motion):
    g = group(motion)
    rng = np.random.default_rng(5)
    T = g.exp(rng.normal(size=g.D), 0.7)
    assert np.allclose(g.inverse(T) @ T, g.identity())


# The series branches (tiny angles) against hand expansions, at tolerances far below the size of each term, and
# the remaining small decisions of the module.

EPS = 1e-9           # below _SMALL = 1e-8: the series branch of the exponentials


def test_tiny_spatial_exponential_by_hand():
    # w = (0, 0, eps), v = (1, 0, 0): R = rotation about z by eps, translation (sin eps / eps, (1 - cos eps) / eps, 0)
    T = exp_twist([0, 0, EPS, 1, 0, 0])
    assert np.allclose(T[:3, :3], [[1, -EPS, 0], [EPS, 1, 0], [0, 0, 1]], rtol=0, atol=1e-20)
    assert np.allclose(T[:3, 3], [1, EPS / 2, 0], rtol=0, atol=1e-20)
    # v along x, w along y: the W^2 v / 6 term is -eps^2 / 6 in x (checked at 1e-3 of its size)
    T = exp_twist([0, 1e-8 * 0.5, 0, 1, 0, 0], 1.0)
    a = 0.5e-8
    assert abs(T[0, 3] - (1 - a * a / 6)) < 1e-20 and abs(T[2, 3] - (-a / 2)) < 1e-22
    assert exp_twist([0, 0, 0, 1, 2, 3], 0.5)[:3, 3].tolist() == [0.5, 1.0, 1.5]


def test_tiny_rotation_vector_and_log_by_hand():
    for angle in (9e-5, 1e-6):                                   # the series branch (angle < 1e-4)
        v = rotation_vector(rotation([0, 0, 1], angle))
        assert abs(v[2] - angle) < 1e-12 * angle and np.allclose(v[:2], 0, atol=1e-30)
    # the W^2 term of the inverse is coef a^2 |v| ~ 2e-8 here; the angle from the trace is good to ~1e-12 / a
    S = np.array([0.0, 0.0, 9e-5, 30.0, -20.0, 10.0])
    assert np.allclose(log_pose(exp_twist(S)), S, rtol=0, atol=2e-11)
    S = np.array([0.0, 0.0, 0.0, 3.0, -2.0, 1.0])                 # a pure translation
    assert np.allclose(log_pose(exp_twist(S)), S, rtol=0, atol=1e-15)


def test_tiny_planar_exponential_and_log_by_hand():
    T = exp_twist_planar([EPS, 1.0, 0.0])
    assert np.allclose(T, [[1, -EPS, 1], [EPS, 1, EPS / 2], [0, 0, 1]], rtol=0, atol=1e-20)
    T = exp_twist_planar([EPS, 0.0, 1.0])
    assert np.allclose(T[:2, 2], [-EPS / 2, 1], rtol=0, atol=1e-20)
    for a in (9e-5, -9e-5):                                      # the series branch of the log (|a| < 1e-4)
        S = np.array([a, 40.0, -30.0])
        assert np.allclose(log_pose_planar(exp_twist_planar(S)), S, rtol=0, atol=2e-11)
    assert log_pose_planar(exp_twist_planar([0.0, 2.0, -1.0])).tolist() == [0.0, 2.0, -1.0]


def test_tiny_spherical_exponential_by_hand():
    R = exp_twist_spherical([0, 0, EPS])
    assert np.allclose(R, [[1, -EPS, 0], [EPS, 1, 0], [0, 0, 1]], rtol=0, atol=1e-20)
    assert np.allclose(exp_twist_spherical([0, 0, 2.0], 0.25), rotation([0, 0, 1], 0.5))
    with pytest.raises(MechanismError, match=r"^exp_twist_spherical: a spherical twist has 3 coordinates, got "
                                             r"shape \(2,\)$"):
        exp_twist_spherical([1, 0])


@pytest.mark.parametrize("axis", [(1, 2, 3), (1, -2, -3), (-3, 1, 0.5), (0, 0, -1)])
def test_rotation_vector_near_a_half_turn_keeps_the_sense(axis):
    u = np.asarray(axis, float) / np.linalg.norm(axis)
    for angle in (np.pi - 1e-6, np.pi - 5e-5):
        v = rotation_vector(rotation(axis, angle))
        assert np.allclose(v, angle * u, atol=1e-9), (axis, angle, v)


def test_shape_errors_and_inverse_poses():
    with pytest.raises(MechanismError, match=r"^exp_twist: a spatial twist has 6 coordinates, got shape \(3,\)$"):
        exp_twist([1, 0, 0])
    with pytest.raises(MechanismError, match=r"^exp_twist_planar: a planar twist has 3 coordinates, got shape "
                                             r"\(6,\)$"):
        exp_twist_planar([1, 0, 0, 0, 0, 0])
    T = exp_twist_planar([np.pi / 2, 0, 0])
    T[:2, 2] = [1.0, 2.0]                                          # turn a quarter, then shift by (1, 2)
    assert np.allclose(inverse_pose(T), [[0, 1, -2], [-1, 0, 1], [0, 0, 1]])
    R = rotation([0, 0, 1], 0.3)
    assert np.allclose(group("spherical").inverse(R), R.T) and group("spherical").identity().shape == (3, 3)
    assert [(g.D, g.size) for g in (group("spatial"), group("planar"), group("spherical"))] == [(6, 4), (3, 3), (3, 3)]
    with pytest.raises(MechanismError, match=r"^unknown motion 'x' \(choose from spatial, planar, spherical\)$"):
        group("x")


def test_adjoints_and_brackets_by_hand():
    T = exp_twist([0, 0, 0, 1.0, 2.0, 3.0])                        # a pure shift by t = (1, 2, 3)
    # a rotation about z through the origin, shifted: the axis through t, v = t x z = (2, -1, 0)
    assert np.allclose(adjoint(T) @ [0, 0, 1, 0, 0, 0], [0, 0, 1, 2, -1, 0])
    assert np.allclose(adjoint_planar(exp_twist_planar([0, 1.0, 2.0])) @ [1, 0, 0], [1, 2, -1])
    Tp = exp_twist_planar([np.pi / 2, 0, 0])
    assert np.allclose(adjoint_planar(Tp) @ [0, 1, 0], [0, 0, 1])
    assert bracket_planar([1, 0, 0], [0, 1, 0]).tolist() == [0, 0, 1]
    assert bracket_planar([1, 0, 0], [0, 0, 1]).tolist() == [0, -1, 0]
    assert bracket_planar([2, 1, 3], [5, 7, 11]).tolist() == [0, 5 * 3 - 2 * 11, 2 * 7 - 5 * 1]
    assert bracket([0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0]).tolist() == [0, 0, 0, 0, 1, 0]
    assert bracket([1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0]).tolist() == [0, 0, 1, 0, 0, 0]
    assert bracket([0, 0, 0, 1, 0, 0], [0, 0, 1, 0, 0, 0]).tolist() == [0, 0, 0, 0, -1, 0]
    assert GROUPS["spherical"].bracket([1, 0, 0], [0, 1, 0]).tolist() == [0, 0, 1]
    assert np.allclose(GROUPS["spherical"].adjoint(rotation([0, 0, 1], 0.2)), rotation([0, 0, 1], 0.2))


def test_points_and_directions_by_hand():
    from mobilitylab.core.kinematics import transform_direction

    T = exp_twist([0, 0, np.pi / 2, 0, 0, 0])                    # a quarter turn about z
    T[:3, 3] = [1.0, 0.0, 0.0]
    assert np.allclose(transform_point(T, [1, 0, 0]), [1, 1, 0])
    assert np.allclose(transform_direction(T, [1, 0, 0]), [0, 1, 0])
    Tp = exp_twist_planar([np.pi / 2, 0, 0])
    Tp[:2, 2] = [0.0, 5.0]
    assert np.allclose(transform_point(Tp, [1, 0], "planar"), [0, 6])
    assert np.allclose(transform_direction(Tp, [1, 0], "planar"), [0, 1])
    R = rotation([0, 0, 1], np.pi / 2)
    assert np.allclose(transform_point(R, [2, 0, 0], "spherical"), [0, 2, 0])
    assert np.allclose(transform_point(R, [2, 0, 0], "spherical", center=[1, 0, 0]), [1, 1, 0])
    assert np.allclose(transform_direction(R, [1, 0, 0], "spherical"), [0, 1, 0])


def test_products_of_exponentials_by_hand():
    S = [[0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0]]                  # turn about z, then slide along x
    T = product_of_exponentials(S, [np.pi / 2, 2.0])
    assert np.allclose(transform_point(T, [0, 0, 0]), [0, 2, 0])  # the slide is turned with the first body
    T = product_of_exponentials(S[::-1], [2.0, np.pi / 2])
    assert np.allclose(transform_point(T, [0, 0, 0]), [2, 0, 0])
    assert np.allclose(product_of_exponentials([], [], "planar"), np.eye(3))
    R = product_of_exponentials([[0, 0, 1], [0, 0, 1]], [0.2, 0.3], motion="spherical")
    assert np.allclose(R, rotation([0, 0, 1], 0.5))
    assert np.allclose(product_of_exponentials([[0, 0, 1]], np.array([[0.4]]), "spherical"), rotation([0, 0, 1], 0.4))
    with pytest.raises(MechanismError, match="^pose_from_twists: give motion='planar' or 'spherical' for "
                                             "3-coordinate twists$"):
        pose_from_twists([], [])
    with pytest.raises(MechanismError, match="give motion"):
        pose_from_twists([[0, 0, 1, 0, 0, 0], [1, 0, 0]], [0.1, 0.2])
    assert np.allclose(pose_from_twists([[0, 0, 1]], [0.3], motion="spherical"), rotation([0, 0, 1], 0.3))


# Tests written for the survivors of the mutation run of 2026-12-18 (benchmarks/mutation/README.md).

@pytest.mark.parametrize("a", [1e-8, 1.5e-8, 1e-7, 1e-6])
def test_exponentials_just_above_the_series_cut_off_keep_their_digits(a):
    # w = (0, 0, a), v = (1, 0, 0): translation (sin a / a, (1 - cos a) / a, 0) = (1 - a^2/6, a/2 - a^3/24, 0) by
    # the series (next terms below 1e-30 here); 1 - cos(a) in floating point lost every digit near 1e-8
    expected = [1 - a * a / 6, a / 2 - a ** 3 / 24]
    assert np.allclose(exp_twist([0, 0, a, 1, 0, 0])[:2, 3], expected, rtol=1e-12, atol=0)
    assert np.allclose(exp_twist_planar([a, 1, 0])[:2, 2], expected, rtol=1e-12, atol=0)


def test_tiny_exponentials_second_order_terms_by_hand():
    # w = (e, e, 0): every off-diagonal entry of W^2 = w w^T - |w|^2 I not on W's pattern is e^2 = 1e-18, so the
    # 1/2 W^2 term stands alone in R[0, 1] and the W^2 v / 6 term alone in t[1] (v = (1, 0, 0): W^2 v = (-e^2, e^2, 0))
    e = 1e-9
    T = exp_twist([e, e, 0, 1, 0, 0])
    assert T[0, 1] == pytest.approx(e * e / 2, rel=1e-9, abs=0) and T[1, 3] == pytest.approx(e * e / 6, rel=1e-9, abs=0)
    assert exp_twist_spherical([e, e, 0])[0, 1] == pytest.approx(e * e / 2, rel=1e-9, abs=0)
    # planar: sin(a)/a = 1 - a^2/6 rounds to exactly 1.0 below 1e-8
    assert exp_twist_planar([0.99e-8, 1.0, 0.0])[0, 2] == 1.0


def test_log_pose_beside_the_series_branch_against_the_matrix_exponential():
    from scipy.linalg import expm

    for S in ([0.0, 0.0, 0.9, 1.0, -2.0, 0.5], [0.0, 0.0, 0.9e-4, 1000.0, 0.0, 0.0]):
        S = np.array(S)
        assert np.allclose(log_pose(expm(hat6(S))), S, rtol=0, atol=1e-12), S


def test_planar_log_series_by_hand_with_a_long_lever():
    # a turn a = 9e-5 (the series branch) with v = (0, 1e4): T from the series of sin(a)/a and (1 - cos a)/a taken
    # two terms further than the function does (the next terms are below 1e-24 of the leading ones)
    a, vy = 9e-5, 1e4
    sa = 1 - a ** 2 / 6 + a ** 4 / 120
    ca = a / 2 - a ** 3 / 24 + a ** 5 / 720
    T = np.array([[np.cos(a), -np.sin(a), -ca * vy], [np.sin(a), np.cos(a), sa * vy], [0, 0, 1]])
    assert np.allclose(log_pose_planar(T), [a, 0, vy], rtol=0, atol=3e-12)


def test_planar_log_of_small_turns_above_the_series_has_no_cancellation():
    # Just above the series cut-off (1e-4) the closed form (1 - cos a) / a loses half the digits of its
    # 5e-5-sized value; 2 sin^2(a/2) / a does not. The round trip exp -> log then holds to a few ulp (it was
    # 1.8e-12 relative with 1 - cos a), checked at 200 turns from 1e-4 to 1e-1, both signs.
    worst = 0.0
    for a in np.geomspace(1.0001e-4, 1e-1, 100):
        for sign in (1.0, -1.0):
            S = np.array([sign * a, 0.3, -1.1])
            worst = max(worst, float(np.max(np.abs(log_pose_planar(exp_twist_planar(S)) - S) / np.abs(S))))
    assert 0.0 <= worst < 4e-15


def test_log_pose_of_an_exact_half_turn_by_hand():
    # a half turn about z through (1, 0, 0): R = diag(-1, -1, 1), t = (2, 0, 0); the twist pi (u, r x u)
    T = np.eye(4)
    T[:3, :3] = np.diag([-1.0, -1.0, 1.0])
    T[:3, 3] = [2.0, 0.0, 0.0]
    assert np.allclose(log_pose(T), [0, 0, np.pi, 0, -np.pi, 0], rtol=0, atol=1e-14)


def test_rotation_vector_of_matrices_rounded_past_the_arccos_range():
    # the trace of a rounded identity or half turn gives cos(angle) just outside [-1, 1]: clipped, not NaN
    assert rotation_vector(np.eye(3) * (1 + 1e-15)).tolist() == [0.0, 0.0, 0.0]
    v = rotation_vector(np.diag([-1.0, -1.0, 1.0]) * (1 + 1e-15))
    assert np.allclose(np.abs(v), [0, 0, np.pi], rtol=0, atol=1e-12)


def test_rotation_zero_axis_message_in_full():
    with pytest.raises(MechanismError, match=r"^rotation: the axis must not be the zero vector$"):
        rotation([0, 0, 0], 1.0)


def test_exact_fraction_inputs_give_float_results():
    from fractions import Fraction as F

    from mobilitylab.core.kinematics import transform_direction

    z = [F(0), F(0), F(2)]
    R = [[F(0), F(-1), F(0)], [F(1), F(0), F(0)], [F(0), F(0), F(1)]]          # a quarter turn about z
    T = [[*row, F(c)] for row, c in zip(R, (1, 0, 0))] + [[F(0), F(0), F(0), F(1)]]
    Tp = [[F(0), F(-1), F(1)], [F(1), F(0), F(0)], [F(0), F(0), F(1)]]
    h = np.pi / 2
    cases = [
        (rotation(z, h), [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
        (rotation_vector(R), [0, 0, h]),
        (exp_twist([F(0), F(0), F(0), F(1), F(2), F(3)], 0.5)[:3, 3], [0.5, 1, 1.5]),
        (exp_twist([*z, F(0), F(0), F(0)], h / 2)[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
        (exp_twist_planar([F(0), F(1), F(2)], 0.5), [[1, 0, 0.5], [0, 1, 1], [0, 0, 1]]),
        (exp_twist_spherical(z, h / 2), [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
        (log_pose(T), [0, 0, h, h / 2, -h / 2, 0]),             # about the pole (1/2, 1/2): v = p x w
        (log_pose_planar(Tp), [h, h / 2, -h / 2]),                # pole (-vy, vx) / w = (1/2, 1/2)
        (inverse_pose(T)[:3, 3], [0, 1, 0]),
        (adjoint(T)[3:, :3], [[0, 0, 0], [0, 0, -1], [1, 0, 0]]),
        (adjoint_planar(Tp)[1:, 0], [0, -1]),
        (bracket([F(0), F(0), F(1), F(0), F(0), F(0)], [F(1), F(0), F(0), F(0), F(0), F(0)]), [0, 1, 0, 0, 0, 0]),
        (bracket_planar([F(1), F(0), F(0)], [F(0), F(1), F(0)]), [0, 0, 1]),
        (GROUPS["spherical"].adjoint(R), [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
        (GROUPS["spherical"].inverse(R), [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]),
        (product_of_exponentials([z], [F(1, 4)], "spherical"), rotation([0, 0, 1], 0.5)),
        (product_of_exponentials([[F(0), F(1), F(0)]], [F(2)], "planar")[:2, 2], [2, 0]),
        (pose_from_twists([[F(0), F(0), F(0), F(1), F(0), F(0)]], [F(3)])[:3, 3], [3, 0, 0]),
        (transform_point(T, [F(1), F(0), F(0)]), [1, 1, 0]),
        (transform_point(R, [F(1), F(0), F(0)], "spherical", center=[F(0), F(1), F(0)]), [1, 2, 0]),
        (transform_direction(T, [F(1), F(0), F(0)]), [0, 1, 0]),
    ]
    for k, (got, expected) in enumerate(cases):
        assert got.dtype == np.float64 and np.allclose(got, expected, rtol=0, atol=1e-12), (k, got)
