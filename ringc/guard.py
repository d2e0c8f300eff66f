"""The one place where a command meets the outside world's faults.

`guarded(func, args, debug)` runs a command and turns every way it can end
into one line on stderr and an exit code, never a traceback (unless --debug):
    0 ok, 1 does not fit / run failed, 2 bad input (or an output that cannot be
    written, or a limit exceeded), 3 a bug in ringc, 130 SIGINT, 143 SIGTERM.
SIGTERM is turned into an exception in the main process so that the same
`finally` blocks run as for Ctrl-C: workers are ended and temporary files removed.
Both signals are also remembered: Python drops an exception raised while a finalizer
(`__del__`, a weakref callback) runs ("Exception ignored in ..."), so a Ctrl-C that lands
there would be lost and the command would run on and write. `raise_if_signalled()` at the
checkpoints (every progress line, the start of a simulation, every 0.5 s of a wait on a worker,
the final write) raises it again."""
from __future__ import annotations

import os
import signal
import sys
import traceback

from . import signals
from .errors import BackendError, InputError, Interrupted, RingcError
from .signals import TerminateRequest, raise_if_signalled, signal_received, worker_init  # noqa: F401  (their home before 0.2.0: old imports keep working)

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_BUG = 0, 1, 2, 3


def __getattr__(name: str):
    """guard.end_pool moved to ringc.parallel.pool in 0.2.0; the old name keeps working (imported
    only when asked for: the pool's imports would slow every command's start)."""
    if name == "end_pool":
        from .parallel.pool import end_pool

        return end_pool
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def report_url() -> str:
    """The package's issue tracker ([project.urls] Issues in pyproject.toml)."""
    from importlib import metadata

    try:
        urls = metadata.metadata("ringc").get_all("Project-URL") or []
    except metadata.PackageNotFoundError:
        urls = []
    found = [u.split(",", 1)[1].strip() for u in urls if u.lower().startswith("issues,")]
    return found[0] if found else "the ringc issue tracker"


def _quiet_about_dropped_signals(previous_hook):
    """sys.unraisablehook for a command: the signal a finalizer dropped is raised again at the next
    checkpoint with the guard's one line, so Python's "Exception ignored in ... Traceback" for it is
    noise. Everything else Python cannot raise is shown as before."""

    def hook(unraisable):
        dropped = unraisable.exc_type is not None and issubclass(unraisable.exc_type, (KeyboardInterrupt,
                                                                                        TerminateRequest))
        if dropped and signal_received() is not None:   # ours: remembered, raised again at the next checkpoint
            _say(f"ringc: {signal_received()} received; stopping at the next checkpoint")
            return
        previous_hook(unraisable)
    return hook


def before_guard(start):
    """start() (parse the command line, import the guard) with Ctrl-C there an interruption too:
    exit 130 and the guard's words, never a traceback or a death by signal."""
    try:
        return start()
    except BaseException as exc:
        cause = _interruption_in(exc)
        if cause is None:
            raise
        _say(f"ringc: {cause if isinstance(cause, Interrupted) else Interrupted('SIGINT')}")
        raise SystemExit(cause.exit_code if isinstance(cause, Interrupted) else 130) from None


def _say(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _where(exc: BaseException) -> str:
    frames = traceback.extract_tb(exc.__traceback__)
    if not frames:
        return "?"
    frame = frames[-1]
    return f"{os.path.basename(frame.filename)}:{frame.lineno} in {frame.name}"


def _interruption_in(exc: BaseException) -> BaseException | None:
    """Libraries wrap what they catch (Brian2 turns a SIGTERM raised inside generated code
    into a BrianObjectException): find an interruption in the cause/context chain."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, TerminateRequest):
            return Interrupted("SIGTERM")
        if isinstance(exc, (Interrupted, KeyboardInterrupt)):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def guarded(func, args, debug: bool = False) -> int:
    signals.reset()
    previous_hook = sys.unraisablehook
    previous = previous_int = None
    try:
        previous = signal.signal(signal.SIGTERM, signals.raise_terminated)
        if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:    # a caller's `trap '' INT` (or `cmd &`) holds
            previous_int = signal.signal(signal.SIGINT, signals.raise_interrupt)   # before Brian2's import: it chains here
        if not debug:
            sys.unraisablehook = _quiet_about_dropped_signals(previous_hook)
        from .fileio import transaction  # inside the try: Ctrl-C during this import is an interruption too

        with transaction():
            return func(args)
    except InputError as exc:
        for problem in exc.problems:
            _say(f"error: {problem}")
        return EXIT_BAD_INPUT
    except Interrupted as exc:
        _say(f"ringc: {exc}")
        return exc.exit_code
    except TerminateRequest:
        terminated = Interrupted("SIGTERM")
        _say(f"ringc: {terminated}")
        return terminated.exit_code
    except KeyboardInterrupt:
        _say(f"ringc: {Interrupted('SIGINT')}")
        return 130
    except BackendError as exc:
        _say(f"error [{exc.code}]: {exc}")
        return EXIT_FAILED
    except BrokenPipeError:   # `ringc ir ... | head`: the reader left; stay quiet like other tools
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_FAILED
    except OSError as exc:
        if debug:
            raise
        name = f"{exc.filename}: " if exc.filename else ""
        _say(f"error: {name}{exc.strerror or exc}")
        return EXIT_BAD_INPUT
    except MemoryError:
        if debug:
            raise
        _say("error: out of memory; make the network, the duration or the trial count smaller "
             "(ringc estimates the cost first: see --max-memory-gb)")
        return EXIT_FAILED
    except Exception as exc:
        cause = _interruption_in(exc) or (Interrupted(signal_received()) if signal_received() else None)   # a dropped one, too
        if cause is not None:
            interrupted = cause if isinstance(cause, Interrupted) else Interrupted("SIGINT")
            _say(f"ringc: {interrupted}")
            return interrupted.exit_code
        if debug:
            raise
        kind = "internal error" if not isinstance(exc, RingcError) else f"internal error [{exc.code}]"
        _say(f"{kind}: this is a bug in ringc, not in your input: {type(exc).__name__}: {exc} "
             f"(at {_where(exc)}). Please report it at {report_url()} with the command you ran; "
             "--debug shows the traceback.")
        return EXIT_BUG
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        if previous_int is not None:
            signal.signal(signal.SIGINT, previous_int)
        sys.unraisablehook = previous_hook
        signals.reset()           # the command is over: library calls after it are not interrupted
