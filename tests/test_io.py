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


# The limits of the file format on both sides, and the exact one-line messages (in-process: these are what a
# change to mobilitylab.core.io must get past).

def _error(text: str, fmt: str = "json") -> str:
    with pytest.raises(MechanismError) as err:
        loads(text, "m." + fmt, fmt)
    return str(err.value)


def _sphere(value) -> str:
    return json.dumps({"joints": [{"type": "S", "bodies": ["a", "b"], "point": [value, 0, 0]}]})


def test_limits_are_the_documented_ones():
    from mobilitylab.core.io import MAX_DEPTH, MAX_DIGITS, MAX_FILE_BYTES, MAX_MAGNITUDE

    assert (MAX_FILE_BYTES, MAX_DEPTH, MAX_MAGNITUDE, MAX_DIGITS) == (16777216, 32, 1e6, 40)


@pytest.mark.parametrize("value, ok", [(1e6, True), (-1e6, True), (1000000, True), (-1000000, True),
                                       (1000000.5, False), (-1000000.5, False), (1000001, False), (-1000001, False)])
def test_magnitude_limit_on_both_sides(value, ok):
    if ok:
        assert loads(_sphere(value)).pairs[0].twists[1].tolist() == [0, 1, 0, 0, 0, value]
    else:
        assert _error(_sphere(value)) == (f"m.json: joints[0].point[0]: {value:.3g} is out of range (numbers must "
                                          f"lie within +-1e+06; give lengths in a larger unit)")


def test_number_literals_on_both_sides_of_the_digit_limit():
    forty = "0." + "0" * 37 + "1"                                  # 40 characters
    assert len(forty) == 40 and loads(_sphere(0).replace("[0, 0, 0]", f"[{forty}, 0, 0]")).n == 2
    assert _error(_sphere(0).replace("[0, 0, 0]", f"[{forty}5, 0, 0]")) == (
        "m.json: a number literal of 41 characters is too long (at most 40)")
    big = "9" * 40                                                 # 40 digits: read, then out of range
    assert _error(_sphere(0).replace("[0, 0, 0]", f"[{big}, 0, 0]")) == (
        "m.json: joints[0].point[0]: 1e+40 is out of range (numbers must lie within +-1e+06; give lengths in a "
        "larger unit)")
    assert _error(_sphere(0).replace("[0, 0, 0]", f"[-{big}9, 0, 0]")) == (
        "m.json: a number with 41 digits is out of range (numbers must lie within +-1e+06)")
    assert _error(_sphere(0).replace("[0, 0, 0]", "[NaN, 0, 0]")) == "m.json: NaN is not a JSON number"
    assert _error(_sphere(0).replace("[0, 0, 0]", "[-Infinity, 0, 0]")) == "m.json: -Infinity is not a JSON number"


def test_json_depth_on_both_sides_of_the_limit():
    def nested(k):   # the top object is level 1, "joints" level 2, then k - 2 lists
        return '{"joints": ' + "[" * (k - 1) + "]" * (k - 1) + "}"
    assert _error(nested(32)) == "m.json: joint #1: must be an object with 'type' and 'bodies'"
    assert _error(nested(33)) == "m.json: nested more than 32 deep"
    # brackets inside strings do not count
    assert loads('{"name": "[[[[' + "[" * 40 + '", "joints": [{"type": "S", "bodies": ["a", "b"]}]}').name == (
        "[[[[" + "[" * 40)


def test_yaml_depth_on_both_sides_of_the_limit_and_after_many_siblings():
    def nested(k):   # the top mapping is level 1
        return "joints: " + "[" * (k - 1) + "]" * (k - 1) + "\n"
    assert _error(nested(32), "yaml") == "m.yaml: joint #1: must be an object with 'type' and 'bodies'"
    assert _error(nested(33), "yaml") == "m.yaml: nested more than 32 deep"
    many = "joints:\n" + "".join(f"  - {{type: S, bodies: [b{k}, b{k + 1}], point: [{k}, 0, 0]}}\n" for k in range(60))
    assert loads(many, "m.yaml", "yaml").n == 61                  # 60 siblings: the depth goes back down
    deep_after = many.replace("joints:\n", "name: x\ndescription: " + "[" * 31 + "]" * 31 + "\njoints:\n")
    assert _error(deep_after, "yaml") == "m.yaml: top-level key 'description' must be a string"
    assert _error(many + "description: " + "[" * 32 + "]" * 32 + "\n", "yaml") == "m.yaml: nested more than 32 deep"


def test_yaml_round_trip_of_a_large_mechanism():
    import yaml

    m = entries()["Stewart platform (SPS legs)"].builder()
    again = loads(yaml.safe_dump(mechanism_to_dict(m)), "s.yaml", "yaml")
    assert (again.n, again.m, again.sum_f, again.ground) == (m.n, m.m, m.sum_f, m.ground)
    assert dumps(again) == dumps(m)


@pytest.mark.parametrize("text, message", [
    ("a: &x [1]\nb: *x\n", "m.yaml: YAML aliases are not allowed in mechanism files (line 2, column 4)"),
    ("joints: []\nmotion: planar\nmotion: spatial\n", "m.yaml: key 'motion' appears twice in one mapping (line 3)"),
    ("? [a, b]\n: 1\njoints: []\n", "m.yaml: a YAML key must be a string"),
    ("joints:\n  - {type: S, bodies: [a, b], point: [" + "1" * 41 + ", 0, 0]}\n",
     "m.yaml: a number with 41 digits is out of range (line 2)"),
    ("joints:\n  - {type: S, bodies: [a, b], point: [" + "1" * 40 + ", 0, 0]}\n",
     "m.yaml: joints[0].point[0]: 1.11e+39 is out of range (numbers must lie within +-1e+06; give lengths in a "
     "larger unit)"),
    ("joints: [\n", "m.yaml: malformed YAML at line 2, column 1"),
    ("when: 2001-12-14\njoints: []\n", "m.yaml: malformed YAML at line 1, column 7"),
    ("joints: !!binary aGVsbG8=\n", "m.yaml: malformed YAML at line 1, column 9"),
    ("joints: !!set {a: null}\n", "m.yaml: malformed YAML at line 1, column 9"),
    ("joints: !!omap [{a: 1}]\n", "m.yaml: malformed YAML at line 1, column 9"),
    ("joints: !!pairs [{a: 1}]\n", "m.yaml: malformed YAML at line 1, column 9"),
])
def test_yaml_messages(text, message):
    assert _error(text, "yaml") == message


@pytest.mark.parametrize("text, message", [
    ('{"joints": [], "joints": []}', "m.json: key 'joints' appears twice in one object"),
    ('{"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, 0, 0]}], "name": true}',
     "m.json: name: true is not allowed here (a number or a string is expected)"),
    ('{"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, false, 0]}]}',
     "m.json: joints[0].point[1]: false is not allowed here (a number or a string is expected)"),
    ('{"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, 0, 0]}], "motion": 3}',
     "m.json: top-level key 'motion' must be a string"),
    ('{"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, 0, 0]}], "ground": ["a"]}',
     "m.json: top-level key 'ground' must be a string"),
    ('{"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, 0, 0]}], "name": 1}',
     "m.json: top-level key 'name' must be a string"),
    ('{"joints": {"type": "S"}}', "m.json: top-level key 'joints' must be a list of joint objects"),
    ('{"joints": [{"name": 5, "type": "S", "bodies": ["a", "b"]}]}', "m.json: joint #1: field 'name' must be a string"),
    ('{"joints": [{"name": "K", "bodies": ["a", "b"]}]}', "m.json: joint 'K' (#1): missing field 'type'"),
    ('{"joints": [{"type": 5, "bodies": ["a", "b"]}]}', "m.json: joint #1: field 'type' must be a string"),
    ('{"joints": [{"type": "S", "bodies": ["a", 5]}]}',
     "m.json: joint #1: field 'bodies' must be a list of body names (strings)"),
    ('{"joints": [{"type": "H", "bodies": ["a", "b"], "point": [0, 0, 0], "axis": [0, 0, 1], "pitch": true}]}',
     "m.json: joints[0].pitch: true is not allowed here (a number or a string is expected)"),
    ('{"motion": "planar", "center": [0, 0, 0], "joints": [{"type": "R", "bodies": ["a", "b"]}]}',
     "m.json: top-level key 'center' applies only to spherical mechanisms (this one is planar)"),
    ('{"center": [0, 0, 0], "joints": [{"type": "S", "bodies": ["a", "b"]}]}',
     "m.json: top-level key 'center' applies only to spherical mechanisms (this one is spatial)"),
    ("[1, 2]", "m.json: a mechanism file must hold one JSON object"),
    ('{"joints": [', "m.json: malformed JSON at line 1, column 13: Expecting value"),
    ('{"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, 0, 0], "axis": [1, 0, 0], "lines": 1}]}',
     "joint #1: field 'axis' is not used by a spatial 'S' joint (it takes 'point')"),   # the model's, no file
])
def test_json_messages(text, message):
    assert _error(text) == message


def test_dict_api_paths_and_types():
    with pytest.raises(MechanismFileError) as err:
        mechanism_from_dict({"joints": [{"type": "S", "bodies": ["a", "b"], "point": (0, 0, 0)}]})
    assert str(err.value) == "joints[0].point: a value of type tuple is not allowed in a mechanism file"
    with pytest.raises(MechanismFileError) as err:
        mechanism_from_dict({"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, 0, 2e6]}], "name": "n"})
    assert str(err.value) == ("joints[0].point[2]: 2e+06 is out of range (numbers must lie within +-1e+06; give "
                              "lengths in a larger unit)")
    with pytest.raises(MechanismFileError) as err:
        mechanism_from_dict({"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, float("nan"), 0]}]})
    assert str(err.value) == "joints[0].point[1]: nan is not a finite number"
    with pytest.raises(MechanismFileError, match="^a mechanism file must hold one JSON object$"):
        mechanism_from_dict([])
    with pytest.raises(MechanismFileError, match="^top-level key 'name' must be a string$"):
        mechanism_from_dict({"joints": [{"type": "S", "bodies": ["a", "b"], "point": [0, 0, 0]}], "name": None})


def test_file_names_are_printed_on_one_line(tmp_path):
    from mobilitylab.core.io import printable

    assert printable("plain.json") == "plain.json"
    assert printable("a\nb\tc\x00.json") == "a\\nb\\tc\\x00.json"
    assert printable(3) == "3"
    with pytest.raises(MechanismFileError) as err:
        loads("{", "two\nlines.json")
    assert str(err.value).startswith("two\\nlines.json: malformed JSON at line 1, column 2")


def test_load_picks_the_format_by_suffix(tmp_path):
    text = "motion: planar\njoints:\n  - {type: R, bodies: [a, b], point: [0, 0]}\n"
    for suffix in (".yaml", ".yml", ".YAML"):
        p = tmp_path / f"m{suffix}"
        p.write_text(text)
        assert load(p).motion == "planar"
    p = tmp_path / "m.json"
    p.write_text(text)
    with pytest.raises(MechanismFileError, match="malformed JSON at line 1, column 1"):
        load(p)
    p.write_bytes(b'{"name": "caf\xc3\xa9", "joints": [{"type": "S", "bodies": ["a", "b"]}]}')
    assert load(p).name == "café"
    p.write_bytes(b'{"name": "\xe9"}')
    with pytest.raises(MechanismFileError, match=r"m\.json: not UTF-8 text \(byte 10\)$"):
        load(p)


def test_mechanism_to_dict_by_hand():
    from mobilitylab.core.model import Joint, Mechanism

    m = Mechanism([Joint("R", ("f", "c"), name="A", point=np.array([0.0, 1.0])), Joint("P", ("c", "s"), axis=(1, 0))],
                  motion="planar", ground="c", name="slider")
    assert mechanism_to_dict(m) == {"name": "slider", "motion": "planar", "ground": "c", "joints": [
        {"name": "A", "type": "R", "bodies": ["f", "c"], "point": [0.0, 1.0]},
        {"type": "P", "bodies": ["c", "s"], "axis": [1, 0]}]}
    unnamed = Mechanism([Joint("S", ("a", "b"), point=(np.float64(0.5), np.int64(2), 0))])
    d = mechanism_to_dict(unnamed)
    assert d == {"motion": "spatial", "ground": "a", "joints": [{"type": "S", "bodies": ["a", "b"],
                                                                  "point": [0.5, 2, 0]}]}
    assert type(d["joints"][0]["point"][0]) is float and type(d["joints"][0]["point"][1]) is int
    lines = Mechanism([Joint("lines", ("a", "b"), lines=[{"point": np.zeros(3), "direction": (1, 0, 0)}])])
    assert mechanism_to_dict(lines)["joints"][0]["lines"] == [{"point": [0.0, 0.0, 0.0], "direction": [1, 0, 0]}]
    assert dumps(unnamed, indent=None) == ('{"motion": "spatial", "ground": "a", "joints": [{"type": "S", '
                                           '"bodies": ["a", "b"], "point": [0.5, 2, 0]}]}')
    assert dumps(unnamed).startswith('{\n "motion": "spatial",\n "ground": "a",')


def test_yaml_depth_counts_from_the_parent_after_a_sibling():
    # top mapping 1, joints 2, the second joint 3, then 30 nested lists: 33, one too deep
    text = "joints:\n  - {type: S, bodies: [a, b]}\n  - {type: S, bodies: " + "[" * 30 + "]" * 30 + "}\n"
    assert _error(text, "yaml") == "m.yaml: nested more than 32 deep"
    text = "joints:\n  - {type: S, bodies: [a, b]}\n  - {type: S, bodies: " + "[" * 29 + "]" * 29 + "}\n"
    assert _error(text, "yaml") == "m.yaml: joint #2: field 'bodies' must be a list of body names (strings)"


def test_read_errors_name_the_file_and_the_reason(tmp_path, monkeypatch):
    import os

    f = tmp_path / "m.json"
    f.write_text('{"joints": [{"type": "S", "bodies": ["a", "b"]}]}')
    with pytest.raises(MechanismFileError) as err:
        load(f"{f}/inner.json")                                  # a path through a file
    assert str(err.value) == f"{f}/inner.json: cannot read the file (Not a directory)"
    with pytest.raises(MechanismFileError) as err:
        load("bad\x00name.json")
    assert str(err.value) == "bad\\x00name.json: cannot read the file (embedded null byte)"

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "open", refuse)
    with pytest.raises(MechanismFileError) as err:
        load(f)
    assert str(err.value) == f"{f}: cannot read the file (Permission denied)"
    monkeypatch.undo()

    def broken(*args, **kwargs):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(os, "read", broken)
    with pytest.raises(MechanismFileError) as err:
        load(f)
    assert str(err.value) == f"{f}: cannot read the file (Input/output error)"
    monkeypatch.undo()

    import stat as _stat

    real_fstat, calls = os.fstat, []

    def swapped(fd):                                               # the file was replaced after the check:
        calls.append(fd)                                           # the open descriptor is a FIFO
        st = real_fstat(fd)
        if len(calls) > 1:
            return st
        return os.stat_result((_stat.S_IFIFO | 0o644, *tuple(st)[1:]))

    monkeypatch.setattr(os, "fstat", swapped)
    with pytest.raises(MechanismFileError) as err:
        load(f)
    monkeypatch.undo()
    assert str(err.value) == f"{f}: not a regular file"


def test_large_files_are_read_in_chunks(tmp_path):
    f = tmp_path / "big.json"
    pad = " " * (3 * 2 ** 20 + 17)                                 # three and a bit chunks of 1 MiB of blanks:
    f.write_text('{"name": "big",' + pad + '"joints": [{"type": "S", "bodies": ["a", "b"]}]}')   # joined as is
    assert load(f).name == "big"


def test_a_socket_is_not_a_regular_file(tmp_path):
    import socket

    path = tmp_path / "s.json"
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
        sock.bind(str(path))
        with pytest.raises(MechanismFileError) as err:
            load(path)
    assert str(err.value) == f"{path}: not a regular file (not a regular file); give a mechanism file"


def _stat_says(monkeypatch, **fields):
    """os.stat reports the given fields (the file changed between the check and the read)."""
    import os

    real = os.stat

    def stat(path, *args, **kwargs):
        st = real(path, *args, **kwargs)
        values = list(st)
        if "mode" in fields:
            values[0] = fields["mode"]
        if "size" in fields:
            values[6] = fields["size"]
        return os.stat_result(values)

    monkeypatch.setattr(os, "stat", stat)


def test_a_file_that_grew_after_the_check_is_still_limited(tmp_path, monkeypatch):
    from mobilitylab.core.io import MAX_FILE_BYTES

    p = tmp_path / "grown.json"
    with open(p, "wb") as fh:
        fh.truncate(MAX_FILE_BYTES + 2 ** 21)                # sparse, 2 MiB over the limit
    _stat_says(monkeypatch, size=10)
    with pytest.raises(MechanismFileError) as err:
        load(p)
    assert str(err.value) == f"{p}: the file is larger than the limit of 16,777,216 bytes"


def test_a_file_swapped_for_a_fifo_after_the_check_is_opened_without_waiting(tmp_path, monkeypatch):
    import os
    import stat
    import threading

    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    _stat_says(monkeypatch, mode=stat.S_IFREG | 0o644, size=10)
    result = []

    def read():
        try:
            load(fifo)
        except MechanismFileError as err:
            result.append(str(err))

    worker = threading.Thread(target=read, daemon=True)
    worker.start()
    worker.join(10)
    if worker.is_alive():                                # opened blocking: release it with a writer, then fail
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        worker.join(5)
        pytest.fail("the FIFO was opened blocking (no O_NONBLOCK)")
    assert result == [f"{fifo}: not a regular file"]


def test_the_slow_number_check_keeps_the_limit_exact():
    # a boolean sends the check down the slow path, which meets 1e6 first (the walk pops from the end): 1e6 is
    # allowed there too, so the boolean is what is reported
    text = '{"joints": [{"type": "S", "bodies": ["a", "b"], "point": [true, 1000000.0, 1000000]}]}'
    assert _error(text) == "m.json: joints[0].point[0]: true is not allowed here (a number or a string is expected)"


def test_top_level_messages_in_full():
    assert _error('{"joint": [], "joints": []}') == (
        "m.json: unknown top-level key 'joint' (allowed: name, motion, ground, center, joints, description)")
    assert _error('{"name": "x"}') == "m.json: missing top-level key 'joints'"
    assert _error('{"joints": [{"type": "R", "bodies": ["a", "b"], "axle": 1}]}') == (
        "m.json: joint #1: unknown field 'axle' (allowed: name, type, bodies, point, axis, pitch, axes, normal, "
        "lines, twists)")


def test_ground_and_name_from_the_file():
    m = loads('{"joints": [{"type": "S", "bodies": ["a", "b"]}, {"type": "S", "bodies": ["b", "c"]}], "ground": "b"}')
    assert m.ground == "b" and m.name == ""
    assert loads('{"joints": [{"type": "S", "bodies": ["a", "b"]}]}').ground == "a"


def test_json_depth_edge_cases():
    # closing brackets step down by one: five empty lists before the deep one do not hide it
    text = '{"joints": [' + "[], " * 5 + "[" * 31 + "]" * 31 + "]}"
    assert _error(text) == "m.json: nested more than 32 deep"
    assert _error("") == "m.json: malformed JSON at line 1, column 1: Expecting value"
    # a lone surrogate outside any string (only possible through the API) is replaced, then refused as JSON
    assert _error('{"joints": []} \ud800').startswith("m.json: malformed JSON at line 1, column 16: Extra data")


def test_yaml_errors_without_a_mark_and_without_pyyaml(monkeypatch):
    import sys

    assert _error("joints: [\x07]\n", "yaml") == "m.yaml: malformed YAML"          # a reader error has no mark
    monkeypatch.setitem(sys.modules, "yaml", None)                               # PyYAML not installed
    assert _error("joints: []\n", "yaml") == "YAML files need PyYAML (pip install pyyaml)"


def test_printable_escapes_only_what_is_not_printable():
    from mobilitylab.core.io import printable

    assert printable("café\tÅ\\x") == "café\\tÅ\\x"


def test_text_without_a_source_is_named_string():
    with pytest.raises(MechanismFileError) as err:
        loads("{")
    assert str(err.value).startswith("<string>: malformed JSON at line 1, column 2")


@pytest.mark.parametrize("fmt, error", [
    ("json", RecursionError("maximum recursion depth exceeded")),
    ("json", ValueError("Exceeds the limit (4300 digits) for integer string conversion")),
    ("yaml", RecursionError("maximum recursion depth exceeded")),
    ("yaml", OverflowError("int too large to convert to float")),
])
def test_parser_failures_past_the_limits_are_one_error_naming_the_file_and_the_cause(monkeypatch, fmt, error):
    # The depth and digit limits are checked before parsing, so no known input reaches these handlers; a
    # parser that fails anyway (another Python, another PyYAML) must still give one clear error.
    import yaml

    def fail(*args, **kwargs):
        raise error

    if fmt == "json":
        monkeypatch.setattr(json, "loads", fail)
    else:
        monkeypatch.setattr(yaml, "load", fail)
    kind = fmt.upper()
    with pytest.raises(MechanismFileError) as caught:
        loads("{}", source="hinge.mech", fmt=fmt)
    assert str(caught.value) == f"hinge.mech: {kind} that cannot be read ({error})"
    assert caught.value.__cause__ is None and caught.value.__suppress_context__
