"""The sparse path of mobilitylab.analysis.finite gives the dense path's answers.

Batched group operations against the scalar ones; the batched residual, the sparse
Jacobian and its incidence form against the dense model; the finite mobility, the
verdict and the rank of both paths on the whole catalogue and on small tiling
patches (folded: mobile; flat: singular through the tangent cone, whose slices of
positive dimension take the dense minimum-norm step); the bordered rank decision
against the SVD, and its fall-back to the elimination when the expected number of
flexes is wrong.
"""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.analysis.finite import LoopModel, finite_mobility
from mobilitylab.analysis.finite._batch import check_against_scalar
from mobilitylab.analysis.finite._numerics import _Scaled
from mobilitylab.analysis.finite._sparse import SparseScaled, min_norm_lstsq, rank_null
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import numerical_rank
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms import tilings as T
from mobilitylab.mechanisms.catalogue import build, entries


def _catalogue() -> list[Mechanism]:
    """The catalogue's mechanisms that have a finite model: all but those with 'lines' or 'twists' joints."""
    out = []
    for name in entries():
        m = build(name)
        try:
            LoopModel(m)
        except MechanismError as err:   # refused only for a joint without moved geometry, and said so
            assert any(j.type in ("lines", "twists") for j in m.joints), f"{name}: {err}"
            continue
        out.append(m)
    return out


CATALOGUE = _catalogue()


@pytest.mark.parametrize("motion, D", [("spatial", 6), ("planar", 3), ("spherical", 3)])
def test_batched_group_operations_agree_with_the_scalar_ones(motion, D):
    rng = np.random.default_rng(1)
    S = rng.normal(size=(40, D))
    theta = np.concatenate([rng.normal(size=30), [0.0, 1e-9, -3e-9, 1e-5, np.pi - 1e-6, 3.0, 2e-4, 0.5, 1.0, -2.0]])
    S[-3:, : 3 if motion == "spatial" else 1] = 0.0          # pure translations (spherical: a zero twist)
    assert check_against_scalar(motion, S, theta) < 1e-12


def test_batched_residual_and_sparse_jacobian_agree_with_the_dense_model():
    rng = np.random.default_rng(2)
    mechs = CATALOGUE + [T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, 4, 4, 0.6).vertices)]
    checked = set()
    for m in mechs:
        model = LoopModel(m)
        if model.nrows == 0:
            continue
        dense, sparse = _Scaled(model), SparseScaled(model)
        for size in (0.0, 0.05):
            x = size * rng.normal(size=model.nvars)
            r1, J1 = dense.eval(x)
            r2, J2 = sparse.eval(x)
            assert np.abs(r1 - r2).max() < 1e-12, m.name
            assert np.abs(J1 - J2.J.toarray()).max() < 1e-12, m.name
            # eliminating the body twists of the incidence form gives the same Jacobian
            C, A, nxi = J2.C.toarray(), J2.A.toarray(), J2.nxi
            xi = -np.linalg.solve(C[:, :nxi], C[:, nxi:]) if nxi else np.zeros((0, model.nvars))
            assert np.abs(A[:, :nxi] @ xi + A[:, nxi:] - J1).max() < 1e-12, m.name
        checked.add(m.motion)
    assert checked == {"spatial", "planar", "spherical"}


def _same(m: Mechanism, seed: int = 0) -> tuple:
    d = finite_mobility(m, method="dense", seed=seed)
    s = finite_mobility(m, method="sparse", seed=seed)
    assert (s.mobility, s.verdict, s.instantaneous, s.rank, s.idle) == \
        (d.mobility, d.verdict, d.instantaneous, d.rank, d.idle), m.name
    assert s.evidence["argument"] == d.evidence["argument"], m.name
    return d.verdict, s


def test_both_paths_agree_on_the_catalogue():
    verdicts = {_same(m)[0] for m in CATALOGUE}
    assert {"rigid", "shaky", "mobile", "singular"} <= verdicts


@pytest.mark.parametrize("n", [3, 4, 5, 8])
def test_both_paths_agree_on_folded_patches(n):
    verdict, s = _same(T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, n, n, 0.6).vertices))
    assert (s.mobility, verdict) == (1, "mobile")
    assert set(s.path_ranks) == {s.rank}


def test_both_paths_agree_on_the_flat_patch_through_the_tangent_cone():
    verdict, s = _same(T.patch_mechanism(T.flat_patch(T.DEFAULT_QUAD, 3, 3)), seed=1)
    assert (s.instantaneous, s.mobility, verdict) == (4, 1, "singular")
    assert s.slices[-1].get("tangent_cone") is True


def test_a_shaky_chain_on_the_sparse_path():
    straight = Mechanism([Joint("R", ("frame", "bar1"), point=(0, 0)), Joint("R", ("bar1", "bar2"), point=(1, 0)),
                          Joint("R", ("bar2", "frame"), point=(2, 0))], motion="planar")
    verdict, s = _same(straight)
    assert (s.instantaneous, s.mobility, verdict) == (1, 0, "shaky")


def test_the_bordered_rank_agrees_with_the_svd_and_falls_back_when_the_guess_is_wrong():
    m = T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, 5, 5, 0.6).vertices)
    model = LoopModel(m)
    sm = SparseScaled(model)
    rng = np.random.default_rng(4)
    x = 0.01 * rng.normal(size=model.nvars)              # off the assembled set: generic rank
    for point in (np.zeros(model.nvars), x):
        _, J = sm.eval(point)
        dense = _Scaled(model).eval(point)[1]
        want = numerical_rank(dense, 1e-9)
        for F, how in ((model.nvars - want, "bordered"), (model.nvars - want + 1, "elimination")):
            hint = np.linalg.qr(rng.normal(size=(model.nvars, F)))[0]
            rank, N, used = rank_null(J, hint, 1e-9)
            assert (rank, used) == (want, how)
            assert N.shape == (model.nvars, model.nvars - want)
            assert np.abs(dense @ N).max(initial=0.0) < 1e-8
            assert np.allclose(N.T @ N, np.eye(N.shape[1]))


def test_min_norm_least_squares_matches_the_dense_solution():
    m = T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, 4, 4, 0.6).vertices)
    model = LoopModel(m)
    sm = SparseScaled(model)
    _, J = sm.eval(np.zeros(model.nvars))
    dense = J.J.toarray()
    _, N, _ = rank_null(J, np.linalg.qr(np.random.default_rng(5).normal(size=(model.nvars, 1)))[0], 1e-9)
    s = np.random.default_rng(6).normal(size=model.nrows)
    y = min_norm_lstsq(J, N, s)
    assert np.allclose(y, np.linalg.lstsq(dense, s, rcond=1e-12)[0], atol=1e-9)


def test_an_unknown_method_is_refused():
    with pytest.raises(MechanismError, match="method must be"):
        finite_mobility(build("planar four-bar"), method="fast")
