"""A board's recording back into ringc (`ringc decode`; recording_file.py reads and checks the
file): samna-like events (chip_id, core_id, neuron_id, timestamp) -> each ring's populations, its
PVA trace over 50 ms windows (the hardware analysis, `events_trace`), rates per population, the
bump's position, and what the recorded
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

import math
from pathlib import Path

import numpy as np

from ....analysis.populations import angular_speed, events_trace
from ....errors import InputError
from .protocols import SWEEP_FIT_S, WINDOW_S, ChipSession
from .recording_file import (  # noqa: F401  (in board_decode.py before 0.2.0: old imports keep working)
    MAX_RECORDING_S,
    PROTOCOLS,
    Recording,
    address_code,
    check_recording,
    placement_warnings,
    read_events,
    read_recording,
    recorded_protocol,
    recording_metadata,
    write_events_csv,
)

TRANSLATION_PHASES_S = {"baseline": (1.0, 2.0), "translation": (2.5, 9.0), "recovery": (9.5, 12.0)}
TRANSLATION_K_STEPS = ((2.0, "K"), (9.0, 0))      # as load_on_board.py's translation(): k = +K from 2 s to 9 s
TRANSLATION_S = 12.0
ACCELERATION_STEP_S = 1.0             # protocols.acceleration's default: one connection more per second


# --- metadata ----------------------------------------------------------------------------------


# --- reading -----------------------------------------------------------------------------------


# --- the recording against the placement and the protocol -------------------------------------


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
