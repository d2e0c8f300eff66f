"""Quantities written as strings with units (`10 ms`, `-50 deg`, `1.2 rad/s`).

A small explicit table instead of a units library: the spec needs five
dimensions, parsing must not import Brian2 (so that `ringc --help` and spec
checks stay fast), and error messages must list exactly the units accepted.
Values are converted to SI (seconds, radians, rad/s, Hz)."""
from __future__ import annotations

import math
import re
from typing import Annotated, Any

from pydantic import BeforeValidator, PlainSerializer, WithJsonSchema
from pydantic_core import PydanticCustomError

# dimension -> {unit symbol: factor to the SI unit of that dimension}
UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "min": 60.0},
    "angle": {"rad": 1.0, "mrad": 1e-3, "deg": math.pi / 180.0},
    "angular velocity": {"rad/s": 1.0, "deg/s": math.pi / 180.0, "rad/ms": 1e3},
    "frequency": {"Hz": 1.0, "kHz": 1e3},
}
EXAMPLES = {"time": "10 ms", "angle": "-50 deg", "angular velocity": "1.2 rad/s", "frequency": "100 Hz"}
SI_UNIT = {"time": "s", "angle": "rad", "angular velocity": "rad/s", "frequency": "Hz"}

# Units of quantities a ring spec never holds: named, so `10 mV` for a time says what it is.
OTHER_UNITS = {**dict.fromkeys(("V", "mV", "uV"), "voltage"), **dict.fromkeys(("A", "mA", "uA", "nA", "pA"), "current"),
               **dict.fromkeys(("F", "nF", "pF"), "capacitance"), **dict.fromkeys(("m", "cm", "mm"), "length")}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_QUANTITY = re.compile(rf"^\s*({_NUMBER})\s*([A-Za-z/]+)\s*$")


def dimension_of(unit: str) -> str | None:
    """The dimension a unit symbol belongs to, or None if unknown."""
    for dimension, table in UNITS.items():
        if unit in table:
            return dimension
    return None


def _a(noun: str) -> str:
    return f"{'an' if noun[0] in 'aeiou' else 'a'} {noun}"


def parse_quantity(text: Any, dimension: str) -> float:
    """Parse `"<number> <unit>"` of the given dimension into its SI value.

    Raises PydanticCustomError (so it becomes a located spec error) naming the
    expected dimension, the accepted units and what was found."""
    accepted = ", ".join(UNITS[dimension])
    expected = f"{_a(dimension)} with a unit, such as '{EXAMPLES[dimension]}' (units: {accepted})"
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise PydanticCustomError("quantity", "expected {expected} (got {got})",
                                  {"expected": expected, "got": repr(text)})
    if isinstance(text, (int, float)):
        raise PydanticCustomError(
            "quantity_no_unit", "expected {expected} (got the bare number {got}; add a unit)",
            {"expected": expected, "got": repr(text)})
    match = _QUANTITY.match(text)
    if not match:
        raise PydanticCustomError("quantity", "expected {expected} (got {got})",
                                  {"expected": expected, "got": repr(text)})
    number, unit = float(match.group(1)), match.group(2)
    if unit in UNITS[dimension]:
        return number * UNITS[dimension][unit]
    found = dimension_of(unit) or OTHER_UNITS.get(unit)
    if found is None:
        raise PydanticCustomError("quantity_unit", "expected {expected} (got unknown unit {got})",
                                  {"expected": expected, "got": repr(unit)})
    raise PydanticCustomError(
        "quantity_dimension", "expected {expected} (got {got}, which is {found})",
        {"expected": expected, "got": repr(text), "found": _a(found)})


def format_quantity(value_si: float, dimension: str, unit: str | None = None) -> str:
    """Inverse of parse_quantity, for writing specs back (exact for SI units)."""
    unit = unit or SI_UNIT[dimension]
    return f"{value_si / UNITS[dimension][unit]!r} {unit}"


def _quantity_type(dimension: str):
    return Annotated[
        float,
        BeforeValidator(lambda v, _d=dimension: parse_quantity(v, _d)),
        PlainSerializer(lambda v, _d=dimension: format_quantity(v, _d), return_type=str),
        WithJsonSchema({
            "type": "string",
            "pattern": rf"^\s*{_NUMBER}\s*({'|'.join(re.escape(u) for u in UNITS[dimension])})\s*$",
            "description": f"{dimension}, e.g. '{EXAMPLES[dimension]}'; stored in {SI_UNIT[dimension]}",
        }),
    ]


Time = _quantity_type("time")                        # seconds
Angle = _quantity_type("angle")                      # radians
AngularVelocity = _quantity_type("angular velocity")  # rad/s
Frequency = _quantity_type("frequency")              # Hz


READABLE_UNIT = {"s": ("time", None), "rad": ("angle", "deg"), "rad/s": ("angular velocity", "deg/s")}
_SI_QUANTITY = re.compile(rf"^\s*({_NUMBER})\s*(s|rad|rad/s)\s*$")


def readable_quantity(text: str) -> str:
    """'0.01 s' -> '10 ms', '0.8726646259971648 rad' -> '50 deg' (12 significant digits: the value
    read back differs from the SI one by under 1e-12 of itself); other strings unchanged. For
    specs ringc writes for people (calibrated, tuned)."""
    match = _SI_QUANTITY.match(text) if isinstance(text, str) else None
    if not match:
        return text
    value, unit = float(match.group(1)), match.group(2)
    dimension, readable = READABLE_UNIT[unit]
    if readable is None:            # time: ms below a second
        readable = "ms" if abs(value) < 1 and value != 0 else "s"
    return f"{value / UNITS[dimension][readable]:.12g} {readable}"


def readable_document(data):
    """readable_quantity on every string of a JSON-like document."""
    if isinstance(data, dict):
        return {key: readable_document(value) for key, value in data.items()}
    if isinstance(data, list):
        return [readable_document(value) for value in data]
    return readable_quantity(data)
