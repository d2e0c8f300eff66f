"""`ringc live`: the host loop of a calibrated placement in real time. Joint velocities come in
as timestamped samples (CSV lines `time,velocity` in s and deg/s on stdin, or UDP datagrams of
such lines); every host period (50 ms) the dithering encoder turns the latest velocity into k
(the velocity connections written into the CAM slots); the chip (the emulator, advanced with the
wall clock in 5 ms chunks, or a board through the samna bundle) runs on; after each chunk every
sample that has arrived is answered with the bump's PVA angle over the last 50 ms.

The joint is taken to hold still at the cue angle while the placement's FPGA cue runs (its
schedule, 1 s); velocity acts after it. Latency = wall time from a sample's arrival to its
answer's write; the loop's lag = wall time minus emulated time (it must not grow)."""
from __future__ import annotations

import math
import queue
import socket
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from ....errors import InputError
from .encoding import HOST_PERIOD_S, DitherEncoder
from .protocols import WINDOW_S

CHUNK_S = 0.005
END = object()


@dataclass
class Sample:
    line: int
    time_s: float
    velocity_deg_s: float
    arrived: float                      # time.monotonic() when read


@dataclass
class LiveStats:
    latencies_ms: list = field(default_factory=list)
    lags_ms: list = field(default_factory=list)

    def summary(self) -> dict:
        lat = np.asarray(self.latencies_ms)
        lag = np.asarray(self.lags_ms)

        def pct(a, q):
            return float(np.percentile(a, q)) if len(a) else float("nan")

        return {"samples": int(len(lat)), "latency_ms": {f"p{q}": pct(lat, q) for q in (50, 90, 99)} |
                {"max": float(lat.max()) if len(lat) else float("nan")},
                "lag_ms": {"first": float(lag[0]) if len(lag) else float("nan"),
                           "last": float(lag[-1]) if len(lag) else float("nan"),
                           "max": float(lag.max()) if len(lag) else float("nan")}}


def parse_line(text: str, number: int, origin: str) -> tuple[float, float] | None:
    """(time_s, velocity_deg_s) of one input line; None for a header or a blank line."""
    cells = [c.strip() for c in text.strip().split(",")]
    if not text.strip() or (number == 1 and cells and cells[0].lower().startswith("time")):
        return None
    try:
        t, v = (float(c) for c in cells)
    except ValueError:
        raise InputError(f"{origin}:{number}: expected 'time [s],velocity [deg/s]' as two numbers (got "
                         f"{text.strip()!r})") from None
    if not (math.isfinite(t) and math.isfinite(v) and abs(v) <= 1e5):
        raise InputError(f"{origin}:{number}: expected finite numbers, |velocity| <= 1e5 deg/s (got {text.strip()!r})")
    return t, v


def read_stream(lines, origin: str, out: queue.Queue) -> None:
    """Reader thread: parsed samples into out, then END (or the InputError)."""
    try:
        for number, text in enumerate(lines, start=1):
            parsed = parse_line(text, number, origin)
            if parsed is not None:
                out.put(Sample(number, *parsed, time.monotonic()))
        out.put(END)
    except InputError as exc:
        out.put(exc)


def udp_lines(address: str, idle_s: float = 5.0):
    """Lines from UDP datagrams on HOST:PORT (one or more lines each); ends after idle_s silence."""
    host, _, port = address.rpartition(":")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((host or "127.0.0.1", int(port)))
    sock.settimeout(idle_s)
    try:
        while True:
            try:
                data, _ = sock.recvfrom(65536)
            except TimeoutError:
                return
            yield from data.decode("utf-8", "replace").splitlines()
    finally:
        sock.close()


class EmulatedBoard:
    def __init__(self, session, seed: int = 0):
        from ....emulator.live import LiveChip
        from .board_decode import placement_trains

        self.session = session
        trains = placement_trains(session.placement)
        self.chip = LiveChip(session.placement, trains, session.mismatch_seed, seed)
        self.population = session.population
        for k in range(-session.max_k, session.max_k + 1):      # every delivery table built before the clock starts
            self.chip.chip.table(k)
        LiveChip(session.placement, trains, session.mismatch_seed, seed).advance(1, 0)   # the step loop loaded

    def advance_to(self, time_s: float, k: int):
        steps = int(math.floor((time_s - self.chip.time_s) / self.chip.dt_s + 1e-9))
        step, index = self.chip.advance(steps, k)
        return step * self.chip.dt_s, self.population[index]

    @property
    def time_s(self) -> float:
        return self.chip.time_s


class SamnaBoard:
    """A board through DIR/samna/load_on_board.py (imported from the placement's folder)."""

    def __init__(self, session, placement_path):
        import importlib.util
        from pathlib import Path

        try:
            import samna  # noqa: F401
        except ImportError:
            raise InputError("--board samna: samna is not importable here (SynSense's wheels install from their "
                             "own index; `pip install samna` from PyPI gives a stub); use --board emulator") from None
        loader_path = Path(placement_path).parent / "samna" / "load_on_board.py"
        if not loader_path.is_file():
            raise InputError(f"--board samna: expected {loader_path} (written by `ringc compile --target dynapse1`)")
        spec = importlib.util.spec_from_file_location("load_on_board", loader_path)
        self.loader = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(self.loader)
        self.model = self.loader.open_board()
        self.state = self.loader.configure(self.model, session.placement.document_copy())
        self.graph, self.sink = self.loader._spike_sink(self.model, self.state["placement"])
        self.graph.start()
        self.sink.get_events()
        self.model.get_dynapse1_api().reset_timestamp()
        self.state["generator"].start()
        self.start = time.monotonic()
        self.k = 0
        lookup = {(r["chip"], r["core"], r["neuron"]): p for r, p in zip(session.placement.neurons, session.population)}
        self.lookup = lookup

    @property
    def time_s(self) -> float:
        return time.monotonic() - self.start

    def advance_to(self, time_s: float, k: int):
        if k != self.k:
            self.loader.set_velocity(self.model, self.state, k)
            self.k = k
        spikes = self.loader._spikes(self.sink.get_events())
        times = np.array([s[3] * 1e-6 for s in spikes])
        pops = np.array([self.lookup.get(s[:3], -1) for s in spikes], dtype=np.int64)
        return times, pops

    def close(self):
        self.state["generator"].stop()
        self.graph.stop()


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


def run_live(session, lines, origin: str, write, board=None, cue_s: float | None = None,
             chunk_s: float = CHUNK_S, clock=time.monotonic, sleep=time.sleep) -> LiveStats:
    """The loop (module docstring). lines: an iterable of input lines (read on a thread);
    write(text): one output line. Ends when the input ends; an InputError from the input ends it
    with that error (what was answered so far stays written: it is a stream)."""
    table = session.placement.velocity.get("speed_table_deg_s")
    if not table:
        raise InputError("the placement has no speed(k) table: run `ringc calibrate --placement P` first")
    encoder = DitherEncoder({int(k): v for k, v in table.items()})
    cue_s = max((g["schedule"]["stop_s"] for g in session.placement.spike_generators
                 if g.get("ring") == session.ring and g.get("role") == "cue"), default=1.0) if cue_s is None else cue_s
    board = board or EmulatedBoard(session)
    decoder = Decoder(session.angles)
    inbox: queue.Queue = queue.Queue()
    threading.Thread(target=read_stream, args=(lines, origin, inbox), name="live-input", daemon=True).start()
    stats = LiveStats()
    pending: list[Sample] = []
    velocity, k, next_decision = 0.0, 0, cue_s
    answered = 0
    start = clock()
    ended = False
    while not ended or pending:
        try:
            while True:
                item = inbox.get_nowait()
                if item is END:
                    ended = True
                    break
                if isinstance(item, InputError):
                    raise item
                pending.append(item)
        except queue.Empty:
            pass
        if pending:
            velocity = pending[-1].velocity_deg_s
        target = max(board.time_s, clock() - start)          # emulated time follows the wall clock
        while next_decision <= target:
            k = encoder.decide(velocity) if next_decision >= cue_s else 0
            times, pops = board.advance_to(next_decision, k)
            decoder.add(times, pops, next_decision)
            next_decision += HOST_PERIOD_S
        times, pops = board.advance_to(target, k)
        decoder.add(times, pops, board.time_s)
        angle = decoder.angle_deg()
        now = clock()
        for sample in pending:
            if not answered:
                write("time [s],angle [deg]")        # with the first answer: a refused input writes nothing
            write(f"{sample.time_s:g},{angle:.2f}")
            stats.latencies_ms.append((now - sample.arrived) * 1e3)
            answered += 1
        if pending:
            stats.lags_ms.append((now - start - board.time_s) * 1e3)
        pending = []
        if ended and not answered:
            raise InputError(f"{origin}: expected velocity samples 'time [s],velocity [deg/s]' (the input closed "
                             "before the first)")
        wait = start + board.time_s + chunk_s - clock()
        if wait > 0 and not ended:
            sleep(wait)
    return stats
