"""The ``s_max`` estimate of the sparse rank test (:func:`mobilitylab.analysis.finite._sparse._smax_estimate`).

The rank cut-off of the sparse path is ``rtol * s_max``, with ``s_max`` estimated from below (a power iteration
and the largest column norm) and warm-started from the previous call's dominant vector. The references are the
dense SVD of the same matrix and a second, independent estimator with the same seed.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import scipy.sparse as sps

from mobilitylab.analysis.finite._sparse import SparseJacobian, _smax_estimate


def _jac(Jd: np.ndarray, owner: SimpleNamespace) -> SparseJacobian:
    Jm = sps.csr_matrix(np.asarray(Jd, dtype=float))
    n = Jm.shape[1]
    return SparseJacobian(lambda: (Jm, sps.csr_matrix((0, n)), Jm), Jm.shape, 0, owner)


def _fresh_owner() -> SimpleNamespace:
    return SimpleNamespace(_perm={}, _power=None)


def _slow() -> np.ndarray:
    """Singular values 1, 0.999, 0.998, ... mixed by fixed rotations: the power iteration converges slowly."""
    rng = np.random.default_rng(11)
    U = np.linalg.qr(rng.standard_normal((24, 24)))[0]
    V = np.linalg.qr(rng.standard_normal((20, 20)))[0]
    S = np.zeros((24, 20))
    S[np.arange(20), np.arange(20)] = 1.0 - 1e-3 * np.arange(20)
    return U @ S @ V.T


def test_the_estimate_is_from_below_and_not_the_frobenius_norm():
    # diag(3, 4): s_max = 4, the Frobenius norm is 5, the largest column norm 4
    for Jd, smax in ((np.diag([3.0, 4.0]), 4.0), (np.array([[3.0, 4.0], [0.0, 0.0]]), 5.0),
                     (np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 1.0]]), np.sqrt(3.0))):
        owner = _fresh_owner()
        J = _jac(Jd, owner)
        cold = _smax_estimate(J)
        warm = _smax_estimate(J)
        for est in (cold, warm):
            assert est <= smax * (1 + 1e-12)
            assert est >= smax * (1 - 1e-6)
    # the Frobenius norm of a rank-2 matrix is well above s_max: an estimate of it would be caught
    Jd = _slow()
    smax = float(np.linalg.svd(Jd, compute_uv=False)[0])
    assert np.linalg.norm(Jd) > 4.0 * smax
    owner = _fresh_owner()
    J = _jac(Jd, owner)
    for _ in range(3):
        est = _smax_estimate(J)
        assert 0.9 * smax <= est <= smax * (1 + 1e-12)


def test_a_warm_estimate_of_a_small_matrix_stays_small():
    # s_max = 0.5 (< 1): a warm call must not report a floor of 1
    Jd = 0.5 * np.eye(3)
    owner = _fresh_owner()
    J = _jac(Jd, owner)
    assert abs(_smax_estimate(J) - 0.5) <= 1e-12
    assert owner._power is not None and owner._power.shape == (3,)
    assert abs(_smax_estimate(J) - 0.5) <= 1e-12        # warm-started from the stored vector
    tiny = _jac(1e-8 * np.array([[1.0, 2.0], [0.0, 1.0]]), _fresh_owner())
    ref = 1e-8 * float(np.linalg.svd(np.array([[1.0, 2.0], [0.0, 1.0]]), compute_uv=False)[0])
    for _ in range(2):
        est = _smax_estimate(tiny)
        assert 0.9 * ref <= est <= ref * (1 + 1e-12)


def test_the_warm_estimates_are_reproducible_from_a_fresh_start():
    # slow convergence (ratio 0.999): after 8 + 8 steps the estimate still depends on the start vector, so two
    # fresh owners agree to the last bit only if the first start is seeded
    Jd = _slow()
    runs = []
    for _ in range(2):
        owner = _fresh_owner()
        J = _jac(Jd, owner)
        runs.append([_smax_estimate(J) for _ in range(3)] + [owner._power.copy()])
    for a, b in zip(runs[0][:3], runs[1][:3], strict=True):
        assert a == b
    assert np.array_equal(runs[0][3], runs[1][3])
    # and the stored vector is not yet the dominant one (so the check above is not vacuous): a different start
    # gives a different vector after the same number of steps
    from mobilitylab.core.linalg import power_iteration
    Jm = sps.csr_matrix(Jd)
    _, v_other = power_iteration(Jm, np.random.default_rng(12345).standard_normal(20), 24)
    assert not np.allclose(np.abs(v_other), np.abs(runs[0][3]), rtol=0.0, atol=1e-10)
