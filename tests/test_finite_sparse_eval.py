"""The evaluation of the sparse path (:class:`mobilitylab.analysis.finite._sparse.SparseScaled`) on small mechanisms.

The references are independent of the sparse code: the dense path of the same :class:`LoopModel`
(``_Scaled``), central finite differences of the residual, and hand counts of rows and variables.
The mechanisms are chosen for what the catalogue does not hold: a chord ending on the first body of
the spanning tree, a slide as chord (a variable scale other than 1), a body on no loop (more variables
than rows), and an open chain (no loop at all).
"""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.analysis.finite import LoopModel
from mobilitylab.analysis.finite._numerics import _Scaled
from mobilitylab.analysis.finite._sparse import SparseScaled
from mobilitylab.core.model import Joint, Mechanism


def _sliding_triangle() -> Mechanism:
    """Two bars pinned to the frame at (0, 0) and (3, 0), joined by a slide, and a bar on the second one.

    Breadth-first from the frame the bodies are ``a`` (1), ``c`` (2), ``d`` (3); the one chord is the slide
    ``(c, a)``, whose body ``b`` is body 1, and whose variable is scaled by the length scale (not 1).
    """
    return Mechanism([Joint("R", ("frame", "a"), point=(0, 0)), Joint("R", ("frame", "c"), point=(3, 0)),
                      Joint("P", ("c", "a"), axis=(0.6, 0.8)), Joint("R", ("c", "d"), point=(3, 2))],
                     motion="planar")


def _open_chain() -> Mechanism:
    return Mechanism([Joint("R", ("frame", "a"), point=(0, 0)), Joint("P", ("a", "b"), axis=(1, 0))],
                     motion="planar")


def _point(model: LoopModel, seed: int) -> np.ndarray:
    return 0.2 * np.random.default_rng(seed).normal(size=model.nvars)


def test_the_sliding_triangle_has_the_structure_the_tests_rely_on():
    model = LoopModel(_sliding_triangle())
    sm = SparseScaled(model)
    assert (model.nrows, model.nvars, model.chords) == (3, 4, [2])
    assert sm.chord_b.tolist() == [1] and sm.chord_a.tolist() == [2]
    assert model.var_scale[2] > 1.5 and model.var_scale[[0, 1, 3]].tolist() == [1.0, 1.0, 1.0]


def test_residual_and_jacobian_match_the_dense_path():
    model = LoopModel(_sliding_triangle())
    sm, dense = SparseScaled(model), _Scaled(model)
    for seed in (1, 2):
        x = _point(model, seed)
        r, J = sm.eval(x)
        r_dense, J_dense = dense.eval(x)
        assert np.abs(r).max() > 1e-2                      # off the assembled set: a real residual
        np.testing.assert_allclose(r, r_dense, rtol=0, atol=1e-12)
        np.testing.assert_allclose(J.J.toarray(), J_dense, rtol=0, atol=1e-12)
        assert np.abs(J_dense[:, 2]).max() > 0.5           # the scaled slide column is not small


def test_the_jacobian_at_the_assembly_is_the_derivative_of_the_residual():
    # at x = 0 (residual 0) the Jacobian is the plain derivative of the residual: central differences
    model = LoopModel(_sliding_triangle())
    sm = SparseScaled(model)
    r, J = sm.eval(np.zeros(4))
    assert np.abs(r).max() == 0.0
    h = 1e-6
    fd = np.column_stack([(sm.eval(h * e, jacobian=False)[0] - sm.eval(-h * e, jacobian=False)[0]) / (2 * h)
                          for e in np.eye(4)])
    np.testing.assert_allclose(J.J.toarray(), fd, rtol=0, atol=1e-8)
    assert np.abs(fd[:, 2]).max() > 0.5 and np.abs(fd[:, 3]).max() == 0.0   # the slide counts, the arm does not


def test_eliminating_the_body_twists_of_the_incidence_form_gives_the_jacobian():
    model = LoopModel(_sliding_triangle())
    sm, dense = SparseScaled(model), _Scaled(model)
    x = _point(model, 3)
    _, J = sm.eval(x)
    J_dense = dense.eval(x)[1]
    C, A, nxi = J.C.toarray(), J.A.toarray(), J.nxi
    assert (nxi, C.shape, A.shape) == (9, (9, 13), (3, 13))     # three moving bodies of three twist components
    xi = -np.linalg.solve(C[:, :nxi], C[:, nxi:])               # the tree rows give the body twists
    np.testing.assert_allclose(A[:, :nxi] @ xi + A[:, nxi:], J_dense, rtol=0, atol=1e-12)
    # the chord's body b (body 1, columns 0..2) enters its rows with the row scale, unrotated
    np.testing.assert_allclose(A[:, 0:3], np.diag(model.scale), rtol=0, atol=0)


def test_the_jacobian_size_is_rows_times_variables():
    model = LoopModel(_sliding_triangle())
    _, J = SparseScaled(model).eval(np.zeros(4))
    assert J.shape == (3, 4)
    assert J.size == 12 and isinstance(J.size, int)


def test_an_open_chain_has_an_empty_residual_and_jacobian():
    model = LoopModel(_open_chain())
    sm = SparseScaled(model)
    r, J = sm.eval(np.array([0.3, -0.2]))
    assert r.shape == (0,)
    assert sm.eval(np.array([0.3, -0.2]), jacobian=False)[0].shape == (0,)
    assert (J.J.shape, J.J.nnz, J.A.shape, J.size) == ((0, 2), 0, (0, 8), 0)
    assert J.C.shape == (6, 8)


def test_a_wrong_number_of_variables_is_refused_with_the_counts():
    sm = SparseScaled(LoopModel(_sliding_triangle()))
    with pytest.raises(ValueError, match=r"^expected 4 variables, got shape \(2, 4\)$"):
        sm.eval(np.zeros((2, 4)))


def test_the_sparsity_patterns_are_computed_once_and_reused(monkeypatch):
    model = LoopModel(_sliding_triangle())
    sm, dense = SparseScaled(model), _Scaled(model)
    calls = []
    assemble = SparseScaled._assemble

    def spy(self, name, vals, index, shape):
        def counted():
            calls.append(1)
            return index()
        return assemble(self, name, vals, counted, shape)

    monkeypatch.setattr(SparseScaled, "_assemble", spy)
    for seed in (4, 5, 6):
        x = _point(model, seed)
        _, J = sm.eval(x)
        np.testing.assert_allclose(J.J.toarray(), dense.eval(x)[1], rtol=0, atol=1e-12)
        assert J.C.shape == (9, 13) and J.A.shape == (3, 13)
    assert len(calls) == 3                                     # J, C and A: one pattern each, at the first point
