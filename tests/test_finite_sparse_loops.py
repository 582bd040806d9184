"""The index arrays of the loop entries of the sparse Jacobian (``SparseScaled._loop_structure``).

``SparseScaled`` builds, once, the (loop, variable) pairs of the Jacobian's entries: the two tree paths of
every loop and its chord.  A fast branch serves the mechanisms with one variable per joint (the paths are
then the columns); the general one expands the joints of several variables.  No catalogue mechanism has
only joints of two variables, and the finite tests never hand a tree to ``SparseScaled`` (``finite_mobility``
answers "no loops" first).  Here: a triangle of cylindrical joints (two variables each), and a tree (the
class supports it, as the dense ``_Scaled`` does: an empty residual, a ``0 x n`` Jacobian).  The reference
is the dense model's Jacobian (``LoopModel``, by loops over the paths) and its residual.
"""

from __future__ import annotations

import numpy as np

from mobilitylab.analysis.finite import LoopModel
from mobilitylab.analysis.finite._numerics import _Scaled
from mobilitylab.analysis.finite._sparse import SparseScaled
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


def _cylinder_triangle() -> Mechanism:
    """Two bodies and the frame in a triangle of cylindrical joints on three skew axes: two variables each."""
    return Mechanism([Joint("C", ("frame", "b1"), point=(0, 0, 0), axis=(0, 0, 1)),
                      Joint("C", ("b1", "b2"), point=(1.0, 0.0, 0.5), axis=(0.0, 0.6, 0.8)),
                      Joint("C", ("b2", "frame"), point=(0.5, 1.0, 0.0), axis=(1, 0, 0))], motion="spatial")


def _agree_with_dense(model: LoopModel, x: np.ndarray) -> np.ndarray:
    r1, J1 = _Scaled(model).eval(x)
    r2, J2 = SparseScaled(model).eval(x)
    assert r2.shape == r1.shape and J2.J.shape == J1.shape
    np.testing.assert_allclose(r2, r1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(J2.J.toarray(), J1, rtol=0, atol=1e-12)
    # eliminating the body twists of the incidence form gives the same Jacobian
    C, A, nxi = J2.C.toarray(), J2.A.toarray(), J2.nxi
    xi = -np.linalg.solve(C[:, :nxi], C[:, nxi:])
    np.testing.assert_allclose(A[:, :nxi] @ xi + A[:, nxi:], J1, rtol=0, atol=1e-12)
    return J1


def test_joints_of_two_variables_each_give_the_dense_jacobian():
    model = LoopModel(_cylinder_triangle())
    assert [p.twists.shape[0] for p in model.mechanism.pairs] == [2, 2, 2] and model.nvars == 6
    assert len(model.chords) == 1
    rng = np.random.default_rng(7)
    for x in (np.zeros(6), 0.3 * rng.normal(size=6)):
        J = _agree_with_dense(model, x)
        # every variable has an entry (the second one of each joint too)
        assert np.all(np.abs(J).max(axis=0) > 0.1)


def test_a_tree_gives_an_empty_residual_and_jacobian_and_only_tree_rows():
    model = LoopModel(build("serial arm (tree)"))
    assert model.chords == [] and model.nvars == 6
    sm = SparseScaled(model)
    x = np.random.default_rng(8).normal(size=6)
    r, J = sm.eval(x)
    assert r.shape == (0,) and J.J.shape == (0, 6) and J.J.nnz == 0
    r1, J1 = _Scaled(model).eval(x)
    assert r1.shape == (0,) and J1.shape == (0, 6)
    # the incidence form: one block of 6 tree rows per moving body, no loop rows
    assert J.nxi == 36 and J.C.shape == (36, 42) and J.A.shape == (0, 42)
    C = J.C.toarray()
    np.testing.assert_array_equal(C[:, :36], np.eye(36) - np.eye(36, k=-6))
