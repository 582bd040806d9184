"""The joint registry: one entry per joint type and motion.

Everything the library knows about a joint type sits in its :class:`JointType`
entry of :data:`JOINTS`: its freedom ``f`` (or how the freedom is counted from
a field), the geometry fields it needs and may take, a one-line description,
the constructor of its freedom twists (rows, relative motion of the second body
with respect to the first, in the coordinates of :mod:`mobilitylab.core.model`)
and how each of its geometry fields moves when the mechanism moves
(:func:`moved_geometry`, used by :mod:`mobilitylab.analysis.finite`).  The
model, the finite analysis, the poles and the planar drawing all read this
registry; a new joint type is one entry here (plus its drawn symbol in
:data:`mobilitylab.viz.planar.JOINT_SYMBOLS` if it is planar) and one row in
``tests/test_joints.py``.

Examples
--------
>>> spec = joint_type("spatial", "C")
>>> spec.freedom, spec.required, spec.description
(2, ('point', 'axis'), 'cylindrical: turns about and slides along one axis')
>>> sorted(names("planar"))
['P', 'R', 'slot', 'twists']
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from mobilitylab.core.checks import check_list, check_number, check_unit, check_vector
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import group, transform_direction, transform_point
from mobilitylab.core.linalg import numerical_rank
from mobilitylab.core.screws import (
    planar_revolute_twist,
    twist_from_line,
    twist_of_unit_line,
    twists_reciprocal_to,
    wrench_from_line,
)

MOTIONS: dict[str, int] = {"spatial": 6, "planar": 3, "spherical": 3}
"""Motion types and the number of freedoms ``D`` of one unconstrained body."""

PARALLEL_TOL = 1e-9
"""Two unit axes with ``|u1 x u2|`` below this are parallel (a universal joint needs them not to be)."""

# A twist basis constructor, ``basis(joint, where, center) -> (f, D)`` array of freedom twists.
_Basis = Callable[[Any, str, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class FieldMotion:
    """How one geometry field of a joint moves with the mechanism.

    ``kind`` is ``"point"``, ``"direction"`` or ``"twist"`` (each item of a
    list field is one of these).  ``after`` says in which frame the field
    lives: ``0`` in the first body's, ``k`` in the frame reached after the
    joint's first ``k`` freedoms, ``"each"`` item ``k`` after ``k`` freedoms
    (the second axis of a ``U`` joint turns with the first).
    """

    kind: str
    after: int | str = 0


POINT, DIRECTION = FieldMotion("point"), FieldMotion("direction")


@dataclass(frozen=True)
class JointType:
    """One joint type of one motion type.

    Attributes
    ----------
    name, motion
        The type as written in a file (``"R"``) and the motion it belongs to.
    freedom
        Its freedom ``f``, or None when ``f`` is counted from ``count_field``.
    required, optional
        The geometry fields it needs (in the order they are checked) and those
        it also accepts.
    description
        One line for tables and messages.
    basis
        Constructor of the freedom twists from validated fields.
    moves
        How every geometry field moves (:class:`FieldMotion`); a field not
        listed (``pitch``) keeps its value.
    count_field, count_rule, max_count, freedom_of_count
        For a joint whose freedom is counted: the field whose length counts,
        the rule in words, the largest allowed count and ``f`` as a function
        of the count and ``D``.
    finite
        False when finite motion is not defined (``lines``: it depends on the
        contact surfaces, which the file does not give): no loop model.
    finite_unavailable
        Why :func:`~mobilitylab.analysis.finite.finite_mobility` gives no
        number for a mechanism with this joint type (empty: it does).
    pole
        Name of the pole source (:mod:`mobilitylab.analysis.poles`) of a planar
        joint with one freedom.
    """

    name: str
    motion: str
    freedom: int | None
    required: tuple[str, ...]
    description: str
    basis: _Basis
    moves: Mapping[str, FieldMotion] = field(default_factory=dict)
    optional: tuple[str, ...] = ()
    count_field: str | None = None
    count_rule: str = ""
    max_count: Callable[[int], int] | None = None
    freedom_of_count: Callable[[int, int], int] | None = None
    finite: bool = True
    finite_unavailable: str = ""
    pole: str = "twist"

    @property
    def freedom_text(self) -> int | str:
        """``f`` as a number, or the counting rule in words (``"6 - number of lines"``).

        >>> joint_type("spatial", "lines").freedom_text
        '6 - number of lines'
        """
        return self.freedom if self.freedom is not None else self.count_rule

    def nominal_freedom(self, joint: Any, where: str) -> int:
        """The freedom ``f`` of ``joint`` that Grübler's formula uses (counted for ``lines``/``twists``).

        >>> from mobilitylab.core.model import Joint
        >>> contact = Joint("lines", ("a", "b"), lines=[[[0, 0, 0], [1, 0, 0]]])
        >>> joint_type("spatial", "lines").nominal_freedom(contact, "joint 'contact'")
        5
        """
        if self.freedom is not None:
            return self.freedom
        D = MOTIONS[self.motion]
        k = len(check_list(getattr(joint, self.count_field), where, self.count_field))
        if k > self.max_count(D):
            raise MechanismError(f"{where}: field {self.count_field!r} holds {k} {self.count_field}, "
                                 f"at most {self.max_count(D)} are possible")
        return self.freedom_of_count(k, D)

    def twist_basis(self, joint: Any, where: str, center: np.ndarray) -> np.ndarray | None:
        """Check the fields of ``joint`` and return its freedom twists (rows), or None without geometry.

        >>> from mobilitylab.core.model import Joint
        >>> joint_type("planar", "slot").twist_basis(Joint("slot", ("a", "b"), point=(1, 0), axis=(0, 2)), "j",
        ...                                          np.zeros(3))
        array([[ 1.,  0., -1.],
               [ 0.,  0.,  1.]])
        """
        given = joint.geometry()
        if not given and self.count_field is None:
            return None
        takes = ", ".join(map(repr, self.required))
        for key in given:
            if key not in self.required and key not in self.optional:
                raise MechanismError(f"{where}: field {key!r} is not used by a {self.motion} {self.name!r} joint "
                                     f"(it takes {takes})")
        for key in self.required:
            if key not in given:
                raise MechanismError(f"{where}: missing field {key!r} (a {self.motion} {self.name!r} joint needs "
                                     f"{takes})")
        return self.basis(joint, where, center)


# --------------------------------------------------------------------------- twist bases
def _point(joint: Any, where: str, size: int = 3) -> np.ndarray:
    return check_vector(joint.point, size, where, "point")


def _axis(joint: Any, where: str, size: int = 3) -> np.ndarray:
    return check_unit(joint.axis, size, where, "axis")


def _revolute(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    return twist_of_unit_line(_point(joint, where), _axis(joint, where))[None, :]


def _prismatic(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    return twist_from_line(np.zeros(3), _axis(joint, where), pitch=np.inf)[None, :]


def _helical(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    pitch = check_number(joint.pitch, where, "pitch")
    return twist_of_unit_line(_point(joint, where), _axis(joint, where), pitch)[None, :]


def _cylindrical(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    return np.vstack([_revolute(joint, where, center), _prismatic(joint, where, center)])


def _universal(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    p = _point(joint, where)
    axes = check_list(joint.axes, where, "axes")
    if len(axes) != 2:
        raise MechanismError(f"{where}: field 'axes' must hold exactly 2 axes, got {len(axes)}")
    u1 = check_unit(axes[0], 3, where, "axes[0]")
    u2 = check_unit(axes[1], 3, where, "axes[1]")
    if np.linalg.norm(np.cross(u1, u2)) < PARALLEL_TOL:
        raise MechanismError(f"{where}: the two 'axes' of a universal joint must not be parallel")
    return np.vstack([twist_from_line(p, u1), twist_from_line(p, u2)])


def _spherical_ball(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    p = _point(joint, where)
    return np.vstack([twist_from_line(p, e) for e in np.eye(3)])


def _planar_contact(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    n = check_unit(joint.normal, 3, where, "normal")
    # two directions in the contact plane
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    e1 = np.cross(n, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    return np.vstack([np.concatenate([n, np.zeros(3)]), np.concatenate([np.zeros(3), e1]),
                      np.concatenate([np.zeros(3), e2])])


def _contact_lines(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    wrenches = [wrench_from_line(*_line(item, k, where)) for k, item in
                enumerate(check_list(joint.lines, where, "lines"))]
    return twists_reciprocal_to(np.array(wrenches))


def _line(item: Any, k: int, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Point and unit direction of ``lines[k]``, given as ``{'point', 'direction'}`` or a pair."""
    name = f"lines[{k}]"
    if isinstance(item, dict):
        unknown = set(item) - {"point", "direction"}
        if unknown:
            raise MechanismError(f"{where}: field {name!r} has unknown key {sorted(unknown)[0]!r} "
                                 f"(a line has 'point' and 'direction')")
        for key in ("point", "direction"):
            if key not in item:
                raise MechanismError(f"{where}: field {name!r} is missing {key!r}")
        point, direction = item["point"], item["direction"]
    elif isinstance(item, (list, tuple)) and len(item) == 2:
        point, direction = item
    else:
        raise MechanismError(f"{where}: field {name!r} must be {{'point': [...], 'direction': [...]}}")
    return check_vector(point, 3, where, f"{name}.point"), check_unit(direction, 3, where, f"{name}.direction")


def _planar_revolute(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    return planar_revolute_twist(_point(joint, where, 2))[None, :]


def _planar_slide(joint: Any, where: str) -> np.ndarray:
    u = _axis(joint, where, 2)
    return np.array([0.0, u[0], u[1]])


def _planar_prismatic(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    return _planar_slide(joint, where)[None, :]


def _pin_in_slot(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    return np.vstack([planar_revolute_twist(_point(joint, where, 2)), _planar_slide(joint, where)])


def _spherical_revolute(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
    u = _axis(joint, where)
    if joint.point is not None:
        p = _point(joint, where)
        off = np.linalg.norm(np.cross(p - center, u))
        if off > 1e-9 * max(1.0, float(np.linalg.norm(p - center))):
            raise MechanismError(f"{where}: the axis of a spherical R joint must pass through the "
                                 f"centre {center.tolist()} (field 'point' is {off:.3g} off it)")
    return u[None, :]


def _given_twists(D: int) -> _Basis:
    def basis(joint: Any, where: str, center: np.ndarray) -> np.ndarray:
        # each twist scaled to unit length before any rank decision (the span is what counts)
        rows = [check_unit(t, D, where, f"twists[{k}]") for k, t in
                enumerate(check_list(joint.twists, where, "twists"))]
        if len(rows) > D:
            raise MechanismError(f"{where}: field 'twists' holds {len(rows)} twists, at most {D} are possible")
        T = np.array(rows)
        if numerical_rank(T) < len(rows):
            raise MechanismError(f"{where}: field 'twists' holds linearly dependent twists; "
                                 f"give a basis of the joint's freedoms")
        return T
    return basis


# --------------------------------------------------------------------------- the registry
_AXIAL = {"point": POINT, "axis": DIRECTION}


def _twists_entry(motion: str) -> JointType:
    return JointType("twists", motion, None, ("twists",), "general joint given by a basis of its freedom twists",
                     _given_twists(MOTIONS[motion]), {"twists": FieldMotion("twist", "each")},
                     count_field="twists", count_rule="number of twists", max_count=lambda D: D,
                     freedom_of_count=lambda k, D: k,
                     finite_unavailable="'twists' joints state first-order freedoms only; their finite motion is "
                                        "not given (describe the joint by its type, for example R, P, U or S)")


_ENTRIES = [
    JointType("R", "spatial", 1, ("point", "axis"), "revolute (hinge) about an axis", _revolute, _AXIAL),
    JointType("P", "spatial", 1, ("axis",), "prismatic (slider) along a direction", _prismatic,
              {"axis": DIRECTION}),
    JointType("H", "spatial", 1, ("point", "axis", "pitch"), "helical (screw) about an axis with a pitch",
              _helical, _AXIAL),
    JointType("C", "spatial", 2, ("point", "axis"), "cylindrical: turns about and slides along one axis",
              _cylindrical, _AXIAL),
    JointType("U", "spatial", 2, ("point", "axes"), "universal (Hooke's) joint: two intersecting axes",
              _universal, {"point": POINT, "axes": FieldMotion("direction", "each")}),
    JointType("S", "spatial", 3, ("point",), "spherical (ball) joint about a point", _spherical_ball,
              {"point": POINT}),
    JointType("E", "spatial", 3, ("normal",), "planar contact: slides on a plane and turns about its normal",
              _planar_contact, {"normal": DIRECTION}),
    JointType("lines", "spatial", None, ("lines",), "point contacts or two-ball rods: one constraint line each",
              _contact_lines, count_field="lines", count_rule="6 - number of lines", max_count=lambda D: 6,
              freedom_of_count=lambda k, D: 6 - k, finite=False,
              finite_unavailable="'lines' (point contact) joints; their finite motion depends on the contact "
                                 "surfaces, which the mechanism does not give"),
    _twists_entry("spatial"),
    JointType("R", "planar", 1, ("point",), "revolute (hinge) about an axis", _planar_revolute,
              {"point": POINT}, pole="joint"),
    JointType("P", "planar", 1, ("axis",), "prismatic (slider) along a direction", _planar_prismatic,
              {"axis": DIRECTION}, pole="prismatic"),
    JointType("slot", "planar", 2, ("point", "axis"),
              "planar pin in a slot: turns about the pin and slides along the slot", _pin_in_slot,
              {"point": POINT, "axis": FieldMotion("direction", 1)}),
    _twists_entry("planar"),
    JointType("R", "spherical", 1, ("axis",), "revolute (hinge) about an axis", _spherical_revolute,
              _AXIAL, optional=("point",)),
    _twists_entry("spherical"),
]

JOINTS: dict[tuple[str, str], JointType] = {(t.motion, t.name): t for t in _ENTRIES}
"""The registry, ``(motion, type) -> JointType``."""

GEOMETRY_FIELDS = ("point", "axis", "pitch", "axes", "normal", "lines", "twists")
"""Every geometry field a joint can have (the fields of :class:`~mobilitylab.core.model.Joint`)."""


def names(motion: str) -> list[str]:
    """The joint types of one motion type, in registry order.

    >>> names("spherical")
    ['R', 'twists']
    """
    return [kind for (mo, kind) in JOINTS if mo == motion]


def descriptions() -> dict[str, str]:
    """One description per joint type name (the first entry's), in registry order.

    >>> list(descriptions())[:3]
    ['R', 'P', 'H']
    """
    out: dict[str, str] = {}
    for spec in JOINTS.values():
        out.setdefault(spec.name, spec.description)
    return out


def joint_type(motion: str, kind: str, where: str = "joint") -> JointType:
    """The registry entry of ``kind`` for ``motion``, or a one-line error naming the allowed types.

    The error names the types allowed for the motion (here ``'R', 'P', 'slot', 'twists'``):

    >>> joint_type("planar", "S", "joint 'A'")
    Traceback (most recent call last):
    ...
    mobilitylab.core.errors.MechanismError: joint 'A': unknown joint type 'S' for a planar mechanism (field 'type' ...
    """
    try:
        return JOINTS[(motion, kind)]
    except (KeyError, TypeError):
        allowed = ", ".join(map(repr, names(motion)))
        raise MechanismError(f"{where}: unknown joint type {kind!r} for a {motion} mechanism "
                             f"(field 'type' must be one of {allowed})") from None


def moved_geometry(joint: Any, motion: str, frames: Sequence[np.ndarray],
                   center: Sequence[float] | None = None) -> dict[str, Any]:
    """The geometry fields of ``joint`` carried by the motion, following its entry's :attr:`JointType.moves`.

    ``frames[k]`` is the displacement of the frame reached after the joint's
    first ``k`` freedoms (``frames[0]`` is that of the joint's first body);
    fields the entry does not list keep their value.

    >>> from mobilitylab.core.kinematics import exp_twist_planar
    >>> from mobilitylab.core.model import Joint
    >>> turn = [exp_twist_planar([np.pi, 0.0, 0.0]), exp_twist_planar([np.pi / 2, 0.0, 0.0])]
    >>> moved = moved_geometry(Joint("slot", ("a", "b"), point=(1, 0), axis=(1, 0)), "planar", turn)
    >>> np.round(moved["point"], 12).tolist(), np.round(moved["axis"], 12).tolist()   # the slot turns with the pin
    ([-1.0, 0.0], [0.0, 1.0])
    """
    g = group(motion)
    out: dict[str, Any] = {}
    for name, how in joint_type(motion, joint.type).moves.items():
        value = getattr(joint, name)
        if value is None:
            continue
        items = value if how.after == "each" else [value]
        moved = []
        for k, item in enumerate(items):
            M = frames[k if how.after == "each" else how.after]
            if how.kind == "point":
                moved.append(transform_point(M, item, motion, center).tolist())
            elif how.kind == "direction":
                moved.append(transform_direction(M, item, motion).tolist())
            else:
                moved.append((g.adjoint(M) @ np.asarray(item, float)).tolist())
        out[name] = moved if how.after == "each" else moved[0]
    return out
