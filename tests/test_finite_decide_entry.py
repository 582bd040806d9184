"""``finite_mobility`` itself (the entry of :mod:`mobilitylab.analysis.finite._decide`, written for the mutation
run of 2026-12-23): what it hands to the instantaneous analysis and to the loop parts, the "unavailable" answer of
joints without a finite motion (its notes, evidence and idle freedoms), and how the results of several loop parts
and the joints on no loop are combined (sums, verdict, evidence, an unavailable part).

The mechanisms (numbers worked by hand):

* ``generic_fourbar`` (planar, ground (0, 0)-(3, 0), crank to (0, 1), coupler to (2, 1.5)): one flex, rank 3 =
  rows, regular: mobile 1.  With ``arm`` a bar pinned to the frame alone: a joint on no loop adds 1, mobile 2.
* ``rssr`` (spatial, R at the origin about z, balls at (1, 0, 0) and (2, 2, 1), R at (3, 0, 0) about y): 8 joint
  variables, 6 rows, rank 6 (regular), mobility 2 of which 1 idle (the rod between the balls spins).  With
  ``four_r``, a spatial 4R loop of parallel axes (4 variables, 6 rows, rank 3, mobility 1) hung from the rocker by
  an R joint on no loop: two loop parts and 1 free freedom, mobility 2 + 1 + 1 = 4, idle 1.
* ``two_bars(eps)`` (planar): bars pinned end to end between (0, 0) and (2, 0), middle pin at (1, eps); with
  ``eps = 1e-4`` rank 3 (rigid) at the default ``rtol``, one flex at ``rtol = 1e-3``.
* ``three_bars`` (planar): with one flex the dense path keeps 2 second-order forms (one per self-stress), the
  sparse path 1 (the span of the projected 1 x 1 forms).
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
from finite_mechanisms import dense_message, generic_fourbar, osculating_trammel, three_bars, two_bars

from mobilitylab.analysis.finite import _decide as decide
from mobilitylab.analysis.finite import finite_mobility
from mobilitylab.analysis.finite._decide import FiniteResult
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build

LINES = "'lines' (point contact) joints; their finite motion depends on the contact surfaces, which the mechanism " \
        "does not give"
TWISTS = "'twists' joints state first-order freedoms only; their finite motion is not given (describe the joint by " \
         "its type, for example R, P, U or S)"
RODS = "model rods with two ball joints as bodies instead"
REGULAR = "constant rank (implicit function theorem)"
MESSAGE = "method must be 'auto', 'dense' or 'sparse', got {!r}"


def tree_note(free, parts):
    return f"{free} freedom(s) of joints on no loop (a tree part) add to {parts} loop part(s) analysed one by one"


def rssr(*extra):
    return Mechanism([Joint("R", ("frame", "crank"), point=(0, 0, 0), axis=(0, 0, 1)),
                      Joint("S", ("crank", "rod"), point=(1, 0, 0)),
                      Joint("S", ("rod", "rocker"), point=(2, 2, 1)),
                      Joint("R", ("rocker", "frame"), point=(3, 0, 0), axis=(0, 1, 0)), *extra], motion="spatial")


def four_r():
    """A 4R loop of parallel axes (z) hung from the rssr's rocker by an R joint about x (on no loop)."""
    P = [(5, 0, 0), (5, 1, 0), (7, 1.5, 0), (8, 0, 0)]
    names = ("c1", "c2", "c3", "c4")
    return [Joint("R", ("rocker", "c1"), point=(4, 0, 0), axis=(1, 0, 0)),
            *(Joint("R", (names[i], names[(i + 1) % 4]), point=P[i], axis=(0, 0, 1)) for i in range(4))]


def spy_on(monkeypatch, name):
    """Record the keyword arguments of every call of ``_decide.<name>`` (the real function still answers)."""
    calls = []
    real = getattr(decide, name)

    def spy(*args, **kw):
        calls.append(kw)
        return real(*args, **kw)
    monkeypatch.setattr(decide, name, spy)
    return calls


# --------------------------------------------------------------------------- the arguments
@pytest.mark.parametrize("method", ["fast", "Dense", None])
def test_an_unknown_method_is_refused_naming_it(method):
    with pytest.raises(MechanismError, match=f"^{re.escape(MESSAGE.format(method))}$"):
        finite_mobility(generic_fourbar(), method=method)


# --------------------------------------------------------------------------- what is handed on
def test_defaults_handed_to_the_loop_part_are_the_documented_ones(monkeypatch):
    calls = spy_on(monkeypatch, "_finite_part")
    r = finite_mobility(generic_fourbar())
    assert (r.mobility, r.verdict) == (1, "mobile")
    assert calls == [{"rtol": 1e-9, "step": 0.02, "samples": 3, "path_steps": 4, "seed": 0, "method": "auto"}]


def test_arguments_given_are_handed_to_every_loop_part(monkeypatch):
    calls = spy_on(monkeypatch, "_finite_part")
    r = finite_mobility(rssr(*four_r()), rtol=1e-8, step=0.03, samples=2, path_steps=1, seed=7, method="dense")
    assert (r.mobility, r.verdict) == (4, "mobile")
    assert calls == [{"rtol": 1e-8, "step": 0.03, "samples": 2, "path_steps": 1, "seed": 7, "method": "dense"}] * 2


def test_the_instantaneous_analysis_is_asked_for_the_mobility_only_at_the_rtol_given(monkeypatch):
    calls = spy_on(monkeypatch, "instantaneous_mobility")
    r = finite_mobility(generic_fourbar(), rtol=1e-7)
    assert (r.instantaneous, r.mobility) == (1, 1)
    assert calls == [{"rtol": 1e-7, "self_stress": False}]
    assert calls[0]["self_stress"] is False


def test_the_rtol_given_decides_the_instantaneous_mobility():
    """Bent by 1e-4 the two bars are rigid at the default ``rtol`` but have a flex at ``rtol = 1e-3``."""
    assert finite_mobility(two_bars(1e-4), rtol=1e-3).instantaneous == 1
    assert finite_mobility(two_bars(1e-4)).instantaneous == 0


def test_an_instantaneous_analysis_given_is_used_and_not_computed_again(monkeypatch):
    """The analysis at ``rtol = 1e-3`` (one flex) given to a run at the default ``rtol`` (where the scaled rank
    finds none): the result reports the mobility given, notes the disagreement, and no analysis is run."""
    given = instantaneous_mobility(two_bars(1e-4), rtol=1e-3)
    assert given.mobility == 1
    calls = spy_on(monkeypatch, "instantaneous_mobility")
    r = finite_mobility(two_bars(1e-4), instantaneous=given)
    assert calls == []
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, "rigid")
    assert r.notes == ["with slides measured in length scales the rank gives mobility 0, the instantaneous analysis 1"]


@pytest.mark.parametrize("method, forms", [("sparse", 1), ("dense", 2)])
def test_the_method_given_is_the_path_taken(method, forms):
    """Three bars (30 Jacobian entries, so ``auto`` is dense): two forms on the dense path, one on the sparse."""
    r = finite_mobility(three_bars(), method=method)
    assert (r.mobility, r.verdict) == (0, "shaky")
    assert r.second_order_forms.shape == (forms, 1, 1)


# --------------------------------------------------------------------------- joints without a finite motion
def test_point_contacts_are_unavailable_with_the_advice_and_the_reason():
    r = finite_mobility(build("five-point contact"))
    assert (r.mobility, r.verdict, r.instantaneous, r.idle) == (None, f"unavailable: {LINES}", 1, 0)
    assert r.notes == [RODS]
    assert r.evidence == {"argument": "none", "reason": LINES}


def test_twists_joints_are_unavailable_with_no_notes_and_the_idle_freedoms_kept():
    """The rssr (mobility 2, one idle spin of the rod) with a bar hung from the frame by a one-twist joint: 3
    instantaneous freedoms, 1 idle; no point contact, so no advice about rods."""
    m = rssr(Joint("twists", ("frame", "arm"), twists=[[0, 0, 1, 0, 0, 0]]))
    r = finite_mobility(m)
    assert (r.mobility, r.verdict, r.instantaneous, r.idle) == (None, f"unavailable: {TWISTS}", 3, 1)
    assert r.notes == []
    assert r.evidence == {"argument": "none", "reason": TWISTS}
    assert r.mobility_without_idle is None


# --------------------------------------------------------------------------- combining the loop parts
def test_two_loop_parts_and_a_free_joint_add_up():
    """2 (rssr, regular) + 1 (4R, traced arc) + 1 (the R joint on no loop) = 4; ranks 6 and 3: the rssr's rank
    once, the 4R loop's at the start, at the confirmed slice and at the 4 continuation steps."""
    r = finite_mobility(rssr(*four_r()))
    assert (r.mobility, r.instantaneous, r.idle, r.verdict, r.rank) == (4, 4, 1, "mobile", 9)
    assert (r.method, r.evidence["argument"], r.evidence["free_joint_freedoms"]) == ("loop parts",) * 2 + (1,)
    assert [(p["argument"], p["bodies"], p["finite"]) for p in r.evidence["parts"]] == \
        [(REGULAR, 4, 2), ("traced arc", 4, 1)]
    assert r.notes == [tree_note(1, 2)]
    assert r.path_ranks == [6, 3, 3, 3, 3, 3, 3]


def test_idle_freedoms_of_the_whole_enter_the_combined_verdict_only():
    """rssr and an arm on the frame: 2 + 1 = 3 freedoms, 1 idle, constant ranks: mobile (2 without idle).  The
    part itself is analysed without idle freedoms (its own verdict is mobile with 2)."""
    r = finite_mobility(rssr(Joint("R", ("frame", "arm"), point=(0, 5, 0), axis=(1, 0, 0))))
    assert (r.mobility, r.instantaneous, r.idle, r.verdict) == (3, 3, 1, "mobile")
    assert r.mobility_without_idle == 2


def test_a_loop_part_is_analysed_without_the_idle_freedoms_of_the_whole():
    """The four-bar beside an arm: its one flex is a real motion of the part (regular, not idle-only)."""
    r = finite_mobility(generic_fourbar(arm=True))
    assert (r.mobility, r.instantaneous, r.verdict) == (2, 2, "mobile")
    (part,) = r.evidence["parts"]
    assert (part["argument"], part["finite"], part["bodies"]) == (REGULAR, 1, 4)


def test_idle_freedoms_given_can_make_the_combination_rigid():
    """The idle count is the instantaneous analysis's: told that both freedoms of the four-bar with an arm are
    idle, no freedom is left: rigid (``F - idle = 0``)."""
    inst = instantaneous_mobility(generic_fourbar(arm=True), self_stress=False)
    assert (inst.mobility, inst.idle) == (2, 0)
    r = finite_mobility(generic_fourbar(arm=True), instantaneous=dataclasses.replace(inst, idle=2))
    assert (r.mobility, r.idle, r.verdict) == (2, 2, "rigid")
    r = finite_mobility(generic_fourbar(arm=True), instantaneous=dataclasses.replace(inst, idle=1))
    assert (r.mobility, r.idle, r.verdict) == (2, 1, "mobile")


def fake_parts(monkeypatch, *results):
    """``_finite_part`` answering the given results, one per loop part in order."""
    given = iter(results)
    monkeypatch.setattr(decide, "_finite_part", lambda *a, **kw: next(given))


@pytest.mark.parametrize("ranks, verdict", [([3, 2, 2], "singular"), ([3, 3, 3], "mobile")])
def test_a_rank_change_in_a_part_makes_the_whole_singular(monkeypatch, ranks, verdict):
    """A part reporting its full mobility (1 of 1) but a rank change along its path: the combination (1 + 1 of
    1 + 1) is singular; with constant ranks mobile."""
    fake_parts(monkeypatch, FiniteResult(1, "singular", 1, rank=3, path_ranks=ranks))
    r = finite_mobility(generic_fourbar(arm=True))
    assert (r.mobility, r.instantaneous, r.verdict, r.path_ranks) == (2, 2, verdict, ranks)


def unavailable_part(why, instantaneous, notes=()):
    return FiniteResult(None, f"unavailable: {why}", instantaneous, evidence={"argument": "none", "reason": why},
                        notes=list(notes))


def test_an_unavailable_part_keeps_its_notes(monkeypatch):
    fake_parts(monkeypatch, unavailable_part("too big", 1, ["a note of the part"]))
    r = finite_mobility(generic_fourbar(arm=True))
    assert (r.mobility, r.verdict, r.instantaneous) == (None, "unavailable: too big", 2)
    assert r.notes == ["a note of the part"]


@pytest.mark.parametrize("limit", [40, 20])
def test_an_unavailable_loop_part_makes_the_whole_unavailable(monkeypatch, limit):
    """The rssr needs ``8 * 8 = 64`` dense numbers, the 4R loop ``6 * 4 = 24``: with the limit 40 the rssr (the
    first part) is unavailable, with 20 both are (the first one answers).  The whole keeps its instantaneous
    mobility 4 and idle freedom 1, and takes the part's reason, evidence and (no) notes."""
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", limit)
    why = dense_message(4, 8, 6, limit)
    r = finite_mobility(rssr(*four_r()))
    assert (r.mobility, r.verdict, r.instantaneous, r.idle) == (None, f"unavailable: {why}", 4, 1)
    assert r.evidence == {"argument": "none", "reason": why}
    assert r.notes == [] and r.path_ranks == [] and r.rank is None


def test_the_unavailable_part_answers_even_when_it_is_not_the_first(monkeypatch):
    """With the limit 40 and the 4R loop first (its 24 numbers pass), the rssr (second) is unavailable."""
    monkeypatch.setattr(decide, "MAX_DENSE_ENTRIES", 40)
    m = Mechanism([*four_r()[1:], four_r()[0], *rssr().joints], motion="spatial")
    parts, free = decide._loop_parts(m)
    assert [p.sum_f for p in parts] == [4, 8] and free == 1
    r = finite_mobility(m)
    why = dense_message(4, 8, 6, 40)
    assert (r.mobility, r.verdict, r.idle) == (None, f"unavailable: {why}", 1)
    assert r.evidence == {"argument": "none", "reason": why}
    assert np.isclose(r.instantaneous, 4)


def change_point_fourbar(names, dx):
    """Ground 2, crank 1, coupler 2, rocker 1 folded flat along the x axis from ``(dx, 0)``: two flexes, two
    one-dimensional branches cross: finite mobility 1, singular."""
    P = [(dx, 0), (dx + 1, 0), (dx + 3, 0), (dx + 2, 0)]
    return [Joint("R", (names[i], names[(i + 1) % 4]), point=P[i]) for i in range(4)]


def test_the_branches_of_singular_parts_are_gathered_in_part_order():
    """Two folded change-point four-bars joined by a bar on no loop: 1 + 1 + 1 = 3 of 2 + 2 + 1 = 5, singular;
    each part found one branch on a slice of dimension 1 at the distance h = 0.02, and the whole lists both."""
    m = Mechanism([*change_point_fourbar(("frame", "crank", "coupler", "rocker"), 0.0),
                   Joint("R", ("rocker", "k0"), point=(5, 1)),
                   *change_point_fourbar(("k0", "k1", "k2", "k3"), 10.0)], motion="planar")
    r = finite_mobility(m)
    assert (r.mobility, r.instantaneous, r.verdict) == (3, 5, "singular")
    assert r.path_ranks == [2, 3, 2, 3]
    first, second = (p["branches"] for p in r.evidence["parts"])
    assert len(first) == len(second) == 1
    assert r.evidence["branches"] == first + second
    for b in r.evidence["branches"]:
        assert (b["k"], b["found"]) == (1, True) and abs(b["distance"] - 0.02) < 1e-4 and b["residual"] < 1e-12


def test_no_branches_are_listed_when_no_part_is_singular():
    r = finite_mobility(rssr(*four_r()))
    assert r.verdict == "mobile" and "branches" not in r.evidence
    assert all("branches" not in p for p in r.evidence["parts"])


def test_a_tree_is_its_free_freedoms_with_no_loop_parts():
    """Two bars hung one from the other from the frame: no loop, 1 + 1 = 2 freedoms, rank 0, mobile."""
    m = Mechanism([Joint("R", ("frame", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0))], motion="planar")
    r = finite_mobility(m)
    assert (r.mobility, r.instantaneous, r.verdict, r.rank, r.method) == (2, 2, "mobile", 0, "no loops")
    assert r.evidence == {"argument": "no loops", "free_joint_freedoms": 2, "parts": []}
    assert r.notes == [tree_note(2, 0)] and r.path_ranks == []


def test_the_notes_of_the_parts_follow_the_note_on_the_tree():
    """The shaky osculating trammel (0 of 1) with an arm (1 of 1): 1 of 2, singular; the part's note on its one
    second-order flex direction, tried with both signs, comes after the note on the joint on no loop."""
    r = finite_mobility(osculating_trammel(arm=(3, 3)))
    assert (r.mobility, r.instantaneous, r.verdict, r.rank, r.path_ranks) == (1, 2, "singular", 5, [5])
    assert r.notes == [tree_note(1, 1), "1 second-order flex direction(s) found; 2 tried, none extends to a curve of "
                                        "assembled configurations"]
    (part,) = r.evidence["parts"]
    assert (part["finite"], part["bodies"], part["slices"]) == (0, 5, 5)
