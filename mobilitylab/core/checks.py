"""Input checks shared by the model and the screw constructors.

Each ``check_*`` function returns the checked value as a float array or number,
or raises :class:`~mobilitylab.core.errors.MechanismError` with a message that
names where the value came from (which joint, which field).

>>> check_unit([0, 0, 2], 3, "joint 'A'", "axis")
array([0., 0., 1.])
>>> check_number("1", "joint 'A'", "pitch")
Traceback (most recent call last):
...
mobilitylab.core.errors.MechanismError: joint 'A': field 'pitch' must be a number
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mobilitylab.core.errors import MechanismError


def check_vector(value: Any, size: int, where: str, field_name: str) -> np.ndarray:
    """Check a coordinate vector: right length, all finite numbers.

    >>> check_vector([1, 2], 3, "joint 'A'", "point")
    Traceback (most recent call last):
    ...
    mobilitylab.core.errors.MechanismError: joint 'A': field 'point' must have 3 coordinates, got 2 coordinates
    """
    if isinstance(value, (str, bytes, dict)):
        raise MechanismError(f"{where}: field {field_name!r} must be a list of {size} numbers")
    if isinstance(value, (list, tuple)) and any(isinstance(x, (str, bytes, bool, np.bool_)) for x in value):
        raise MechanismError(f"{where}: field {field_name!r} must be a list of {size} numbers")
    try:
        arr = np.asarray(value, dtype=float)
    except OverflowError:                          # an integer beyond the float range
        raise MechanismError(f"{where}: field {field_name!r} has a value beyond the float range") from None
    except (TypeError, ValueError):
        raise MechanismError(f"{where}: field {field_name!r} must be a list of {size} numbers") from None
    if arr.shape != (size,):
        got = f"{arr.shape[0]} coordinates" if arr.ndim == 1 else f"shape {arr.shape}"
        raise MechanismError(f"{where}: field {field_name!r} must have {size} coordinates, got {got}")
    if not all(map(math.isfinite, arr.tolist())):  # a few numbers: cheaper than np.isfinite(arr).all()
        raise MechanismError(f"{where}: field {field_name!r} has a non-finite value")
    return arr


def check_unit(value: Any, size: int, where: str, field_name: str) -> np.ndarray:
    """A checked direction (:func:`check_vector`), divided by its length; the zero vector is an error.

    >>> check_unit([3, 4], 2, "joint 'P'", "axis")
    array([0.6, 0.8])
    """
    arr = check_vector(value, size, where, field_name)
    norm = math.sqrt(float(arr @ arr))             # np.linalg.norm's own formula, without its overhead
    if norm == 0.0:
        raise MechanismError(f"{where}: field {field_name!r} must not be the zero vector")
    return arr / norm


def check_number(value: Any, where: str, field_name: str) -> float:
    """A finite real number (not a boolean, not a string).

    >>> check_number(0.25, "joint 'H'", "pitch")
    0.25
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise MechanismError(f"{where}: field {field_name!r} must be a number")
    if not np.isfinite(value):
        raise MechanismError(f"{where}: field {field_name!r} must be finite")
    return float(value)


def check_list(value: Any, where: str, field_name: str) -> list:
    """A non-empty list (or tuple or array) as a list.

    >>> check_list((1, 2), "joint 'U'", "axes")
    [1, 2]
    """
    if isinstance(value, (str, bytes, dict)) or not isinstance(value, (list, tuple, np.ndarray)):
        raise MechanismError(f"{where}: field {field_name!r} must be a list")
    if len(value) == 0:
        raise MechanismError(f"{where}: field {field_name!r} must not be empty")
    return list(value)


def check_vector3(x: Any, what: str) -> np.ndarray:
    """Three finite numbers as a float array; the message names ``what``.

    >>> check_vector3((0, 0, 1), "direction")
    array([0., 0., 1.])
    """
    a = np.asarray(x, dtype=float)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise MechanismError(f"{what} must be 3 finite numbers, got {x!r}")
    return a


def check_screw(x: Any, what: str = "screw") -> np.ndarray:
    """Six finite numbers (a line, twist or wrench) as a float array; the message names ``what``.

    >>> check_screw([0, 0, 1, 0, 0, 0]).shape
    (6,)
    """
    a = np.asarray(x, dtype=float)
    if a.shape != (6,) or not np.all(np.isfinite(a)):
        raise MechanismError(f"{what} must be 6 finite numbers (first part, second part), got shape {a.shape}")
    return a


