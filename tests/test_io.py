"""Mechanism files: parsing, errors that name the place, round trips."""

from __future__ import annotations

import json

import pytest

from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.errors import MechanismError, MechanismFileError
from mobilitylab.core.io import dumps, load, loads, mechanism_from_dict
from mobilitylab.mechanisms.catalogue import entries


def test_round_trip_of_every_catalogue_mechanism():
    for name, e in entries().items():
        m = e.builder()
        again = loads(dumps(m))
        assert (again.n, again.m, again.sum_f, again.ground, again.motion) == (m.n, m.m, m.sum_f, m.ground, m.motion)
        if m.has_geometry and m.n < 40:
            assert instantaneous_mobility(again).mobility == instantaneous_mobility(m).mobility, name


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
    with pytest.raises(MechanismError, match="non-finite"):
        loads(text)


def test_dict_api_same_errors():
    with pytest.raises(MechanismError, match="joint #2"):
        mechanism_from_dict({"joints": [{"type": "S", "bodies": ["a", "b"]}, {"type": "S", "bodies": ["b", "b"]}]})
