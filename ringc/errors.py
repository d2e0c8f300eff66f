"""Exception hierarchy. Every error carries a stable code (RINGC-Exxx) so users,
tests and documentation can refer to it; the CLI turns them into exit codes
(2 for bad input) without a traceback."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Problem:
    """One located problem in a user's input: `FILE:LINE:COL: path: message`."""

    file: str
    line: int | None
    column: int | None
    path: str
    message: str

    def __str__(self) -> str:
        where = self.file
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        return f"{where}: {self.path}: {self.message}" if self.path else f"{where}: {self.message}"


def expected_message(pydantic_message: str) -> str:
    """pydantic's "Input should be a valid integer" -> "expected a valid integer"."""
    message = pydantic_message.removeprefix("Value error, ")
    if message.startswith("expected"):
        return message
    message = f"expected {message[0].lower()}{message[1:]}"
    return message.replace("expected input should be ", "expected ").replace("expected field required",
                                                                             "expected a value (missing required key)")


class SpecWarning(UserWarning):
    """A spec that is legal and probably not what its author meant (ringc.spec.checks); its
    text is located like a Problem. The CLI prints it on stderr once."""


class RingcError(Exception):
    """Base class; `code` is stable across releases."""

    code = "RINGC-E000"


class InputError(RingcError):
    """Bad user input (spec, CSV, command line). The CLI exits 2."""

    code = "RINGC-E100"

    def __init__(self, problems: list[Problem] | str):
        if isinstance(problems, str):
            problems = [Problem(file="ringc", line=None, column=None, path="", message=problems)]
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


class SpecError(InputError):
    """The spec file is not valid YAML or does not match the schema."""

    code = "RINGC-E101"


class DataFileError(InputError):
    """A data file the spec or the command line refers to (velocity, truth CSV) is bad."""

    code = "RINGC-E102"


class IRError(RingcError):
    """The IR violates an invariant: a bug in a pass, not in the user's input."""

    code = "RINGC-E200"


class BackendError(RingcError):
    """A target could not build or run the network."""

    code = "RINGC-E300"


class WorkerLost(BackendError):
    """A worker process died under a command (killed from outside: the out-of-memory killer, a
    user's kill). Not a bug in ringc and not a bad input: the CLI exits 1 and names the worker."""

    code = "RINGC-E302"


class NothingMeasured(BackendError):
    """A chip protocol or calibration ran and measured nothing (the bump died after the cue on every
    run): the CLI prints what happened and exits 1, writing no result that would read as one."""

    code = "RINGC-E303"


class CalibrationWorse(BackendError):
    """A calibration's result tracked held-out trajectories worse than the spec it started from
    (experiments/calibration_check.py): the CLI prints both figures and exits 1, writing nothing,
    unless told to write it anyway."""

    code = "RINGC-E304"


class DesignRuleError(BackendError):
    """A placement that breaks the chip's design rules was given to run. The CLI exits 1."""

    code = "RINGC-E301"


class Interrupted(RingcError):
    """The user (SIGINT, Ctrl-C) or the system (SIGTERM) stopped a command. Nothing
    it was computing is written: a partial run would look complete."""

    code = "RINGC-E400"
    EXIT = {"SIGINT": 130, "SIGTERM": 143}

    def __init__(self, signal_name: str = "SIGINT", detail: str = ""):
        self.signal_name = signal_name
        self.exit_code = self.EXIT.get(signal_name, 130)
        super().__init__(f"interrupted by {signal_name}{': ' + detail if detail else ''}; "
                         "nothing was written (earlier results are untouched)")


class ResourceError(InputError):
    """The work asked for exceeds a configured limit (memory, time); the message says
    what it would cost and which option raises the limit."""

    code = "RINGC-E103"


class OutputError(InputError):
    """An output path cannot be written (read-only, a file where a folder is wanted, disk full)."""

    code = "RINGC-E104"


def checked_duration_s(duration_s, error: type[Exception]) -> float:
    """duration_s as seconds, or `error` for NaN, inf, a negative or a non-number: the library's
    run() calls say so in ringc's words before Brian2 ("cannot convert float NaN to integer") or the
    emulator's step count meets it."""
    import math

    try:
        seconds = float(duration_s)
    except (TypeError, ValueError):
        seconds = math.nan
    if not (math.isfinite(seconds) and seconds >= 0):
        raise error(f"run(duration_s={duration_s!r}): expected a finite number of seconds >= 0")
    return seconds
