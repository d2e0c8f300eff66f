"""CSV files of joint signals with units in the header: `time [s],velocity [deg/s]`.

The header names each column and its unit, so a file says what it holds and
ringc can convert it (to s, rad, rad/s) or refuse it with a located message."""
from __future__ import annotations

import csv
import io
import re
from pathlib import Path

import numpy as np

from ..errors import DataFileError, Problem
from ..fileio import write_text
from .units import UNITS, _a, dimension_of

_HEADER = re.compile(r"^\s*([^\[\]]+?)\s*\[\s*([^\]]+?)\s*\]\s*$")


def _fail(file: str, line: int | None, message: str) -> DataFileError:
    return DataFileError([Problem(file, line, None, "", message)])


# Largest magnitude accepted per dimension, in SI: beyond these a file is a mistake
# (a 1e300 velocity, a time after 11 days), and the simulation would overflow or never end.
LIMITS_SI = {"time": 1e6, "angle": 1e4, "angular velocity": 1e3, "frequency": 1e6}
MAX_CSV_BYTES = 200 * 2**20
MAX_CSV_ROWS = 1_000_000   # counted before parsing (the row loop takes seconds per million rows)


def read_columns(path: str | Path, wanted: dict[str, str]) -> dict[str, np.ndarray]:
    """Read columns `{name: dimension}` from a unit-headed CSV, converted to SI.

    Every cell must be a finite number within LIMITS_SI, rows no longer than the
    header, column names unique; errors name the line. Returns the columns and,
    under the key `_line`, the file line of each row (for later located errors)."""
    from ..fileio import line_of_item, read_input_text

    file = str(path)
    text = read_input_text(path, MAX_CSV_BYTES, "CSV file", DataFileError)
    crowded = line_of_item(text, b"\n", MAX_CSV_ROWS + 1)
    if crowded is not None:
        raise _fail(file, crowded, f"expected at most {MAX_CSV_ROWS} data rows ({MAX_CSV_ROWS * 1e-3:g} s at one "
                                   "sample per ms; the run holds its input on a 1 ms grid): resample the signal")
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise _fail(file, 1, "expected a header such as 'time [s],velocity [deg/s]' (got an empty file)")
    columns: dict[str, tuple[int, str]] = {}
    for index, cell in enumerate(rows[0]):
        match = _HEADER.match(cell)
        if not match:
            raise _fail(file, 1, f"expected header cells 'name [unit]' such as 'time [s]' (got {cell!r})")
        if match.group(1) in columns:
            raise _fail(file, 1, f"column {match.group(1)!r} appears twice (cells {columns[match.group(1)][0] + 1} "
                                 f"and {index + 1})")
        columns[match.group(1)] = (index, match.group(2))
    data_rows = [(line, row) for line, row in enumerate(rows[1:], start=2) if row and any(c.strip() for c in row)]
    for line, row in data_rows:
        if len(row) > len(rows[0]):
            raise _fail(file, line, f"expected {len(rows[0])} cells as in the header (got {len(row)})")
    out: dict[str, np.ndarray] = {}
    for name, dimension in wanted.items():
        if name not in columns:
            raise _fail(file, 1, f"expected a column {name!r} with {_a(dimension)} unit (found columns: {', '.join(columns)})")
        index, unit = columns[name]
        if unit not in UNITS[dimension]:
            found = dimension_of(unit)
            what = f"{_a(found)} unit" if found else "an unknown unit"
            raise _fail(file, 1, f"column {name!r}: expected {_a(dimension)} unit ({', '.join(UNITS[dimension])}) "
                                 f"(got {unit!r}, {what})")
        values = []
        limit = LIMITS_SI[dimension] / UNITS[dimension][unit]
        for line, row in data_rows:
            got = row[index] if index < len(row) else None
            try:
                value = float(got)
            except (TypeError, ValueError):
                raise _fail(file, line, f"column {name!r}: expected a number "
                                        f"(got {'a missing cell' if got is None else repr(got)})") from None
            if not (np.isfinite(value) and abs(value) <= limit):
                raise _fail(file, line, f"column {name!r}: expected a finite number within +-{limit:.6g} {unit} "
                                        f"(got {got.strip()!r})")
            values.append(value)
        out[name] = np.asarray(values) * UNITS[dimension][unit]
    if not data_rows:
        raise _fail(file, 2, "expected at least one data row (got only the header)")
    out["_line"] = np.asarray([line for line, _ in data_rows])
    return out


def check_time(file: str, time_s: np.ndarray, lines: np.ndarray | None = None) -> None:
    lines = lines if lines is not None else np.arange(len(time_s)) + 2
    bad = np.nonzero(np.diff(time_s) <= 0)[0]
    if bad.size:
        raise _fail(file, int(lines[bad[0] + 1]), f"expected strictly increasing time (got {float(time_s[bad[0] + 1])!r} s "
                                                  f"after {float(time_s[bad[0]])!r} s)")
    if time_s[0] < 0:
        raise _fail(file, int(lines[0]), f"expected time >= 0 (got {float(time_s[0])!r} s)")


def read_signal(path: str | Path, time_column: str, value_column: str, dimension: str) -> tuple[np.ndarray, np.ndarray]:
    """(time_s, value_si) from a unit-headed CSV."""
    cols = read_columns(path, {time_column: "time", value_column: dimension})
    check_time(str(path), cols[time_column], cols["_line"])
    return cols[time_column], cols[value_column]


def _cells(values: np.ndarray) -> list[str]:
    """Integers as integers (neuron 3, not 3.0); floats with 12 significant digits, so
    0.1 + 0.2 is written 0.3, not 0.30000000000000004."""
    if np.issubdtype(values.dtype, np.integer):
        return [str(int(x)) for x in values]
    return [format(float(x), ".12g") for x in values]


def write_columns(path: str | Path, columns: dict[str, tuple[str, np.ndarray]]) -> Path:
    """Write `{name: (unit, values)}` atomically (temporary name, then rename)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    names = list(columns)
    writer.writerow([f"{n} [{columns[n][0]}]" for n in names])
    cells = [_cells(np.asarray(columns[n][1])) for n in names]
    writer.writerows(zip(*cells))
    return write_text(path, buffer.getvalue())
