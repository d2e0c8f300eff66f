"""`ringc live`'s input: joint velocities as timestamped lines (CSV `time,velocity`, in s and deg/s
unless a first line `time [s],velocity [rad/s]` names other units) from stdin, a file or UDP
datagrams, each line bounded in length and checked (a timestamp may not go backwards, repeat or
jump more than MAX_GAP_S ahead), read on a thread into a queue the host loop (live.py) drains."""
from __future__ import annotations

import math
import os
import queue
import re
import socket
import time
from dataclasses import dataclass

from ....errors import InputError, OutputError, Problem

END = object()


# A timestamp more than this ahead of the previous line is refused (--max-gap): the loop plays the
# input at its own pace, holding the last velocity in between, so a gap is a real-time wait; 10 s
# is 200 host periods, far beyond any sensor's sample interval (1-50 ms), and a held neck velocity
# over 10 s has long since reached a joint limit: a larger jump is a wrong unit or a broken sender.
MAX_GAP_S = 10.0


IDLE_GRACE_S = 2.0         # the input ends after max_gap + this without a line (a silent sender; network jitter)


# |velocity| above this is refused: 10000 deg/s is 28 turns a second, >20x a fast robot neck
# (the iCub's is ~400 deg/s); such a number is a unit slip (mdeg/s, rad/ms), not a joint.
MAX_VELOCITY_DEG_S = 10_000.0


MAX_LINE_CHARS = 4096      # one input line; a longer one (no newline in a stream) is refused, not buffered


def located(file: str, message: str, line: int | None = None, path: str = "") -> InputError:
    """`FILE:LINE: path: message`, the project's located error."""
    return InputError([Problem(file, line, None, path, message)])


_HEADER_CELL = re.compile(r"^\s*([^\[\]]+?)\s*\[\s*([^\]]+?)\s*\]\s*$")


@dataclass
class Sample:
    line: int
    time_s: float
    velocity_deg_s: float
    arrived: float                      # time.monotonic() when read


class LineParser:
    """The input's lines in order: an optional header on line 1 naming the units (converted to s
    and deg/s), then `time,velocity` lines whose times rise by at most max_gap_s each."""

    def __init__(self, origin: str, max_gap_s: float = MAX_GAP_S):
        from ....spec.units import UNITS

        self.origin = origin
        self.max_gap_s = max_gap_s
        self.time_units, self.velocity_units = UNITS["time"], UNITS["angular velocity"]
        self.time_scale, self.velocity_scale = 1.0, 1.0      # to s, to deg/s
        self.previous: tuple[int, float] | None = None      # (line, time_s) of the last sample

    def fail(self, number: int, message: str) -> InputError:
        return located(self.origin, message, number)

    def header(self, cells: list[str], number: int) -> None:
        """time [s|ms|us|min], NAME [deg/s|rad/s|rad/ms]: anything else is refused by name (a rad/s
        column read as deg/s moved the bump 57 times too slowly)."""
        expected = "a header 'time [s],velocity [deg/s]' (or velocity [rad/s])"
        parts = [_HEADER_CELL.match(c) for c in cells]
        if len(cells) != 2 or not all(parts):
            raise self.fail(number, f"expected {expected} (got {','.join(cells)!r}: every cell 'name [unit]')")
        (_, t_unit), (_, v_unit) = (m.groups() for m in parts)
        if t_unit not in self.time_units:
            raise self.fail(number, f"expected {expected}: the time in {', '.join(self.time_units)} (got {t_unit!r})")
        if v_unit not in self.velocity_units:
            raise self.fail(number, f"expected {expected}: the velocity in {', '.join(self.velocity_units)} "
                                    f"(got {v_unit!r})")
        self.time_scale = self.time_units[t_unit]
        self.velocity_scale = math.degrees(self.velocity_units[v_unit])

    def parse(self, text: str, number: int) -> tuple[float, float] | None:
        """(time_s, velocity_deg_s) of one line; None for the header or a blank line."""
        cells = [c.strip() for c in text.strip().split(",")]
        if not text.strip():
            return None
        if number == 1 and not _is_number(cells[0]):
            self.header(cells, number)
            return None
        try:
            t, v = (float(c) for c in cells)
        except ValueError:
            raise self.fail(number, f"expected 'time [s],velocity [deg/s]' as two numbers (got {text.strip()!r})") from None
        t, v = t * self.time_scale, v * self.velocity_scale
        if not (math.isfinite(t) and math.isfinite(v)):
            raise self.fail(number, f"expected finite numbers (got {text.strip()!r})")
        if abs(v) > MAX_VELOCITY_DEG_S:
            raise self.fail(number, f"expected |velocity| <= {MAX_VELOCITY_DEG_S:g} deg/s (got {v:g} deg/s: a unit "
                                    "slip?)")
        if self.previous is not None:
            line, before = self.previous
            if t <= before:
                raise self.fail(number, f"expected a time after line {line}'s {before:g} s (got {t:g} s): times must "
                                        "rise from line to line")
            if t - before > self.max_gap_s:
                raise self.fail(number, f"expected a time at most {self.max_gap_s:g} s after line {line}'s {before:g} s "
                                        f"(got {t:g} s, {t - before:g} s later; the loop would wait that long holding "
                                        "the last velocity; --max-gap S allows more)")
        self.previous = (number, t)
        return t, v


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def parse_line(text: str, number: int, origin: str) -> tuple[float, float] | None:
    """One line on its own (no order between lines): LineParser(origin).parse."""
    return LineParser(origin).parse(text, number)


def bounded_lines(stream, limit: int = MAX_LINE_CHARS):
    """The stream's lines, each read with readline(limit + 1): a line longer than `limit` (a stream
    without newlines) is refused, never buffered whole."""
    number = 0
    while True:
        text = stream.readline(limit + 1)
        if not text:
            return
        number += 1
        if len(text) > limit and not text.endswith("\n"):
            raise located("<stdin>", f"expected a line of at most {limit} characters 'time [s],velocity [deg/s]' "
                          "(got a longer one)", number)
        yield text


def read_stream(lines, parser: LineParser | str, out: queue.Queue) -> None:
    """Reader thread: parsed samples into out, then END, or the error that ended the input (as an
    InputError: the main loop raises it, so the loop never waits on a reader that died)."""
    parser = LineParser(parser) if isinstance(parser, str) else parser
    origin = parser.origin
    try:
        for number, text in enumerate(lines, start=1):
            parsed = parser.parse(text, number)
            if parsed is not None:
                out.put(Sample(number, *parsed, time.monotonic()))
        out.put(END)
    except InputError as exc:
        out.put(exc)
    except UnicodeDecodeError:
        out.put(located(origin, "expected UTF-8 text lines 'time [s],velocity [deg/s]'"))
    except Exception as exc:       # noqa: BLE001 (any failure of the input ends the run with its words)
        out.put(located(origin, f"reading the input failed: {type(exc).__name__}: {exc}"))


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


def udp_lines(sock: socket.socket, idle_s: float = MAX_GAP_S + IDLE_GRACE_S):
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


def open_stream(path: str, option: str):
    """A FIFO or character device opened for writing without blocking: a FIFO no process reads is
    refused (a blocking open would wait for a reader without end)."""
    import errno
    import fcntl

    try:
        fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
    except OSError as exc:
        if exc.errno == errno.ENXIO:
            raise OutputError(f"{option} {path}: a FIFO that no process reads (start its reader first; ringc "
                              "does not wait for one)") from None
        raise OutputError(f"{option} {path}: cannot open it for writing ({exc.strerror or exc})") from None
    flags = fcntl.fcntl(fd, fcntl.F_GETFL)
    fcntl.fcntl(fd, fcntl.F_SETFL, flags & ~os.O_NONBLOCK)      # then a slow reader makes writes wait, as a pipe does
    return os.fdopen(fd, "w", buffering=1, encoding="utf-8")
