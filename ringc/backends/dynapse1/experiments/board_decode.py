"""A board's recording back into ringc (`ringc decode`): samna-like events (chip_id, core_id,
neuron_id, timestamp) -> each ring's populations, its PVA trace over 50 ms windows (the hardware
analysis, `events_trace`), rates per population, the bump's position, and what the recorded
protocol measures (the translation's phase speeds, the acceleration's per-step speeds, a tracking
run's error against a truth); with `compare`, the same of an emulator run of the placement under
the same protocol and duration.

What was recorded is the recording's own metadata: a CSV's first line `# ringc-recording: {JSON}`,
an NPZ's 0-d string array `metadata` (protocol, duration_s, k, k_steps, mismatch_seed, source,
placement_rings, ...), or `--protocol` for a recording without it (an older file, another tool).
Without either, only what needs no protocol is reported: a tracking run decoded as a translation
reported a "baseline -41.8 deg/s" (issue 33).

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

from ....analysis.populations import angular_speed, events_trace
from ....errors import DataFileError, InputError, Problem
from ..emulator.chip import SPIKE_DTYPE
from .protocols import SWEEP_FIT_S, WINDOW_S, ChipSession

COLUMNS = ("chip_id", "core_id", "neuron_id", "timestamp")
PROTOCOLS = ("translation", "drift", "velocity-sweep", "acceleration", "tracking")
SOURCES = ("emulator", "board")
METADATA_PREFIX = "# ringc-recording:"
MAX_METADATA_CHARS = 64 * 1024        # one line of JSON: a k(t) of a few thousand steps fits
TIME_UNITS_US = {"": 1.0, "us": 1.0, "ms": 1e3, "s": 1e6}
TRANSLATION_PHASES_S = {"baseline": (1.0, 2.0), "translation": (2.5, 9.0), "recovery": (9.5, 12.0)}
TRANSLATION_K_STEPS = ((2.0, "K"), (9.0, 0))      # as load_on_board.py's translation(): k = +K from 2 s to 9 s
TRANSLATION_S = 12.0
ACCELERATION_STEP_S = 1.0             # protocols.acceleration's default: one connection more per second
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


# --- metadata ----------------------------------------------------------------------------------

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


# --- reading -----------------------------------------------------------------------------------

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


# --- the recording against the placement and the protocol -------------------------------------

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


# --- decoding ----------------------------------------------------------------------------------

def protocol_phases(protocol: str | None, placement, metadata: dict | None, duration_s: float) -> dict:
    """name -> (start_s, stop_s) of the speeds the protocol measures, those that fit in duration_s."""
    if protocol == "translation":
        spans = dict(TRANSLATION_PHASES_S)
    elif protocol == "velocity-sweep":
        spans = {"sweep fit": SWEEP_FIT_S}
    elif protocol == "acceleration":
        spans = {f"k={k} at {t:g} s": (t + 0.2, t + step) for t, k, step in _acceleration_steps(placement, metadata)}
    else:
        spans = {}
    return {name: span for name, span in spans.items() if span[1] <= duration_s + 1e-9}


def _acceleration_steps(placement, metadata) -> list[tuple[float, int, float]]:
    """(start_s, k, length_s) of each k step: the recorded k(t), else protocols.acceleration's."""
    steps = (metadata or {}).get("k_steps")
    if not steps:
        steps = default_k_steps("acceleration", placement, metadata)
    ends = [t for t, _ in steps[1:]] + [steps[-1][0] + ACCELERATION_STEP_S] if steps else []
    return [(float(t), int(k), float(end - t)) for (t, k), end in zip(steps, ends)]


def _k_max(placement, metadata) -> int:
    k = (metadata or {}).get("k")
    return int(k) if k else max((c["rank"] for c in placement.velocity.get("connections", [])), default=0)


def default_k_steps(protocol: str, placement, metadata) -> list[tuple[float, int]] | None:
    """The k(t) a protocol plays when the recording does not record it (None: it has none)."""
    k = _k_max(placement, metadata)
    if protocol == "translation":
        return [(t, k if s == "K" else s) for t, s in TRANSLATION_K_STEPS]
    if protocol == "drift":
        return []
    if protocol == "acceleration":
        top = 2.0 + k * ACCELERATION_STEP_S
        return ([(2.0 + i * ACCELERATION_STEP_S, i + 1) for i in range(k)]
                + [(top + i * ACCELERATION_STEP_S, k - 1 - i) for i in range(k)])
    return None


def _bump(trace) -> dict:
    """How much of the run the bump was decoded, and when it was lost (protocols.bump_lost_at, the
    protocols' rule: silent for good, LOST_AFTER_S or more before the end; None: it held)."""
    from .protocols import bump_lost_at

    decoded = np.isfinite(trace.angle_rad)
    n = len(decoded)
    lost = bump_lost_at(trace, n * WINDOW_S)
    return {"windows": n, "decoded_windows": int(decoded.sum()), "bump_lost_s": None if lost is None else round(lost, 6)}


def event_populations(placement, events: np.ndarray, ring: str) -> np.ndarray:
    """Each event's population in `ring`, -1 for a neuron of another ring, of none, or not placed."""
    lookup = np.full(16 * 1024, -1, dtype=np.int64)        # (chip, core, neuron) -> population
    for r in placement.neurons:
        if r.get("ring") == ring and r.get("population") is not None:
            lookup[address_code(r["chip"], r["core"], r["neuron"])] = r["population"]
    return lookup[address_code(events["chip"], events["core"], events["neuron"])]


def ring_trace(placement, events: np.ndarray, ring: str, duration_s: float):
    """The ring's PVA trace (WINDOW_S windows) from a recording: its populations' neurons only."""
    population = event_populations(placement, events, ring)
    mine = population >= 0
    return events_trace(events["t_us"][mine], population[mine],
                        np.radians(placement.ring(ring)["population_angle_deg"]), duration_s, WINDOW_S)


def decode_ring(placement, events: np.ndarray, ring: str, duration_s: float, protocol: str | None = None,
                metadata: dict | None = None) -> dict:
    """One ring's populations, trace and metrics from events in [0, duration_s) (neurons of other
    rings, or not placed, are counted, not decoded)."""
    record = placement.ring(ring)
    members = [r for r in placement.neurons if r.get("ring") == ring and r.get("population") is not None]
    population = event_populations(placement, events, ring)
    mine = population >= 0
    angles = np.radians(record["population_angle_deg"])
    trace = events_trace(events["t_us"][mine], population[mine], angles, duration_s, WINDOW_S)
    sizes = np.bincount([r["population"] for r in members], minlength=len(angles))
    rates = np.bincount(population[mine], minlength=len(angles)) / np.maximum(sizes, 1) / duration_s
    decoded = np.isfinite(trace.angle_rad)
    last = trace.angle_rad[decoded][-1] if decoded.any() else float("nan")
    speeds = {}
    for name, (a, b) in protocol_phases(protocol, placement, metadata, duration_s).items():
        speed = math.degrees(angular_speed(trace, a, b))
        speeds[name] = speed if math.isfinite(speed) else None
    return {"ring": ring, "spikes": int(mine.sum()), "duration_s": duration_s,
            "rate_per_population_hz": [float(x) for x in rates],
            "final_angle_deg": float(math.degrees(last)) if math.isfinite(last) else None,
            "decoded_fraction": float(decoded.mean()) if len(decoded) else 0.0, **_bump(trace),
            "speed_deg_s": speeds, "_trace": trace}


def decoded_duration(events: np.ndarray, given_s: float | None, metadata: dict | None) -> float:
    """--duration, else the recorded duration (metadata), else the last event to a whole window."""
    if given_s is not None:
        if not (WINDOW_S <= given_s <= MAX_RECORDING_S):
            raise InputError(f"--duration: expected seconds from {WINDOW_S:g} (one PVA window) to "
                             f"{MAX_RECORDING_S:g} (got {given_s:g})")
        recorded = (metadata or {}).get("duration_s")
        if recorded is not None and given_s > recorded + 1e-9:
            raise InputError(f"--duration {given_s:g}: the recording holds {recorded:g} s (its metadata duration_s): "
                             "a longer decode would count silence it did not record as a dead bump")
        return float(given_s)
    if (metadata or {}).get("duration_s") is not None:
        return float(metadata["duration_s"])
    last_s = float(events["t_us"].max()) * 1e-6 if len(events) else 0.0
    return max(WINDOW_S, math.ceil(last_s / WINDOW_S + 1e-9) * WINDOW_S)


def decode(placement, events: np.ndarray, duration_s: float | None = None, protocol: str | None = None,
           metadata: dict | None = None) -> dict:
    """Every ring of the placement over [0, duration_s): events after it are not counted (a rate
    over 1 ms of 12 s of events was 194150 Hz)."""
    duration_s = decoded_duration(events, duration_s, metadata)
    kept = events[events["t_us"] < int(round(duration_s * 1e6))]
    rings = {r["name"]: decode_ring(placement, kept, r["name"], duration_s, protocol, metadata)
             for r in placement.rings}
    return {"duration_s": duration_s, "events": int(len(events)), "events_decoded": int(len(kept)),
            "protocol": protocol, "rings": rings}


def score_tracking(result: dict, truth, metadata: dict | None, placement) -> None:
    """Errors of each ring's trace against a truth (time from the trajectory's start, after the
    cue), with the MAE of a bump that never moves from the cue beside them (in result, per ring)."""
    from ....analysis.metrics import error_summary

    start_s = float((metadata or {}).get("trajectory_start_s", (metadata or {}).get("cue_s", 0.0)) or 0.0)
    tracked = (metadata or {}).get("ring")
    for name, r in result["rings"].items():
        if tracked is not None and name != tracked:
            continue
        t = r["_trace"]
        keep = t.time_s >= start_s
        cue_deg = (metadata or {}).get("cue_angle_deg", placement.ring(name).get("cue_angle_deg", 0.0))
        truth_rad = truth.at(t.time_s[keep] - start_s)
        r["errors"] = error_summary(t.angle_rad[keep], truth_rad, math.radians(cue_deg)).as_degrees()
        r["truth_from_s"] = start_s


# --- the emulator beside it --------------------------------------------------------------------

def compare_k_steps(recording: Recording, protocol: str | None, placement) -> list[tuple[float, int]]:
    """The k(t) to emulate beside the recording: the one it records, else its protocol's; refused
    (InputError) when neither says what was played."""
    where = f"{recording.path}"
    if protocol is None:
        raise InputError(f"--compare: {where} does not say which protocol it recorded (no '# ringc-recording:' "
                         f"metadata line): give --protocol ({', '.join(PROTOCOLS)}) to emulate the same run")
    if (recording.metadata or {}).get("reanchor_s"):
        raise InputError(f"--compare: {where} was re-anchored every {recording.metadata['reanchor_s']:g} s (later cues "
                         "and resets of the ring): the emulator beside it plays one cue only, so it would not be the "
                         "same run; decode it without --compare")
    steps = (recording.metadata or {}).get("k_steps")
    if steps is not None:
        return [(float(t), int(k)) for t, k in steps]
    default = default_k_steps(protocol, placement, recording.metadata)
    if default is None:
        raise InputError(f"--compare: {where} is a {protocol} recording without its k(t) (metadata k_steps): "
                         f"the emulator cannot play the same run; decode it without --compare")
    return default


def placement_trains(placement):
    """The FPGA trains the placement's spike generators play (regular, from their schedules):
    what load_on_board.py preloads."""
    from ..emulator.inputs import Train

    tick_s = placement.board.fpga.tick_s
    out = []
    for g in placement.spike_generators:
        s = g.get("schedule") or {}
        ticks = int(s.get("isi_ticks") or 0)
        if s.get("kind") != "regular" or ticks <= 0:
            continue
        isi = ticks * tick_s
        out.append(Train(g["id"], s["start_s"] + isi * np.arange(int(math.ceil((s["stop_s"] - s["start_s"]) / isi
                                                                                  - 1e-9)))))
    return out


def recorded_cue(recording: Recording, placement) -> tuple[str, float, float] | None:
    """(ring, cue angle in deg, cue length in s) when the metadata records where and how long the
    host cued (an emulator run: ChipSession's relay cue), else None (the placement's FPGA cue)."""
    m = recording.metadata or {}
    if m.get("cue_angle_deg") is None or m.get("cue_s") is None:
        return None
    ring = m.get("ring") or (placement.rings[0]["name"] if len(placement.rings) == 1 else None)
    if ring not in {r["name"] for r in placement.rings}:
        return None
    return ring, float(m["cue_angle_deg"]), float(m["cue_s"])


def emulated_recording(placement, mismatch_seed: int, duration_s: float, k_steps, seed: int = 0,
                       cue: tuple[str, float, float] | None = None) -> np.ndarray:
    """The events of the emulated chip for duration_s under the k(t) given and the cue: the
    recorded one (ring, angle_deg, cue_s: the relay cue of ChipSession.run, with the same seeds, so
    an emulator recording is reproduced exactly), else the placement's FPGA cue (what
    load_on_board.py preloads)."""
    from .... import cost
    from ..emulator import Chip, HostSchedule

    cost.check(cost.emulator_runs(len(placement.neurons), duration_s))
    steps = [(float(t), int(k)) for t, k in k_steps]
    if cue is not None:
        ring, angle_deg, cue_s = cue
        session = ChipSession(placement, mismatch_seed, ring)
        nearest = int(np.argmin(np.abs(np.angle(np.exp(1j * (session.angles - math.radians(angle_deg)))))))
        return session.run(duration_s, nearest, k_steps=steps, cue_s=cue_s, seed=seed)[0].events
    schedule = HostSchedule(steps, placement_trains(placement))
    return Chip(placement, mismatch_seed).run(duration_s, schedule, init_seed=seed, noise_seed=seed).events


# --- output ------------------------------------------------------------------------------------

def _speed_text(name: str, value, r: dict, span) -> str:
    if value is not None:
        return f"{name} {value:.1f}"
    a, b = span
    lost = r["bump_lost_s"]
    why = f"the bump was lost at {lost:g} s" if lost is not None and lost <= b else "fewer than 3 decoded windows"
    return f"{name} not measured over {a:g}-{b:g} s ({why})"


def _bump_text(r: dict) -> str:
    decoded = f"decoded {r['decoded_windows']} of {r['windows']} windows of {WINDOW_S * 1000:g} ms"
    if r["decoded_windows"] == 0:
        return f"no bump: {decoded}"
    if r["bump_lost_s"] is not None:
        return f"bump lost at {r['bump_lost_s']:g} s (last seen at {r['final_angle_deg']:.1f} deg), {decoded}"
    return f"bump at the end {r['final_angle_deg']:.1f} deg, {decoded}"


def _ring_line(r: dict, spans: dict, label: str = "") -> str:
    speeds = ", ".join(_speed_text(k, v, r, spans[k]) for k, v in r["speed_deg_s"].items())
    return (f"{label}{r['spikes']} spikes, mean rate {np.mean(r['rate_per_population_hz']):.1f} Hz per neuron over "
            f"0-{r['duration_s']:g} s, {_bump_text(r)}" + (f"; speeds (deg/s): {speeds}" if speeds else ""))


def _error_lines(r: dict) -> list[str]:
    e = r.get("errors")
    if e is None:
        return []
    if not e["decoded_fraction"]:
        return [f"  error vs truth: not measured (no window decoded after {r['truth_from_s']:g} s)"]
    lines = [f"  error vs truth (from {r['truth_from_s']:g} s): MAE {e['mae_deg']:.2f} deg, RMSE {e['rmse_deg']:.2f} "
             f"deg, max {e['max_deg']:.2f} deg, decoded {100 * e['decoded_fraction']:.0f}% of windows"]
    if "still_mae_deg" in e:
        lines.append(f"  a bump that never moves from the cue: MAE {e['still_mae_deg']:.2f} deg")
    return lines


def decode_warnings(result: dict) -> list[str]:
    """stderr lines: an MAE no better than a bump that never moves (metrics.still_warning)."""
    from ....analysis.metrics import still_warning

    out = []
    for name, r in result["rings"].items():
        warning = still_warning(r["errors"]) if r.get("errors") and r["errors"]["decoded_fraction"] else None
        if warning:
            out.append(f"{name}: {warning}")
    return out


def decode_lines(result: dict, emulated: dict | None = None, placement=None, metadata=None,
                 origin: str = "") -> list[str]:
    protocol = result.get("protocol")
    head = f"{result['events']} events over {result['duration_s']:g} s"
    if result.get("events_decoded", result["events"]) != result["events"]:
        head += f" ({result['events_decoded']} before {result['duration_s']:g} s decoded)"
    lines = [head + (f"; protocol {protocol} ({origin})" if protocol else
                     "; protocol unknown (no metadata line, no --protocol): trace, rates and bump only, no speeds")]
    spans = protocol_phases(protocol, placement, metadata, result["duration_s"]) if placement is not None else {}
    for name, r in result["rings"].items():
        lines.append(f"{name}: " + _ring_line(r, spans))
        lines += _error_lines(r)
        if emulated:
            lines.append("  " + _ring_line(emulated["rings"][name], spans, "emulator, same placement and protocol: "))
    return lines


def output_paths(placement, out_dir: Path, placement_path) -> dict[str, Path]:
    """ring -> its decoded CSV in out_dir; a ring name that is not a plain file name (`../../x`, an
    absolute path) is refused before any work, naming the placement field."""
    from ....fileio import output_name

    return {r["name"]: output_name(out_dir, f"{r['name']}.decoded.csv", f"{placement_path}: rings[{i}].name")
            for i, r in enumerate(placement.rings)}


def write_decoded(result: dict, out_dir: Path, emulated: dict | None = None, plot: bool = True,
                  paths_of: dict[str, Path] | None = None, metadata: dict | None = None) -> list[Path]:
    from ....fileio import make_dir, output_name, write_json
    from ....results import public
    from ....spec.csvfile import write_columns

    make_dir(out_dir)
    paths = []
    for name, r in result["rings"].items():
        t = r["_trace"]
        target = (paths_of or {}).get(name) or output_name(out_dir, f"{name}.decoded.csv", f"ring {name!r}")
        paths.append(write_columns(target, {"time": ("s", t.time_s), "angle": ("deg", np.degrees(t.angle_rad))}))
    record = {**public(result), "recording_metadata": metadata, **({"emulator": public(emulated)} if emulated else {})}
    paths.append(write_json(out_dir / "decoded.json", record))
    if plot:
        paths.append(_plot(out_dir / "decoded.png", result, emulated))
    return paths


def _plot(path: Path, result: dict, emulated: dict | None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ....analysis.plot import save_figure

    rings = list(result["rings"])
    fig, axes = plt.subplots(len(rings), 1, figsize=(9, 2.8 * len(rings)), squeeze=False)
    for ax, name in zip(axes[:, 0], rings):
        for source, color, label in ((result, "tab:blue", "recording"), (emulated, "tab:orange", "emulator")):
            if source:
                t = source["rings"][name]["_trace"]
                ax.plot(t.time_s, np.degrees(np.unwrap(np.nan_to_num(t.angle_rad))), color=color, lw=1.2, label=label)
        ax.set_title(name[:80], fontsize=9)
        ax.set_ylabel("PVA angle (deg, unwrapped)")
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    return save_figure(plt, fig, path)
