"""``finite_motion``'s defaults and refusals, each pinned by a literal (written for the survivors of the full
mutation run of ``analysis/finite/_motion.py`` on 2026-12-23)."""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.analysis.finite import finite_motion
from mobilitylab.analysis.finite._model import LoopModel
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


def test_default_path_has_twenty_steps_of_the_default_length():
    path = finite_motion(build("planar four-bar"))
    assert len(path) == 21 and path.stopped is None and path.step == 0.05
    assert path.distance() == pytest.approx(20 * 0.05, rel=1e-3)


def test_default_direction_is_signed_so_its_largest_entry_is_positive_when_the_flex_comes_out_negative():
    # the spherical four-bar's first flex, as the SVD returns it, has a negative largest entry (all four joint
    # variables are angles, so the dimensionless direction is the joint-variable one)
    m = build("spherical four-bar")
    assert LoopModel(m).var_scale.tolist() == [1.0, 1.0, 1.0, 1.0]
    first = finite_motion(m, steps=1, step=0.05).q[1]
    assert first[np.argmax(np.abs(first))] > 0
    assert np.linalg.norm(first) == pytest.approx(0.05, rel=1e-2)


def test_rigid_path_keeps_its_loop_model():
    tri = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
                     Joint("R", ("b", "f"), point=(0, 1))], motion="planar")
    rigid = finite_motion(tri)
    assert rigid.stopped == "no first-order motion (rigid)"
    assert rigid.labels == ["joint #1", "joint #2", "joint #3"]
    assert rigid.mechanism(0).n == tri.n


def test_wrong_direction_shape_names_every_joint_variable():
    with pytest.raises(MechanismError) as err:
        finite_motion(build("planar four-bar"), direction=[1, 0])
    assert str(err.value) == ("direction must have 4 joint variables (joint 'A' (#1), joint 'B' (#2), "
                              "joint 'C' (#3), joint 'D' (#4)), got shape (2,)")


def test_projection_cut_off_is_absolute_below_a_unit_direction():
    # |d| < 1: a direction is refused when its projection onto the flexes is below 1e-9 (not 1e-9 |d|, not 2e-9)
    m = build("planar four-bar")
    flex = np.linalg.svd(LoopModel(m).jacobian(np.zeros(4)))[2][3]
    assert len(finite_motion(m, steps=1, step=0.05, direction=1.5e-9 * flex)) == 2
    with pytest.raises(MechanismError, match="projection onto the flexes is zero"):
        finite_motion(m, steps=1, step=0.05, direction=0.9e-9 * flex)
