"""Bounded readers: every input file is checked for what would make its parser hang, recurse or
allocate without end (size, nesting depth, number length, decompressed size) before it is parsed.

JSON: Python's json module recurses once per `[`/`{` (20,000 nested brackets is a RecursionError),
turns a 5,000-digit integer into a ValueError (int max_str_digits) and accepts NaN, Infinity and
1e999 (= inf), none of them JSON (RFC 8259 section 6). A pre-scan in numpy finds the first two in
milliseconds, before json.loads; the parser's hooks refuse the rest. NPZ: np.load's size limit is
the compressed file; a 3 MB archive of zeros inflates to gigabytes, and an .npy header may declare
a shape far larger than its data (numpy allocates the declared shape first). Every failure is an
`error([Problem(file, line, col, "", message)])` naming the file."""
from __future__ import annotations

import io
import json
import math
import zipfile
from pathlib import Path

import numpy as np

from .errors import InputError, Problem

MAX_JSON_BYTES = 64 * 2**20
MAX_JSON_DEPTH = 200          # nesting of [ and {: ringc's own files nest at most 6 deep
MAX_NUMBER_DIGITS = 100       # a float64 has 17 significant digits; an integer ringc reads fits in 64 bits
MAX_NPZ_BYTES = 64 * 2**20
MAX_NPZ_UNCOMPRESSED_BYTES = 1024 * 2**20
MAX_NPZ_MEMBERS = 64


def _fail(error, file: str, line: int | None, column: int | None, message: str):
    return error([Problem(file, line, column, "", message)])


def _line_col(data: np.ndarray, offset: int) -> tuple[int, int]:
    """1-based line and column of byte `offset`."""
    newlines = np.flatnonzero(data[:offset] == ord("\n"))
    line = len(newlines) + 1
    column = offset - (int(newlines[-1]) if len(newlines) else -1)
    return line, column


def _string_quotes(data: np.ndarray) -> np.ndarray:
    """Offsets of the quotes that open or close a JSON string, in order: a quote counts unless an odd
    number of backslashes precede it (RFC 8259 section 7)."""
    quotes = np.flatnonzero(data == ord('"'))
    backslashes = np.flatnonzero(data == ord("\\"))
    if not len(backslashes):
        return quotes
    run_starts = np.flatnonzero(np.diff(backslashes, prepend=-2) != 1)      # index in `backslashes` of each run's first
    after = quotes[np.isin(quotes - 1, backslashes)]
    last = np.searchsorted(backslashes, after - 1)                           # the backslash just before each such quote
    first = run_starts[np.searchsorted(run_starts, last, side="right") - 1]
    escaped = after[(last - first + 1) % 2 == 1]
    return np.setdiff1d(quotes, escaped, assume_unique=True)


def _outside(offsets: np.ndarray, quotes: np.ndarray) -> np.ndarray:
    """True for each offset outside a string: an even number of string quotes before it."""
    return np.searchsorted(quotes, offsets) % 2 == 0


def _check_depth(data: np.ndarray, quotes: np.ndarray, file: str, error, max_depth: int) -> None:
    opening = (data == ord("[")) | (data == ord("{"))
    brackets = np.flatnonzero(opening | (data == ord("]")) | (data == ord("}")))
    brackets = brackets[_outside(brackets, quotes)]
    depth = np.cumsum(np.where(opening[brackets], 1, -1))
    too_deep = np.flatnonzero(depth > max_depth)
    if len(too_deep):
        line, column = _line_col(data, int(brackets[too_deep[0]]))
        raise _fail(error, file, line, column, f"expected JSON nested at most {max_depth} deep "
                                               f"(brackets go deeper here)")


def _check_numbers(data: np.ndarray, quotes: np.ndarray, file: str, error, max_digits: int) -> None:
    digit = ((data >= ord("0")) & (data <= ord("9"))).view(np.int8)
    edges = np.diff(digit, prepend=np.int8(0), append=np.int8(0))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    long = np.flatnonzero(stops - starts > max_digits)
    long = long[_outside(starts[long], quotes)]           # a long run of digits inside a string is text
    if len(long):
        at = int(starts[long[0]])
        line, column = _line_col(data, at)
        raise _fail(error, file, line, column, f"expected numbers of at most {max_digits} digits "
                                               f"(got one of {int(stops[long[0]] - at)} digits)")


def check_json_text(text: str, file: str, error=InputError, max_depth: int = MAX_JSON_DEPTH,
                    max_digits: int = MAX_NUMBER_DIGITS) -> None:
    """Refuse JSON text nested deeper than `max_depth` or holding a number longer than `max_digits`,
    in linear time and without recursion, so neither json.loads nor pydantic's parser sees it."""
    data = np.frombuffer(text.encode("utf-8", "surrogatepass"), dtype=np.uint8)
    quotes = _string_quotes(data)
    _check_depth(data, quotes, file, error, max_depth)
    _check_numbers(data, quotes, file, error, max_digits)


def loads_json(text: str, file: str, what: str, error=InputError):
    """The value of JSON `text` (already read, e.g. from stdin or a socket), bounded as check_json_text;
    NaN, Infinity and numbers that overflow a float refused."""
    check_json_text(text, file, error)

    def refuse_constant(name: str):
        raise ValueError(f"expected a finite number in {what} (got {name}, which JSON does not have)")

    def finite_float(literal: str) -> float:
        value = float(literal)
        if not math.isfinite(value):
            raise ValueError(f"expected a finite number in {what} (got {literal}, beyond a float's range)")
        return value

    try:
        return json.loads(text, parse_constant=refuse_constant, parse_float=finite_float)
    except json.JSONDecodeError as exc:
        raise _fail(error, file, exc.lineno, exc.colno, f"invalid JSON: {exc.msg} (expected {what})") from None
    except (ValueError, RecursionError) as exc:
        line, column = _constant_at(text)
        raise _fail(error, file, line, column, str(exc) if str(exc).startswith("expected") else
                    f"expected {what} in JSON ({exc})") from None


def _constant_at(text: str) -> tuple[int | None, int | None]:
    """(line, column) of the first NaN / Infinity / overflowing number outside a string, for the message."""
    import re

    match = re.search(r'(?<![\w."])(NaN|-?Infinity|-?[0-9.]+[eE]\+?[0-9]{3,})(?![\w"])', text)
    if match is None:
        return None, None
    line = text.count("\n", 0, match.start()) + 1
    return line, match.start() - (text.rfind("\n", 0, match.start()) + 1) + 1


def read_json(path: str | Path, what: str, max_bytes: int = MAX_JSON_BYTES, error=InputError):
    """The parsed value of a JSON file: a regular file of at most `max_bytes`, UTF-8, bounded as
    loads_json. `what` says what the file should be ("a placement file")."""
    from .fileio import read_input_text

    text = read_input_text(path, max_bytes, what, error)
    return loads_json(text, str(path), what, error)


def _npy_declared_bytes(member: zipfile.ZipExtFile) -> int:
    """The bytes an .npy member's header declares (shape x item size): numpy allocates this before
    it reads the data, so it must fit what the member holds."""
    version = np.lib.format.read_magic(member)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(member)
    else:
        shape, _, dtype = np.lib.format.read_array_header_2_0(member)
    return math.prod(shape) * dtype.itemsize


def _check_npz_members(archive: zipfile.ZipFile, file: str, what: str, error, max_uncompressed_bytes: int,
                       max_members: int) -> None:
    members = archive.infolist()
    if len(members) > max_members:
        raise _fail(error, file, None, None, f"expected {what} of at most {max_members} arrays (got {len(members)})")
    total = sum(m.file_size for m in members)
    if total > max_uncompressed_bytes:
        raise _fail(error, file, None, None, f"expected {what} of at most {max_uncompressed_bytes // 2**20} MiB "
                                             f"uncompressed (its arrays hold {total / 2**20:.1f} MiB)")
    for m in members:
        if not m.filename.endswith(".npy"):
            raise _fail(error, file, None, None, f"expected {what}: an NPZ of .npy arrays (got member {m.filename!r})")
        try:
            with archive.open(m) as member:
                declared = _npy_declared_bytes(member)
        except (ValueError, OSError, EOFError, zipfile.BadZipFile, SyntaxError) as exc:
            raise _fail(error, file, None, None, f"expected {what}: array {m.filename!r} is not a valid .npy ({exc})") \
                from None
        if declared > m.file_size:
            raise _fail(error, file, None, None, f"expected {what}: array {m.filename!r} declares {declared} bytes "
                                                 f"but holds {m.file_size} (a truncated or forged file)")


def read_npz(path: str | Path, what: str, max_bytes: int = MAX_NPZ_BYTES,
             max_uncompressed_bytes: int = MAX_NPZ_UNCOMPRESSED_BYTES, max_members: int = MAX_NPZ_MEMBERS,
             error=InputError) -> dict[str, np.ndarray]:
    """Every array of an NPZ file (name -> array, loaded now): a regular file of at most `max_bytes`
    whose members together inflate to at most `max_uncompressed_bytes`, each header's shape within
    its data, no pickled objects."""
    from .fileio import check_input_file

    file = str(path)
    check_input_file(path, max_bytes, what, error)
    try:
        with open(path, "rb") as handle:
            raw = handle.read(max_bytes + 1)
    except OSError as exc:
        raise _fail(error, file, None, None, f"cannot read {what}: {exc.strerror}") from None
    try:
        with zipfile.ZipFile(io.BytesIO(raw)) as archive:
            _check_npz_members(archive, file, what, error, max_uncompressed_bytes, max_members)
        with np.load(io.BytesIO(raw), allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
    except InputError:
        raise
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
        raise _fail(error, file, None, None, f"expected {what} (an NPZ archive, as numpy.savez writes): {exc}") from None


def count_rows(text: str, limit: int, file: str, what: str, error=InputError) -> None:
    """Refuse text of more than `limit` lines before a parser sees it, naming the line where the
    limit is passed."""
    from .fileio import line_of_item

    line = line_of_item(text, b"\n", limit)
    if line is not None:
        raise _fail(error, file, line, None, f"expected {what} of at most {limit} rows (more from this line on)")
