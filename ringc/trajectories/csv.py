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
from ..spec.units import UNITS, dimension_of

_HEADER = re.compile(r"^\s*([^\[\]]+?)\s*\[\s*([^\]]+?)\s*\]\s*$")


def _fail(file: str, line: int | None, message: str) -> DataFileError:
    return DataFileError([Problem(file, line, None, "", message)])


def read_columns(path: str | Path, wanted: dict[str, str]) -> dict[str, np.ndarray]:
    """Read columns `{name: dimension}` from a unit-headed CSV, converted to SI.

    Rows must be numeric; time (if asked) must be strictly increasing."""
    file = str(path)
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except FileNotFoundError:
        raise _fail(file, None, "expected a CSV file (no such file)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise _fail(file, None, f"cannot read CSV: {exc}") from None
    if not rows:
        raise _fail(file, 1, "expected a header such as 'time [s],velocity [deg/s]' (got an empty file)")
    columns: dict[str, tuple[int, str]] = {}
    for index, cell in enumerate(rows[0]):
        match = _HEADER.match(cell)
        if not match:
            raise _fail(file, 1, f"expected header cells 'name [unit]' such as 'time [s]' (got {cell!r})")
        columns[match.group(1)] = (index, match.group(2))
    out: dict[str, np.ndarray] = {}
    for name, dimension in wanted.items():
        if name not in columns:
            raise _fail(file, 1, f"expected a column {name!r} with a {dimension} unit (found columns: {', '.join(columns)})")
        index, unit = columns[name]
        if unit not in UNITS[dimension]:
            found = dimension_of(unit)
            what = f"a {found} unit" if found else "an unknown unit"
            raise _fail(file, 1, f"column {name!r}: expected a {dimension} unit ({', '.join(UNITS[dimension])}) "
                                 f"(got {unit!r}, {what})")
        values = []
        for line, row in enumerate(rows[1:], start=2):
            if not row or all(not c.strip() for c in row):
                continue
            try:
                values.append(float(row[index]))
            except (IndexError, ValueError):
                got = row[index] if index < len(row) else "a missing cell"
                raise _fail(file, line, f"column {name!r}: expected a number (got {got!r})") from None
        out[name] = np.asarray(values) * UNITS[dimension][unit]
    lengths = {len(v) for v in out.values()}
    if lengths == {0}:
        raise _fail(file, 2, "expected at least one data row (got only the header)")
    return out


def check_time(file: str, time_s: np.ndarray) -> None:
    bad = np.nonzero(np.diff(time_s) <= 0)[0]
    if bad.size:
        raise _fail(file, int(bad[0]) + 3, f"expected strictly increasing time (got {float(time_s[bad[0] + 1])!r} s "
                                           f"after {float(time_s[bad[0]])!r} s)")
    if time_s[0] < 0:
        raise _fail(file, 2, f"expected time >= 0 (got {float(time_s[0])!r} s)")


def read_signal(path: str | Path, time_column: str, value_column: str, dimension: str) -> tuple[np.ndarray, np.ndarray]:
    """(time_s, value_si) from a unit-headed CSV."""
    cols = read_columns(path, {time_column: "time", value_column: dimension})
    check_time(str(path), cols[time_column])
    return cols[time_column], cols[value_column]


def write_columns(path: str | Path, columns: dict[str, tuple[str, np.ndarray]]) -> Path:
    """Write `{name: (unit, values)}` atomically (temporary name, then rename)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    names = list(columns)
    writer.writerow([f"{n} [{columns[n][0]}]" for n in names])
    for row in zip(*(columns[n][1] for n in names)):
        writer.writerow([repr(float(x)) for x in row])
    return write_text(path, buffer.getvalue())
