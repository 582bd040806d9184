"""``_finite_part`` of :mod:`mobilitylab.analysis.finite._decide`: the decision for one loop part (written for the
mutation run of 2026-12-23).

It checks the size limits (``SPARSE_ENTRIES`` for ``method="auto"``, ``MAX_DENSE_ENTRIES`` on the dense and on the
sparse path: each on both sides, with the constant of ``_decide`` made small so that tiny mechanisms cross it, and
the exact "unavailable: ..." messages), the first-order, constant-rank and prestress exits (their evidence and
methods), the note when the scaled rank and the instantaneous analysis disagree, the flexes in joint units and the
instantaneous analysis of a part of a larger mechanism.

The mechanisms (planar, revolute and prismatic joints; the numbers are worked by hand):

* ``three_bars``: bars pinned end to end along the x axis, frame (0, 0) - bar1 - (1, 0) - bar2 - (2, 0) - frame,
  and a third bar from the middle pin (1, 0) to the frame at (3, 0).  4 bodies, 5 joint variables, 2 loops,
  6 loop rows (so ``rows * variables = 30`` Jacobian entries and ``max(variables, rows) = 6``); the middle pin may
  start to move across (one flex), rank 4, two self-stresses; prestress stable: shaky.  With one flex the dense
  path keeps one 1 x 1 second-order form per self-stress (2), the sparse path one per direction of the span of
  the projected forms (a 1 x 1 form spans at most one): that tells the paths apart.
* ``two_bars(eps)``: the first two bars, with the middle pin at (1, eps).  Straight (``eps = 0``) the loop's
  second-order form is ``-1/3`` by hand: the twists ``X_i = (1, 0, -p_i)`` at ``p = 0, 1, 2`` (length scale 1,
  the largest distance of a pin from their centroid (1, 0)), the unit flex ``v = (1, -2, 1) / sqrt 6``, and
  ``sum_{i<j} v_i v_j (p_j - p_i) = (-2 + 2 - 2) / 6``, all in the one translational row that is the self-stress:
  prestress margin ``1/3``.  With ``eps = 1e-4`` the smallest singular value of the loop matrix is about
  ``8.2e-5``: rank 3 (rigid) at the default ``rtol``, rank 2 (one flex) at ``rtol = 1e-3``.  With
  ``eps = 0.5`` a rigid triangle.
* ``change_point_fourbar``: ground 2, crank 1, coupler 2, rocker 1 folded flat: 4 joint variables, 3 rows, two
  flexes (``max(variables, rows) * F * (F + 1) = 4 * 2 * 3 = 24``).
* ``trammel(theta, length)``: sliders on the x and y axes carry the ends ``A = (l cos theta, 0)`` and
  ``B = (0, l sin theta)`` of a bar: one flex, in joint units ``dA = -l sin theta dphi``, ``dB = l cos theta dphi``
  for a turn ``dphi`` of the bar (the same at both pins).
"""

from __future__ import annotations

import numpy as np
import pytest
from finite_mechanisms import change_point_fourbar, dense_message, generic_fourbar, three_bars, two_bars

from mobilitylab.analysis.finite import _decide as decide
from mobilitylab.analysis.finite import _second_order, finite_mobility
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.model import Joint, Mechanism

PRESTRESS = "second order (prestress stable)"
SLICING = "slicing and continuation"


def trammel(theta=0.3, length=6.0):
    A, B = (length * np.cos(theta), 0.0), (0.0, length * np.sin(theta))
    return Mechanism([Joint("P", ("frame", "s1"), axis=(1, 0)), Joint("R", ("s1", "bar"), point=A),
                      Joint("P", ("frame", "s2"), axis=(0, 1)), Joint("R", ("s2", "bar"), point=B)], motion="planar")


def sparse_message(bodies, F, rows, limit):
    return (f"the loop part of {bodies} bodies has {F} first-order motions: its flexes and second-order forms on "
            f"{rows} rows would exceed {limit} numbers")


def assert_unavailable(r, why, instantaneous):
    assert r.mobility is None and r.verdict == f"unavailable: {why}"
    assert r.instantaneous == instantaneous and r.idle == 0
    assert r.evidence == {"argument": "none", "reason": why}


# --------------------------------------------------------------------------- the choice of the path
def forms(r):
    return r.second_order_forms.shape


def test_three_bars_have_two_forms_on_the_dense_path_and_one_on_the_sparse_path():
    d = finite_mobility(three_bars(), method="dense")
    s = finite_mobility(three_bars(), method="sparse")
    for r in (d, s):
        assert (r.instantaneous, r.mobility, r.verdict, r.rank, r.method) == (1, 0, "shaky", 4, PRESTRESS)
    assert forms(d) == (2, 1, 1) and forms(s) == (1, 1, 1)
    # the best stress makes the one 1 x 1 form as large as it can: the norm of the two forms (Cauchy-Schwarz)
    assert d.prestress_margin == pytest.approx(np.linalg.norm(d.second_order_forms), rel=1e-12)
    assert s.prestress_margin == pytest.approx(d.prestress_margin, rel=1e-9)


@pytest.mark.parametrize("limit, shape", [(29, (1, 1, 1)), (30, (2, 1, 1))])
def test_auto_takes_the_sparse_path_above_sparse_entries_jacobian_entries(monkeypatch, limit, shape):
    """30 entries (6 rows times 5 variables): sparse when the limit is 29, dense when it is 30."""
    monkeypatch.setattr(decide, "SPARSE_ENTRIES", limit)
    assert forms(finite_mobility(three_bars())) == shape
    assert forms(finite_mobility(three_bars(), method="auto")) == shape


def test_an_explicit_method_ignores_sparse_entries(monkeypatch):
    monkeypatch.setattr(decide, "SPARSE_ENTRIES", 29)
    assert forms(finite_mobility(three_bars(), method="dense")) == (2, 1, 1)
    monkeypatch.setattr(decide, "SPARSE_ENTRIES", 30)
    assert forms(finite_mobility(three_bars(), method="sparse")) == (1, 1, 1)


@pytest.mark.parametrize("limit, shape", [(29, (1, 1, 1)), (30, (2, 1, 1))])
def test_finite_part_called_without_a_method_chooses_by_size(monkeypatch, limit, shape):
    monkeypatch.setattr(decide, "SPARSE_ENTRIES", limit)
    r = decide._finite_part(three_bars(), None, 0, rtol=1e-9, step=0.02, samples=3, path_steps=4, seed=0)
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, "shaky") and forms(r) == shape


# --------------------------------------------------------------------------- MAX_DENSE_ENTRIES, dense path
def test_dense_path_is_unavailable_above_max_dense_entries(monkeypatch):
    """``max(5, 6) * 5 = 30`` numbers: unavailable with the limit 29."""
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", 29)
    for method in ("dense", "auto"):
        r = finite_mobility(three_bars(), method=method)
        assert_unavailable(r, dense_message(4, 5, 6, 29), 1)
        assert r.rank is None and r.method == "" and r.notes == [] and r.path_ranks == []


def test_dense_path_is_available_at_max_dense_entries(monkeypatch):
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", 30)
    r = finite_mobility(three_bars(), method="dense")
    assert (r.mobility, r.verdict, r.method) == (0, "shaky", PRESTRESS) and forms(r) == (2, 1, 1)


def test_the_dense_limit_does_not_apply_to_the_sparse_path(monkeypatch):
    """The sparse path needs only ``6 * 1 * 2 = 12`` dense numbers: available with the limit 29."""
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", 29)
    r = finite_mobility(three_bars(), method="sparse")
    assert (r.mobility, r.verdict, r.method) == (0, "shaky", PRESTRESS) and forms(r) == (1, 1, 1)


@pytest.mark.parametrize("method, why", [("dense", dense_message(4, 5, 6, 29)),
                                         ("sparse", sparse_message(4, 1, 6, 11))])
def test_unavailable_part_keeps_the_idle_freedoms_given(monkeypatch, method, why):
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", 29 if method == "dense" else 11)
    r = decide._finite_part(three_bars(), 1, 2, rtol=1e-9, step=0.02, samples=3, path_steps=4, seed=0,
                            method=method)
    assert (r.mobility, r.idle, r.instantaneous, r.verdict) == (None, 2, 1, f"unavailable: {why}")


# --------------------------------------------------------------------------- MAX_DENSE_ENTRIES, sparse path
@pytest.mark.parametrize("limit, available", [(11, False), (12, True)])
def test_sparse_path_limit_with_one_flex(monkeypatch, limit, available):
    """One flex on ``max(5, 6) = 6`` rows: ``6 * 1 * 2 = 12`` numbers."""
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", limit)
    r = finite_mobility(three_bars(), method="sparse")
    if available:
        assert (r.mobility, r.verdict, r.method) == (0, "shaky", PRESTRESS)
    else:
        assert_unavailable(r, sparse_message(4, 1, 6, 11), 1)
        assert r.rank is None and r.method == "" and r.notes == []


@pytest.mark.parametrize("limit, available", [(23, False), (24, True)])
def test_sparse_path_limit_with_two_flexes(monkeypatch, limit, available):
    """Two flexes on ``max(4, 3) = 4`` rows: ``4 * 2 * 3 = 24`` numbers."""
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", limit)
    r = finite_mobility(change_point_fourbar(), method="sparse", path_steps=1)
    if available:
        assert (r.instantaneous, r.mobility, r.verdict) == (2, 1, "singular")
    else:
        assert_unavailable(r, sparse_message(4, 2, 4, 23), 2)


def test_sparse_path_counts_at_least_one_flex(monkeypatch):
    """A rigid triangle (no flex) on the sparse path still needs ``max(3, 3) * 1 * 2 = 6`` numbers."""
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", 5)
    assert_unavailable(finite_mobility(two_bars(0.5), method="sparse"), sparse_message(3, 1, 3, 5), 0)
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", 6)
    r = finite_mobility(two_bars(0.5), method="sparse")
    assert (r.mobility, r.verdict, r.method) == (0, "rigid", "first order")


# --------------------------------------------------------------------------- the first-order and regular exits
def test_rigid_triangle_is_rigid_at_first_order():
    r = finite_mobility(two_bars(0.5))
    assert (r.instantaneous, r.mobility, r.verdict, r.rank, r.method) == (0, 0, "rigid", 3, "first order")
    assert r.evidence == {"argument": "first order", "rank": 3, "variables": 3}
    assert r.notes == [] and r.path_ranks == [3] and r.flexes.shape == (3, 0)


def test_a_disagreeing_instantaneous_analysis_is_noted():
    """The bent bars with the instantaneous analysis of ``rtol = 1e-3`` (one flex) handed to the default
    ``rtol`` (rank 3): the scaled rank decides, and the note gives both numbers."""
    m = two_bars(1e-4)
    r = finite_mobility(m, instantaneous=instantaneous_mobility(m, rtol=1e-3))
    assert (r.instantaneous, r.mobility, r.verdict, r.rank, r.method) == (1, 0, "rigid", 3, "first order")
    assert r.notes == ["with slides measured in length scales the rank gives mobility 0, the instantaneous "
                       "analysis 1"]
    assert r.evidence == {"argument": "first order", "rank": 3, "variables": 3}


def test_generic_fourbar_is_regular_with_the_step_given():
    r = finite_mobility(generic_fourbar(), step=0.03)
    assert (r.instantaneous, r.mobility, r.verdict, r.rank, r.method) == (1, 1, "mobile", 3, "regular")
    assert r.evidence == {"argument": "constant rank (implicit function theorem)", "rank": 3, "equations": 3,
                          "variables": 4}
    assert r.step == 0.03 and r.notes == [] and r.path_ranks == [3]


def test_rod_between_two_balls_spinning_alone_is_rigid_with_constant_rank():
    """A rod on two balls closes a loop with a revolute: 7 variables, 6 rows, rank 6; the one flex is the rod's
    idle spin."""
    m = Mechanism([Joint("S", ("frame", "rod"), point=(0, 0, 0)), Joint("S", ("rod", "b"), point=(1, 2, 0.5)),
                   Joint("R", ("b", "frame"), point=(2, 0, 0), axis=(0.3, 0.2, 1))])
    r = finite_mobility(m)
    assert (r.instantaneous, r.idle, r.mobility, r.verdict, r.rank, r.method) == (1, 1, 1, "rigid", 6, "regular")
    assert r.evidence == {"argument": "first order (idle freedoms only; constant rank)", "rank": 6, "equations": 6,
                          "variables": 7}


def test_flexes_are_in_joint_units():
    """The trammel of length 6 (length scale 3: the pins are 3 from their centroid): per unit turn of the bar the
    sliders move ``6 sin 0.3`` and ``6 cos 0.3``, the two turns are equal."""
    r = finite_mobility(trammel(0.3, 6.0))
    assert (r.mobility, r.verdict, r.method) == (1, "mobile", "regular")
    f = r.flexes[:, 0]
    assert r.flexes.shape == (4, 1) and np.linalg.norm(f) > 0.1
    assert abs(f[0] / f[1]) == pytest.approx(6 * np.sin(0.3), rel=1e-9)
    assert abs(f[2] / f[1]) == pytest.approx(6 * np.cos(0.3), rel=1e-9)
    assert abs(f[3]) == pytest.approx(abs(f[1]), rel=1e-9)


# --------------------------------------------------------------------------- the prestress exit
def test_straight_bars_are_prestress_stable_with_the_hand_worked_margin():
    r = finite_mobility(two_bars())
    assert (r.instantaneous, r.mobility, r.verdict, r.rank, r.method) == (1, 0, "shaky", 2, PRESTRESS)
    assert r.prestress_margin == pytest.approx(1 / 3, rel=1e-12)
    assert set(r.evidence) == {"argument", "stress", "smallest_eigenvalue"}
    assert r.evidence["argument"] == "prestress stability" and r.evidence["stress"] in ([1.0], [-1.0])
    assert r.evidence["smallest_eigenvalue"] == pytest.approx(1 / 3, rel=1e-12)
    assert r.path_ranks == [2] and r.notes == [] and r.slices == []


def test_prestress_stress_is_the_unit_stress_along_the_forms_rounded_to_12_decimals():
    """Two self-stresses, one 1 x 1 form each: the best unit stress points along the two forms."""
    r = finite_mobility(three_bars(), method="dense")
    q = r.second_order_forms[:, 0, 0]
    w = np.array(r.evidence["stress"])
    assert w.shape == (2,) and np.allclose(w, q / np.linalg.norm(q), rtol=0, atol=1e-6)
    assert min(abs(w)) > 0.1                                # neither coordinate rounds to a whole number
    assert np.array_equal(w, np.round(w, 12))
    assert np.allclose(w * 1e12, np.round(w * 1e12), rtol=0, atol=1e-3)
    assert r.evidence["smallest_eigenvalue"] == pytest.approx(float(w @ q), rel=1e-10)


def fixed_prestress(monkeypatch, margin, w=(0.6, 0.8)):
    monkeypatch.setattr(_second_order, "_prestress", lambda Qs, rng: (margin, np.array(w)))


@pytest.mark.parametrize("rtol, margin, stable", [
    (1e-10, 2e-9, False),        # above 10 rtol, below 1e-8
    (1e-10, 1e-8, False),        # at the threshold 1e-8
    (1e-10, 1.1e-8, True),
    (1e-8, 5e-8, False),         # above 1e-8, below 10 rtol
    (1e-8, 1.1e-7, True),
])
def test_prestress_threshold_is_the_larger_of_1e_8_and_ten_rtol(monkeypatch, rtol, margin, stable):
    fixed_prestress(monkeypatch, margin)
    r = finite_mobility(three_bars(), rtol=rtol, method="dense", path_steps=1)
    assert (r.mobility, r.verdict, r.prestress_margin) == (0, "shaky", margin)
    if stable:
        assert r.method == PRESTRESS
        assert r.evidence == {"argument": "prestress stability", "stress": [0.6, 0.8], "smallest_eigenvalue": margin}
        assert r.slices == []
    else:
        assert r.method == SLICING and r.evidence["argument"] != "prestress stability" and len(r.slices) >= 3


def test_rounded_stress_in_the_evidence(monkeypatch):
    fixed_prestress(monkeypatch, 0.25, (0.12345678901234567, -0.9923501234567891))
    r = finite_mobility(three_bars(), method="dense")
    assert r.evidence["stress"] == [0.123456789012, -0.992350123457]
    assert type(r.evidence["smallest_eigenvalue"]) is float


# --------------------------------------------------------------------------- a part of a larger mechanism
def test_a_loop_part_gets_its_instantaneous_analysis_at_the_rtol_given():
    """The bent bars beside a bar on the frame (a joint on no loop): at ``rtol = 1e-3`` the part has one flex
    (prestress stable) and the whole two; at the default ``rtol`` the part would be rigid."""
    r = finite_mobility(two_bars(1e-4, arm=True), rtol=1e-3)
    assert (r.instantaneous, r.mobility, r.verdict) == (2, 1, "singular")
    assert r.notes == ["1 freedom(s) of joints on no loop (a tree part) add to 1 loop part(s) analysed one by one"]
    (part,) = r.evidence["parts"]
    assert part["argument"] == "prestress stability" and part["finite"] == 0


def test_a_loop_part_computes_no_self_stresses_for_its_instantaneous_analysis(monkeypatch):
    """Only the part's mobility is needed: its self-stresses (hundreds on a folded patch) are not computed."""
    calls = []
    real = decide.instantaneous_mobility

    def spy(mechanism, **kw):
        calls.append(kw)
        return real(mechanism, **kw)
    monkeypatch.setattr(decide, "instantaneous_mobility", spy)
    r = finite_mobility(two_bars(1e-4, arm=True), rtol=1e-3)
    assert (r.instantaneous, r.mobility) == (2, 1)
    assert calls == [{"rtol": 1e-3, "self_stress": False}, {"rtol": 1e-3, "self_stress": False}]
