import math

import pytest
from pydantic_core import PydanticCustomError

from ringc.spec.units import format_quantity, parse_quantity


@pytest.mark.parametrize("text, dimension, expected", [
    ("10 ms", "time", 0.010), ("2s", "time", 2.0), ("-50 deg", "angle", -50 * math.pi / 180),
    ("1.2 rad/s", "angular velocity", 1.2), ("30 deg/s", "angular velocity", math.radians(30)),
    ("1e-1 ms", "time", 1e-4), ("100 Hz", "frequency", 100.0),
])
def test_parse_converts_to_si(text, dimension, expected):
    assert parse_quantity(text, dimension) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("text, dimension, fragment", [
    ("10 mV", "time", "which is a voltage"),
    ("10 deg", "time", "which is an angle"),
    ("3 rad", "angular velocity", "which is an angle"),
    (5, "time", "bare number 5; add a unit"),
    ("fast", "time", "got 'fast'"),
])
def test_parse_rejects_with_reason(text, dimension, fragment):
    with pytest.raises(PydanticCustomError) as info:
        parse_quantity(text, dimension)
    assert fragment in str(info.value)


def test_format_round_trips_exactly():
    value = parse_quantity("0.1 ms", "time")
    assert parse_quantity(format_quantity(value, "time"), "time") == value
