"""mobilitylab.viz.threejs and mobilitylab.notebook.viewer3d: posed scenes, packing, the HTML block."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import rotation
from mobilitylab.mechanisms import bricard_line as bl
from mobilitylab.mechanisms import bricard_trihedral as tri
from mobilitylab.mechanisms.chains import body_plates
from mobilitylab.mechanisms.couplings import HomokineticCoupling, hooke_output_angle, shaft2_axis, sigma_normal
from mobilitylab.notebook import viewer3d
from mobilitylab.viz import threejs


@pytest.fixture(scope="module")
def views():
    return {"tri": threejs.trihedral_view(step_deg=5.0), "line": threejs.line_bricard_view(step_deg=5.0),
            "coupling": threejs.coupling_view(betas_deg=(0.0, 40.0), step_deg=15.0, initial=(40.0, 60.0))}


def _world(view, frame, body, points):
    R, t = view.rotations[frame, body], view.translations[frame, body]
    return np.asarray(points) @ R.T + t


def test_quaternions_round_trip():
    rng = np.random.default_rng(7)
    Rs = [rotation(rng.normal(size=3), a) for a in rng.uniform(-np.pi, np.pi, 50)]
    Rs += [rotation([1, 0, 0], np.pi), rotation([0, 1, 0], np.pi), rotation([0, 0, 1], np.pi), np.eye(3)]
    q = threejs.quaternion_xyzw(np.array(Rs))
    x, y, z, w = q.T
    back = np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                     np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                     np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)
    assert np.allclose(back, Rs, atol=1e-12) and np.all(q[:, 3] >= 0)


@pytest.mark.parametrize("name", ["tri", "line", "coupling"])
def test_packed_poses_are_close(views, name):
    view = views[name]
    R, t = threejs.unpack_poses(view.to_json())
    scale = np.abs(view.translations).max()
    assert np.abs(R - view.rotations).max() < 1e-4 and np.abs(t - view.translations).max() < 1e-4 * scale


@pytest.mark.parametrize("name", ["tri", "line"])
def test_chain_meshes_follow_the_configurations(views, name):
    """The posed plate corners are the plates of the mechanism module at that pose."""
    view = views[name]
    phi1s = view.controls[1].values
    for branch in (1, 2):
        for p in phi1s[::7]:
            f = view.frame_index(branch=branch, phi1=p)
            if name == "tri":
                cfg = tri.configuration(np.radians(p), branch)
                ref = tri.configuration(0.0)
                flap = tri.flap_length(np.radians(28.0))
                plates, plates0 = body_plates(cfg, flap), body_plates(ref, flap)
            else:
                cfg, ref = bl.solve(np.radians(p), branch), bl.configuration(np.zeros(6))
                plates, plates0 = bl.body_plates(cfg)[:, None], bl.body_plates(ref)[:, None]
            for b in range(6):
                got = _world(view, f, b, plates0[b].reshape(-1, 3))
                assert np.allclose(got, plates[b].reshape(-1, 3), atol=1e-9), (name, branch, p, b)


def test_phi1_covers_the_range_in_small_steps(views):
    for name, (lo, hi) in (("tri", tri.PHI1_RANGE_DEG), ("line", np.degrees([bl.PHI1_MIN, bl.PHI1_MAX]))):
        v = np.array(views[name].controls[1].values)
        assert np.isclose(v[0], lo) and np.isclose(v[-1], hi) and np.diff(v).max() <= 5.0 + 1e-9
    assert np.diff(threejs.trihedral_view(step_deg=2.0).controls[1].values).max() <= 2.0


def test_coupling_poses(views):
    view = views["coupling"]
    cp = HomokineticCoupling()
    f = view.frame_index(beta=40.0, phi1=60.0)
    assert view.controls[0].values[view.controls[0].initial] == 40.0
    assert abs(view.readouts[0].values[f] - 60.0) < 1e-6           # plane-symmetric: phi2 = phi1
    assert abs(view.readouts[1].values[f] - np.degrees(hooke_output_angle(np.radians(60.0), np.radians(40.0)))) < 1e-5
    b = np.radians(40.0)
    names = [body.name for body in view.bodies]
    # shaft 2 of both couplings turns about e2; Sigma's normal is the bisector; the ball S2 closes the loop
    assert np.allclose(view.rotations[f, 2] @ [1, 0, 0], shaft2_axis(b))
    assert np.allclose(view.rotations[f, names.index("Σ")] @ [1, 0, 0], sigma_normal(b))
    s = np.asarray(cp.s0)
    from mobilitylab.mechanisms.couplings import M0
    assert np.allclose(_world(view, f, 3, [s]), _world(view, f, 4, [M0 @ s]), atol=1e-9)
    hooke_shaft2 = 8
    assert np.allclose(view.rotations[f, hooke_shaft2] @ [1, 0, 0], shaft2_axis(b))


def test_bad_input():
    with pytest.raises(MechanismError, match="control 'x' has no values"):
        threejs.Control("x", "x", [])
    with pytest.raises(MechanismError, match="face indices"):
        threejs.Part(np.zeros((3, 3)), [[0, 1, 3]], "#000000")
    with pytest.raises(MechanismError, match="need rotations of shape"):
        threejs.PosedScene("s", [], np.zeros((2, 0, 3, 3)), np.zeros((2, 0, 3)), [threejs.Control("x", "x", [1])])
    with pytest.raises(MechanismError, match="no value for control 'phi1'"):
        threejs.trihedral_view(step_deg=30.0).frame_index(branch=1)
    with pytest.raises(MechanismError, match="height"):
        viewer3d.view_html(threejs.trihedral_view(step_deg=30.0), height=0)


def test_html_block(views):
    html = viewer3d.view_html(views["tri"])
    data = html.split('class="mlab3d-data">')[1].split("</script>")[0]
    assert json.loads(data)["frames"] == views["tri"].n_frames
    assert "documentation_options.js" in html and "</script" not in data
    assert viewer3d.library_html().count("<script>") == 1
