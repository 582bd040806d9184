"""The batched group operations of ``mobilitylab.analysis.finite._batch``, against hand-computed literals and the
scalar functions of ``mobilitylab.core.kinematics`` (the series branches, the half turn, the input conversion and
the scalar cross-check used by ``tests/test_finite_sparse.py``)."""

import numpy as np
import pytest

from mobilitylab.analysis.finite import _batch
from mobilitylab.analysis.finite._batch import (
    _rodrigues,
    _rotation_vectors,
    check_against_scalar,
    exp_batch,
    log_batch,
    skew_batch,
)
from mobilitylab.core.kinematics import (
    exp_twist,
    exp_twist_planar,
    exp_twist_spherical,
    log_pose,
    log_pose_planar,
    rotation,
)


# --------------------------------------------------------------------------- skew_batch
def test_skew_batch_of_a_two_dimensional_stack_keeps_both_leading_axes():
    w = np.arange(24.0).reshape(2, 4, 3)
    K = skew_batch(w)
    assert K.shape == (2, 4, 3, 3)
    # [w] x = w x x, with w = (21, 22, 23) and x = (1, 0, 0): (0, 23, -22)
    assert np.array_equal(K[1, 3] @ [1.0, 0.0, 0.0], [0.0, 23.0, -22.0])


def test_skew_batch_of_one_vector_is_one_matrix():
    K = skew_batch(np.array([1.0, 2.0, 3.0]))
    assert np.array_equal(K, [[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]])


# --------------------------------------------------------------------------- _rodrigues: the series below _SMALL
def test_rodrigues_below_the_cutoff_uses_the_series_coefficients():
    w = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 5e-9], [3e-9, 4e-9, 0.0]])
    R, W, W2, cf = _rodrigues(w)
    assert cf.shape == (3, 2)
    assert np.array_equal(cf, [[0.5, 1.0 / 6.0]] * 3)
    assert np.array_equal(R[0], np.eye(3))
    # R = I + W + W^2 / 2: R[1, 0] = w_z, R[0, 1] = -w_z, and R[0, 1] = w_x w_y / 2 for w = (3, 4, 0) 1e-9
    assert R[1, 1, 0] == 5e-9 and R[1, 0, 1] == -5e-9
    assert R[2, 0, 1] == pytest.approx(6e-18, rel=1e-12, abs=0.0)
    assert R[2, 2, 0] == pytest.approx(-4e-9, rel=1e-12, abs=0.0)       # -w_y


def test_rodrigues_of_a_zero_rotation_raises_no_floating_point_warning():
    with np.errstate(divide="raise", invalid="raise"):
        R, _, _, cf = _rodrigues(np.zeros((2, 3)))
    assert np.array_equal(R, np.stack([np.eye(3)] * 2)) and np.array_equal(cf, [[0.5, 1.0 / 6.0]] * 2)


def test_rodrigues_quarter_turn_about_z():
    R, _, _, cf = _rodrigues(np.array([[0.0, 0.0, np.pi / 2]]))
    assert np.allclose(R[0], [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], atol=1e-15)
    # (1 - cos a) / a^2 = 4 / pi^2, (a - sin a) / a^3 = (pi/2 - 1) 8 / pi^3
    assert cf[0] == pytest.approx([4.0 / np.pi ** 2, (np.pi / 2 - 1.0) * 8.0 / np.pi ** 3], rel=1e-14)


# --------------------------------------------------------------------------- exp_batch: input conversion
@pytest.mark.parametrize("motion, D", [("spatial", 6), ("planar", 3), ("spherical", 3)])
def test_exp_batch_converts_long_double_input_to_float64_first(motion, D):
    rng = np.random.default_rng(7)
    S = rng.normal(size=(6, D))
    theta = rng.normal(size=6)
    ref = exp_batch(motion, S, theta)
    assert np.array_equal(exp_batch(motion, S.astype(np.longdouble), theta), ref)
    assert np.array_equal(exp_batch(motion, S, theta.astype(np.longdouble)), ref)
    assert ref.dtype == np.float64


# --------------------------------------------------------------------------- _rotation_vectors and log_batch
def test_rotation_vectors_just_below_the_series_cutoff_are_exact_to_round_off():
    angles = np.array([9e-5, 5e-5, 2e-4])           # the first two by the series, the last by angle / sin(angle)
    R = np.stack([rotation([0.0, 0.0, 1.0], t) for t in angles])
    r = _rotation_vectors(R)
    assert r[:, 2] == pytest.approx(angles, rel=1e-12, abs=0.0)
    assert np.abs(r[:, :2]).max() < 1e-20


def test_rotation_vectors_of_the_identity_raise_no_floating_point_warning():
    with np.errstate(divide="raise", invalid="raise"):
        r = _rotation_vectors(np.stack([np.eye(3), rotation([1.0, 0.0, 0.0], 0.5)]))
    assert np.array_equal(r[0], [0.0, 0.0, 0.0]) and r[1] == pytest.approx([0.5, 0.0, 0.0], rel=1e-14)


def test_log_batch_spherical_half_turns():
    # a half turn about x (trace exactly -1) and about (1, 1, 1) (trace - 1 is below -2 by round-off), between
    # two ordinary rotations
    R = np.stack([rotation([0.0, 1.0, 0.0], 0.3), np.diag([1.0, -1.0, -1.0]), rotation([1.0, 1.0, 1.0], np.pi),
                  rotation([0.0, 0.0, 1.0], np.pi / 2)])
    assert (np.trace(R[2]) - 1.0) / 2.0 < -1.0
    r = log_batch("spherical", R)
    assert np.all(np.isfinite(r))
    assert r[0] == pytest.approx([0.0, 0.3, 0.0], abs=1e-15)
    assert r[1] == pytest.approx([np.pi, 0.0, 0.0], abs=1e-15)
    u = np.ones(3) / np.sqrt(3.0)
    assert abs(r[2] @ u) == pytest.approx(np.pi, rel=1e-12)
    assert np.linalg.norm(np.cross(r[2], u)) < 1e-7
    assert r[3] == pytest.approx([0.0, 0.0, np.pi / 2], abs=1e-15)


def test_log_batch_spatial_half_turn_about_a_shifted_axis():
    # a half turn about the z axis through (0.5, 0, 0) takes the origin to (1, 0, 0); its twist is
    # w = (0, 0, pi), v = -w x (0.5, 0, 0) = (0, -pi/2, 0)
    T = np.eye(4)
    T[:3, :3] = np.diag([-1.0, -1.0, 1.0])
    T[0, 3] = 1.0
    S = log_batch("spatial", T[None])
    assert S[0] == pytest.approx([0.0, 0.0, np.pi, 0.0, -np.pi / 2, 0.0], abs=1e-14)
    assert np.allclose(exp_twist(S[0]), T, atol=1e-14)


# --------------------------------------------------------------------------- check_against_scalar
def test_check_against_scalar_with_fewer_twists_than_coordinates():
    S = np.array([[0.0, 0.0, 1.0, 0.5, 0.0, 0.0], [0.3, 0.1, -0.2, 1.0, 0.0, 0.5]])
    assert 0.0 <= check_against_scalar("spatial", S, np.array([np.pi / 2, 0.7])) < 1e-12
    assert 0.0 <= check_against_scalar("planar", S[:1, 2:5], np.array([0.4])) < 1e-12


@pytest.mark.parametrize("name, index", [("exp_batch", (3, 0)),        # a bottom-row entry, read by nothing else
                                         ("adjoint_batch", (4, 1)),
                                         ("log_batch", (5,))])
def test_check_against_scalar_reports_a_disagreement_in_the_first_of_three_rows(monkeypatch, name, index):
    S = np.array([[0.0, 0.0, 1.0, 0.5, 0.0, 0.0], [0.3, 0.1, -0.2, 1.0, 0.0, 0.5], [0.0, 0.0, 0.0, 1.0, 2.0, 0.0]])
    theta = np.array([np.pi / 2, 0.7, 0.0])
    fn = getattr(_batch, name)
    calls = []

    def first_call_perturbed(*args):
        out = fn(*args).copy()
        if not calls:
            out[(0,) + index] += 1e-3
        calls.append(args[1].shape[0])
        return out

    monkeypatch.setattr(_batch, name, first_call_perturbed)
    err = check_against_scalar("spatial", S, theta)
    assert len(calls) == (1 if name == "exp_batch" else 3)
    assert 1e-3 - 1e-12 < err < 1e-3 + 1e-12


# --------------------------------------------------------------------------- the cancellation of 1 - cos(a)
@pytest.mark.parametrize("a", [1e-8, 2e-8, 1e-7, 1e-6])
def test_rodrigues_just_above_the_cutoff_has_the_limit_of_one_minus_cos_over_a_squared(a):
    # (1 - cos a) / a^2 = 1/2 - a^2/24 + ...: computed as 1 - cos(a) it would be 0 at a = 1e-8 and 0.555 at 2e-8
    cf = _rodrigues(np.array([[0.0, 0.0, a]]))[3]
    assert cf[0, 0] == pytest.approx(0.5, rel=1e-13, abs=0.0)


@pytest.mark.parametrize("a", [2e-8, 1e-7, 1e-5])
def test_exp_batch_of_a_nearly_pure_translation_agrees_with_exp_twist(a):
    # w = (0, 0, a), v = (1, 0, 0): the translation's y is (1 - cos a) / a = a/2 - a^3/24 + a^5/720 - ...
    S = np.array([[0.0, 0.0, a, 1.0, 0.0, 0.0]])
    T = exp_batch("spatial", S, np.array([1.0]))[0]
    assert np.abs(T - exp_twist(S[0], 1.0)).max() < 1e-15
    assert T[1, 3] == pytest.approx(a / 2.0 - a ** 3 / 24.0 + a ** 5 / 720.0, rel=1e-14, abs=0.0)


@pytest.mark.parametrize("a", [1.2e-4, 3e-4, 1e-2])
def test_log_batch_just_above_its_series_cutoff_agrees_with_log_pose(a):
    # a screw about z with rotation a and translation (1, 0, 0): the log gives back w = (0, 0, a), v = (1, 0, 0)
    S = np.array([0.0, 0.0, a, 1.0, 0.0, 0.0])
    T = exp_twist(S, 1.0)
    assert np.abs(log_batch("spatial", T[None])[0] - S).max() < 1e-14


def test_exp_batch_at_exactly_the_series_cutoff_takes_the_scalar_branch():
    # |w| = |(6, 8, 0)| 1e-9 = 1e-8 = _SMALL exactly: both functions take the closed form (a < _SMALL is false)
    S = np.array([[6e-9, 8e-9, 0.0, 0.0, 1.0, 0.0], [6e-9, 0.0, 8e-9, 1.0, 0.0, 0.0]])
    assert np.linalg.norm(S[0, :3]) == 1e-8 == np.linalg.norm(S[1, :3])
    T = exp_batch("spatial", S, np.ones(2))
    for i in range(2):
        assert np.array_equal(T[i], exp_twist(S[i], 1.0))
    assert np.array_equal(exp_batch("spherical", S[:, :3], np.ones(2))[0], exp_twist_spherical(S[0, :3], 1.0))
    P = np.array([[1e-8, 0.0, 1.0], [-1e-8, 1.0, 0.0]])
    Tp = exp_batch("planar", P, np.ones(2))
    for i in range(2):
        assert np.array_equal(Tp[i], exp_twist_planar(P[i], 1.0))


# --------------------------------------------------------------------------- the series branches, entry by entry
def test_exp_batch_spatial_series_below_the_cutoff():
    # w = (3, 4, 0) 1e-9, v = (0, 1, 0): R = I + W + W^2/2, t = v + (w x v)/2 + w x (w x v)/6, so
    # R[0, 1] = w_x w_y / 2, t_x = w_x w_y / 6, t_z = w_x / 2
    T = exp_batch("spatial", np.array([[3e-9, 4e-9, 0.0, 0.0, 1.0, 0.0]]), np.ones(1))[0]
    assert T[0, 1] == pytest.approx(6e-18, rel=1e-12, abs=0.0)
    assert T[0, 3] == pytest.approx(2e-18, rel=1e-12, abs=0.0)
    assert T[2, 3] == pytest.approx(1.5e-9, rel=1e-12, abs=0.0)
    assert T[1, 3] == 1.0


def test_exp_batch_spherical_series_below_the_cutoff():
    R = exp_batch("spherical", np.array([[3e-9, 4e-9, 0.0], [0.0, 0.0, 0.0]]), np.ones(2))
    assert R[0, 0, 1] == pytest.approx(6e-18, rel=1e-12, abs=0.0)       # w_x w_y / 2
    assert R[0, 2, 0] == pytest.approx(-4e-9, rel=1e-12, abs=0.0)
    assert np.array_equal(R[1], np.eye(3))


def test_exp_batch_planar_series_below_the_cutoff():
    # a = 9e-9: sin(a)/a = 1 - a^2/6 rounds to 1; (1 - cos a)/a = a/2
    T = exp_batch("planar", np.array([[9e-9, 1.0, 0.0], [9e-9, 0.0, 1.0]]), np.ones(2))
    assert T[0, 0, 2] == 1.0 and T[0, 1, 2] == pytest.approx(4.5e-9, rel=1e-12, abs=0.0)
    assert T[1, 0, 2] == pytest.approx(-4.5e-9, rel=1e-12, abs=0.0) and T[1, 1, 2] == 1.0


@pytest.mark.parametrize("motion, D", [("spatial", 6), ("planar", 3), ("spherical", 3)])
def test_exp_and_log_batch_of_zero_twists_raise_no_floating_point_warning(motion, D):
    S = np.zeros((2, D))
    S[1, -1] = 1.0                                       # a pure translation (spherical: a turn about z)
    with np.errstate(divide="raise", invalid="raise"):
        T = exp_batch(motion, S, np.array([1.0, 0.0]))
        r = log_batch(motion, T)
    assert np.array_equal(r, np.zeros((2, D)))


@pytest.mark.parametrize("a", [0.0, 3e-9, 5e-5, 9e-5])
def test_log_batch_spatial_below_its_series_cutoff_is_log_pose_bit_for_bit(a):
    # w = a (0.6, 0.8, 0), t = (0, 1, 0.5): the log's v_x is coef w_x w_y with coef = 1/12 + a^2/720 below 1e-4
    T = exp_twist([0.6 * a, 0.8 * a, 0.0, 0.3, 1.0, 0.5])
    r = log_batch("spatial", T[None])[0]
    assert np.array_equal(r, log_pose(T))
    w = r[:3]
    coef = 1.0 / 12.0 + (w @ w) / 720.0
    assert r[3] == pytest.approx(-0.5 * (w[1] * T[2, 3] - w[2] * T[1, 3]) + coef * w[0] * (w @ T[:3, 3])
                                 - coef * (w @ w) * T[0, 3] + T[0, 3], rel=1e-13, abs=1e-30)


@pytest.mark.parametrize("a", [3e-5, 9e-5])
def test_log_batch_spatial_series_coefficient_of_w_squared(a):
    # R the rotation by w = a (0.6, 0.8, 0), t = (0, 1, 0): v = t - w x t / 2 + coef w x (w x t), whose x
    # component is coef w_x w_y with coef = 1/12 + a^2/720 (the a^2/720 term is 1e-10 of it at a = 9e-5)
    T = np.eye(4)
    T[:3, :3] = rotation([0.6, 0.8, 0.0], a)
    T[1, 3] = 1.0
    r = log_batch("spatial", T[None])[0]
    assert r[:3] == pytest.approx([0.6 * a, 0.8 * a, 0.0], rel=1e-12, abs=1e-30)
    assert r[3] == pytest.approx((1.0 / 12.0 + a * a / 720.0) * r[0] * r[1], rel=2e-14, abs=0.0)


@pytest.mark.parametrize("a", [0.0, 4e-9, -3e-5, 9e-5])
def test_log_batch_planar_below_its_series_cutoff(a):
    # the log of the turn a with v = (100, -30): bit for bit log_pose_planar (the same series
    # sin(a)/a = 1 - a^2/6, (1 - cos a)/a = a/2 - a^3/24), and the twist back to round-off
    twist = np.array([a, 100.0, -30.0])
    T = exp_twist_planar(twist)
    r = log_batch("planar", T[None])[0]
    assert np.array_equal(r, log_pose_planar(T))
    assert r == pytest.approx(twist, rel=0.0, abs=5e-14)


def test_log_batch_planar_at_exactly_its_series_cutoff_takes_the_scalar_branch():
    T = exp_twist_planar([1e-4, 100.0, -30.0])
    assert np.arctan2(T[1, 0], T[0, 0]) == 1e-4                     # the closed form, as in log_pose_planar
    assert np.array_equal(log_batch("planar", T[None])[0], log_pose_planar(T))


def test_log_batch_planar_of_small_turns_above_the_series_has_no_cancellation():
    # the batched planar log computes (1 - cos a) / a as 2 sin^2(a/2) / a, as log_pose_planar does: the round
    # trip from exp_twist_planar holds to a few ulp just above the 1e-4 cut-off (1.8e-12 with 1 - cos a)
    a = np.concatenate([np.geomspace(1.0001e-4, 1e-1, 100), -np.geomspace(1.0001e-4, 1e-1, 100)])
    S = np.stack([a, np.full_like(a, 0.3), np.full_like(a, -1.1)], axis=1)
    T = np.stack([exp_twist_planar(s) for s in S])
    worst = float(np.max(np.abs(log_batch("planar", T) - S) / np.abs(S)))
    assert 0.0 <= worst < 4e-15
