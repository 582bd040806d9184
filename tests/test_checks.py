"""mobilitylab.core.checks: every accepted and every refused input, with the exact message."""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.core.checks import (
    check_list,
    check_number,
    check_screw,
    check_unit,
    check_vector,
    check_vector3,
)
from mobilitylab.core.errors import MechanismError

W = "joint 'A' (#1)"


def refused(fn, *args):
    with pytest.raises(MechanismError) as err:
        fn(*args)
    return str(err.value)


def test_check_vector_accepts_lists_tuples_arrays_and_ints():
    for value in ([1, 2, 3], (1.0, 2.0, 3.0), np.array([1, 2, 3]), [np.int64(1), 2.0, np.float32(3)]):
        out = check_vector(value, 3, W, "point")
        assert out.dtype == float and out.tolist() == [1.0, 2.0, 3.0]
    assert check_vector([0, 0], 2, W, "point").tolist() == [0.0, 0.0]


@pytest.mark.parametrize("value, message", [
    ("abc", "joint 'A' (#1): field 'point' must be a list of 3 numbers"),
    (b"ab", "joint 'A' (#1): field 'point' must be a list of 3 numbers"),
    ({"x": 1}, "joint 'A' (#1): field 'point' must be a list of 3 numbers"),
    (["a", 1, 2], "joint 'A' (#1): field 'point' must be a list of 3 numbers"),
    ([[1, 2], [3]], "joint 'A' (#1): field 'point' must be a list of 3 numbers"),
    ([1, 2], "joint 'A' (#1): field 'point' must have 3 coordinates, got 2 coordinates"),
    ([1, 2, 3, 4], "joint 'A' (#1): field 'point' must have 3 coordinates, got 4 coordinates"),
    ([[1, 2, 3]], "joint 'A' (#1): field 'point' must have 3 coordinates, got shape (1, 3)"),
    (5.0, "joint 'A' (#1): field 'point' must have 3 coordinates, got shape ()"),
    ([1, float("nan"), 3], "joint 'A' (#1): field 'point' has a non-finite value"),
    ([1, 2, float("-inf")], "joint 'A' (#1): field 'point' has a non-finite value"),
])
def test_check_vector_refuses(value, message):
    assert refused(check_vector, value, 3, W, "point") == message


def test_check_unit_normalises_and_refuses_zero():
    assert check_unit([0, 0, 2], 3, W, "axis").tolist() == [0.0, 0.0, 1.0]
    assert np.allclose(check_unit([3, 4], 2, W, "axis"), [0.6, 0.8], rtol=1e-15)
    assert check_unit([0, -1e-30, 0], 3, W, "axis").tolist() == [0.0, -1.0, 0.0]
    assert refused(check_unit, [0, 0, 0], 3, W, "axis") == "joint 'A' (#1): field 'axis' must not be the zero vector"
    assert refused(check_unit, [0, 0], 3, W, "axis") == ("joint 'A' (#1): field 'axis' must have 3 coordinates, "
                                                         "got 2 coordinates")


def test_check_number():
    assert check_number(2, W, "pitch") == 2.0 and isinstance(check_number(2, W, "pitch"), float)
    assert check_number(np.float32(0.5), W, "pitch") == 0.5
    assert check_number(np.int64(-3), W, "pitch") == -3.0
    assert check_number(0, W, "pitch") == 0.0
    for bad in ("1", None, [1], True, False, np.array([1.0])):
        assert refused(check_number, bad, W, "pitch") == "joint 'A' (#1): field 'pitch' must be a number"
    for bad in (float("nan"), float("inf"), -float("inf")):
        assert refused(check_number, bad, W, "pitch") == "joint 'A' (#1): field 'pitch' must be finite"


def test_check_list():
    assert check_list((1, 2), W, "lines") == [1, 2]
    assert check_list([[0, 0, 0]], W, "lines") == [[0, 0, 0]]
    assert len(check_list(np.zeros((2, 3)), W, "twists")) == 2
    for bad in ("ab", b"ab", {"a": 1}, 3, None):
        assert refused(check_list, bad, W, "lines") == "joint 'A' (#1): field 'lines' must be a list"
    for empty in ([], (), np.zeros((0, 3))):
        assert refused(check_list, empty, W, "lines") == "joint 'A' (#1): field 'lines' must not be empty"


def test_check_vector3_and_screw():
    assert check_vector3((1, 2, 3), "point P").tolist() == [1.0, 2.0, 3.0]
    assert check_vector3([1, 2, 3], "p").dtype == float and check_screw(range(6)).dtype == float
    assert refused(check_vector3, (1, 2), "point P") == "point P must be 3 finite numbers, got (1, 2)"
    assert refused(check_vector3, (1, 2, np.nan), "point P").startswith("point P must be 3 finite numbers")
    assert check_screw(range(6)).tolist() == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    assert refused(check_screw, [1] * 5) == ("screw must be 6 finite numbers (first part, second part), "
                                             "got shape (5,)")
    assert refused(check_screw, [1, 1, 1, 1, 1, np.inf], "wrench W").startswith("wrench W must be 6 finite")


def test_check_vector_names_an_integer_beyond_the_float_range():
    """10**400 cannot become a float (numpy raises OverflowError): a one-line error naming the field."""
    with pytest.raises(MechanismError, match=r"joint #1: field 'point' has a value beyond the float range"):
        check_vector([10**400, 0, 0], 3, "joint #1", "point")
    assert check_vector([10**300, 0, 0], 3, "joint #1", "point")[0] == 1e300


def test_check_vector_finds_a_non_finite_value_in_any_position():
    for k in range(3):
        for bad in (np.inf, -np.inf, np.nan):
            v = [1.0, 2.0, 3.0]
            v[k] = bad
            with pytest.raises(MechanismError, match="non-finite"):
                check_vector(v, 3, "joint #1", "point")
    assert check_vector([1e308, 1e308, -1e308], 3, "joint #1", "point").tolist() == [1e308, 1e308, -1e308]
