"""A board's recording read and checked (the first half of `ringc decode`, board_decode.py the
second): samna-like events (chip_id, core_id, neuron_id, timestamp) and the recording's own
metadata, bounded before they are parsed, and written back (`write_events_csv`).

What was recorded is the recording's own metadata: a CSV's first line `# ringc-recording: {JSON}`,
an NPZ's 0-d string array `metadata` (protocol, duration_s, k, k_steps, mismatch_seed, source,
placement_rings, ...), or `--protocol` for a recording without it (an older file, another tool).

Events come as CSV (`chip_id,core_id,neuron_id,timestamp`, units in brackets optional; timestamps
in us, or [ms] / [s] converted) or NPZ (an `events` array with fields chip, core, neuron, t_us, as
the emulator's spikes.npz, or four arrays chip_id, core_id, neuron_id, timestamp in us)."""
from __future__ import annotations

import json
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ....errors import DataFileError, InputError, Problem
from ..emulator.chip import SPIKE_DTYPE
from .protocols import WINDOW_S

COLUMNS = ("chip_id", "core_id", "neuron_id", "timestamp")


PROTOCOLS = ("translation", "drift", "velocity-sweep", "acceleration", "tracking")


SOURCES = ("emulator", "board")


METADATA_PREFIX = "# ringc-recording:"


MAX_METADATA_CHARS = 64 * 1024        # one line of JSON: a k(t) of a few thousand steps fits


TIME_UNITS_US = {"": 1.0, "us": 1.0, "ms": 1e3, "s": 1e6}


# The longest recording decoded: an hour is 72,000 windows of 50 ms per ring (decoded.csv of about
# 2 MB per ring), 300 times ringc's longest protocol (the 12 s translation); a timestamp beyond it is
# a corrupt event (one at 1e11 us made 2 million NaN windows, 23 MB), not a longer run.
MAX_RECORDING_S = 3600.0


MAX_EVENTS_BYTES = 2 * 2**30          # CSV text: about 100 M events


# NPZ: an hour of a full chip (1024 neurons) at 10 Hz is 37 M events of 14 bytes, 0.5 GB; the size
# limit is on what the archive inflates to (a 3 MB archive of zeros inflated to 1.6 GB).
MAX_NPZ_BYTES = 512 * 2**20


MAX_NPZ_UNCOMPRESSED_BYTES = 512 * 2**20


@dataclass(frozen=True)
class Recording:
    """A recording's events (SPIKE_DTYPE, t_us in us) and its metadata (None: a recording without it)."""

    path: Path
    events: np.ndarray
    metadata: dict | None

    def line(self, i: int) -> int | None:
        """The file line of event i (None for an NPZ): the numbers reader skips blank lines, so the
        file is read again, only when an error names a line, to count them."""
        if self.path.suffix == ".npz":
            return None
        wanted = int(i)
        try:
            with open(self.path, encoding="utf-8", errors="replace") as handle:
                for number, text in enumerate(handle, start=1):
                    if number >= self.first_data_line and text.strip():
                        if wanted == 0:
                            return number
                        wanted -= 1
        except OSError:
            pass
        return int(i) + self.first_data_line

    @property
    def first_data_line(self) -> int:
        return 3 if self.metadata is not None else 2


def _fail(path, line, message) -> DataFileError:
    return DataFileError([Problem(str(path), line, None, "", message)])


def recording_metadata(protocol: str, duration_s: float, placement, *, k_steps=(), mismatch_seed: int | None = None,
                       source: str = "emulator", ring: str | None = None, **extra) -> dict:
    """What a recording says about itself: the protocol and duration it ran (the whole run, cue
    included), its k(t) (k_steps: (time_s, k) pairs, what --compare replays), the chip (mismatch seed,
    or None for a board), and the placement's ring names (decoding it against another placement is
    refused). extra: cue_s and cue_angle_deg (the host's cue, replayed by --compare), seed (the run's
    init/noise seed), trajectory_start_s (a tracking run: where its truth's time 0 is), reanchor_s."""
    steps = [[float(t), int(k)] for t, k in k_steps]
    return {"protocol": protocol, "duration_s": float(duration_s),
            "k": max((abs(k) for _, k in steps), default=0), "k_steps": steps,
            "mismatch_seed": mismatch_seed, "source": source,
            "placement_rings": [r["name"] for r in placement.rings], **({"ring": ring} if ring else {}), **extra}


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _check_k_steps(bad, steps, duration_s) -> None:
    if not isinstance(steps, list) or len(steps) > 100_000:
        bad("k_steps", "a list of [time_s, k] pairs", steps)
    previous = 0.0
    for i, step in enumerate(steps):
        if not (isinstance(step, list) and len(step) == 2 and _number(step[0]) and _integer(step[1])):
            bad(f"k_steps[{i}]", "[time_s, k]: a number and an integer", step)
        t, k = step
        if t < previous or (duration_s is not None and t > duration_s) or abs(k) > 1024:
            bad(f"k_steps[{i}]", f"times in order within 0..duration_s and |k| <= 1024 (after {previous:g} s)", step)
        previous = t


def check_metadata(path, line: int | None, metadata) -> dict:
    """The metadata's known fields checked (unknown fields are kept: a newer writer may add some)."""
    def bad(field, expected, got):
        shown = json.dumps(got)[:80] if not isinstance(got, str) else repr(got[:80])
        raise _fail(path, line, f"metadata {field}: expected {expected} (got {shown})")

    if not isinstance(metadata, dict):
        bad("", "a JSON object after '# ringc-recording:'", metadata)
    m = metadata
    if "protocol" in m and m["protocol"] is not None and m["protocol"] not in PROTOCOLS:
        bad("protocol", "one of " + ", ".join(PROTOCOLS), m["protocol"])
    if "duration_s" in m and not (_number(m["duration_s"]) and 0 < m["duration_s"] <= MAX_RECORDING_S):
        bad("duration_s", f"seconds, more than 0 and at most {MAX_RECORDING_S:g}", m["duration_s"])
    if m.get("k") is not None and not (_integer(m["k"]) and abs(m["k"]) <= 1024):
        bad("k", "an integer number of velocity connections", m["k"])
    if "k_steps" in m:
        _check_k_steps(bad, m["k_steps"], m.get("duration_s"))
    if m.get("mismatch_seed") is not None and not (_integer(m["mismatch_seed"]) and m["mismatch_seed"] >= 0):
        bad("mismatch_seed", "an integer >= 0 or null (a board)", m["mismatch_seed"])
    if m.get("seed") is not None and not (_integer(m["seed"]) and 0 <= m["seed"] < 2**32):
        bad("seed", "the run's seed, an integer from 0 to 2^32 - 1", m["seed"])
    if "source" in m and m["source"] not in SOURCES:
        bad("source", " or ".join(SOURCES), m["source"])
    rings = m.get("placement_rings")
    if rings is not None and not (isinstance(rings, list) and all(isinstance(r, str) for r in rings)):
        bad("placement_rings", "a list of ring names", rings)
    if m.get("ring") is not None and not (isinstance(m["ring"], str) and (rings is None or m["ring"] in rings)):
        bad("ring", "the name of one of the placement's rings" + (f" ({', '.join(rings)})" if rings else ""), m["ring"])
    limit = m["duration_s"] if _number(m.get("duration_s")) else MAX_RECORDING_S
    for name in ("cue_s", "trajectory_start_s", "reanchor_s"):
        if m.get(name) is not None and not (_number(m[name]) and 0 <= m[name] <= limit):
            bad(name, f"seconds within the recording (0 to {limit:g})", m[name])
    if m.get("cue_angle_deg") is not None and not (_number(m["cue_angle_deg"]) and abs(m["cue_angle_deg"]) <= 360):
        bad("cue_angle_deg", "degrees, from -360 to 360", m["cue_angle_deg"])
    return m


def _parse_metadata(path, line: int | None, text: str) -> dict:
    from ....readers import loads_json

    value = loads_json(text, str(path), "the recording's metadata (one line of JSON)", error=DataFileError)
    return check_metadata(path, line, value)


def _header_unit(path, line: int, header: str) -> float:
    """The timestamp's unit as a factor to us, after checking the header names the four columns."""
    cells = [re.fullmatch(r"\s*([^\[\]]*?)\s*(?:\[([^\[\]]*)\])?\s*", cell) for cell in header.strip().split(",")]
    names = [c.group(1) if c else None for c in cells]
    if names != list(COLUMNS):
        raise _fail(path, line, f"expected the header {','.join(COLUMNS)} (units in brackets optional, e.g. "
                                f"'timestamp [us]'; got {header.strip()[:200]!r})")
    unit = (cells[3].group(2) or "").strip()
    if unit not in TIME_UNITS_US:
        raise _fail(path, line, f"timestamp [{unit}]: expected the unit us, ms or s (got {unit!r})")
    return TIME_UNITS_US[unit]


def _loadtxt_line(text: str, skip: int) -> int | None:
    cell = re.search(r"at row (\d+), column", text)          # numpy: rows after the skipped ones, from 0
    columns = re.search(r"changed from \d+ to \d+ at row (\d+)", text)   # numpy: from 1
    return int(cell.group(1)) + skip + 1 if cell else int(columns.group(1)) + skip if columns else None


def _csv_recording(path: Path) -> Recording:
    from ....fileio import check_input_file

    check_input_file(path, MAX_EVENTS_BYTES, "an events file (.csv or .npz)", DataFileError)
    try:
        with open(path, encoding="utf-8", errors="strict", newline="") as handle:
            first = handle.readline(MAX_METADATA_CHARS + 1)
            metadata, skip = None, 1
            if first.startswith(METADATA_PREFIX):
                if len(first) > MAX_METADATA_CHARS:
                    raise _fail(path, 1, f"expected a metadata line of at most {MAX_METADATA_CHARS} characters")
                metadata, skip = _parse_metadata(path, 1, first[len(METADATA_PREFIX):].strip()), 2
                header = handle.readline(4096)
            else:
                header = first[:4096]
    except UnicodeDecodeError:
        raise _fail(path, 1, "expected UTF-8 text (a CSV of events)") from None
    scale = _header_unit(path, skip, header)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # numpy warns on a file with no data rows: refused below
            table = np.loadtxt(path, delimiter=",", skiprows=skip, dtype=np.int64 if scale == 1.0 else np.float64,
                               ndmin=2, encoding="utf-8", comments=None)
    except (ValueError, UnicodeDecodeError, OverflowError) as exc:
        text = str(exc)
        what = "four integers per row" if scale == 1.0 else "four numbers per row"
        raise _fail(path, _loadtxt_line(text, skip), f"expected {what} ({text.split(';')[0]})") from None
    if table.size == 0:
        raise _fail(path, skip + 1, "expected at least one event (the file holds only the header)")
    if table.shape[1] != 4:
        raise _fail(path, skip + 1, f"expected 4 columns per row (got {table.shape[1]})")
    recording = Recording(path, np.zeros(0, SPIKE_DTYPE), metadata)
    if scale != 1.0:
        table = _float_table_to_us(recording, table, scale)
    return Recording(path, _as_events(recording, *table.T), metadata)


def _float_table_to_us(recording: Recording, table: np.ndarray, scale: float) -> np.ndarray:
    """A table read as numbers (timestamps in ms or s) as integers: ids must be whole, timestamps
    finite and are rounded to the board's 1 us."""
    ids = table[:, :3]
    bad_id = np.flatnonzero(~np.all(np.isfinite(ids) & (ids == np.round(ids)), axis=1))
    if bad_id.size:
        i = int(bad_id[0])
        raise _fail(recording.path, recording.line(i), f"expected integer chip, core and neuron (got {table[i, :3].tolist()})")
    t_us = table[:, 3] * scale
    bad_t = np.flatnonzero(~np.isfinite(t_us) | (np.abs(t_us) > MAX_RECORDING_S * 1e6))
    if bad_t.size:
        i = int(bad_t[0])
        raise _fail(recording.path, recording.line(i), f"expected a timestamp within {MAX_RECORDING_S:g} s "
                                                       f"(got {float(table[i, 3]):g})")
    return np.column_stack([ids, np.rint(t_us)]).astype(np.int64)


def _npz_recording(path: Path) -> Recording:
    from ....readers import read_npz

    data = read_npz(path, "an .npz archive of events", max_bytes=MAX_NPZ_BYTES,
                    max_uncompressed_bytes=MAX_NPZ_UNCOMPRESSED_BYTES, error=DataFileError)
    metadata = None
    if "metadata" in data:
        m = data["metadata"]
        if m.ndim != 0 or m.dtype.kind != "U" or len(str(m[()])) > MAX_METADATA_CHARS:
            raise _fail(path, None, f"expected `metadata` as one string of JSON of at most {MAX_METADATA_CHARS} "
                                    f"characters (a 0-d string array; got dtype {m.dtype}, shape {m.shape})")
        metadata = _parse_metadata(path, None, str(m[()]))
    recording = Recording(path, np.zeros(0, SPIKE_DTYPE), metadata)
    if "events" in data:
        e = data["events"]
        if e.dtype.names is None or not {"chip", "core", "neuron", "t_us"} <= set(e.dtype.names):
            raise _fail(path, None, "expected `events` with fields chip, core, neuron, t_us")
        return Recording(path, _as_events(recording, e["chip"], e["core"], e["neuron"], e["t_us"]), metadata)
    if set(COLUMNS) <= set(data):
        return Recording(path, _as_events(recording, *(data[c] for c in COLUMNS)), metadata)
    raise _fail(path, None, f"expected an array `events` (fields chip, core, neuron, t_us) or arrays "
                            f"{', '.join(COLUMNS)}")


def _as_events(recording: Recording, chip, core, neuron, timestamp_us) -> np.ndarray:
    """The columns as SPIKE_DTYPE, after checking they are integers of one length within range
    (before the narrowing cast, so 65537 is not taken for neuron 1)."""
    path = recording.path
    columns = [np.asarray(c) for c in (chip, core, neuron, timestamp_us)]
    if len({len(c) for c in columns}) != 1 or any(c.ndim != 1 for c in columns):
        raise _fail(path, None, "expected chip, core, neuron and timestamp columns of one length")
    if not all(np.issubdtype(c.dtype, np.integer) for c in columns):
        raise _fail(path, None, "expected integer chip, core, neuron and timestamp (us) values")
    chip, core, neuron, t_us = (c.astype(np.int64) for c in columns)
    bad = np.flatnonzero((chip < 0) | (chip > 15) | (core < 0) | (core > 3) | (neuron < 0) | (neuron > 255)
                         | (t_us < 0))
    if bad.size:
        i = int(bad[0])
        raise _fail(path, recording.line(i), f"expected chip 0-15, core 0-3, neuron 0-255, timestamp >= 0 (got "
                                             f"{(int(chip[i]), int(core[i]), int(neuron[i]), int(t_us[i]))})"
                                             + _event_note(recording, i))
    out = np.zeros(len(chip), SPIKE_DTYPE)
    out["chip"], out["core"], out["neuron"], out["t_us"] = chip, core, neuron, t_us
    return out


def _event_note(recording: Recording, i: int) -> str:
    return f" (event {i})" if recording.line(i) is None else ""


def read_recording(path: str | Path) -> Recording:
    """A recording's events, checked: in range, in time order (as a board's sink delivers them),
    within MAX_RECORDING_S and within the duration its metadata records; and its metadata."""
    path = Path(path)
    recording = _npz_recording(path) if path.suffix == ".npz" else _csv_recording(path)
    t = recording.events["t_us"]
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        i = int(back[0]) + 1
        raise _fail(path, recording.line(i), f"expected events in time order (timestamp {int(t[i])} us after "
                                             f"{int(t[i - 1])} us){_event_note(recording, i)}: a board's sink "
                                             "delivers them in order; sort the file by timestamp if it was merged")
    _check_span(recording)
    return recording


def _check_span(recording: Recording) -> None:
    """No event beyond MAX_RECORDING_S, nor (with metadata) beyond the recorded duration plus a window."""
    t = recording.events["t_us"]
    recorded = (recording.metadata or {}).get("duration_s")
    limit_s, why = ((recorded + WINDOW_S, f"the {recorded:g} s its metadata records") if recorded is not None
                    else (MAX_RECORDING_S, f"{MAX_RECORDING_S:g} s, the longest recording decoded"))
    beyond = np.flatnonzero(t > limit_s * 1e6)
    if beyond.size:
        i = int(beyond[0])
        before = f"; the event before it is at {int(t[i - 1])} us" if i else ""
        raise _fail(recording.path, recording.line(i), f"expected events within {why} (got timestamp {int(t[i])} us"
                                                       f"{before}){_event_note(recording, i)}: a corrupt timestamp?")


def read_events(path: str | Path) -> np.ndarray:
    """The events of read_recording (for callers that need no metadata)."""
    return read_recording(path).events


def check_recording(recording: Recording, placement, placement_path) -> None:
    """The recording is of this placement: its metadata's rings are the placement's, and every event
    comes from a neuron the placement uses (overlapping ids alone cannot tell two placements apart)."""
    rings = (recording.metadata or {}).get("placement_rings")
    mine = [r["name"] for r in placement.rings]
    if rings is not None and sorted(rings) != sorted(mine):
        raise _fail(recording.path, 1 if recording.line(0) else None,
                    f"metadata placement_rings: the recording was made with rings {', '.join(rings) or '(none)'}, but "
                    f"{placement_path} has rings {', '.join(mine)}: decode it with the placement it was recorded with")
    events = recording.events
    placed = np.zeros(16 * 1024, dtype=bool)
    placed[[address_code(r["chip"], r["core"], r["neuron"]) for r in placement.neurons]] = True
    stray = np.flatnonzero(~placed[address_code(events["chip"], events["core"], events["neuron"])])
    if stray.size:
        i = int(stray[0])
        e = events[i]
        raise _fail(recording.path, recording.line(i),
                    f"expected events of the {len(placement.neurons)} neurons {placement_path} places: {stray.size} of "
                    f"{len(events)} come from neurons it does not use (the first: chip {int(e['chip'])}, core "
                    f"{int(e['core'])}, neuron {int(e['neuron'])}){_event_note(recording, i)}; a recording of another "
                    "placement?")


def placement_warnings(recording: Recording, placement, placement_path) -> list[str]:
    """Without metadata naming its rings, overlapping neuron ids cannot tell two placements apart (a ring40 recording
    decodes "fine" against the ei_pool placement, whose ring sits on the same neurons): a role of
    the placement none of whose neurons fired is the one sign left, said on stderr."""
    if (recording.metadata or {}).get("placement_rings") is not None or not len(recording.events):
        return []
    fired = np.zeros(16 * 1024, dtype=bool)
    fired[address_code(recording.events["chip"], recording.events["core"], recording.events["neuron"])] = True
    roles: dict[str, list[bool]] = {}
    for r in placement.neurons:
        roles.setdefault(str(r.get("role")), []).append(bool(fired[address_code(r["chip"], r["core"], r["neuron"])]))
    silent = [f"{len(v)} {role}" for role, v in roles.items() if not any(v)]
    if not silent:
        return []
    return [f"warning: {recording.path} has no metadata line to say which placement it is of, and none of the "
            f"placement's {' and '.join(silent)} neurons fired: a recording of another placement (one without "
            f"them) decodes as if it were of {placement_path}"]


def recorded_protocol(recording: Recording, given: str | None) -> tuple[str | None, str]:
    """(the protocol decoded, where it came from): the recording's metadata, else --protocol; both
    and different is an error naming both."""
    recorded = (recording.metadata or {}).get("protocol")
    if given is not None and given not in PROTOCOLS:
        raise InputError(f"--protocol: expected one of {', '.join(PROTOCOLS)} (got {given!r})")
    if recorded is not None and given is not None and recorded != given:
        raise _fail(recording.path, 1 if recording.line(0) else None,
                    f"--protocol {given}: the recording's metadata says it is a {recorded} run; decode it as "
                    f"{recorded} (drop --protocol) or give the recording of a {given} run")
    if recorded is not None:
        return recorded, "from the recording's metadata"
    if given is not None:
        return given, "--protocol"
    return None, "unknown"


def address_code(chip, core, neuron):
    """(chip, core, neuron) as one integer below 16 * 1024 (their 4, 2 and 8 bits): an index for lookup tables."""
    return (np.asarray(chip, dtype=np.int64) * 4 + core) * 256 + neuron


def write_events_csv(path: Path, events: np.ndarray, metadata: dict | None = None) -> Path:
    """Events in the format a board's recording has (load_on_board.py writes the same), with the
    metadata line first when given (recording_metadata)."""
    from ....fileio import strict_json_value, write_text

    rows = np.stack([events["chip"], events["core"], events["neuron"], events["t_us"]], axis=1).astype(np.int64)
    body = "\n".join(",".join(map(str, row)) for row in rows.tolist())
    first = (f"{METADATA_PREFIX} {json.dumps(strict_json_value(metadata), separators=(',', ':'))}\n"
             if metadata is not None else "")
    return write_text(path, first + "chip_id [index],core_id [index],neuron_id [index],timestamp [us]\n"
                      + (body + "\n" if len(rows) else ""))
