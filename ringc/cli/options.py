"""Argument types and option helpers that every command group's parser uses (no command here).
Importing this module imports nothing heavy: `ringc --help` builds every parser without Brian2."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def _scheduler_address(text: str) -> str:
    from ..parallel.distributed import check_address

    try:
        return check_address(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _number(kind, low, high, what: str):
    """An argparse type: a finite number in [low, high]; the message names the range."""
    import math

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what} (got {text!r})") from None
        if not (math.isfinite(value) and low <= value <= high):
            raise argparse.ArgumentTypeError(f"expected {what} (got {text!r})")
        return value

    parse.__name__ = what
    return parse


SECONDS = _number(float, 1e-3, 1e6, "seconds, a number from 0.001 to 1e6")


SEED = _number(int, 0, 2**32 - 1, "a seed, an integer from 0 to 4294967295")


HELD_OUT_NOISE_OFFSET = 1000   # tune --mismatch-seed: held-out tracking runs take noise seeds from here


TRIM_RATE_HZ = 20.0   # experiments/trim.TRIM_RATE_HZ (the parser is built without importing the experiments)


REPETITIONS = _number(int, 1, 1000, "repetitions, an integer from 1 to 1000")


TRIALS = _number(int, 1, 100_000, "trials, an integer from 1 to 100000")


WORKERS = _number(int, 1, 1024, "workers, an integer from 1 to 1024")


MINUTES = _number(float, 1e-4, 10_000, "minutes, a number from 0.0001 to 10000")


PROBE_SECONDS = _number(float, 0.5, 600, "seconds, a number from 0.5 to 600")


REANCHOR_SECONDS = _number(float, 0.6, 1e6, "seconds, a number from 0.6 to 1e6")


def _bias_value(text: str) -> tuple[int, int]:
    """An argparse type: COARSE,FINE of a DYNAP-SE1 bias (samna convention, coarse 7 = largest)."""
    parts = text.split(",")
    try:
        coarse, fine = (int(x) for x in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected COARSE,FINE, two integers (got {text!r})") from None
    if not (0 <= coarse <= 7 and 0 <= fine <= 255):
        raise argparse.ArgumentTypeError(f"expected coarse 0-7 and fine 0-255 (got {text!r})")
    return coarse, fine


def raise_input(message: str):
    from ..errors import InputError

    raise InputError(message)


def _limit_options(parser: argparse.ArgumentParser, default=None) -> None:
    """--max-memory-gb / --max-hours, before or after the command (`ringc experiment neck --max-hours 8`)."""
    parser.add_argument("--max-memory-gb", type=_number(float, 0.01, 1e6, "GiB, a number from 0.01 to 1e6"),
                        default=default, help="refuse work estimated to need more memory (default 8, or "
                        "RINGC_MAX_MEMORY_GB)")
    parser.add_argument("--max-hours", type=_number(float, 1e-4, 1e5, "hours, a number from 0.0001 to 1e5"),
                        default=default, help="refuse work estimated to take longer (default 4, or RINGC_MAX_HOURS)")


def _command(sub, name: str, help: str, costly: bool = True, **kwargs) -> argparse.ArgumentParser:  # noqa: A002
    """A sub-command whose `--help` starts with what it does (the list's one-liner, as a sentence);
    costly: it takes the cost limits (commands that only read or print do not show them)."""
    p = sub.add_parser(name, help=help, description=f"{help[0].upper()}{help[1:]}.", **kwargs)
    if costly:
        _limit_options(p, default=argparse.SUPPRESS)      # keeps a value given before the command
    return p


def _chip_input_options(p: argparse.ArgumentParser, verb: str) -> None:
    """The chip a measuring command (probe, characterize) works on: a spec or a placement file, the
    board and the emulated chip."""
    p.add_argument("spec", type=Path, nargs="?", help="spec YAML (optional with --placement)")
    p.add_argument("--target", help="dynapse1 (default) or a board .yaml file")
    p.add_argument("--placement", type=Path, help=f"{verb} the cores of this placement.json")
    p.add_argument("--unchecked", action="store_true", help=f"{verb} a placement that fails the design-rule check")
    p.add_argument("--mismatch-seed", type=SEED, help="which emulated chip, the seed of its frozen mismatch "
                   "(default: the chip the placement was measured on, its measured_on; "
                   "else the spec's simulation.seed, 0 for a placement file)")


def _study_codegen(given: str | None) -> str:
    """The Brian2 codegen of --codegen, else RINGC_STUDY_CODEGEN, else auto, resolved (auto: cython
    where it builds here) and said on stderr."""
    from ..experiments.trials import CODEGENS, resolved_codegen

    value = given if given is not None else os.environ.get("RINGC_STUDY_CODEGEN", "auto")
    if value not in CODEGENS:
        raise_input(f"RINGC_STUDY_CODEGEN: expected one of {', '.join(CODEGENS)} (got {value!r})")
    codegen = resolved_codegen(value)
    print(f"Brian2 code generation: {codegen}" + (" (the first run of a network compiles it, then it is cached)"
                                                 if codegen == "cython" else ""), file=sys.stderr)
    return codegen
