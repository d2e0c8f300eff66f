"""Progress on stderr for anything that can take more than a few seconds: a bar
that redraws in place on a terminal, else (a log, CI, a pipe) one line every
few seconds, so a long command never looks hung and never floods a log."""
from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager

from .signals import raise_if_signalled

LINE_EVERY_S = 5.0


class Progress:
    """Call it once per finished step: `progress = Progress("calibrate", total=63); progress()`."""

    def __init__(self, label: str, total: int | None = None, stream=None):
        self.label, self.total, self.done = label, total, 0
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.start = self.last_line = time.monotonic()
        self.open_line = False     # a terminal line drawn without its newline yet (close() ends it)

    def __call__(self, steps: int = 1) -> None:
        self.done += steps
        self.show(self.done / self.total if self.total else None)

    def show(self, fraction: float | None, detail: str = "") -> None:
        raise_if_signalled()       # every progress line is a checkpoint for a dropped Ctrl-C
        now = time.monotonic()
        elapsed = now - self.start
        if fraction is not None:
            text = f"{self.label} {100 * fraction:5.1f}%"
            if self.total:
                text += f" ({self.done}/{self.total})"
            if 0 < fraction < 1:
                text += f", {elapsed:.0f} s elapsed, about {elapsed * (1 - fraction) / fraction:.0f} s left"
            elif fraction == 0:
                text += f", {elapsed:.0f} s elapsed"
        else:
            text = f"{self.label}: {self.done} steps, {elapsed:.0f} s elapsed"
        text += detail
        finished = fraction is not None and fraction >= 1
        if self.tty:
            width = 24
            bar = "" if fraction is None else f"[{'#' * int(width * fraction)}{'.' * (width - int(width * fraction))}] "
            self.stream.write(f"\r  {bar}{text}\033[K" + ("\n" if finished else ""))
            self.open_line = not finished
        elif finished or now - self.last_line >= LINE_EVERY_S:
            self.stream.write(f"  {text}\n")
            self.last_line = now
        self.stream.flush()

    @contextmanager
    def heartbeat(self, detail: str = "", every_s: float = LINE_EVERY_S):
        """While the body waits on work it cannot see into (worker processes, one long network),
        show the state again every every_s, so the elapsed time keeps moving."""
        stop = threading.Event()
        lock = threading.Lock()

        def beat():
            while not stop.wait(every_s):
                with lock:
                    self.show(self.done / self.total if self.total else None, detail)

        def step(steps: int = 1) -> None:
            with lock:
                self(steps)

        thread = threading.Thread(target=beat, name="progress-heartbeat", daemon=True)
        thread.start()
        try:
            yield step
        finally:
            stop.set()
            thread.join()

    def close(self) -> None:
        """End the redrawn line, so what the command prints next starts on a line of its own."""
        if self.tty and self.open_line:
            self.stream.write("\n")
            self.stream.flush()
            self.open_line = False
