"""Tests of mobilitylab.analysis.finite._model (LoopModel) against hand computations and finite differences."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mobilitylab.analysis.finite import LoopModel
from mobilitylab.analysis.finite._model import _brackets
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


# --------------------------------------------------------------------------- mechanisms built here
def spatial_loop() -> Mechanism:
    """A C-S-R-P loop: a turn-and-slide, a ball, a turn about z and a slide along x (7 variables)."""
    return Mechanism([Joint("C", ("g", "a"), name="A", point=(0, 0, 0), axis=(1, 0, 0)),
                      Joint("S", ("a", "b"), name="B", point=(1, 0, 0)),
                      Joint("R", ("b", "c"), name="C", point=(1, 1, 0), axis=(0, 0, 1)),
                      Joint("P", ("c", "g"), name="D", axis=(1, 0, 0))])


CENTER = np.array([1.0, -0.5, 2.0])
U1 = np.array([0.0, 0.6, 0.8])
U3 = np.array([0.6, 0.0, 0.8])
U4 = np.array([0.0, 0.0, 1.0])
BALL = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def off_centre_spherical() -> Mechanism:
    """A spherical loop about CENTER (not the origin): R, a three-row twists joint (a ball), R, R; held at b2,
    with an explicit body order and a name (none of them the defaults)."""
    return Mechanism([Joint("R", ("b0", "b1"), axis=U1, point=CENTER + 1.5 * U1),
                      Joint("twists", ("b1", "b2"), twists=BALL),
                      Joint("R", ("b2", "b3"), axis=U3),
                      Joint("R", ("b3", "b0"), axis=U4, point=CENTER - 2.0 * U4)],
                     motion="spherical", ground="b2", name="off-centre spherical loop", center=CENTER,
                     bodies=["b3", "b2", "b1", "b0"])


def planar_turn(point, angle):
    """The planar displacement turning by ``angle`` about ``point`` (3 x 3 homogeneous), by hand."""
    c, s = np.cos(angle), np.sin(angle)
    x, y = point
    return np.array([[c, -s, x - c * x + s * y], [s, c, y - s * x - c * y], [0.0, 0.0, 1.0]])


# --------------------------------------------------------------------------- construction
def test_missing_geometry_names_the_first_joint_without_it():
    m = Mechanism([Joint("R", ("a", "b"), point=(0, 0)), Joint("R", ("b", "c")), Joint("R", ("c", "a"))],
                  motion="planar")
    with pytest.raises(MechanismError, match=r"^finite mobility needs the geometry of every joint; "
                                             r"joint #2 has none$"):
        LoopModel(m)


def test_labels_number_the_freedoms_of_multi_freedom_joints_from_one():
    assert LoopModel(spatial_loop()).labels == ["joint 'A' (#1) [1]", "joint 'A' (#1) [2]",
                                                "joint 'B' (#2) [1]", "joint 'B' (#2) [2]", "joint 'B' (#2) [3]",
                                                "joint 'C' (#3)", "joint 'D' (#4)"]


def test_slides_are_scaled_by_the_length_scale_and_turns_are_not():
    """Points (0,0,0), (1,0,0), (1,1,0): centroid (2/3, 1/3, 0), farthest at sqrt(5)/3."""
    model = LoopModel(spatial_loop())
    L = np.sqrt(5) / 3
    assert model.length == pytest.approx(L, rel=1e-14)
    # C: turn about x, slide along x; S: three turns; R about z; P along x
    assert np.allclose(model.var_scale, [1, L, 1, 1, 1, 1, L], rtol=1e-14, atol=0)


def test_wrong_number_of_variables_is_named_in_the_error():
    model = LoopModel(build("planar four-bar"))
    with pytest.raises(MechanismError, match=r"^expected 4 joint variables, got shape \(3,\)$"):
        model.residual([0.1, 0.2, 0.3])


# --------------------------------------------------------------------------- evaluation
def test_every_joint_pose_of_the_planar_four_bar_is_its_turn_about_its_pin():
    m = build("planar four-bar")
    model = LoopModel(m)
    q = np.array([0.3, -0.2, 0.5, 0.7])
    _, J, _, joints = model._evaluate(q, jacobian=False)
    assert J is None                                   # no Jacobian is built when none is asked for
    assert sorted(joints) == [0, 1, 2, 3]              # tree joints and the chord
    for k, joint in enumerate(m.joints):
        G, Z = joints[k]
        assert np.allclose(G, planar_turn(joint.point, q[k]), atol=1e-14), k
        x, y = joint.point
        assert np.allclose(Z[:, 0], [1.0, y, -x], atol=1e-14)


def test_poses_of_the_planar_four_bar_follow_its_spanning_tree():
    """Tree: crank and rocker on the frame (A, D), coupler on the crank (B); D is (rocker, frame)."""
    m = build("planar four-bar")
    model = LoopModel(m)
    q = [0.3, -0.2, 0.5, 0.7]
    T = model.poses(q)
    A, B, _, D = (j.point for j in m.joints)
    assert np.allclose(T["frame"], np.eye(3))
    assert np.allclose(T["crank"], planar_turn(A, 0.3), atol=1e-14)
    assert np.allclose(T["coupler"], planar_turn(A, 0.3) @ planar_turn(B, -0.2), atol=1e-14)
    assert np.allclose(T["rocker"], planar_turn(D, -0.7), atol=1e-14)


def test_a_tree_has_no_loop_rows_and_no_second_order_forms():
    model = LoopModel(build("serial arm (tree)"))
    assert model.nrows == 0
    assert model.residual(np.full(model.nvars, 0.2)).shape == (0,)
    assert model.second_order_forms(np.eye(model.nvars)[:, :2]).shape == (0, 2, 2)
    assert model.second_derivative(np.ones(model.nvars)).shape == (0,)


def test_second_order_forms_on_no_directions_are_empty():
    """A mechanism with no first-order flex gives a subspace of dimension 0: forms of shape (nrows, 0, 0)."""
    model = LoopModel(build("planar four-bar"))
    S = model.second_order_forms(np.zeros((model.nvars, 0)))
    assert S.shape == (3, 0, 0)


# --------------------------------------------------------------------------- brackets and second derivatives
def test_brackets_by_hand():
    e1, e2, e3 = np.eye(3)
    assert np.array_equal(_brackets("spherical", e1, e2), e3)
    assert np.array_equal(_brackets("spherical", np.array([1.0, 2, 3]), np.array([4.0, 5, 6])), [-3.0, 6, -3])
    # spatial: [(w1, v1), (w2, v2)] = (w1 x w2, w1 x v2 - w2 x v1)
    a = np.array([0.0, 0, 1, 0, 0, 0])                 # turn about z through the origin
    b = np.array([0.0, 0, 0, 1, 0, 0])                 # slide along x
    assert np.array_equal(_brackets("spatial", a, b), [0.0, 0, 0, 0, 1, 0])
    # planar (w, vx, vy): the same as the spatial bracket of (0, 0, w, vx, vy, 0)
    assert np.array_equal(_brackets("planar", np.array([2.0, 0, 0]), np.array([0.0, 1, 3])), [0.0, -6, 2])
    # broadcast over leading axes
    out = _brackets("spherical", np.array([e1, e2])[:, None, :], e3[None, None, :])
    assert out.shape == (2, 1, 3) and np.array_equal(out[:, 0], [-e2, e1])


def test_second_derivative_of_the_spherical_four_bar_matches_finite_differences():
    model = LoopModel(build("spherical four-bar"))
    rng = np.random.default_rng(4)
    h = 1e-3
    for _ in range(3):
        v = rng.normal(size=model.nvars)
        fd = (model.residual(h * v) + model.residual(-h * v)) / h ** 2
        H = model.second_derivative(v)
        assert np.abs(H).max() > 1e-2                   # not trivially zero
        assert np.allclose(H, fd, atol=1e-5)


def test_second_order_forms_of_many_columns_are_split_into_chunks_correctly():
    """240 columns on 5 loops of up to 8 factors: the loops go in chunks of 4 (2e6 numbers a chunk);
    entries on every loop row, the last chunk included, match finite differences of the residual."""
    model = LoopModel(build("chain of four planar four-bars"))
    assert model.nrows == 15 and max(len(i) for _, i in model._sequences) == 8
    rng = np.random.default_rng(5)
    V = rng.normal(size=(model.nvars, 240))
    S = model.second_order_forms(V)
    assert S.shape == (15, 240, 240)
    h = 1e-3

    def d2(v):
        return (model.residual(h * v) + model.residual(-h * v)) / h ** 2

    for i, j in [(0, 0), (7, 200), (239, 239)]:
        vi, vj = V[:, i], V[:, j]
        expected = (d2(vi + vj) - d2(vi - vj)) / 4         # polarisation of the quadratic form
        assert np.abs(expected[12:]).max() > 1e-2          # the last loop (second chunk) is not zero
        assert np.allclose(S[:, i, j], expected, atol=1e-4), (i, j)


# --------------------------------------------------------------------------- moved geometry
def test_moved_off_centre_spherical_mechanism_keeps_its_fields_and_moves_its_geometry():
    m = off_centre_spherical()
    model = LoopModel(m)
    assert model.nvars == 6 and model.col_start == [0, 1, 4, 5]
    q = np.array([0.4, 0.3, -0.6, 0.8, 0.5, -0.35])
    moved = model.moved_mechanism(q)
    assert moved.motion == "spherical"
    assert moved.ground == "b2" and moved.name == "off-centre spherical loop"
    assert moved.bodies == ["b3", "b2", "b1", "b0"]
    assert np.array_equal(moved.center, CENTER)
    T = model.poses(q)
    # the first body of every joint carries it: points about the centre, axes by the rotation
    for i, (a, u) in enumerate([("b0", U1), ("b2", U3), ("b3", U4)]):
        j = [0, 2, 3][i]
        assert np.allclose(moved.joints[j].axis, T[a] @ u, atol=1e-12), j
    assert np.allclose(moved.joints[0].point, CENTER + T["b0"] @ (1.5 * U1), atol=1e-12)
    assert np.allclose(moved.joints[3].point, CENTER + T["b3"] @ (-2.0 * U4), atol=1e-12)
    assert moved.joints[2].point is None
    # the ball's rows: row t moved by T_b1 exp(S_0 q_1) ... exp(S_(t-1) q_t) (scipy's rotations)
    R = T["b1"]
    expected = []
    for t, row in enumerate(BALL):
        expected.append(R @ row)
        R = R @ Rotation.from_rotvec(np.array(row) * q[1 + t]).as_matrix()
    assert np.allclose(moved.joints[1].twists, expected, atol=1e-12)
    # the poses themselves, by hand along the tree from b2
    Rx = Rotation.from_rotvec
    assert np.allclose(T["b2"], np.eye(3))
    ball = (Rx(np.array(BALL[0]) * q[1]) * Rx(np.array(BALL[1]) * q[2]) * Rx(np.array(BALL[2]) * q[3])).as_matrix()
    assert np.allclose(T["b1"], ball.T, atol=1e-12)
    assert np.allclose(T["b3"], Rx(U3 * q[4]).as_matrix(), atol=1e-12)
