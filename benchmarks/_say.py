"""A benchmark says what it is measuring before each step (on stderr, flushed), so a run of
minutes never looks hung; the results stay on stdout."""
from __future__ import annotations

import sys
import time

_START = time.monotonic()


def say(what: str) -> None:
    print(f"[{time.monotonic() - _START:6.0f} s] {what} ...", file=sys.stderr, flush=True)
