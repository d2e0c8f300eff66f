"""Which signal arrived during the current command, kept apart from the guard so that the modules
the guard itself uses (fileio, progress) can ask without importing it.

SIGTERM and SIGINT raise in the main thread (TerminateRequest, KeyboardInterrupt) and are also
remembered here: Python drops an exception raised while a finalizer (`__del__`, a weakref callback)
runs, so `raise_if_signalled()` at the checkpoints raises a remembered one again. guard.py installs
the handlers and resets the record at a command's start and end."""
from __future__ import annotations

import contextlib
import signal
import threading

from .errors import Interrupted


class TerminateRequest(BaseException):
    """SIGTERM, raised in the main thread. A BaseException like KeyboardInterrupt, so a library's
    `except Exception` around an import or a callback (matplotlib has one) cannot swallow it and
    leave the run going; the guard turns it into Interrupted("SIGTERM"), exit 143."""


_signalled: str | None = None     # "SIGINT" / "SIGTERM" once one arrived during this command
_holding = 0                      # inside held(): a signal's exception waits for the block's end
_pending: type[BaseException] | None = None


def reset() -> None:
    """Forget any signal: a command starts (or has ended) and nothing is pending."""
    global _signalled, _pending
    _signalled = _pending = None


def _arrived(name: str, exception: type[BaseException]) -> None:
    global _signalled, _pending
    _signalled = name
    if _holding:
        _pending = exception          # raised when held() ends
        return
    raise exception()


def raise_terminated(signum, frame):
    """SIGTERM handler: remember it and raise TerminateRequest in the main thread (at the end of a held() block)."""
    _arrived("SIGTERM", TerminateRequest)


def raise_interrupt(signum, frame):
    """SIGINT handler: remember it and raise KeyboardInterrupt in the main thread (at the end of a held() block)."""
    _arrived("SIGINT", KeyboardInterrupt)


@contextlib.contextmanager
def held():
    """A signal that arrives inside the block (under these handlers, which the guard installs) raises
    its exception at the block's end, not inside it: a step that must not be cut in two (a file
    created and its name kept, so it can be removed again) runs whole. Signals are handled in the
    main thread whichever thread the block runs in, so a hold is a flag, not a signal mask; a block
    in another thread holds nothing (no signal's exception is raised there)."""
    global _holding, _pending
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _holding += 1
    try:
        yield
    finally:
        _holding -= 1
        if not _holding and _pending is not None:
            exception, _pending = _pending, None
            raise exception()


def raise_if_signalled() -> None:
    """Raise Interrupted if a SIGINT/SIGTERM arrived during this command, even one whose exception
    Python dropped. Called in the main thread only (a thread's exception would not end the command)."""
    if _signalled is not None and threading.current_thread() is threading.main_thread():
        raise Interrupted(_signalled)


def signal_received() -> str | None:
    """The signal that arrived during this command, from any thread: a worker thread that loops
    (a probe's levels) ends its loop on it, so the main thread's interruption is not kept waiting."""
    return _signalled


def worker_init() -> None:
    """For pool workers: the parent handles Ctrl-C and SIGTERM and ends its workers (a signal the
    parent remembered before the fork is the parent's to raise, not the worker's)."""
    global _signalled
    _signalled = None
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
