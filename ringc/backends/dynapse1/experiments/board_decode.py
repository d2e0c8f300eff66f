"""A board's recording back into ringc (`ringc decode`): samna-like events (chip_id, core_id,
neuron_id, timestamp in us) -> each ring's populations, its PVA trace over 50 ms windows (the
hardware analysis, `events_trace`), rates per population, the bump's position and the speeds of
the translation protocol's phases; with `compare`, the same metrics of an emulator run of the
placement under the protocol load_on_board.py plays (its FPGA cue, k = 0 / +K / 0).

Events come as CSV (`chip_id,core_id,neuron_id,timestamp`, header units optional: what
load_on_board.py and the emulator write) or NPZ (an `events` array with fields chip, core, neuron,
t_us, as the emulator's spikes.npz, or four arrays chip_id, core_id, neuron_id, timestamp)."""
from __future__ import annotations

import math
import re
import warnings
import zipfile
from pathlib import Path

import numpy as np

from ....analysis.populations import angular_speed, events_trace
from ....emulator.chip import SPIKE_DTYPE
from ....errors import DataFileError, Problem
from .protocols import WINDOW_S

COLUMNS = ("chip_id", "core_id", "neuron_id", "timestamp")
TRANSLATION_PHASES_S = {"baseline": (1.0, 2.0), "translation": (2.5, 9.0), "recovery": (9.5, 12.0)}
TRANSLATION_K_STEPS = ((2.0, "K"), (9.0, 0))      # as load_on_board.py's translation(): k = +K from 2 s to 9 s
TRANSLATION_S = 12.0
MAX_EVENTS_BYTES = 2 * 2**30


def _fail(path, line, message) -> DataFileError:
    return DataFileError([Problem(str(path), line, None, "", message)])


def _csv_events(path: Path) -> np.ndarray:
    try:
        with open(path, encoding="utf-8", errors="strict") as handle:
            header = handle.readline()
    except UnicodeDecodeError:
        raise _fail(path, 1, "expected UTF-8 text (a CSV of events)") from None
    names = [re.sub(r"\s*\[.*\]\s*$", "", cell).strip() for cell in header.strip().split(",")]
    if names != list(COLUMNS):
        raise _fail(path, 1, f"expected the header {','.join(COLUMNS)} (units in brackets optional, e.g. "
                             f"'timestamp [us]'; got {header.strip()!r})")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # numpy warns on a file with no data rows: refused below
            table = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.int64, ndmin=2, encoding="utf-8")
    except (ValueError, UnicodeDecodeError) as exc:
        text = str(exc)
        cell = re.search(r"at row (\d+), column", text)          # numpy: data rows from 0
        columns = re.search(r"changed from \d+ to \d+ at row (\d+)", text)   # numpy: data rows from 1
        line = int(cell.group(1)) + 2 if cell else int(columns.group(1)) + 1 if columns else None
        raise _fail(path, line, f"expected four integers per row ({text.split(';')[0]})") from None
    if table.size == 0:
        raise _fail(path, 2, "expected at least one event (the file holds only the header)")
    if table.shape[1] != 4:
        raise _fail(path, 2, f"expected 4 columns per row (got {table.shape[1]})")
    return _as_events(path, table[:, 0], table[:, 1], table[:, 2], table[:, 3])


def _npz_events(path: Path) -> np.ndarray:
    try:
        with np.load(path, allow_pickle=False) as data:
            if "events" in data.files:
                e = data["events"]
                if e.dtype.names is None or not {"chip", "core", "neuron", "t_us"} <= set(e.dtype.names):
                    raise _fail(path, None, "expected `events` with fields chip, core, neuron, t_us")
                return _as_events(path, e["chip"], e["core"], e["neuron"], e["t_us"])
            if set(COLUMNS) <= set(data.files):
                return _as_events(path, *(data[c] for c in COLUMNS))
    except DataFileError:
        raise
    except (OSError, ValueError, TypeError, EOFError, AttributeError, zipfile.BadZipFile) as exc:
        raise _fail(path, None, f"expected an .npz archive of events ({type(exc).__name__}: {exc})") from None
    raise _fail(path, None, f"expected an array `events` (fields chip, core, neuron, t_us) or arrays "
                            f"{', '.join(COLUMNS)}")


def _as_events(path, chip, core, neuron, timestamp_us) -> np.ndarray:
    """The columns as SPIKE_DTYPE, after checking they are integers of one length within range
    (before the narrowing cast, so 65537 is not taken for neuron 1)."""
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
        where = (i + 2, "") if path.suffix != ".npz" else (None, f" (event {i})")
        raise _fail(path, where[0], f"expected chip 0-15, core 0-3, neuron 0-255, timestamp >= 0 (got "
                                    f"{(int(chip[i]), int(core[i]), int(neuron[i]), int(t_us[i]))}){where[1]}")
    out = np.zeros(len(chip), SPIKE_DTYPE)
    out["chip"], out["core"], out["neuron"], out["t_us"] = chip, core, neuron, t_us
    return out


def read_events(path: str | Path) -> np.ndarray:
    """Events of a recording, checked: in range and in time order (as a board's sink delivers them)."""
    path = Path(path)
    if not path.is_file():
        raise _fail(path, None, "expected an events file (.csv or .npz): no such file")
    if path.stat().st_size > MAX_EVENTS_BYTES:
        raise _fail(path, None, f"expected at most {MAX_EVENTS_BYTES // 2**30} GiB of events")
    events = _npz_events(path) if path.suffix == ".npz" else _csv_events(path)
    line = (lambda i: int(i) + 2) if path.suffix != ".npz" else (lambda i: None)
    where = "" if path.suffix != ".npz" else " (event {})"
    back = np.flatnonzero(np.diff(events["t_us"]) < 0)
    if back.size:
        i = back[0] + 1
        raise _fail(path, line(i), f"expected events in time order (timestamp {int(events['t_us'][i])} us after "
                                   f"{int(events['t_us'][i - 1])} us){where.format(i)}: a board's sink delivers "
                                   "them in order; sort the file by timestamp if it was merged")
    return events


def check_placed(path, placement, events: np.ndarray) -> None:
    """Every event from a neuron the placement uses: otherwise the recording is of another placement
    (or another board's numbering), and decoding it would mean nothing."""
    placed = np.zeros(16 * 1024, dtype=bool)
    placed[[_address(r["chip"], r["core"], r["neuron"]) for r in placement.neurons]] = True
    stray = np.flatnonzero(~placed[_address(events["chip"], events["core"], events["neuron"])])
    if stray.size:
        e = events[stray[0]]
        line = int(stray[0]) + 2 if Path(path).suffix != ".npz" else None
        raise _fail(path, line, f"expected events of the placement's {len(placement.neurons)} neurons: {stray.size} of "
                                f"{len(events)} come from neurons it does not use (the first: chip {int(e['chip'])}, "
                                f"core {int(e['core'])}, neuron {int(e['neuron'])}); a recording of another placement?")


def _address(chip, core, neuron):
    return (np.asarray(chip, dtype=np.int64) * 4 + core) * 256 + neuron


def write_events_csv(path: Path, events: np.ndarray) -> Path:
    """Events in the format a board's recording has (load_on_board.py writes the same)."""
    from ....fileio import write_text

    rows = np.stack([events["chip"], events["core"], events["neuron"], events["t_us"]], axis=1).astype(np.int64)
    body = "\n".join(",".join(map(str, row)) for row in rows.tolist())
    return write_text(path, "chip_id [index],core_id [index],neuron_id [index],timestamp [us]\n"
                      + (body + "\n" if len(rows) else ""))


def decode_ring(placement, events: np.ndarray, ring: str, duration_s: float) -> dict:
    """One ring's populations, trace and metrics from events (neurons of other rings, or not
    placed, are counted, not decoded)."""
    record = placement.ring(ring)
    lookup = np.full(16 * 1024, -1, dtype=np.int64)        # (chip, core, neuron) -> population, -1: not this ring's
    members = [r for r in placement.neurons if r.get("ring") == ring and r.get("population") is not None]
    for r in members:
        lookup[_address(r["chip"], r["core"], r["neuron"])] = r["population"]
    population = lookup[_address(events["chip"], events["core"], events["neuron"])]
    mine = population >= 0
    angles = np.radians(record["population_angle_deg"])
    trace = events_trace(events["t_us"][mine], population[mine], angles, duration_s, WINDOW_S)
    sizes = np.bincount([r["population"] for r in members], minlength=len(angles))
    rates = np.bincount(population[mine], minlength=len(angles)) / np.maximum(sizes, 1) / duration_s
    decoded = np.isfinite(trace.angle_rad)
    last = trace.angle_rad[decoded][-1] if decoded.any() else float("nan")
    phases = {name: math.degrees(angular_speed(trace, a, b)) for name, (a, b) in TRANSLATION_PHASES_S.items()
              if b <= duration_s + 1e-9}
    return {"ring": ring, "spikes": int(mine.sum()), "duration_s": duration_s,
            "rate_per_population_hz": [float(x) for x in rates],
            "final_angle_deg": float(math.degrees(last)) if math.isfinite(last) else None,
            "decoded_fraction": float(decoded.mean()) if len(decoded) else 0.0,
            "translation_speed_deg_s": phases, "_trace": trace}


def decode(placement, events: np.ndarray, duration_s: float | None = None) -> dict:
    """Every ring of the placement; duration: the recording's last event, to a whole window."""
    last_s = float(events["t_us"].max()) * 1e-6 if len(events) else 0.0
    duration_s = duration_s or max(WINDOW_S, math.ceil(last_s / WINDOW_S + 1e-9) * WINDOW_S)
    rings = {r["name"]: decode_ring(placement, events, r["name"], duration_s) for r in placement.rings}
    return {"duration_s": duration_s, "events": int(len(events)), "rings": rings}


def placement_trains(placement):
    """The FPGA trains the placement's spike generators play (regular, from their schedules):
    what load_on_board.py preloads."""
    from ....emulator.inputs import Train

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


def emulated_recording(placement, mismatch_seed: int = 0, duration_s: float = TRANSLATION_S,
                       seed: int = 0) -> np.ndarray:
    """The events of the emulated chip under load_on_board.py's translation protocol: the
    placement's FPGA cue, k = 0 until 2 s, +K until 9 s, 0 after."""
    from ....emulator import Chip, HostSchedule

    k_max = max((c["rank"] for c in placement.velocity.get("connections", [])), default=0)
    steps = [(t, k_max if k == "K" else k) for t, k in TRANSLATION_K_STEPS]
    schedule = HostSchedule(steps, placement_trains(placement))
    return Chip(placement, mismatch_seed).run(duration_s, schedule, init_seed=seed, noise_seed=seed).events


def decode_lines(result: dict, emulated: dict | None = None) -> list[str]:
    lines = [f"{result['events']} events over {result['duration_s']:g} s"]
    for name, r in result["rings"].items():
        speeds = ", ".join(f"{k} {v:.1f}" for k, v in r["translation_speed_deg_s"].items())
        final = "no spikes" if r["final_angle_deg"] is None else f"{r['final_angle_deg']:.1f} deg"
        lines.append(f"{name}: {r['spikes']} spikes, mean rate {np.mean(r['rate_per_population_hz']):.1f} Hz per "
                     f"neuron, bump at the end {final}, decoded {100 * r['decoded_fraction']:.0f}% of 50 ms windows"
                     + (f"; speeds (deg/s): {speeds}" if speeds else ""))
        if emulated:
            e = emulated["rings"][name]
            es = ", ".join(f"{k} {v:.1f}" for k, v in e["translation_speed_deg_s"].items())
            ef = "no spikes" if e["final_angle_deg"] is None else f"{e['final_angle_deg']:.1f} deg"
            lines.append(f"  emulator, same placement: {e['spikes']} spikes, mean rate "
                         f"{np.mean(e['rate_per_population_hz']):.1f} Hz, bump at the end {ef}"
                         + (f"; speeds (deg/s): {es}" if es else ""))
    return lines


def write_decoded(result: dict, out_dir: Path, emulated: dict | None = None, plot: bool = True) -> list[Path]:
    from ....experiments.results import public
    from ....fileio import make_dir, write_json
    from ....spec.csvfile import write_columns

    make_dir(out_dir)
    paths = []
    for name, r in result["rings"].items():
        t = r["_trace"]
        paths.append(write_columns(out_dir / f"{name}.decoded.csv", {
            "time": ("s", t.time_s), "angle": ("deg", np.degrees(t.angle_rad))}))
    record = {**public(result), **({"emulator": public(emulated)} if emulated else {})}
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
        ax.set_title(name, fontsize=9)
        ax.set_ylabel("PVA angle (deg, unwrapped)")
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    return save_figure(plt, fig, path)
