"""`ringc live`: the host loop of a calibrated placement in real time (its input: live_input.py). Joint velocities come in
as timestamped samples (CSV lines `time,velocity`, in s and deg/s unless a first line
`time [s],velocity [rad/s]` names other units, on stdin, or UDP datagrams of such lines); every
host period (50 ms) the dithering encoder turns the latest velocity into k (the velocity
connections written into the CAM slots); the chip (the emulator, advanced with the wall clock in
5 ms chunks, or a board through the samna bundle) runs on; after each chunk every sample that has
arrived is answered with the bump's PVA angle over the last 50 ms.

The cue: the placement's FPGA cue (its schedule, 1 s, at its cue angle; `--cue-angle` moves it)
runs from the start of the loop, and the joint is taken to hold still at the cue angle while it
runs: a velocity line whose time is less than the cue's end after the first line's time is
answered, not applied (the ring is held at the cue). Velocity acts after it.

Every wait has an end: the input ends at EOF or after `idle_s` without a line; a timestamp may
not go backwards, repeat, or jump more than `max_gap_s` ahead (the loop would hold the last
velocity for that long, in real time: a 1e9 s jump is a wait without end); a signal stops the
loop at its next chunk (`raise_if_signalled`). Latency = wall time from a sample's arrival to its
answer's write; the loop's lag = wall time minus emulated time (it must not grow)."""
from __future__ import annotations

import contextlib
import io
import math
import os
import queue
import socket
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ....errors import InputError, OutputError
from ....signals import raise_if_signalled
from .encoding import HOST_PERIOD_S, DitherEncoder
from .live_input import (  # noqa: F401  (in live.py before 0.2.0)
    END,
    IDLE_GRACE_S,
    MAX_GAP_S,
    LineParser,
    Sample,
    bounded_lines,
    located,
    open_stream,
    parse_line,
    read_stream,
    udp_address,
    udp_lines,
    udp_socket,
)
from .protocols import WINDOW_S

CHUNK_S = 0.005
MOVING_DEG_S = 1.0         # a speed(k) level that moves the bump (as the velocity sweep's `moving`)


@dataclass
class LiveStats:
    latencies_ms: list = field(default_factory=list)
    lags_ms: list = field(default_factory=list)
    held_by_cue: int = 0                # velocity lines (non-zero) answered while the cue held the ring
    ended_idle: bool = False            # the input ended by silence (idle_s), not by EOF

    def summary(self) -> dict:
        lat = np.asarray(self.latencies_ms)
        lag = np.asarray(self.lags_ms)

        def pct(a, q):
            return float(np.percentile(a, q)) if len(a) else float("nan")

        return {"samples": int(len(lat)), "latency_ms": {f"p{q}": pct(lat, q) for q in (50, 90, 99)} |
                {"max": float(lat.max()) if len(lat) else float("nan")},
                "lag_ms": {"first": float(lag[0]) if len(lag) else float("nan"),
                           "last": float(lag[-1]) if len(lag) else float("nan"),
                           "max": float(lag.max()) if len(lag) else float("nan")},
                "nonzero_velocity_lines_held_by_cue": self.held_by_cue}


@dataclass(frozen=True)
class Cue:
    """Where and when the loop's cue runs: angle, [start, stop) in loop time, its generators."""

    angle_deg: float
    start_s: float
    stop_s: float
    generators: tuple            # the placement's spike-generator records, the cue's rates at angle_deg
    moved: bool                  # --cue-angle (else the placement's own cue)


def live_cue(session, angle_deg: float | None = None) -> Cue:
    """The placement's cue, or (angle_deg given) the same generators and schedule with the
    Gaussian rates recentred at angle_deg (cue.cue_generators_at)."""
    from .cue import cue_generators_at, ring_cue_generators

    record = session.record
    schedules = [g["schedule"] for g in ring_cue_generators(session.placement, session.ring)]
    start = min((float(s.get("start_s", 0.0)) for s in schedules), default=0.0)
    stop = max((float(s.get("stop_s", 0.0)) for s in schedules), default=float(record.get("cue_duration_s", 1.0)))
    if angle_deg is None:
        return Cue(float(record.get("cue_angle_deg", 0.0)), start, stop, tuple(session.placement.spike_generators), False)
    return Cue(float(angle_deg), start, stop, tuple(cue_generators_at(session.placement, session.ring, angle_deg)), True)


def cue_line(session, cue: Cue) -> str:
    """What the user must know before sending velocities: where the ring is cued, for how long,
    and that velocity lines inside the cue are not applied."""
    populations = [g for g in cue.generators if g.get("role") == "cue" and g.get("ring") == session.ring]
    rates = [float((g.get("schedule") or {}).get("rate_hz") or 0.0) for g in populations]
    top = max(rates, default=0.0)
    angles = session.record["population_angle_deg"]
    strongest = [f"{g['population']} at {angles[g['population']]:g} deg" for g, r in zip(populations, rates)
                 if top > 0 and r >= top * (1 - 1e-6)]
    where = f"population {' and '.join(strongest)}" if strongest else "no population (every cue generator is silent)"
    origin = "--cue-angle" if cue.moved else "the placement's cue; --cue-angle DEG moves it"
    return (f"cue: {where}, centred at {cue.angle_deg:g} deg, from {cue.start_s:g} to {cue.stop_s:g} s ({origin}); "
            f"velocity lines less than {cue.stop_s:g} s after the first line's time are answered but not applied "
            "(the ring is held at the cue)")


class EmulatedBoard:
    def __init__(self, session, seed: int = 0, cue: Cue | None = None):
        from types import SimpleNamespace

        from ..emulator.live import LiveChip
        from .board_decode import placement_trains

        self.session = session
        generators = list(cue.generators) if cue is not None else session.placement.spike_generators
        trains = placement_trains(SimpleNamespace(spike_generators=generators, board=session.placement.board))
        cue_end = max((float(t.times_s[-1]) for t in trains if len(t.times_s)), default=0.0)
        self.chip = LiveChip(session.placement, trains, session.mismatch_seed, seed, inputs_s=cue_end + 1.0)
        self.population = session.population
        self.chip.warm(range(-session.max_k, session.max_k + 1))     # before the clock starts

    def advance_to(self, time_s: float, k: int):
        steps = int(math.floor((time_s - self.chip.time_s) / self.chip.dt_s + 1e-9))
        step, index = self.chip.advance(steps, k)
        return step * self.chip.dt_s, self.population[index]

    @property
    def time_s(self) -> float:
        return self.chip.time_s

    def close(self) -> None:
        pass


class SamnaBoard:
    """A board through DIR/samna/load_on_board.py (imported from the placement's folder)."""

    def __init__(self, session, placement_path, cue: Cue | None = None):
        from ....errors import BackendError
        from .host import bundle_loader

        self.loader = bundle_loader(placement_path)
        self.graph = None
        try:
            self.model = self.loader.open_board()
            document = session.placement.document_copy()
            if cue is not None and cue.moved:         # --cue-angle: the FPGA preloads the recentred rates
                document["spike_generators"] = [dict(g) for g in cue.generators]
            self.state = self.loader.configure(self.model, document)
            self.graph, self.sink, self.start = self.loader.start_run(self.model, self.state)
        except (RuntimeError, ValueError, IndexError, OSError) as exc:
            self.close()
            raise BackendError(f"--board samna: {exc}") from None
        self.k = 0
        self.lookup = {(r["chip"], r["core"], r["neuron"]): p for r, p in zip(session.placement.neurons,
                                                                                session.population)}

    @property
    def time_s(self) -> float:
        return time.monotonic() - self.start

    def advance_to(self, time_s: float, k: int):
        if k != self.k:
            self.loader.set_velocity(self.model, self.state, k)
            self.k = k
        events = self.loader.poll(self.state, self.sink, self.time_s)
        return (np.array([e[3] * 1e-6 for e in events]),
                np.array([self.lookup.get(e[:3], -1) for e in events], dtype=np.int64))

    def close(self):
        if self.graph is not None:
            self.loader.stop_run(self.state, self.graph)
            self.graph = None


class Decoder:
    """PVA over the ring's populations of the spikes in the last WINDOW_S."""

    def __init__(self, angles_rad: np.ndarray):
        self.vectors = np.exp(1j * np.asarray(angles_rad))
        self.times = np.zeros(0)
        self.pops = np.zeros(0, np.int64)

    def add(self, times_s: np.ndarray, populations: np.ndarray, now_s: float) -> None:
        keep = populations >= 0
        self.times = np.concatenate([self.times, times_s[keep]])
        self.pops = np.concatenate([self.pops, populations[keep]])
        recent = self.times > now_s - WINDOW_S
        self.times, self.pops = self.times[recent], self.pops[recent]

    def angle_deg(self) -> float:
        if not len(self.pops):
            return float("nan")
        return math.degrees(float(np.angle(self.vectors[self.pops].sum())))


def _table_field(session) -> str:
    """Where the ring's speed(k) table is in placement.json (Placement.ring_calibration)."""
    if len(session.placement.rings) == 1:
        return "velocity.speed_table_deg_s"
    return f"velocity.rings.{session.ring}.speed_table_deg_s"


def _table_entries(table: dict, file: str, where: str, max_k: int) -> dict[int, float]:
    """{k: speed} with every k an integer within the placement's velocity slots and every speed a
    finite number (a k of 999 on 8 slots asks the host for connections the CAM does not hold)."""
    out = {}
    for key, value in table.items():
        try:
            k = int(str(key).strip())
        except ValueError:
            raise located(file, f"expected integer keys k (got {str(key)[:40]!r})", path=where) from None
        if abs(k) > max_k:
            raise located(file, f"expected k from -{max_k} to {max_k}, the placement's {max_k} velocity slots per "
                                f"direction (got k = {str(k)[:40]})", path=where)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
            raise located(file, f"expected a finite number of deg/s (got {str(value)[:40]!r})", path=f"{where}[{k}]")
        out[k] = float(value)
    return out


def _table_problem(table: dict[int, float]) -> str | None:
    """Why a dithering host cannot track with this speed(k) table, or None. It needs k = 0 (no
    connections) and, in each direction, a level that moves the bump the way k says (positive k
    to larger angles: DESIGN.md's sign convention); monotone_table drops every level of the wrong
    sign, so a reversed table would leave the ring standing still at every velocity."""
    if 0 not in table:
        return "expected a level for k = 0 (no velocity connections)"
    moving = {k: v for k, v in table.items() if k != 0 and abs(v) > MOVING_DEG_S}
    if not moving:
        return (f"no k moves the bump (every |speed| <= {MOVING_DEG_S:g} deg/s"
                f"{', only k = 0 is listed' if len(table) == 1 else ''}): it cannot follow any velocity")
    ks = np.array(sorted(table))
    slope = np.polyfit(ks, [table[k] for k in ks], 1)[0] if len(ks) > 1 else 0.0
    if slope < 0 or all(np.sign(v) != np.sign(k) for k, v in moving.items()):
        shown = ", ".join(f"k {k:+d}: {v:.0f}" for k, v in sorted(moving.items())[:4])
        return (f"the speeds fall as k rises (reversed in sign: {shown} deg/s); positive k must move the bump to "
                "larger angles (calibrate this placement again)")
    for sign, name in ((1, "positive"), (-1, "negative")):
        if not any(np.sign(k) == sign and np.sign(v) == sign for k, v in moving.items()):
            return f"no k moves the bump towards {name} angles: it cannot follow a {name} velocity"
    return None


def speed_table(session, origin: str = "the placement") -> dict[int, float]:
    """The placement's calibrated speed(k), which the dithering host needs, refused (exit 2, naming
    the placement and the field) when it cannot track: missing, not numbers, k beyond the velocity
    slots, no moving level, reversed in sign, one direction dead; and a ring without neurons."""
    table = session.placement.ring_calibration(session.ring).get("speed_table_deg_s")
    where = _table_field(session)
    if not table:
        raise InputError(f"the placement has no speed(k) table for ring {session.ring}: run `ringc calibrate "
                         f"--placement P{' --joint ' + session.ring if len(session.placement.rings) > 1 else ''}` first")
    if not isinstance(table, dict):
        raise located(origin, f"expected an object {{k: deg/s}} (got {type(table).__name__})", path=where)
    entries = _table_entries(table, origin, where, session.max_k)
    problem = _table_problem(entries)
    if problem:
        raise located(origin, f"ring {session.ring}'s calibration cannot drive `ringc live`: {problem}", path=where)
    check_ring(session, origin)
    return entries


def check_ring(session, origin: str = "the placement") -> None:
    """A ring the PVA can decode: some neurons carry one of its populations (else every answer is
    NaN), and every population index names one of its angles."""
    mine = session.population[session.population >= 0]
    if not len(mine):
        raise located(origin, f"ring {session.ring}: expected neurons of this ring (records with \"ring\": "
                              f"{session.ring!r} and a population); none has one, so every answer would be NaN",
                      path="neurons")
    if int(mine.max()) >= session.populations:
        raise located(origin, f"ring {session.ring}: expected populations 0-{session.populations - 1} "
                              f"(population_angle_deg has {session.populations}; got a neuron of population "
                              f"{int(mine.max())})", path="neurons")


class _Clock:
    """The loop's wall clock from its start, and the input's: a sample is due when its own time
    (from the first line's) has come, so a file piped in plays at its pace."""

    def __init__(self, clock):
        self.clock = clock
        self.start = clock()

    def now_s(self) -> float:
        return self.clock() - self.start


def run_live(session, lines, origin: str, write, board=None, cue_s: float | None = None,
             chunk_s: float = CHUNK_S, clock=time.monotonic, sleep=time.sleep, max_gap_s: float = MAX_GAP_S,
             idle_s: float | None = None, say=None, cue: Cue | None = None) -> LiveStats:
    """The loop (module docstring). lines: an iterable of input lines (read on a thread);
    write(text): one output line. Ends when the input ends (EOF, or idle_s without a line: said
    through say); an InputError from the input ends it with that error, saying how far the answers
    went (what was answered so far stays written: it is a stream)."""
    encoder = DitherEncoder(speed_table(session))
    cue = cue or live_cue(session)
    cue_s = cue.stop_s if cue_s is None else cue_s
    idle_s = max_gap_s + IDLE_GRACE_S if idle_s is None else idle_s
    board = board or EmulatedBoard(session, cue=cue)
    decoder = Decoder(session.angles)
    inbox: queue.Queue = queue.Queue()
    parser = LineParser(origin, max_gap_s)
    threading.Thread(target=read_stream, args=(lines, parser, inbox), name="live-input", daemon=True).start()
    stats = LiveStats()
    waiting: list[Sample] = []           # arrived, not yet due
    velocity, k, next_decision = 0.0, 0, cue_s
    answered, first_time_s, last = 0, None, None
    wall = _Clock(clock)
    last_input = wall.start
    ended = False
    while not ended or waiting:
        raise_if_signalled()
        try:
            while True:
                item = inbox.get_nowait()
                last_input = clock()
                if item is END:
                    ended = True
                    break
                if isinstance(item, InputError):
                    raise _stopped(item, answered, last)
                first_time_s = item.time_s if first_time_s is None else first_time_s
                waiting.append(item)
        except queue.Empty:
            pass
        if not ended and not waiting and clock() - last_input > idle_s:
            ended = stats.ended_idle = True
            if say is not None:
                say(f"ringc live: no input line for {idle_s:g} s: the input is taken as ended")
        if ended and not answered and not waiting:
            how = f"was silent for {idle_s:g} s" if stats.ended_idle else "closed"
            raise located(origin, f"expected velocity samples 'time [s],velocity [deg/s]' (the input {how} before the first)")
        now_s = wall.now_s()
        due = [x for x in waiting if x.time_s - first_time_s <= now_s]
        waiting = [x for x in waiting if x.time_s - first_time_s > now_s]
        applied = [x for x in due if x.time_s - first_time_s >= cue_s]     # inside the cue: the ring is held
        stats.held_by_cue += sum(1 for x in due if x.time_s - first_time_s < cue_s and x.velocity_deg_s != 0)
        if applied:
            velocity = applied[-1].velocity_deg_s
        target = max(board.time_s, now_s)                    # emulated time follows the wall clock
        while next_decision <= target:
            times, pops = board.advance_to(next_decision, k)     # the old k up to the decision
            decoder.add(times, pops, next_decision)
            k = encoder.decide(velocity)
            next_decision += HOST_PERIOD_S
        times, pops = board.advance_to(target, k)
        decoder.add(times, pops, board.time_s)
        angle = decoder.angle_deg()
        now = clock()
        for sample in due:
            if not answered:
                write("time [s],angle [deg]")        # with the first answer: a refused input writes nothing
            write(f"{sample.time_s:g},{angle:.2f}")
            stats.latencies_ms.append((now - max(sample.arrived, wall.start + sample.time_s - first_time_s)) * 1e3)
            answered, last = answered + 1, sample
        if due:
            last_input = max(last_input, now)        # silence counts from the last line's answer, too
        if due and isinstance(board, EmulatedBoard):
            stats.lags_ms.append((now - wall.start - board.time_s) * 1e3)
        wait = wall.start + board.time_s + chunk_s - clock()
        if wait > 0 and (not ended or waiting):
            sleep(min(wait, chunk_s))
    return stats


def _stopped(error: InputError, answered: int, last: Sample | None) -> InputError:
    """The input's error with where the answers stopped (a stream keeps what it was sent)."""
    if not answered:
        return error
    where = f"; {answered} samples were answered before it stopped, the last line {last.line} (t = {last.time_s:g} s)"
    problems = list(error.problems)
    from dataclasses import replace

    problems[-1] = replace(problems[-1], message=problems[-1].message + where)
    return InputError(problems)


class AngleOutput:
    """Where `--angle-out` (or `--stats`) goes, opened before the loop: stdout (`-`), UDP, a
    stream the user named on purpose (a FIFO or character device: opened and written line by line,
    never replaced by a regular file), or a regular file written whole at the end (all or nothing).
    A symlink to a file, a folder, a socket or a block device is refused (fileio.check_output_file)."""

    def __init__(self, text: str, option: str):
        from ....fileio import check_output_file, is_stream_target

        self.text, self.option, self.lines = text, option, 0
        self.collected: list[str] | None = None
        self.handle = self.socket = self.destination = None
        if text == "-":
            if sys.stdout is None or sys.stdout.closed:
                raise OutputError(f"{option} -: stdout is closed; give {option} FILE (or open stdout)")
            self.kind = "stdout"
        elif text.startswith("udp://"):
            self.destination = udp_address(text, option)
            self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self.kind = "udp"
        elif is_stream_target(text):
            self.handle = open_stream(text, option)
            self.kind = "stream"
        else:
            check_output_file(Path(text))
            self.collected, self.kind = [], "file"

    def write(self, line: str) -> None:
        if self.kind == "stdout":
            print(line, flush=True)
        elif self.kind == "udp":
            self.socket.sendto((line + "\n").encode(), self.destination)
        elif self.kind == "stream":
            self._stream_write(line + "\n")
        else:
            self.collected.append(line)
        self.lines += 1

    def _stream_write(self, text: str) -> None:
        try:
            self.handle.write(text)
            self.handle.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise OutputError(f"{self.option} {self.text}: writing failed after {self.lines} lines "
                              f"({exc.strerror or exc})") from None

    def write_all(self, text: str) -> str:
        """One whole document (the --stats JSON) to this output; returns the line to print."""
        from ....fileio import write_text

        if self.kind == "stream":
            self._stream_write(text)
            return f"streamed {self.option} to {self.text}"
        if self.kind == "stdout":
            print(text, end="", flush=True)
            return ""
        if self.kind == "udp":
            self.socket.sendto(text.encode(), self.destination)
            return f"sent {self.option} to {self.text}"
        return f"wrote {write_text(Path(self.text), text, what=self.option)}"

    def finish(self) -> str:
        """The line to print once the loop ended: a file is written now (whole), a stream said so."""
        from ....fileio import write_text

        if self.kind == "file":
            return f"wrote {write_text(Path(self.text), ''.join(x + chr(10) for x in self.collected), what=self.option)}"
        if self.kind == "stream":
            return f"streamed {self.lines} lines to {self.text}"
        return ""

    def broken(self) -> str:
        """The reader left (EPIPE): stdout is pointed at /dev/null so Python's final flush stays
        quiet; the one line that says where the stream stopped."""
        if self.kind == "stdout":
            with contextlib.suppress(OSError, ValueError, AttributeError, io.UnsupportedOperation):
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        where = "stdout" if self.kind == "stdout" else self.text
        return (f"{self.option}: the reader of {where} left (broken pipe) after {self.lines} lines; the loop "
                "stopped there")

    def close(self) -> None:
        for thing in (self.socket, self.handle):
            if thing is not None:
                with contextlib.suppress(OSError):
                    thing.close()


