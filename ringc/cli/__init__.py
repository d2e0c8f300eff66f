"""`ringc` command line: argument parsing and exit codes only.

One module per command group, each owning its commands' parsers (`add_NAME(sub)`) and handlers
(`cmd_NAME(args)`): spec_commands (check, schema, ir, specs, init), run_commands (demo, compile,
run), chip_commands (probe, characterize, fit-board, trim, tune), calibrate_command, board_commands
(decode, live, import-biases), study_commands (experiment, trajectory, report). options.py holds the
argument types they share, chip_session.py what the chip commands share. This module puts the
parsers together in `ringc --help`'s order and runs a command under the guard.

Exit codes: 0 success, 1 a model that does not fit / a run that failed,
2 bad input (every problem printed as FILE:LINE:COL: path: message), 3 a bug
in ringc, 130/143 interrupted (SIGINT/SIGTERM); see guard.py."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

# Each group's parsers (add_NAME). The handlers (cmd_NAME), exit codes and shared options were in
# cli.py before 0.2.0 and are re-exported here, so old imports keep working (F401).
# isort: off
from ..guard import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK  # noqa: F401
from .board_commands import add_decode, add_import_biases, add_live, cmd_decode, cmd_import_biases, cmd_live  # noqa: F401
from .calibrate_command import add_calibrate, cmd_calibrate  # noqa: F401
from .chip_commands import add_characterize, add_fit_board, add_probe, add_trim, add_tune
from .chip_commands import cmd_characterize, cmd_fit_board, cmd_probe, cmd_trim, cmd_tune  # noqa: F401
from .chip_session import _mismatch_seed  # noqa: F401
from .options import SECONDS, SEED, TRIM_RATE_HZ, _limit_options  # noqa: F401
from .run_commands import add_compile, add_demo, add_run, cmd_compile, cmd_demo, cmd_run  # noqa: F401
from .spec_commands import add_check, add_init, add_ir, add_schema, add_specs
from .spec_commands import cmd_check, cmd_init, cmd_ir, cmd_schema, cmd_specs  # noqa: F401
from .study_commands import add_experiment, add_report, add_trajectory
from .study_commands import cmd_experiment, cmd_report, cmd_trajectory  # noqa: F401
# isort: on


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ringc", description="Compile spiking ring attractors for joint-angle "
                                     "estimation from a YAML spec (targets: Brian2, DYNAP-SE1).")
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"ringc {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an internal error")
    _limit_options(parser)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    add_demo(sub)
    add_check(sub)
    add_schema(sub)
    add_ir(sub)
    add_compile(sub)
    add_run(sub)
    add_probe(sub)
    add_characterize(sub)
    add_fit_board(sub)
    add_trim(sub)
    add_calibrate(sub)
    add_tune(sub)
    add_experiment(sub)
    add_specs(sub)
    add_init(sub)
    add_trajectory(sub)
    add_decode(sub)
    add_live(sub)
    add_import_biases(sub)
    add_report(sub)
    return parser


def _show_spec_warnings() -> None:
    """A SpecWarning prints as its located text on stderr, once per text (a spec read twice by one
    command warns once); other warnings keep Python's format."""
    import warnings

    from ..errors import SpecWarning

    warnings.simplefilter("default", SpecWarning)     # every command anew (a filter change resets the registries)
    shown = warnings.showwarning
    if getattr(shown, "ringc", False):
        return

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, SpecWarning):
            print(message, file=sys.stderr)
        else:
            shown(message, category, filename, lineno, file, line)

    show.ringc = True
    warnings.showwarning = show
    warnings.simplefilter("default", SpecWarning)


def main(argv: list[str] | None = None) -> int:
    from ..guard import before_guard, guarded

    _show_spec_warnings()

    args = before_guard(lambda: build_parser().parse_args(argv))
    return guarded(_checked_then_run, args, debug=args.debug)


def _checked_then_run(args) -> int:
    """Output paths are checked before any work (one clear error, exit 2)."""
    from .. import cost
    from ..fileio import check_output_dir, check_output_file

    cost.LIMITS.memory_gb = getattr(args, "max_memory_gb", None)     # this command's (None: the environment's)
    cost.LIMITS.hours = getattr(args, "max_hours", None)
    cost.LIMITS.resolved()              # RINGC_MAX_* checked like the options, before any work
    if isinstance(getattr(args, "spec", None), Path) and args.spec.suffix != ".json":
        from ..spec.bundled import resolve_spec_path

        args.spec = resolve_spec_path(args.spec)      # a bundled spec by name: `ringc check paper_ring120`
    if args.command == "init":
        args.output = args.output or Path(f"{args.name}.yaml")
        check_output_file(args.output)
    elif args.command == "import-biases" and args.output is not None:
        check_output_file(args.output)              # -o is the YAML file (re-run: it is replaced)
    elif getattr(args, "output", None) is not None:
        check_output_dir(args.output)
    elif args.command == "calibrate" and args.placement is not None:
        check_output_file(args.placement)           # calibrated in place
    return args.func(args)
