"""The state a fresh :class:`~mobilitylab.analysis.finite._sparse.SparseScaled` starts from.

Before any rank is taken the sparse model knows no slice (``nullity`` 0): a Gauss-Newton step of a system of full
column rank is the sparse one, never the dense minimum-norm least squares (module notes, "Least squares"). Before
the flexes at ``x = 0`` are known (``flexes0`` unset), a continuation borders its first rank decision with its own
direction, as the dense path does.
"""

from __future__ import annotations

import numpy as np
import pytest
from finite_mechanisms import generic_fourbar, two_bars
from scipy.linalg import null_space

from mobilitylab.analysis import finite
from mobilitylab.analysis.finite import LoopModel
from mobilitylab.analysis.finite._numerics import _continue, _Scaled
from mobilitylab.analysis.finite._sparse import SparseScaled
from mobilitylab.core.errors import MechanismError


def test_a_fresh_sparse_model_takes_the_sparse_step_and_a_known_slice_the_dense_one(monkeypatch):
    monkeypatch.setattr(finite, "MAX_DENSE_ENTRIES", 0)       # any dense least squares would be refused
    # the bent two bars (middle pin at (1, 0.5)) are rigid: 3 x 3 Jacobian of full rank
    model = LoopModel(two_bars(0.5))
    sm = SparseScaled(model)
    x = np.array([0.1, -0.2, 0.05])                          # off the assembled configuration
    r, J = sm.eval(x)
    assert np.linalg.norm(r) > 0.1
    dx = sm.step(J, np.zeros((3, 0)), -r)                     # no rank taken yet: no slice
    want = np.linalg.solve(_Scaled(model).eval(x)[1], -r)     # the dense model's Newton step
    np.testing.assert_allclose(dx, want, rtol=1e-9, atol=1e-12)
    # once a rank decision has found a flex (the straight two bars), the same step is the dense one
    straight = SparseScaled(LoopModel(two_bars(0.0)))
    r0, J0 = straight.eval(np.zeros(3))
    rank, N = straight.rank_null(J0, 1e-9, np.array([[0.0], [1.0], [0.0]]))
    assert (rank, N.shape) == (2, (3, 1))
    with pytest.raises(MechanismError, match="a slice of dimension 1 needs a minimum-norm step"):
        straight.step(J0, np.zeros((3, 0)), -r0)


def test_a_fresh_sparse_model_continues_along_the_given_direction_as_the_dense_one():
    model = LoopModel(generic_fourbar())
    x0 = np.zeros(model.nvars)
    t0 = null_space(_Scaled(model).eval(x0)[1])[:, 0]         # the one flex at x = 0 (SVD)
    sparse = _continue(SparseScaled(model), x0, t0, 3, 0.05, 1e-9, 1e-8)
    dense = _continue(_Scaled(model), x0, t0, 3, 0.05, 1e-9, 1e-8)
    assert sparse[1] == dense[1] == [3, 3, 3, 3]              # rank 3 of 4 variables all along
    assert sparse[3] is None and dense[3] is None
    xs, ys = np.array(sparse[0]), np.array(dense[0])
    assert xs.shape == ys.shape == (4, model.nvars)
    np.testing.assert_allclose(xs, ys, rtol=0, atol=1e-7)
    assert np.linalg.norm(xs[-1]) > 0.1                        # it did move (3 steps of 0.05)
