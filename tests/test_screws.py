"""Tests of mobilitylab.core.screws: Plücker lines, reciprocity, screw axes, the linear complex (4.6)–(4.7)."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import adjoint
from mobilitylab.core.screws import (
    ScrewAxis,
    complex_axis,
    helix_points,
    linear_complex,
    plucker_from_point_direction,
    point_direction_from_plucker,
    reciprocal_product,
    screw_axis_from_twist,
    twist_from_line,
    twists_reciprocal_to,
    wrench_from_line,
)
from mobilitylab.mechanisms.catalogue import build
from mobilitylab.viz.screws import draw_screw

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(finite, finite, finite)


def random_lines(rng, k):
    return [(rng.normal(size=3), rng.normal(size=3)) for _ in range(k)]


def test_line_coordinates_match_model_conventions():
    rng = np.random.default_rng(1)
    for _ in range(5):
        r, u = rng.normal(size=3), rng.normal(size=3)
        n = u / np.linalg.norm(u)
        assert np.allclose(plucker_from_point_direction(r, u), np.concatenate([n, np.cross(r, n)]))
        assert np.allclose(wrench_from_line(r, u), plucker_from_point_direction(r, u))
        assert np.allclose(twist_from_line(r, u), plucker_from_point_direction(r, u))


def test_point_direction_round_trip():
    rng = np.random.default_rng(2)
    r, u = rng.normal(size=3), rng.normal(size=3)
    p, n = point_direction_from_plucker(plucker_from_point_direction(r, u))
    assert np.isclose(p @ n, 0)                                     # nearest point to the origin
    assert np.linalg.norm(np.cross(p - r, u)) < 1e-12               # on the line
    with pytest.raises(MechanismError, match="Plücker condition"):
        point_direction_from_plucker([1, 0, 0, 1, 0, 0])


def test_reciprocal_product_meeting_lines():
    rng = np.random.default_rng(3)
    c = rng.normal(size=3)
    l1 = plucker_from_point_direction(c, rng.normal(size=3))
    l2 = plucker_from_point_direction(c, rng.normal(size=3))
    assert abs(reciprocal_product(l1, l2)) < 1e-12                  # they meet
    l3 = plucker_from_point_direction(c + [0, 0, 1.0], [1, 0, 0])
    l4 = plucker_from_point_direction(c, [0, 1, 0])
    # skew lines at distance 1 crossing at right angles: mutual moment -+1
    assert np.isclose(abs(reciprocal_product(l3, l4)), 1.0)


def test_reciprocal_product_is_power():
    """twist o wrench = power of the force on the moving body point where it acts."""
    rng = np.random.default_rng(4)
    t = rng.normal(size=6)
    r, f = rng.normal(size=3), rng.normal(size=3)
    wrench = np.concatenate([f, np.cross(r, f)])
    velocity = t[3:] + np.cross(t[:3], r)
    assert np.isclose(reciprocal_product(t, wrench), f @ velocity)


@settings(max_examples=60)
@given(vec3, vec3, vec3, vec3, vec3, st.floats(-3, 3), st.floats(0, 6.28), vec3)
def test_reciprocal_product_invariant_under_rigid_motion(r1, u1, r2, u2, rotvec, pitch, angle, shift):
    assume(np.linalg.norm(u1) >= 1e-3 and np.linalg.norm(u2) >= 1e-3)
    s1 = twist_from_line(r1, u1, pitch=pitch)
    s2 = plucker_from_point_direction(r2, u2)
    rv = np.asarray(rotvec, float)
    R = Rotation.from_rotvec(angle * rv / np.linalg.norm(rv)).as_matrix() if np.linalg.norm(rv) > 1e-6 \
        else np.eye(3)
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = R, shift
    T = adjoint(pose)
    before = reciprocal_product(s1, s2)
    after = reciprocal_product(T @ s1, T @ s2)
    assert np.isclose(before, after, atol=1e-8 * (1 + abs(before))), (before, after)
    # moving the line = the line through the moved point along the turned direction
    moved = plucker_from_point_direction(R @ np.asarray(r2) + shift, R @ np.asarray(u2))
    assert np.allclose(T @ s2, moved, atol=1e-8 * (1 + np.linalg.norm(moved)))


@settings(max_examples=60)
@given(vec3, vec3, st.floats(-5, 5), st.floats(0.1, 4))
def test_screw_axis_round_trip(point, direction, pitch, speed):
    assume(np.linalg.norm(direction) >= 1e-3)
    t = twist_from_line(point, direction, pitch=pitch, speed=speed)
    s = screw_axis_from_twist(t)
    assert np.isclose(s.pitch, pitch, atol=1e-9 * (1 + abs(pitch)))
    assert np.isclose(s.magnitude, speed)
    assert np.allclose(s.twist(), t, atol=1e-9 * (1 + np.linalg.norm(t)))
    # a point on the axis moves along the axis, at speed pitch * |omega|
    vel = t[3:] + np.cross(t[:3], s.point)
    assert np.allclose(vel, pitch * speed * s.direction, atol=1e-7 * (1 + np.linalg.norm(t)))


def test_translation_has_infinite_pitch():
    s = screw_axis_from_twist([0, 0, 0, 0, 3, 4])
    assert np.isinf(s.pitch) and np.allclose(s.direction, [0, 0.6, 0.8])
    assert np.allclose(twist_from_line([0, 0, 0], [0, 3, 4], pitch=np.inf, speed=5), [0, 0, 0, 0, 3, 4])
    with pytest.raises(MechanismError, match="zero twist"):
        screw_axis_from_twist(np.zeros(6))
    with pytest.raises(MechanismError, match="a = 0"):
        complex_axis([0, 0, 0], [1, 0, 0])


def test_complex_axis_of_a_known_screw():
    """(4.7) against a screw built from its axis (b = r x n + p n, not (4.7)): axis foot point and pitch back."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        foot = np.cross(n, rng.normal(size=3))          # a point of the axis at right angles to n: the foot
        pitch, speed = rng.normal(), rng.uniform(0.2, 3)
        t = twist_from_line(foot + rng.normal() * n, n, pitch=pitch, speed=speed)
        u, p = complex_axis(t[:3], t[3:])
        assert np.allclose(u, foot, atol=1e-12 * (1 + np.linalg.norm(foot))) and np.isclose(p, pitch)
        s = screw_axis_from_twist(t)
        assert np.allclose(s.point, foot) and np.isclose(s.pitch, pitch) and np.isclose(s.magnitude, speed)


def test_five_generic_lines_give_one_complex():
    rng = np.random.default_rng(6)
    lines = random_lines(rng, 5)
    lc = linear_complex(lines)
    assert (lc.rank, lc.defect, lc.freedom) == (5, 0, 1)
    # (4.6): every line belongs to the complex
    t = lc.solutions[0]
    for r, n in lines:
        assert abs(reciprocal_product(t, plucker_from_point_direction(r, n))) < 1e-12
    # (a; b) is the twist of the body: contact points move tangentially to their surfaces
    for r, n in lines:
        velocity = t[3:] + np.cross(t[:3], r)
        assert abs(velocity @ n) < 1e-12 * np.linalg.norm(n) * (1 + np.linalg.norm(r))
    # and the same as the joint twist of the model
    basis = twists_reciprocal_to(np.array([wrench_from_line(r, n) for r, n in lines]))
    assert basis.shape == (1, 6)
    assert np.isclose(abs(basis[0] @ t), 1.0)
    # the axis of (4.7): its points move along it, at pitch times the angular speed (Chasles)
    u, p = complex_axis(lc.a, lc.b)
    velocity = lc.b + np.cross(lc.a, u)
    assert np.allclose(velocity, p * lc.a, atol=1e-12 * np.linalg.norm(lc.b))
    assert np.allclose(lc.screw_axis().point, u) and lc.screw_axis().pitch == pytest.approx(p)


def test_catalogue_five_point_contact_entries():
    j = build("five-point contact").joints[0]
    assert linear_complex([(d["point"], d["direction"]) for d in j.lines]).freedom == 1
    j = build("five lines through one point").joints[0]
    lc = linear_complex([(d["point"], d["direction"]) for d in j.lines])
    assert (lc.freedom, lc.defect) == (3, 2)
    with pytest.raises(MechanismError, match="not unique"):
        lc.screw_axis()


def test_lines_through_a_point_allow_rotations_about_it():
    rng = np.random.default_rng(7)
    c = np.array([1.0, -2.0, 0.5])
    lc = linear_complex([(c, d) for d in rng.normal(size=(5, 3))])
    assert (lc.rank, lc.defect, lc.freedom) == (3, 2, 3)
    for t in lc.solutions:       # every solution is a rotation about an axis through c
        s = screw_axis_from_twist(t)
        assert np.isclose(s.pitch, 0, atol=1e-9)
        assert np.linalg.norm(np.cross(c - s.point, s.direction)) < 1e-9


def test_lines_meeting_two_skew_lines_have_defect_one():
    rng = np.random.default_rng(8)
    A = (np.array([0, 0, 0.0]), np.array([1, 0, 0.0]))
    B = (np.array([0, 0, 1.0]), np.array([0, 1, 0.0]))
    lines = []
    for _ in range(5):
        p = A[0] + rng.normal() * A[1]
        q = B[0] + rng.normal() * B[1]
        lines.append((p, q - p))
    lc = linear_complex(lines)
    assert (lc.rank, lc.defect, lc.freedom) == (4, 1, 2)
    # the rotations about the two lines are the solutions
    for r, u in (A, B):
        t = twist_from_line(r, u)
        assert np.linalg.norm(t - lc.solutions.T @ (lc.solutions @ t)) < 1e-9


def test_rank_is_scale_invariant():
    rng = np.random.default_rng(9)
    lines = random_lines(rng, 5)
    for k in (1e-3, 1.0, 1e4):
        assert linear_complex([(k * r, n) for r, n in lines]).freedom == 1


def test_helix_has_the_pitch():
    axis = screw_axis_from_twist(twist_from_line([1, 2, 0], [0, 1, 1], pitch=0.3))
    pts = helix_points(axis, [2, 2, 0], angle=2 * np.pi, samples=50)
    advance = (pts[-1] - pts[0]) @ axis.direction
    assert np.isclose(advance, 0.3 * 2 * np.pi)
    dist = np.linalg.norm(np.cross(pts - axis.point, axis.direction), axis=1)
    assert np.allclose(dist, dist[0])


def test_draw_screw():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ax = draw_screw(twist_from_line([0, 0, 0], [0, 0, 1], pitch=0.2))
    assert len(ax.lines) == 2
    plt.close("all")


def test_bad_input():
    with pytest.raises(MechanismError, match="zero vector"):
        plucker_from_point_direction([0, 0, 0], [0, 0, 0])
    with pytest.raises(MechanismError, match="6 finite numbers"):
        reciprocal_product([1, 2, 3], [1, 2, 3, 4, 5, 6])
    with pytest.raises(MechanismError, match="at least one line"):
        linear_complex([])
    assert isinstance(screw_axis_from_twist(np.ones(6)), ScrewAxis)


# Literal values, both sides of each tolerance, and the readable-output conventions (no negative zeros, a positive
# largest component).

def _no_negative_zero(x):
    x = np.asarray(x, float)
    return not np.any((x == 0) & np.signbit(x))


def test_exact_coordinates_without_negative_zeros():
    line = plucker_from_point_direction([0, 1, 0], [2, 0, 0])
    assert line.tolist() == [1, 0, 0, 0, 0, -1] and _no_negative_zero(line)
    p, n = point_direction_from_plucker([0, 0, 2, 0, -2, 0])
    assert p.tolist() == [1, 0, 0] and n.tolist() == [0, 0, 1] and _no_negative_zero(p) and _no_negative_zero(n)
    s = screw_axis_from_twist([0, 0, 2, 0, -2, 1])
    assert (s.point.tolist(), s.direction.tolist(), s.pitch, s.magnitude) == ([1, 0, 0], [0, 0, 1], 0.5, 2.0)
    assert _no_negative_zero(s.point) and _no_negative_zero(s.direction)
    u, p = complex_axis([0, 0, 1], [0, -1, 0.5])
    assert u.tolist() == [1, 0, 0] and p == 0.5 and _no_negative_zero(u)
    assert wrench_from_line([0, 0, 1], [1, 0, 0], magnitude=3).tolist() == [3, 0, 0, 0, 3, 0]
    assert twist_from_line([0, 0, 0], [0, 0, 1], pitch=2.0, speed=3).tolist() == [0, 0, 3, 0, 0, 6]
    assert twist_from_line([1, 0, 0], [0, 0, 2], pitch=np.inf, speed=2).tolist() == [0, 0, 0, 0, 0, 2]
    assert reciprocal_product([1, 0, 0, 0, 0, 0], [0, 0, 0, 2, 0, 0]) == 2.0
    assert reciprocal_product([0, 0, 0, 0, 3, 0], [0, 5, 0, 0, 0, 0]) == 15.0


@pytest.mark.parametrize("moment, line", [(1e-10, True), (1e-8, False)])
def test_plucker_condition_tolerance_on_both_sides(moment, line):
    # direction (0, 0, 1), moment (1, 0, moment): direction . moment = moment, allowed 1e-9 * 1 * max(|m|, 1)
    s = [0, 0, 1, 1, 0, moment]
    if line:
        p, n = point_direction_from_plucker(s)
        assert np.allclose(p, [0, 1, 0]) and n.tolist() == [0, 0, 1]
    else:
        with pytest.raises(MechanismError, match=r"^not a line: direction \. moment = 1e-08 must be 0"):
            point_direction_from_plucker(s)
    # scaled: a moment of size 1e4 allows 1e4 times more
    s = [0, 0, 1, 1e4, 0, moment * 1e4]
    if line:
        point_direction_from_plucker(s)
    else:
        with pytest.raises(MechanismError, match="Plücker condition"):
            point_direction_from_plucker(s)
    with pytest.raises(MechanismError, match="^a line needs a non-zero direction part$"):
        point_direction_from_plucker([0, 0, 0, 1, 0, 0])


@pytest.mark.parametrize("w, translation", [(4e-12, True), (6e-12, False)])   # |v| = 5: the cut-off is 5e-12
def test_translation_tolerance_on_both_sides(w, translation):
    s = screw_axis_from_twist([0, 0, w, 0, 3, 4])
    if translation:
        assert (s.point.tolist(), s.direction.tolist(), s.pitch, s.magnitude) == ([0, 0, 0], [0, 0.6, 0.8], np.inf, 5)
    else:
        assert s.direction.tolist() == [0, 0, 1] and s.magnitude == w
        assert np.isclose(s.pitch, 4 / w) and np.allclose(s.point, [-3 / w, 0, 0])    # w x v / w^2
    assert screw_axis_from_twist([0, 0, w, 0, 3, 4], atol=1e-15).pitch != np.inf


def test_screw_axis_twist_back_for_a_translation():
    s = ScrewAxis(np.zeros(3), np.array([0, 0.6, 0.8]), np.inf, 5.0)
    assert s.twist().tolist() == [0, 0, 0, 0, 3, 4]


def test_lines_matrix_forms():
    from mobilitylab.core.screws import lines_matrix

    L = lines_matrix([{"point": [0, 1, 0], "direction": [2, 0, 0]}, ([0, 1, 0], [2, 0, 0]),
                      [1, 0, 0, 0, 0, -1], np.array([1, 0, 0, 0, 0, -1.0])])
    assert L.tolist() == [[1, 0, 0, 0, 0, -1]] * 4
    with pytest.raises(MechanismError, match=r"^lines\[0\] must be 6 finite numbers"):
        lines_matrix([[1, 2, 3]])


def test_linear_complex_by_hand():
    # five lines through the origin along five directions in the xy plane and z: rotations about the origin only
    lc = linear_complex([([0, 0, 0], [1, 0, 0]), ([0, 0, 0], [0, 1, 0]), ([0, 0, 0], [0, 0, 1]),
                         ([0, 0, 0], [1, 1, 0]), ([0, 0, 0], [0, 1, 1])])
    assert (lc.rank, lc.defect, lc.freedom) == (3, 2, 3)
    assert np.allclose(lc.solutions[:, 3:], 0, atol=1e-12)             # no translation part: v = 0 at the origin
    assert np.allclose(lc.solutions @ lc.solutions.T, np.eye(3))       # an orthonormal basis of the rotations
    for row in lc.solutions:                                    # the largest component of each row is positive
        assert row[np.argmax(np.abs(row))] > 0
    with pytest.raises(MechanismError, match=r"^the lines belong to a 3-parameter family of complexes \(f = 3\); "
                                             r"\(a; b\) is not unique$"):
        lc.a
    with pytest.raises(MechanismError, match="not unique"):
        lc.b
    assert lc.coefficients.tolist()[0] == [0, 0, 0, 1, 0, 0]     # row (w_i, v_i) = (moment, direction)
    assert lc.singular_values.shape == (5,)


def test_linear_complex_of_five_lines_meeting_the_z_axis_is_the_z_rotation():
    # every line meets the z axis (or is parallel to it): the unique complex is the rotation about z
    lines = [([0, 0, 0], [1, 0, 0]), ([0, 0, 1], [0, 1, 0]), ([0, 0, 2], [1, 1, 0]), ([1, 0, 0], [0, 0, 1]),
             ([0, 0, 3], [1, 2, 0.5])]
    lc = linear_complex(lines)
    assert lc.freedom == 1
    assert np.allclose(lc.solutions[0], [0, 0, 1, 0, 0, 0], atol=1e-12)       # sign: largest component positive
    assert np.allclose(lc.a, [0, 0, 1], atol=1e-12) and np.allclose(lc.b, 0, atol=1e-12)
    far = [([100 * r[0], 100 * r[1], 100 * r[2]], d) for r, d in lines]        # the length scale follows the lines
    assert linear_complex(far).freedom == 1
    assert linear_complex(lines, length=1.0).freedom == 1
    moved = [([r[0] + 5, r[1], r[2]], d) for r, d in lines]                   # the same lines about x = 5
    ax = linear_complex(moved).screw_axis()
    assert np.allclose(ax.point, [5, 0, 0]) and np.isclose(ax.pitch, 0, atol=1e-12)


def test_linear_complex_rank_tolerance_is_relative():
    rng = np.random.default_rng(11)
    base = [(rng.normal(size=3), rng.normal(size=3)) for _ in range(4)]
    r5, d5 = rng.normal(size=3), rng.normal(size=3)
    # a fifth line: the fourth moved by delta, so the lines are dependent up to about delta
    for delta, rank in ((1e-12, 4), (1e-6, 5)):
        lines = base + [(base[3][0] + delta * r5, base[3][1] + delta * d5)]
        assert linear_complex(lines).rank == rank, delta
    lines = base + [(base[3][0] + 1e-12 * r5, base[3][1] + 1e-12 * d5)]
    assert linear_complex(lines, rtol=1e-15).rank == 5                 # a tighter rtol tells them apart


def test_helix_of_a_translation_is_a_segment():
    ax = ScrewAxis(np.zeros(3), np.array([0, 0.6, 0.8]), np.inf, 5.0)
    pts = helix_points(ax, [1, 0, 0], angle=2.0, samples=3)
    assert np.allclose(pts, [[1, 0, 0], [1, 0.6, 0.8], [1, 1.2, 1.6]])
    ax = ScrewAxis(np.array([1.0, 0, 0]), np.array([0, 0, 1.0]), 0.5, 1.0)
    pts = helix_points(ax, [2, 0, 3], angle=np.pi / 2, samples=2)
    assert np.allclose(pts, [[2, 0, 3], [1, 1, 3 + 0.25 * np.pi]])     # a quarter turn about x = 1, up pi / 4


# Tests written for the survivors of the mutation run of 2026-12-18 (benchmarks/mutation/README.md).

def test_every_argument_is_named_in_its_message():
    from mobilitylab.core.screws import complex_axis as ca

    cases = [
        (lambda: plucker_from_point_direction([0, 0], [0, 0, 1]), r"^point must be 3 finite numbers, got \[0, 0\]$"),
        (lambda: plucker_from_point_direction([0, 0, 0], [0, 1]),
         r"^direction must be 3 finite numbers, got \[0, 1\]$"),
        (lambda: plucker_from_point_direction([0, 0, 0], [0, 0, 0]),
         r"^direction of a line must not be the zero vector$"),
        (lambda: point_direction_from_plucker([1, 2]), r"^line must be 6 finite numbers \(first part, second part\), "
                                                       r"got shape \(2,\)$"),
        (lambda: reciprocal_product([1, 2], np.zeros(6)), r"^s1 must be 6 finite numbers"),
        (lambda: reciprocal_product(np.zeros(6), [1, 2]), r"^s2 must be 6 finite numbers"),
        (lambda: screw_axis_from_twist([1, 2]), r"^twist must be 6 finite numbers"),
        (lambda: screw_axis_from_twist(np.zeros(6)), r"^the zero twist has no screw axis$"),
        (lambda: ca([0, 1], [0, 0, 1]), r"^a must be 3 finite numbers, got \[0, 1\]$"),
        (lambda: ca([0, 0, 1], [0, 1]), r"^b must be 3 finite numbers, got \[0, 1\]$"),
        (lambda: ca([0, 0, 0], [0, 0, 1]), r"^a = 0: the complex \(0; b\) has no finite axis \(a pure translation\)$"),
        (lambda: linear_complex([]), r"^at least one line is needed$"),
        (lambda: helix_points(screw_axis_from_twist([0, 0, 1, 0, 0, 0]), [0, 1]),
         r"^start must be 3 finite numbers, got \[0, 1\]$"),
    ]
    for call, message in cases:
        with pytest.raises(MechanismError, match=message):
            call()


def test_pitch_enters_each_moment_component_with_its_sign():
    from mobilitylab.core.screws import twist_of_unit_line

    for k in range(3):
        n = np.eye(3)[k]
        assert twist_of_unit_line(np.zeros(3), n, pitch=2.0).tolist() == [*n, *(2 * n)]
    assert _no_negative_zero(twist_of_unit_line(np.zeros(3), np.array([-0.0, 0.0, 1.0])))
    # a direction given with a negative zero comes back without it
    p, n = point_direction_from_plucker([-0.0, 0, 1, 0, 0, 0])
    assert n.tolist() == [0, 0, 1] and _no_negative_zero(n) and _no_negative_zero(p)
    assert _no_negative_zero(screw_axis_from_twist([-0.0, 0, 1, 0, 0, 0]).direction)


def test_plucker_condition_tolerance_scales_with_the_direction_and_the_moment():
    # allowed |n . m| <= 1e-9 |n| max(|m|, 1): |n| = 2, |m| = 2 allows 4e-9 (here 3e-9); |m| < 1 allows 1e-9
    p, n = point_direction_from_plucker([0, 0, 2, 0, -2, 1.5e-9])
    assert np.allclose(p, [1, 0, 0], atol=1e-12) and n.tolist() == [0, 0, 1]
    with pytest.raises(MechanismError, match="Plücker condition"):
        point_direction_from_plucker([0, 0, 1, 0, 0, 1.5e-9])


def test_translation_cut_off_is_inclusive():
    # |omega| = atol |v| exactly (1e-12 = 1e-12 * 1.0) is still a translation, as documented (<=)
    assert float(np.sqrt(1e-12 * 1e-12)) == 1e-12
    assert screw_axis_from_twist([1e-12, 0, 0, 1, 0, 0]).pitch == np.inf


def test_twists_reciprocal_to_forwards_rtol():
    W = np.array([[1, 0, 0, 0, 0, 0], [1, 0, 0, 1e-6, 0, 0]])     # singular values about 1.4 and 7e-7
    assert twists_reciprocal_to(W).shape == (4, 6)
    assert twists_reciprocal_to(W, rtol=1e-3).shape == (5, 6)


def test_linear_complex_length_is_the_largest_distance_of_a_line():
    # one line along z through (1, 0, 0): C = (0, -1, 0, 0, 0, 1), length 1: singular value sqrt(2)
    assert np.allclose(linear_complex([([1, 0, 0], [0, 0, 1])]).singular_values, [np.sqrt(2)])
    # through (0, 10, 0): moment (10, 0, 0), length 10: the scaled row (1, 0, 0, 0, 0, 1)
    assert np.allclose(linear_complex([([0, 10, 0], [0, 0, 1])]).singular_values, [np.sqrt(2)])
    # a raw row with |n| = 2 of the line through (10, 0, 0): distance 10, not |m| = 20; scaled row (0, -2, 0, 0, 0, 2)
    assert np.allclose(linear_complex([[0, 0, 2, 0, -20, 0]]).singular_values, [2 * np.sqrt(2)])
    # and with |n| = 1/2 (moment (0, -5, 0)): distance 10 again, scaled row (0, -1/2, 0, 0, 0, 1/2)
    assert np.allclose(linear_complex([[0, 0, 0.5, 0, -5, 0]]).singular_values, [np.sqrt(0.5)])


def test_linear_complex_solutions_have_a_positive_largest_component():
    lc = linear_complex([([1, 2, 3], d) for d in np.random.default_rng(0).normal(size=(5, 3))])
    assert lc.solutions.shape == (3, 6)
    for row in lc.solutions:
        assert row[np.argmax(np.abs(row))] > 0 and np.max(np.abs(row)) < 1


def test_helix_about_an_axis_given_by_any_of_its_points():
    from mobilitylab.core.screws import ScrewAxis

    ax = ScrewAxis(np.array([1.0, 0.0, 5.0]), np.array([0.0, 0.0, 1.0]), 0.0, 1.0)   # the line x = 1, y = 0
    pts = helix_points(ax, [2, 0, 0], angle=np.pi, samples=3)
    assert np.allclose(pts, [[2, 0, 0], [1, 1, 0], [0, 0, 0]], atol=1e-12)
    assert helix_points(ax, [2, 0, 0]).shape == (200, 3)


def test_planar_revolute_twist_by_hand():
    from mobilitylab.core.screws import planar_revolute_twist

    assert planar_revolute_twist([2.0, 1.0]).tolist() == [1.0, 1.0, -2.0]
    assert planar_revolute_twist((0, -3)).tolist() == [1.0, -3.0, 0.0]
