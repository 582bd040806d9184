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

Limits (every violation is one :class:`~mobilitylab.core.errors.MechanismFileError`
line that names the file and the field):

* only regular files are read (not FIFOs, devices or directories; checked
  with ``os.stat`` before opening, and opened non-blocking), at most
  :data:`MAX_FILE_BYTES` bytes, UTF-8 text;
* JSON and YAML nested at most :data:`MAX_DEPTH` deep; YAML through a safe
  loader that refuses anchors and aliases (no alias bombs) and duplicate keys;
  JSON duplicate keys are refused too;
* every number is a JSON number (not a string, not ``true``/``false``), finite,
  with at most :data:`MAX_DIGITS` digits and magnitude at most
  :data:`MAX_MAGNITUDE` (give lengths in a unit that keeps them so; rank
  decisions are relative, so the unit does not matter otherwise);
* ``center`` only in spherical files; ``name``, ``description``, ``motion``,
  ``ground`` are strings.

>>> m = mechanism_from_dict({"motion": "planar", "joints": [
...     {"type": "R", "bodies": ["a", "b"], "point": [0, 0]}]})
>>> m.n, m.ground
(2, 'a')
>>> mechanism_from_dict({"joints": [{"type": "Q", "bodies": ["a", "b"]}]})  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
mobilitylab.core.errors.MechanismError: joint #1: unknown joint type 'Q' for a spatial mechanism (field 'type' must ...
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
from pathlib import Path
from typing import Any

import numpy as np

from mobilitylab.core.errors import MechanismFileError
from mobilitylab.core.joints import GEOMETRY_FIELDS
from mobilitylab.core.model import Joint, Mechanism, joint_label

TOP_KEYS = ("name", "motion", "ground", "center", "joints", "description")

MAX_FILE_BYTES = 16 * 2 ** 20
"""Largest mechanism file read (16 MiB)."""

MAX_DEPTH = 32
"""Deepest nesting of lists and objects in a mechanism file (a file needs 6)."""

MAX_MAGNITUDE = 1e6
"""Largest magnitude of a number in a mechanism file."""

MAX_DIGITS = 40
"""Most characters of one number literal."""


def printable(text: Any) -> str:
    """``text`` on one line: control characters (newlines too) shown as escapes.

    >>> printable("a\\nb.json")
    'a\\\\nb.json'
    """
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


def _all_numbers_fine(value: Any) -> bool:
    """True when :func:`_check_numbers` has nothing to say (a fast walk that builds no paths)."""
    stack = [value]
    while stack:
        v = stack.pop()
        t = type(v)
        if t is float:
            if not (abs(v) <= MAX_MAGNITUDE):       # also NaN
                return False
        elif t is int:
            if abs(v) > MAX_MAGNITUDE:
                return False
        elif t is list:
            stack.extend(v)
        elif t is dict:
            stack.extend(v.values())
        elif v is not None and t is not str:
            return False
    return True


def _check_numbers(value: Any, path: str) -> None:
    """Every number finite and in range, no booleans anywhere (iterative: no recursion limit)."""
    if _all_numbers_fine(value):
        return
    stack = [(value, path)]
    while stack:
        v, where = stack.pop()
        if isinstance(v, bool):
            raise MechanismFileError(f"{where}: {str(v).lower()} is not allowed here (a number or a string "
                                     f"is expected)")
        if isinstance(v, (int, float)):
            if isinstance(v, float) and not math.isfinite(v):
                raise MechanismFileError(f"{where}: {v} is not a finite number")
            if abs(v) > MAX_MAGNITUDE:
                raise MechanismFileError(f"{where}: {v:.3g} is out of range (numbers must lie within "
                                         f"+-{MAX_MAGNITUDE:g}; give lengths in a larger unit)")
        elif isinstance(v, dict):
            stack += [(x, f"{where}.{printable(k)}" if where else printable(k)) for k, x in v.items()]
        elif isinstance(v, list):
            stack += [(x, f"{where}[{k}]") for k, x in enumerate(v)]
        elif v is not None and not isinstance(v, str):
            raise MechanismFileError(f"{where}: a value of type {type(v).__name__} is not allowed in a "
                                     f"mechanism file")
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
    _check_numbers(data, "")
    joints = []
    for i, item in enumerate(raw):
        if not isinstance(item, dict):
            raise MechanismFileError(f"joint #{i + 1}: must be an object with 'type' and 'bodies'")
        name = item.get("name") if isinstance(item.get("name"), str) else None
        probe = Joint(str(item.get("type", "?")), (), name=name)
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
    for key in ("name", "motion", "ground", "description"):
        if key in data and not isinstance(data[key], str):
            raise MechanismFileError(f"top-level key {key!r} must be a string")
    if "center" in data and data.get("motion", "spatial") != "spherical":
        raise MechanismFileError(f"top-level key 'center' applies only to spherical mechanisms "
                                 f"(this one is {printable(data.get('motion', 'spatial'))})")
    return Mechanism(joints, motion=data.get("motion", "spatial"), ground=data.get("ground"),
                     name=data.get("name", ""), center=data.get("center"))


def _json_error(err: json.JSONDecodeError, source: str) -> MechanismFileError:
    return MechanismFileError(f"{source}: malformed JSON at line {err.lineno}, column {err.colno}: {err.msg}")


_STRINGS = re.compile(r'"(?:[^"\\]|\\.)*"')


def _json_depth(text: str) -> int:
    """Deepest nesting of ``[`` and ``{`` outside strings (a cheap scan before parsing)."""
    import numpy as np

    bare = _STRINGS.sub('""', text).encode("utf-8", "replace")
    codes = np.frombuffer(bare, dtype=np.uint8)
    step = np.zeros(codes.shape, np.int32)
    step[(codes == ord("[")) | (codes == ord("{"))] = 1
    step[(codes == ord("]")) | (codes == ord("}"))] = -1
    return int(np.cumsum(step).max(initial=0))


def _parse_int(text: str) -> int:
    digits = len(text.lstrip("-"))              # the sign is not a digit
    if digits > MAX_DIGITS:
        raise MechanismFileError(f"a number with {digits} digits is out of range (numbers must lie "
                                 f"within +-{MAX_MAGNITUDE:g})")
    return int(text)


def _parse_float(text: str) -> float:
    if len(text) > MAX_DIGITS:
        raise MechanismFileError(f"a number literal of {len(text)} characters is too long (at most {MAX_DIGITS})")
    return float(text)


def _parse_constant(text: str) -> float:
    raise MechanismFileError(f"{text} is not a JSON number")


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise MechanismFileError(f"key {printable(k)!r} appears twice in one object")
        out[k] = v
    return out


def _yaml_loader():
    """A safe YAML loader with a depth limit that refuses aliases and duplicate keys."""
    import yaml

    class Loader(yaml.SafeLoader):
        depth = 0

        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                mark = self.peek_event().start_mark
                raise MechanismFileError(f"YAML aliases are not allowed in mechanism files "
                                         f"(line {mark.line + 1}, column {mark.column + 1})")
            self.depth += 1
            if self.depth > MAX_DEPTH:
                raise MechanismFileError(f"nested more than {MAX_DEPTH} deep")
            try:
                return super().compose_node(parent, index)
            finally:
                self.depth -= 1

        def construct_mapping(self, node, deep=False):
            keys = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if isinstance(key, (list, dict)):
                    raise MechanismFileError("a YAML key must be a string")
                if key in keys:
                    raise MechanismFileError(f"key {printable(key)!r} appears twice in one mapping "
                                             f"(line {key_node.start_mark.line + 1})")
                keys.add(key)
            return super().construct_mapping(node, deep=deep)

        def construct_yaml_int(self, node):
            value = self.construct_scalar(node)
            if len(value) > MAX_DIGITS:
                raise MechanismFileError(f"a number with {len(value)} digits is out of range (line "
                                         f"{node.start_mark.line + 1})")
            return super().construct_yaml_int(node)

    Loader.add_constructor("tag:yaml.org,2002:int", Loader.construct_yaml_int)
    for tag in ("timestamp", "binary", "set", "omap", "pairs"):
        Loader.add_constructor(f"tag:yaml.org,2002:{tag}", Loader.construct_undefined)
    return Loader


def loads(text: str, source: str = "<string>", fmt: str = "json") -> Mechanism:
    """Parse a mechanism from JSON (``fmt='json'``) or YAML text (limits in the module notes).

    >>> loads('{"joints": [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]}')
    Traceback (most recent call last):
    ...
    mobilitylab.core.errors.MechanismFileError: <string>: nested more than 32 deep
    """
    source = printable(source)
    if fmt == "yaml":
        try:
            import yaml
        except ImportError:  # pragma: no cover - PyYAML is a dependency
            raise MechanismFileError("YAML files need PyYAML (pip install pyyaml)") from None
        try:
            data = yaml.load(text, Loader=_yaml_loader())   # noqa: S506 - a SafeLoader subclass
        except MechanismFileError as err:
            raise MechanismFileError(f"{source}: {err}") from None
        except yaml.YAMLError as err:
            mark = getattr(err, "problem_mark", None)
            at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
            raise MechanismFileError(f"{source}: malformed YAML{at}") from None
        except (RecursionError, ValueError, OverflowError) as err:
            raise MechanismFileError(f"{source}: YAML that cannot be read ({printable(err)[:80]})") from None
    else:
        if _json_depth(text) > MAX_DEPTH:
            raise MechanismFileError(f"{source}: nested more than {MAX_DEPTH} deep")
        try:
            data = json.loads(text, parse_int=_parse_int, parse_float=_parse_float,
                              parse_constant=_parse_constant, object_pairs_hook=_no_duplicates)
        except MechanismFileError as err:
            raise MechanismFileError(f"{source}: {err}") from None
        except json.JSONDecodeError as err:
            raise _json_error(err, source) from None
        except (RecursionError, ValueError) as err:
            raise MechanismFileError(f"{source}: JSON that cannot be read ({printable(err)[:80]})") from None
    try:
        return mechanism_from_dict(data)
    except MechanismFileError as err:
        if str(err).startswith(source + ":"):
            raise
        raise MechanismFileError(f"{source}: {err}") from None


def read_text(path: str | Path) -> str:
    """The text of a regular file of at most :data:`MAX_FILE_BYTES` bytes, or one clear error.

    The file is checked with ``os.stat`` before it is opened (a FIFO, a device
    such as ``/dev/zero`` or a directory is refused without reading), opened
    non-blocking, checked again, and read up to one byte past the limit.
    """
    name = printable(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise MechanismFileError(f"{name}: no such file") from None
    except (OSError, ValueError) as err:
        raise MechanismFileError(f"{name}: cannot read the file ({printable(getattr(err, 'strerror', err))})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = ("a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode)
                else "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else "not a regular file")
        raise MechanismFileError(f"{name}: not a regular file ({kind}); give a mechanism file")
    if st.st_size > MAX_FILE_BYTES:
        raise MechanismFileError(f"{name}: the file has {st.st_size:,} bytes, more than the limit of "
                                 f"{MAX_FILE_BYTES:,}")
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as err:
        raise MechanismFileError(f"{name}: cannot read the file ({printable(err.strerror)})") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise MechanismFileError(f"{name}: not a regular file")
        chunks, size = [], 0
        while size <= MAX_FILE_BYTES:
            chunk = os.read(fd, min(2 ** 20, MAX_FILE_BYTES + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as err:
        raise MechanismFileError(f"{name}: cannot read the file ({printable(err.strerror)})") from None
    finally:
        os.close(fd)
    if size > MAX_FILE_BYTES:
        raise MechanismFileError(f"{name}: the file is larger than the limit of {MAX_FILE_BYTES:,} bytes")
    try:
        return b"".join(chunks).decode("utf-8")
    except UnicodeDecodeError as err:
        raise MechanismFileError(f"{name}: not UTF-8 text (byte {err.start})") from None


def load(path: str | Path) -> Mechanism:
    """Read a mechanism file (``.json``, ``.yaml`` or ``.yml``; limits in the module notes)."""
    text = read_text(path)
    fmt = "yaml" if Path(path).suffix.lower() in (".yaml", ".yml") else "json"
    return loads(text, str(path), fmt)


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
