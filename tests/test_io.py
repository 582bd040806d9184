"""Mechanism files: parsing, errors that name the place, round trips."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.errors import MechanismError, MechanismFileError
from mobilitylab.core.io import dumps, load, loads, mechanism_from_dict, mechanism_to_dict
from mobilitylab.mechanisms.catalogue import entries


def test_round_trip_of_every_catalogue_mechanism():
    ranked = 0
    for name, e in entries().items():
        m = e.builder()
        again = loads(dumps(m))
        assert (again.n, again.m, again.sum_f, again.ground, again.motion) == (m.n, m.m, m.sum_f, m.ground, m.motion)
        assert m.has_geometry and again.has_geometry, name
        if m.n < 40:                                           # the rank of the small ones (time)
            assert instantaneous_mobility(again).mobility == instantaneous_mobility(m).mobility, name
            ranked += 1
    assert ranked >= 25


@pytest.mark.parametrize("text, message", [
    ('{"joints": [', "malformed JSON at line 1, column 13"),
    ('[1, 2]', "must hold one JSON object"),
    ('{"joint": []}', "unknown top-level key 'joint'"),
    ('{"name": "x"}', "missing top-level key 'joints'"),
    ('{"joints": [{"type": "R"}]}', "joint #1: missing field 'bodies'"),
    ('{"joints": [{"type": "R", "bodies": ["a", "b"], "axle": [0, 0, 1]}]}', "joint #1: unknown field 'axle'"),
    ('{"joints": [{"name": "A", "type": "R", "bodies": ["a", "b"], "point": [0, 0, 0], "axis": "z"}]}',
     "joint 'A' (#1): field 'axis' must be a list of 3 numbers"),
    ('{"joints": [{"type": "H", "bodies": ["a", "b"], "point": [0, 0, 0], "axis": [0, 0, 1], "pitch": "x"}]}',
     "field 'pitch' must be a number"),
    ('{"joints": [{"type": "R", "bodies": "ab"}]}', "field 'bodies' must be a list of body names"),
    ('{"motion": "planar", "joints": [{"type": "R", "bodies": ["a", "b"], "point": [0, 0, 1]}]}',
     "field 'point' must have 2 coordinates, got 3"),
])
def test_bad_files(text, message):
    with pytest.raises(MechanismFileError if "JSON" in message or "key" in message else MechanismError) as err:
        loads(text)
    assert message in str(err.value)


def test_yaml_files(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text("motion: planar\njoints:\n  - {type: R, bodies: [a, b], point: [0, 0]}\n")
    assert load(p).motion == "planar"


def test_missing_file(tmp_path):
    with pytest.raises(MechanismFileError, match="no such file"):
        load(tmp_path / "nothing.json")


def test_non_finite_in_json_is_refused():
    text = json.dumps({"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, float("inf"), 0]}]})
    with pytest.raises(MechanismError, match="Infinity is not a JSON number"):
        loads(text)


def test_dict_api_same_errors():
    with pytest.raises(MechanismError, match="joint #2"):
        mechanism_from_dict({"joints": [{"type": "S", "bodies": ["a", "b"]}, {"type": "S", "bodies": ["b", "b"]}]})


def _spherical_fourbar_about(center):
    """Four revolutes whose axes meet at ``center``; each joint also gives a point on its axis."""
    from mobilitylab.core.model import Joint, Mechanism

    c = np.asarray(center, float)
    axes = [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
    names = ["frame", "crank", "coupler", "rocker"]
    return Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), name=f"A{i}", axis=u,
                            point=c + 2 * np.asarray(u, float)) for i, u in enumerate(axes)],
                     motion="spherical", center=center, name="off-centre spherical four-bar")


def test_spherical_center_round_trip():
    m = _spherical_fourbar_about((1.0, -2.0, 0.5))
    d = mechanism_to_dict(m)
    assert d["center"] == [1.0, -2.0, 0.5]
    again = loads(dumps(m))
    assert again.center.tolist() == [1.0, -2.0, 0.5]
    assert loads(dumps(again)).center.tolist() == [1.0, -2.0, 0.5]
    # the points lie on axes through the centre, not through the origin: without the centre the file is refused
    d.pop("center")
    with pytest.raises(MechanismError, match="must pass through the centre"):
        mechanism_from_dict(d)
    assert instantaneous_mobility(again).mobility == instantaneous_mobility(m).mobility == 1


def test_center_is_written_only_where_it_means_something():
    assert "center" not in mechanism_to_dict(_spherical_fourbar_about((0.0, 0.0, 0.0)))
    assert "center" not in mechanism_to_dict(entries()["planar four-bar"].builder())
    assert loads('{"motion": "spherical", "center": [0, 0, 3], "joints": [{"type": "R", "bodies": ["a", "b"], '
                 '"axis": [0, 0, 1], "point": [0, 0, 5]}]}').center.tolist() == [0.0, 0.0, 3.0]


@pytest.mark.parametrize("data, message", [
    ({"centre": [0, 0, 0], "joints": []}, "unknown top-level key 'centre'"),
    ({"Joints": [], "joints": []}, "unknown top-level key 'Joints'"),
    ({"joints": [{"type": "S", "bodies": ["a", "b"], "Point": [0, 0, 0]}]}, "joint #1: unknown field 'Point'"),
    ({"joints": [{"name": "K", "type": "S", "bodies": ["a", "b"], "point": [0, 0, 0], "note": "x"}]},
     "joint 'K' (#1): unknown field 'note'"),
    ({"joints": [{"type": "lines", "bodies": ["a", "b"], "lines": [{"point": [0, 0, 0], "direction": [0, 0, 1],
                                                                     "pont": 1}]}]},
     "joint #1: field 'lines[0]' has unknown key 'pont'"),
])
def test_unknown_keys_are_refused_at_every_level(data, message):
    with pytest.raises(MechanismError) as err:
        mechanism_from_dict(data)
    assert message in str(err.value)


def test_every_documented_key_is_accepted():
    from mobilitylab.core.io import JOINT_KEYS, TOP_KEYS

    assert set(TOP_KEYS) == {"name", "motion", "ground", "center", "joints", "description"}
    assert set(JOINT_KEYS) == {"name", "type", "bodies", "point", "axis", "pitch", "axes", "normal", "lines",
                               "twists"}
    sph = mechanism_from_dict({"motion": "spherical", "center": [0, 0, 1], "joints": [
        {"type": "R", "bodies": ["a", "b"], "axis": [0, 0, 1]}]})
    assert sph.center.tolist() == [0, 0, 1]
    with pytest.raises(MechanismFileError, match="'center' applies only to spherical"):
        mechanism_from_dict({"motion": "spatial", "center": [0, 0, 0], "joints": [
            {"type": "S", "bodies": ["a", "b"], "point": [0, 0, 0]}]})
    m = mechanism_from_dict({"name": "n", "motion": "spatial", "ground": "a",
                             "description": "d", "joints": [{"name": "H", "type": "H", "bodies": ["a", "b"],
                                                             "point": [0, 0, 0], "axis": [0, 0, 1], "pitch": 0.1}]})
    assert (m.name, m.ground, m.sum_f) == ("n", "a", 1)
