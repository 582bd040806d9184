"""Mechanism files: JSON (or YAML), one mechanism per file.

The format (all geometry in the fixed body's frame at the analysed configuration)::

    {"name": "planar four-bar", "motion": "planar", "ground": "frame",
     "joints": [
       {"name": "A", "type": "R", "bodies": ["frame", "crank"], "point": [0, 0]},
       {"type": "R", "bodies": ["crank", "coupler"], "point": [0.4, 0.8]},
       {"type": "R", "bodies": ["coupler", "rocker"], "point": [2.1, 1.3]},
       {"type": "R", "bodies": ["rocker", "frame"], "point": [2.5, 0]}]}

Top-level keys: ``name``, ``motion`` (``spatial`` default, ``planar``,
``spherical``), ``ground`` (default: the first body of the first joint),
``center`` (spherical mechanisms; default the origin), ``joints``.  Per joint:
``type``, ``bodies``, optional ``name`` and the geometry its type needs
(``point``, ``axis``, ``pitch``, ``axes``, ``normal``, ``lines``, ``twists``; see
:mod:`mobilitylab.core.model`).  Unknown keys are errors, never ignored.

>>> m = mechanism_from_dict({"motion": "planar", "joints": [
...     {"type": "R", "bodies": ["a", "b"], "point": [0, 0]}]})
>>> m.n, m.ground
(2, 'a')
>>> mechanism_from_dict({"joints": [{"type": "Q", "bodies": ["a", "b"]}]})
Traceback (most recent call last):
...
mobilitylab.core.errors.MechanismError: joint #1: unknown joint type 'Q' for a spatial mechanism (field 'type' must be one of 'R', 'P', 'H', 'C', 'U', 'S', 'E', 'lines', 'twists')
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from mobilitylab.core.errors import MechanismFileError
from mobilitylab.core.joints import GEOMETRY_FIELDS
from mobilitylab.core.model import Joint, Mechanism, joint_label

TOP_KEYS = ("name", "motion", "ground", "center", "joints", "description")
JOINT_KEYS = ("name", "type", "bodies", *GEOMETRY_FIELDS)


def mechanism_from_dict(data: Any) -> Mechanism:
    """Build a mechanism from the parsed content of a mechanism file."""
    if not isinstance(data, dict):
        raise MechanismFileError("a mechanism file must hold one JSON object")
    unknown = [k for k in data if k not in TOP_KEYS]
    if unknown:
        raise MechanismFileError(f"unknown top-level key {unknown[0]!r} (allowed: {', '.join(TOP_KEYS)})")
    if "joints" not in data:
        raise MechanismFileError("missing top-level key 'joints'")
    raw = data["joints"]
    if not isinstance(raw, list):
        raise MechanismFileError("top-level key 'joints' must be a list of joint objects")
    joints = []
    for i, item in enumerate(raw):
        if not isinstance(item, dict):
            raise MechanismFileError(f"joint #{i + 1}: must be an object with 'type' and 'bodies'")
        probe = Joint(str(item.get("type", "?")), (), name=item.get("name") if isinstance(item.get("name"), str) else None)
        where = joint_label(probe, i)
        if "name" in item and not isinstance(item["name"], str):
            raise MechanismFileError(f"{where}: field 'name' must be a string")
        bad = [k for k in item if k not in JOINT_KEYS]
        if bad:
            raise MechanismFileError(f"{where}: unknown field {bad[0]!r} (allowed: {', '.join(JOINT_KEYS)})")
        for key in ("type", "bodies"):
            if key not in item:
                raise MechanismFileError(f"{where}: missing field {key!r}")
        if not isinstance(item["type"], str):
            raise MechanismFileError(f"{where}: field 'type' must be a string")
        bodies = item["bodies"]
        if not isinstance(bodies, list) or not all(isinstance(b, str) for b in bodies):
            raise MechanismFileError(f"{where}: field 'bodies' must be a list of body names (strings)")
        geometry = {k: item[k] for k in GEOMETRY_FIELDS if k in item}
        if "pitch" in geometry and (isinstance(geometry["pitch"], bool)
                                    or not isinstance(geometry["pitch"], (int, float))):
            raise MechanismFileError(f"{where}: field 'pitch' must be a number")
        joints.append(Joint(item["type"], tuple(bodies), name=item.get("name"), **geometry))
    for key in ("name", "motion", "ground"):
        if key in data and not isinstance(data[key], str):
            raise MechanismFileError(f"top-level key {key!r} must be a string")
    return Mechanism(joints, motion=data.get("motion", "spatial"), ground=data.get("ground"),
                     name=data.get("name", ""), center=data.get("center"))


def _json_error(err: json.JSONDecodeError, source: str) -> MechanismFileError:
    return MechanismFileError(f"{source}: malformed JSON at line {err.lineno}, column {err.colno}: {err.msg}")


def loads(text: str, source: str = "<string>", fmt: str = "json") -> Mechanism:
    """Parse a mechanism from JSON (``fmt='json'``) or YAML text."""
    if fmt == "yaml":
        try:
            import yaml
        except ImportError:  # pragma: no cover - PyYAML ships with jupyter-book
            raise MechanismFileError("YAML files need PyYAML (pip install pyyaml)") from None
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as err:
            mark = getattr(err, "problem_mark", None)
            at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
            raise MechanismFileError(f"{source}: malformed YAML{at}") from None
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise _json_error(err, source) from None
    return mechanism_from_dict(data)


def load(path: str | Path) -> Mechanism:
    """Read a mechanism file (``.json``, ``.yaml`` or ``.yml``)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MechanismFileError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise MechanismFileError(f"{p}: cannot read the file ({err})") from None
    fmt = "yaml" if p.suffix.lower() in (".yaml", ".yml") else "json"
    return loads(text, str(p), fmt)


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def mechanism_to_dict(mechanism: Mechanism) -> dict[str, Any]:
    """The mechanism-file form of ``mechanism`` (round-trips through :func:`mechanism_from_dict`)."""
    out: dict[str, Any] = {}
    if mechanism.name:
        out["name"] = mechanism.name
    out["motion"] = mechanism.motion
    out["ground"] = mechanism.ground
    if mechanism.motion == "spherical" and np.any(mechanism.center):
        out["center"] = mechanism.center.tolist()
    joints = []
    for j in mechanism.joints:
        d: dict[str, Any] = {}
        if j.name:
            d["name"] = j.name
        d["type"] = j.type
        d["bodies"] = list(j.bodies)
        d.update({k: _plain(v) for k, v in j.geometry().items()})
        joints.append(d)
    out["joints"] = joints
    return out


def dumps(mechanism: Mechanism, indent: int | None = 1) -> str:
    """JSON text of a mechanism file."""
    return json.dumps(mechanism_to_dict(mechanism), indent=indent)
