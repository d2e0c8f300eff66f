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
    """Reader thread: parsed samples into out, then END, or the error that ended the input (as an
    InputError: the main loop raises it, so the loop never waits on a reader that died)."""
    try:
        for number, text in enumerate(lines, start=1):
            parsed = parse_line(text, number, origin)
            if parsed is not None:
                out.put(Sample(number, *parsed, time.monotonic()))
        out.put(END)
    except InputError as exc:
        out.put(exc)
    except UnicodeDecodeError:
        out.put(InputError(f"{origin}: expected UTF-8 text lines 'time [s],velocity [deg/s]'"))
    except Exception as exc:       # noqa: BLE001 (any failure of the input ends the run with its words)
        out.put(InputError(f"{origin}: reading the input failed: {type(exc).__name__}: {exc}"))


def udp_address(text: str, option: str) -> tuple[str, int]:
    """(host, port) of udp://HOST:PORT (IPv4 or a name), checked before any work."""
    host, sep, port = text.removeprefix("udp://").rpartition(":")
    if not sep or not port.isdigit() or not 1 <= int(port) <= 65535 or "[" in host:
        raise InputError(f"{option}: expected udp://HOST:PORT with a port 1-65535, IPv4 (got {text!r})")
    return host or "127.0.0.1", int(port)


def udp_socket(text: str) -> socket.socket:
    """A UDP socket bound to --velocity-in's address (refused with the reason if it cannot be)."""
    host, port = udp_address(text, "--velocity-in")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise InputError(f"--velocity-in {text}: cannot listen there ({exc.strerror or exc})") from None
    return sock


def udp_lines(sock: socket.socket, idle_s: float = 5.0):
    """Lines from UDP datagrams on a bound socket (one or more lines each); ends after idle_s silence."""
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

    def __init__(self, session, placement_path):
        import importlib.util
        from pathlib import Path

        from ....errors import BackendError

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
        self.graph = None
        try:
            self.model = self.loader.open_board()
            self.state = self.loader.configure(self.model, session.placement.document_copy())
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


def speed_table(session) -> dict[int, float]:
    """The placement's calibrated speed(k), which the dithering host needs."""
    table = session.placement.ring_calibration(session.ring).get("speed_table_deg_s")
    if not table:
        raise InputError(f"the placement has no speed(k) table for ring {session.ring}: run `ringc calibrate "
                         f"--placement P{' --joint ' + session.ring if len(session.placement.rings) > 1 else ''}` first")
    return {int(k): v for k, v in table.items()}


def run_live(session, lines, origin: str, write, board=None, cue_s: float | None = None,
             chunk_s: float = CHUNK_S, clock=time.monotonic, sleep=time.sleep) -> LiveStats:
    """The loop (module docstring). lines: an iterable of input lines (read on a thread);
    write(text): one output line. Ends when the input ends; an InputError from the input ends it
    with that error (what was answered so far stays written: it is a stream)."""
    encoder = DitherEncoder(speed_table(session))
    cue_s = max((g["schedule"]["stop_s"] for g in session.placement.spike_generators
                 if g.get("ring") == session.ring and g.get("role") == "cue"), default=1.0) if cue_s is None else cue_s
    board = board or EmulatedBoard(session)
    decoder = Decoder(session.angles)
    inbox: queue.Queue = queue.Queue()
    threading.Thread(target=read_stream, args=(lines, origin, inbox), name="live-input", daemon=True).start()
    stats = LiveStats()
    waiting: list[Sample] = []           # arrived, not yet due
    velocity, k, next_decision = 0.0, 0, cue_s
    answered, first_time_s = 0, None
    start = clock()
    ended = False
    while not ended or waiting:
        try:
            while True:
                item = inbox.get_nowait()
                if item is END:
                    ended = True
                    break
                if isinstance(item, InputError):
                    raise item
                first_time_s = item.time_s if first_time_s is None else first_time_s
                waiting.append(item)
        except queue.Empty:
            pass
        if ended and not answered and not waiting:
            raise InputError(f"{origin}: expected velocity samples 'time [s],velocity [deg/s]' (the input closed "
                             "before the first)")
        now_s = clock() - start
        # a sample is due when it has arrived and its own time has come (a file piped in plays at its pace)
        due = [x for x in waiting if x.time_s - first_time_s <= now_s]
        waiting = [x for x in waiting if x.time_s - first_time_s > now_s]
        if due:
            velocity = due[-1].velocity_deg_s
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
            stats.latencies_ms.append((now - max(sample.arrived, start + sample.time_s - first_time_s)) * 1e3)
            answered += 1
        if due and isinstance(board, EmulatedBoard):
            stats.lags_ms.append((now - start - board.time_s) * 1e3)
        wait = start + board.time_s + chunk_s - clock()
        if wait > 0 and (not ended or waiting):
            sleep(wait)
    return stats
