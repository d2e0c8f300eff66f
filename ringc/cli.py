"""`ringc` command line: argument parsing and exit codes only.

Exit codes: 0 success, 1 a model that does not fit / a run that failed,
2 bad input (every problem printed as FILE:LINE:COL: path: message), 3 a bug
in ringc, 130/143 interrupted (SIGINT/SIGTERM); see guard.py."""
from __future__ import annotations

if __name__ == "__main__" and not __package__:    # `python ringc/cli.py`: run as the package's module instead
    import os as _os
    import runpy as _runpy
    import sys as _sys

    # The script's folder (ringc/) would shadow top-level modules with ringc's own (errors, progress, ...):
    # its parent, the folder holding this file's package, goes first instead, so this checkout's ringc runs.
    _sys.path[0] = _os.path.dirname(_os.path.dirname(_os.path.abspath(__file__)))
    _runpy.run_module("ringc.cli", run_name="__main__", alter_sys=True)
    raise SystemExit(0)

import argparse
import os
import sys
from pathlib import Path

from .guard import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK  # noqa: F401  (exit codes live with the guard)


def _scheduler_address(text: str) -> str:
    from .parallel.distributed import check_address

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


def cmd_schema(args) -> int:
    import json

    from .spec.models import Spec

    print(json.dumps(Spec.model_json_schema(), indent=2))
    return EXIT_OK


def cmd_check(args) -> int:
    from .backends import EMULATED_TARGET, get_target
    from .spec import load_spec

    if args.spec.suffix == ".json":                      # a placement file: re-run its design-rule check
        if args.target is not None:
            raise_input(f"--target {args.target}: {args.spec} is checked against the board in its own `target` "
                        "section (the one it was compiled for); drop --target, or check the spec on another board")
        return get_target(EMULATED_TARGET).check_file(args.spec, args.format)
    spec = load_spec(args.spec)
    target = get_target(args.target)
    status = target.check(spec, args.spec, args.target or target.name, args.format)
    if args.format == "text" and target.emulated and args.target:
        from .backends.dynapse1 import load_board
        from .backends.dynapse1.hardware.board import is_board_file
        from .backends.dynapse1.hardware.board_unknowns import unknowns_lines

        if is_board_file(args.target):          # a user's board file: which of its numbers are known
            print("\n".join(unknowns_lines(load_board(args.target))))
    note = _defaults_note(spec) if args.format == "text" else None
    if note:
        print(note, file=sys.stderr)
    return status


def _defaults_note(spec) -> str | None:
    """`name: mine` alone is valid and silently becomes the paper's ring: say so
    (pydantic records which sections the file gave: `model_fields_set`)."""
    sections = [k for k in type(spec).model_fields if k not in ("format", "version", "name", "description")]
    missing = [k for k in sections if k not in spec.model_fields_set]
    if len(missing) <= len(sections) // 2:
        return None
    return (f"note: {len(missing)} of {len(sections)} sections take their defaults, the paper's ring "
            f"({', '.join(missing)}); `ringc init NAME` writes a spec with every value spelled out")


def cmd_ir(args) -> int:
    from . import build_ir
    from .ir import to_json
    from .ir.summary import summary_lines
    from .spec import load_spec

    def show(ir) -> str:
        return to_json(ir, indent=1) if args.json else "\n".join(summary_lines(ir))

    seen = []

    def after(name, ir):
        seen.append(name)
        if args.print_after in (name, "all"):
            print(f"// IR after {name}" if args.json else f"=== IR after {name} ===")
            print(show(ir))

    ir = build_ir(load_spec(args.spec), args.target, after=after if args.print_after else None)
    if not args.print_after:
        print(show(ir))
    elif args.print_after != "all" and args.print_after not in seen:
        raise_input(f"--print-after: expected a pass of this target's pipeline ({', '.join(seen)}) or all "
                    f"(got {args.print_after!r})")
    return EXIT_OK


def cmd_compile(args) -> int:
    from .backends import get_target
    from .spec import load_spec

    spec = load_spec(args.spec)
    target = get_target(args.target)
    if args.profile is None:
        paths, status = target.emit(spec, args.spec, args.target or target.name, args.output)
    else:
        from .backends.dynapse1.profile import load_profile

        if not target.emulated:
            raise_input("--profile chooses DYNAP-SE1 neurons: give --target dynapse1 (or a board .yaml file)")
        profile, seed = load_profile(args.profile, target.board(args.target))
        paths, status = target.emit(spec, args.spec, args.target, args.output, profile=profile, profile_seed=seed)
        if seed is not None:
            print(f"note: the profile was measured on mismatch seed {seed}: the choice holds for that chip, and "
                  "placement.json records it (`measured_on`): chip commands on it run that chip", file=sys.stderr)
        else:
            print("warning: the profile does not say which chip it was measured on (no mismatch_seed): the "
                  "placement cannot record it, and chip commands on it run seed 0 unless told", file=sys.stderr)
    for path in paths:
        print(f"wrote {path}")
    return status


def cmd_run(args) -> int:
    from .backends import EMULATED_TARGET, get_target

    if args.placement and args.target is None:
        args.target = EMULATED_TARGET                    # a placement file runs on the emulated chip
    target = get_target(args.target)
    if args.spec is None and not (args.placement and target.emulated):
        raise_input(f"give a spec (or --target {EMULATED_TARGET} --placement FILE)")
    if args.plot and not args.output:
        print("note: --plot draws into the output folder: give -o DIR (nothing will be drawn)", file=sys.stderr)

    if args.compare and not args.protocol:
        from .experiments.compare import compare, compare_lines, compare_warnings

        result = compare(args.spec, args.target if target.emulated else EMULATED_TARGET, args.placement, args.velocity,
                         args.truth, args.duration, args.mismatch_seed, args.output,
                         say=lambda line: print(line, file=sys.stderr))
        print("\n".join(compare_lines(result)))
        for warning in compare_warnings(result):
            print(warning, file=sys.stderr)
        return EXIT_OK
    if target.emulated:
        return _run_chip(args)
    chip_only = [flag for flag, given in (("--protocol", args.protocol), ("--placement", args.placement),
                                          ("--reanchor", args.reanchor), ("--mismatch-seed", args.mismatch_seed),
                                          ("--encoding", args.encoding), ("--repetitions", args.repetitions),
                                          ("--unchecked", args.unchecked)) if given is not None and given is not False]
    if chip_only:
        why = "; a Brian2 run has no mismatch (its noise seed is --seed)" if "--mismatch-seed" in chip_only else ""
        raise_input(f"{', '.join(chip_only)}: {'options' if len(chip_only) > 1 else 'an option'} of the emulated chip "
                    f"(--target {EMULATED_TARGET}), not of a Brian2 run{why}")
    import math

    from .experiments.tracking import run_joints, run_tracking, summary_lines, write_joint_outputs, write_outputs
    from .spec import load_spec

    if args.joint is None and load_spec(args.spec).joints:
        if args.cue_angle is not None:
            raise_input("--cue-angle cues one ring: give --joint NAME with it (each joint keeps its own cue.angle)")
        trackings = run_joints(args.spec, velocity=args.velocity, truth=args.truth, duration_s=args.duration,
                               progress=True, seed=args.seed)
        for tracking in trackings:
            for warning in tracking.warnings:
                print(f"{tracking.name}: {warning}", file=sys.stderr)
            print("\n".join(summary_lines(tracking)))
        for path in write_joint_outputs(trackings, args.output, plot=args.plot) if args.output else []:
            print(f"wrote {path}")
        return EXIT_OK
    tracking = run_tracking(args.spec, velocity=args.velocity, truth=args.truth, duration_s=args.duration,
                            progress=True, seed=args.seed, joint=args.joint,
                            cue_angle_rad=None if args.cue_angle is None else math.radians(args.cue_angle))
    for warning in tracking.warnings:
        print(warning, file=sys.stderr)
    print("\n".join(summary_lines(tracking)))
    if args.output:
        for path in write_outputs(tracking, args.output, plot=args.plot):
            print(f"wrote {path}")
    return EXIT_OK


def raise_input(message: str):
    from .errors import InputError

    raise InputError(message)


def _chip_session(args, say=print):
    """say: where the mismatch-seed line goes (stderr where stdout is a data stream)."""
    from .backends import EMULATED_TARGET
    from .backends.dynapse1.experiments.protocols import ChipSession
    from .backends.dynapse1.experiments.runs import load_chip

    args.target = args.target or EMULATED_TARGET
    _spec_or_placement(args)
    loaded = load_chip(args.spec, args.target, args.placement, unchecked=args.unchecked,
                       warn=lambda line: print(line, file=sys.stderr))
    if getattr(args, "seed", None) is not None:
        raise_input("--seed is a Brian2 run's simulation seed; for the emulated chip give --mismatch-seed N "
                    "(which chip)")
    seed, origin = _mismatch_seed(args.mismatch_seed, loaded.spec, loaded.placement if args.placement else None)
    say(f"emulated chip: mismatch seed {seed} ({origin})")
    joint = getattr(args, "joint", None)
    names = [r["name"] for r in loaded.placement.rings]
    if joint is not None and joint not in names:
        raise_input(f"no ring {joint!r} in this placement (rings: {', '.join(names)})")
    if joint is None and len(names) > 1:
        raise_input(f"this placement has {len(names)} rings ({', '.join(names)}) and `ringc {args.command}` works "
                    f"on one: give --joint NAME (each ring is calibrated and run on its own)")
    return loaded, ChipSession(loaded.placement, mismatch_seed=seed, ring=joint)


def _spec_or_placement(args) -> None:
    """A chip command runs a placement file as it is, or compiles the spec: given both, the spec would
    be ignored without a word (`run --compare` is the exception: its Brian2 side is the spec)."""
    if args.spec is not None and args.placement is not None and not getattr(args, "compare", False):
        raise_input(f"give {args.spec} or --placement {args.placement}, not both: a placement is used as it was "
                    "compiled (and calibrated), so the spec would be ignored")


def _mismatch_seed(given: int | None, spec, placement=None) -> tuple[int, str]:
    """(which emulated chip, where that choice came from): --mismatch-seed, else the chip the
    placement's profile or calibration was measured on (`measured_on`), else the spec's
    simulation.seed, else 0 for a placement file. Another chip than the measured one is a choice the
    user makes by name, and is told that the measurements do not apply to it."""
    measured = (placement.measured_on if placement is not None else {}) or {}
    recorded = measured.get("mismatch_seed")
    seeds = measured.get("measurements") or {}
    kinds = sorted(k for k, seed in seeds.items() if seed == recorded)
    what = f"{' and '.join(kinds)} {'was' if len(kinds) == 1 else 'were'}" if kinds else "measurements were"
    others = [f"{k} on mismatch seed {seeds[k]}" for k in sorted(seeds) if seeds[k] != recorded]
    if others:
        print(f"warning: this placement's measurements come from different chips: {', '.join(others)}, the "
              f"{what} on mismatch seed {recorded} (the latest): the older ones do not apply to it", file=sys.stderr)
    if given is not None:
        if recorded is not None and given != recorded:
            print(f"warning: --mismatch-seed {given}: this placement's {what} measured on mismatch seed "
                  f"{recorded}; on chip {given} they do not apply (another chip's mismatch)", file=sys.stderr)
        return given, "--mismatch-seed"
    if recorded is not None:
        return recorded, f"the chip this placement's {what} measured on (measured_on)"
    if spec is not None:
        return spec.simulation.seed, "the spec's simulation.seed; --mismatch-seed N picks another chip"
    return 0, "the default for a placement file; --mismatch-seed N picks another chip"


def _twin(loaded, session):
    from .backends.dynapse1.experiments.twin import twin_session

    if loaded.spec is None:
        raise_input("--protocol with --compare runs the placement's Brian2 twin, whose LIF parameters come from "
                    "the spec: give the spec (not only --placement)")
    return twin_session(loaded.spec, loaded.placement, session.ring)


def _run_twin(args, twin, out) -> list:
    """The protocol again on the placement's Brian2 twin (ideal LIF, the same synapses)."""
    from .backends.dynapse1.experiments import runs as chip_runs
    from .progress import Progress

    progress = Progress(f"{args.protocol} runs on the Brian2 twin",
                        total=chip_runs.protocol_runs(args.protocol, twin, args.repetitions))
    result = chip_runs.run_protocol(args.protocol, twin, args.repetitions, progress=progress)
    progress.close()
    print("Brian2 twin (the same neurons and synapses as ideal LIF in threshold units, no mismatch):")
    print("\n".join(chip_runs.protocol_lines(args.protocol, result)))
    if not out:
        return []
    from .fileio import write_json
    from .results import public

    return [write_json(out / f"{args.protocol}.twin.json", public(result))]


def _run_chip(args) -> int:
    from .backends.dynapse1.experiments import runs as chip_runs

    loaded, session = _chip_session(args)
    out = Path(args.output) if args.output else None
    if args.protocol:
        from .progress import Progress

        twin = _twin(loaded, session) if args.compare else None     # refused before the emulator runs
        progress = Progress(f"{args.protocol} runs", total=chip_runs.protocol_runs(args.protocol, session,
                                                                                  args.repetitions))
        result = chip_runs.run_protocol(args.protocol, session, args.repetitions, progress=progress)
        progress.close()
        if twin:
            print(f"emulated chip (mismatch seed {session.mismatch_seed}):")
        print("\n".join(chip_runs.protocol_lines(args.protocol, result)))
        empty = chip_runs.nothing_measured(args.protocol, result)
        if empty:
            from .errors import NothingMeasured

            raise NothingMeasured(empty)
        paths = chip_runs.write_protocol(args.protocol, result, session, out, args.plot) if out else []
        if twin:
            paths += _run_twin(args, twin, out)
    else:
        import math

        stored = session.placement.ring_calibration(session.ring).get("calibration") or {}
        if stored.get("linear") is False:
            print(f"warning: this placement's speed(k) is not a line (stored with --allow-nonlinear: "
                  f"{'; '.join(stored.get('problems') or [])}); tracking dithers on the measured table",
                  file=sys.stderr)
        result = chip_runs.track_files(loaded, session, args.spec, args.velocity, args.truth, args.duration,
                                       encoding=args.encoding or "dither", warn=lambda line: print(line, file=sys.stderr),
                                       cue_angle_rad=None if args.cue_angle is None else math.radians(args.cue_angle),
                                       reanchor_s=args.reanchor)
        print("\n".join(chip_runs.tracking_lines(session, result)))
        from .analysis.metrics import still_warning

        warning = still_warning(result["errors"])
        if warning:
            print(warning, file=sys.stderr)
        paths = chip_runs.write_tracking(result, session, out, args.plot) if out else []
    for path in paths:
        print(f"wrote {path}")
    return EXIT_OK


def cmd_probe(args) -> int:
    from .backends.dynapse1.emulator.probe import plot_probe, probe, probe_lines
    from .backends.dynapse1.experiments.runs import load_chip
    from .fileio import make_dir, write_json

    _emulated_chip_input(args, "probe measures an emulated chip: --target {target} or a board .yaml file")
    loaded = load_chip(args.spec, args.target, args.placement, unchecked=args.unchecked,
                       warn=lambda line: print(line, file=sys.stderr))
    seed, origin = _mismatch_seed(args.mismatch_seed, loaded.spec, loaded.placement if args.placement else None)
    print(f"emulated chip: mismatch seed {seed} ({origin})")
    from . import cost
    from .backends.dynapse1.emulator.probe import probe_cores, probe_steps
    from .progress import Progress

    neurons = len(probe_cores(loaded.placement, args.cores)) * loaded.board.neurons_per_core
    cost.check(cost.emulator_runs(neurons, args.duration, 2))       # two levels of every probed neuron
    progress = Progress(f"probing {neurons} neurons at two levels", total=probe_steps(args.duration))
    result = probe(loaded.placement, seed, args.cores, args.duration, args.dc, progress=progress)
    progress.close()
    print("\n".join(probe_lines(result)))
    make_dir(args.output)
    for path in (write_json(args.output / "probe.json", result.as_dict()),
                 plot_probe(args.output / "probe.png", result)):
        print(f"wrote {path}")
    return EXIT_OK


def _emulated_chip_input(args, refusal: str, missing: str = "give a spec or --placement FILE") -> None:
    """The input checks of a command that measures or fits a DYNAP-SE1 (probe, characterize,
    fit-board): --target defaults to the emulated board and must be one (refusal: the message,
    {target} its name), a spec or --placement must be given, and not both."""
    from .backends import EMULATED_TARGET, get_target

    args.target = args.target or EMULATED_TARGET
    if not get_target(args.target).emulated:
        raise_input(refusal.format(target=EMULATED_TARGET))
    if args.spec is None and args.placement is None:
        raise_input(missing)
    _spec_or_placement(args)


def _chip_host(args, loaded, seed: int):
    """The host interface (experiments/host.py) to the chip a command measures: the emulated chip of
    mismatch seed `seed` (--board emulator; its physics from --chip-board where given), or a board
    through samna and the placement's bundle."""
    from .backends.dynapse1 import load_board
    from .backends.dynapse1.experiments.host import EmulatorHost, samna_host

    if args.board == "samna":
        return samna_host(getattr(args, "placement", None), loaded.board)
    chip_board = getattr(args, "chip_board", None)
    if not chip_board:
        return EmulatorHost(loaded.board, seed)
    physics = load_board(chip_board)
    layout = ("chips", "cores_per_chip", "neurons_per_core", "cam_per_neuron", "sram_per_neuron")
    differ = [k for k in layout if getattr(physics, k) != getattr(loaded.board, k)]
    if differ:
        raise_input(f"--chip-board {chip_board}: its {', '.join(differ)} differ from the board the placement is "
                    f"compiled for ({loaded.board.name}): a chip's physics may differ, not its layout")
    return EmulatorHost(physics, seed)


def _characterized(host, loaded, emulated: bool) -> dict:
    """The characterization of the chip behind `host` (its cost checked first on the emulator), with
    progress, and its lines printed."""
    from . import cost
    from .backends.dynapse1.experiments import characterize as ch
    from .progress import Progress

    neurons = len(ch.plan_cores(loaded.placement)) * loaded.board.neurons_per_core
    if emulated:
        cost.check(cost.emulator_runs(neurons, ch.RUN_S, ch.run_count()))
    progress = Progress(f"characterizing {neurons} neurons ({ch.run_count()} records of {ch.RUN_S:g} s)",
                        total=ch.run_count())
    document = ch.characterize(host, loaded.placement, progress=progress)
    progress.close()
    print("\n".join(ch.characterization_lines(document)))
    return document


def cmd_characterize(args) -> int:
    """Every neuron of the cores the ring may use, measured from the host with spikes only
    (characterize.py): f-I curves, per-type efficacies, trial-to-trial spread."""
    from .backends.dynapse1.experiments import characterize as ch
    from .backends.dynapse1.experiments.runs import load_chip
    from .fileio import check_output_dir, make_dir, write_json

    _emulated_chip_input(args, "characterize measures a DYNAP-SE1 (emulated, or a board with --board samna): "
                         "--target {target} or a board .yaml file")
    check_output_dir(args.output)
    loaded = load_chip(args.spec, args.target, args.placement, unchecked=args.unchecked,
                       warn=lambda line: print(line, file=sys.stderr))
    seed, origin = _mismatch_seed(args.mismatch_seed, loaded.spec, loaded.placement if args.placement else None)
    if args.board == "samna" and (args.mismatch_seed is not None or args.chip_board is not None):
        raise_input("--mismatch-seed and --chip-board describe an emulated chip; a board through samna is the chip "
                    "it is")
    host = _chip_host(args, loaded, seed)
    physics = f"; its physics from {args.chip_board}" if args.chip_board else ""
    print(f"{host.label}" + (f" ({origin}{physics})" if args.board == "emulator" else ""))
    document = _characterized(host, loaded, emulated=args.board == "emulator")
    truth = None
    if args.board == "emulator":
        from .backends.dynapse1.hardware.placement import Placement

        truth = ch.emulator_truth(document, Placement(loaded.placement.document, host.board), seed)
        eff = ", ".join(f"{s} {'-' if r is None else format(r, '.3f')}" for s, r in truth["efficacy_correlation"].items())
        rheobase = truth["rheobase_correlation"]
        print(f"against the emulator's own values (a board cannot give these; the measurement never read them): "
              f"rheobase r = {'-' if rheobase is None else format(rheobase, '.3f')} (fitted / true median "
              f"{truth['rheobase_fitted_over_true_median'] or float('nan'):.3f}); efficacy r: {eff}")
        document["emulator_truth"] = {k: v for k, v in truth.items() if k not in ("true_A", "fitted_A")}
    make_dir(args.output)
    for path in (write_json(args.output / "characterization.json", document, what="the characterization"),
                 ch.plot_characterization(args.output / "characterization.png", document, truth)):
        print(f"wrote {path}")
    return EXIT_OK


def cmd_fit_board(args) -> int:
    """A board file for the chip a characterization measured: its unknowns fitted by emulating the
    same characterization (experiments/fit_board.py)."""
    import re

    import yaml

    from . import cost
    from .backends.dynapse1.experiments import characterize as ch
    from .backends.dynapse1.experiments import fit_board as fb
    from .backends.dynapse1.experiments.runs import load_chip
    from .fileio import check_output_dir, make_dir, transaction, write_text
    from .progress import Progress

    if args.placement is not None and args.target is not None:
        raise_input("--target with --placement: the fit starts from the placement's own board (its `target`); "
                    "drop --target, or give the spec instead of the placement")
    _emulated_chip_input(args, "fit-board fits a DYNAP-SE1 board file: --target {target} or a board .yaml file",
                         "give the spec the chip was characterized for, or --placement FILE")
    if args.name is not None and not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}", args.name):
        raise_input(f"--name {args.name!r}: expected a board name of letters, digits, '_', '.' or '-' (it is the "
                    "file's name too)")
    check_output_dir(args.output)
    loaded = load_chip(args.spec, args.target, args.placement, warn=lambda line: print(line, file=sys.stderr))
    name = args.name or re.sub(r"[^A-Za-z0-9_.-]", "_", f"{loaded.board.name}_fitted")[:64]
    document = ch.read_characterization(args.characterization, loaded.placement, None)
    design = document["design"]
    neurons = len(document["neurons"])
    cost.check(cost.emulator_runs(neurons, design["settle_s"] + design["count_s"],
                                  ch.run_count() * fb.emulated_characterizations()))
    chip = document["chip"]
    label = " ".join(str(chip.get("label") or chip.get("host")).split())[:120]     # one line in the file's header
    print(f"fitting {len(fb.PARAMETERS)} unknowns of board {loaded.board.name} to the characterization of {label} "
          f"({args.characterization})")
    progress = Progress("emulating the characterization", total=fb.emulated_characterizations())
    result = fb.fit(document, loaded.placement, loaded.board, progress=progress)
    progress.close()
    print("\n".join(fb.fit_lines(result, loaded.board)))
    board = fb.fitted_board(result, name, f"{args.characterization.name} ({label})")
    header = (f"# Fitted by `ringc fit-board` from {args.characterization.name} ({label}), starting from board\n"
              f"# {loaded.board.name}. The `fitted:` section says which values were fitted, each with one standard\n"
              "# error; `ringc check SPEC --target THIS_FILE` lists every unknown and its status.\n")
    text = header + yaml.safe_dump(board.model_dump(mode="json"), sort_keys=False, width=110)
    make_dir(args.output)
    with transaction():
        path = write_text(args.output / f"{name}.yaml", text, what="the fitted board file")
    print(f"wrote {path}")
    return EXIT_OK


def cmd_trim(args) -> int:
    """characterize -> choose the ring's neurons -> its operating point where they fire --rate alone ->
    speed(k) calibration -> acceptance, on one chip (experiments/trim.py)."""
    from .backends import EMULATED_TARGET, get_target
    from .backends.dynapse1 import compile_placement
    from .backends.dynapse1.experiments import characterize as ch
    from .backends.dynapse1.experiments import trim
    from .backends.dynapse1.experiments.host_sweep import sweep_through_host
    from .backends.dynapse1.experiments.protocols import SWEEP_RUN_S, ChipSession, cued_populations
    from .backends.dynapse1.experiments.runs import calibrate, load_chip, sweep_lines
    from .backends.dynapse1.hardware.placement import Placement
    from .errors import NothingMeasured
    from .fileio import check_output_dir, make_dir, write_json
    from .progress import Progress

    args.target = args.target or EMULATED_TARGET
    if not get_target(args.target).emulated:
        raise_input(f"trim measures a DYNAP-SE1: --target {EMULATED_TARGET} or a board .yaml file")
    board = args.board == "samna"
    if board and args.mismatch_seed is not None:
        raise_input("--mismatch-seed picks an emulated chip; a board through samna is the chip it is")
    check_output_dir(args.output)
    loaded = load_chip(args.spec, args.target, None, warn=lambda line: print(line, file=sys.stderr))
    if len(loaded.placement.rings) != 1:
        names = ", ".join(r["name"] for r in loaded.placement.rings)
        raise_input(f"{args.spec} has {len(loaded.placement.rings)} rings ({names}); `ringc trim` trims one ring: give "
                    "a spec of one joint")
    seed, origin = _mismatch_seed(args.mismatch_seed, loaded.spec)
    host = _chip_host(args, loaded, seed)
    print(host.label if board else f"{host.label} ({origin})")
    if args.characterization is not None:
        document = ch.read_characterization(args.characterization, loaded.placement, host.chip)
        print(f"characterization: {args.characterization} ({len(document['neurons'])} neurons, measured on this "
              "chip)")
    else:
        document = _characterized(host, loaded, emulated=not board)
    chosen = compile_placement(loaded.spec, loaded.board,
                               profile=trim.excitability_profile(document, args.rate)).placement
    try:
        point = trim.set_operating_point(chosen, document, args.rate)
    except ValueError as exc:
        raise NothingMeasured(f"trim: {exc}") from None
    cv = "-" if point.chosen_dc_cv is None else f"{point.chosen_dc_cv:.3f}"
    print(f"chosen: {sum(c['ring_neurons'] for c in point.cores)} ring neurons, their DC for {args.rate:g} Hz alone "
          f"spreads with CV {cv}; operating point: "
          + "; ".join(f"C{c['chip']}c{c['core']} IF_DC_P {tuple(c['dc'])} = {c['dc_A'] * 1e12:.1f} pA (their median "
                      f"DC for {args.rate:g} Hz alone, {c['median_dc_for_rate_A'] * 1e12:.1f} pA)" for c in point.cores))
    trimmed, offset_record = point.placement, None
    if point.placement.rings[0].get("trim_cam_slots"):
        from .backends.dynapse1.experiments import offsets

        print(f"offset trims ({point.placement.rings[0]['trim_synapse']} entries from tonic neurons, up to "
              f"{point.placement.rings[0]['trim_cam_slots']} per ring neuron; each ring neuron alone, "
              f"{offsets.REPEATS} records per round):")
        try:
            result = offsets.offset_trim(host, point.placement, document, args.rate, log=print)
        except ValueError as exc:
            raise NothingMeasured(f"trim: {exc}") from None
        trimmed, offset_record, point = result.placement, result.record, result.point
        last = result.rounds[-1]
        spread = last["population_cv_beyond_noise"]
        print(f"  {'reached' if result.record['reached'] else 'NOT reached'}: population sums CV "
              f"{'-' if spread is None else format(spread, '.3f')} beyond the trial noise (target "
              f"{offsets.TARGET_POPULATION_CV:g}); measured in the last round: {last['below_uncorrectable']} ring neurons "
              f"below {args.rate:g} Hz with no trim (an inhibitory trim cannot lift them), {last['above_at_limit']} "
              f"above it at their last slot; the ring's DC now "
              + "; ".join(f"C{c['chip']}c{c['core']} IF_DC_P {tuple(c['dc'])} = {c['dc_A'] * 1e12:.1f} pA (the "
                          f"{offsets.DC_QUANTILE:g} quantile of its neurons' DC for {args.rate:g} Hz alone)"
                          for c in point.cores))
    else:
        print("offset trims: none (the spec holds no targets.dynapse1.trim.cam_slots)")
    session = ChipSession(trimmed, seed)
    populations = cued_populations(session, args.positions)
    runs = (2 * session.max_k + 1) * len(populations) * args.repetitions
    measured_s = 0.0 if args.characterization is not None else document["design"]["chip_time_s"]
    offset_s = offset_record["chip_time_s"] if offset_record else 0.0
    print(f"chip time: {(measured_s + offset_s + runs * SWEEP_RUN_S) / 60:.1f} min (a board runs these one after "
          "another: " + (f"characterization {measured_s:g} s + " if measured_s else "")
          + (f"offset trims {offset_s:g} s ({offset_record['records']} records) + " if offset_record else "")
          + f"{runs} calibration runs of {SWEEP_RUN_S:g} s)")
    progress = Progress("calibrating speed(k) on this chip", total=runs)

    def through_host(ks, repetitions, progress, populations):
        return sweep_through_host(host, trimmed, session.ring, ks, populations, repetitions, progress)

    calibrated, sweep = calibrate(session, repetitions=args.repetitions, progress=progress, populations=populations,
                                  measure=through_host, board=board)
    progress.close()
    print("\n".join(sweep_lines(sweep)))
    checks = trim.acceptance(sweep)
    failures = trim.failed(checks)
    print("acceptance:" if not failures else f"acceptance: {len(failures)} of {len(checks)} checks failed:")
    print("\n".join(trim.check_lines(checks)))
    record = trim.trim_record(point, args.rate, checks, offset_record)
    out = calibrated.document_copy()
    out["trim"] = record
    result = Placement(out, loaded.board)
    if not board:           # a board has no mismatch seed: the placement is for the board it was trimmed on
        result = result.with_measurement("characterization", seed).with_measurement("trim", seed) \
            .with_measurement("calibration", seed)
    report = {"format": "ringc.dynapse1.trim-report", "version": 1, "spec": str(args.spec), "chip": host.chip,
              "trim": record, "sweep": {k: v for k, v in sweep.items() if k != "speeds_deg_s"}}
    make_dir(args.output)
    paths = [write_json(args.output / "trim_report.json", report, what="the trim report")]
    if args.characterization is None:
        paths.append(write_json(args.output / "characterization.json", document, what="the characterization"))
    if not failures or args.keep_failed:
        paths.append(result.write(args.output / "placement.json"))
    for path in paths:
        print(f"wrote {path}")
    if failures:
        kept = ("placement.json written anyway (--keep-failed; its trim.accepted is false)" if args.keep_failed
                else "no placement.json written (--keep-failed writes it anyway)")
        print(f"trim: this chip was not brought to a ring that integrates ({', '.join(c['check'] for c in failures)}); "
              f"{kept}", file=sys.stderr)
        return EXIT_FAILED
    print(f"next: ringc run {args.spec} --target {args.target} --placement {args.output / 'placement.json'} "
          f"--velocity velocity.csv --truth truth.csv")
    return EXIT_OK


def cmd_decode(args) -> int:
    """A board's (or the emulator's) recorded events -> each ring's trace, rates, bump and what its
    protocol measures: the protocol from the recording's metadata line, else --protocol (a tracking
    recording decoded as a translation reported a "baseline" speed). --compare emulates the same
    protocol and duration on the placement, after its design-rule check."""
    from .backends.dynapse1.experiments import board_decode
    from .backends.dynapse1.experiments.runs import load_chip
    from .backends.dynapse1.hardware.placement_file import load_placement

    def warn(line):
        print(line, file=sys.stderr)

    placement = load_placement(args.placement)
    paths_of = board_decode.output_paths(placement, args.output, args.placement)
    recording = board_decode.read_recording(args.events)
    board_decode.check_recording(recording, placement, args.placement)
    for line in board_decode.placement_warnings(recording, placement, args.placement):
        warn(line)
    protocol, origin = board_decode.recorded_protocol(recording, args.protocol)
    if args.truth is not None and protocol != "tracking":
        raise_input(f"--truth {args.truth}: a truth scores a tracking recording ({args.events} is "
                    f"{'a ' + protocol if protocol else 'of an unknown protocol'} run; --protocol tracking if it is one)")
    chip, steps = None, None
    if args.compare:
        steps = board_decode.compare_k_steps(recording, protocol, placement)
        from .backends import EMULATED_TARGET

        chip = load_chip(None, EMULATED_TARGET, args.placement, unchecked=args.unchecked, warn=warn).placement
    result = board_decode.decode(placement, recording.events, args.duration, protocol, recording.metadata)
    if args.truth is not None:
        from .analysis.truth import read_truth

        board_decode.score_tracking(result, read_truth(args.truth), recording.metadata, placement)
    emulated = None
    if chip is not None:
        recorded = (recording.metadata or {}).get("mismatch_seed")
        if args.mismatch_seed is None and not chip.measured_on and recorded is not None:
            seed, seed_origin = recorded, "the emulated chip the recording was made on; --mismatch-seed N picks another"
        else:
            seed, seed_origin = _mismatch_seed(args.mismatch_seed, None, placement=chip)
        print(f"emulated chip: mismatch seed {seed} ({seed_origin})")
        if recorded is not None and recorded != seed:
            warn(f"warning: {args.events} was recorded on emulated chip {recorded}; comparing with chip {seed}")
        cue = board_decode.recorded_cue(recording, chip)
        cue_text = f"its {cue[2]:g} s cue at {cue[1]:g} deg" if cue else "the placement's FPGA cue"
        warn(f"emulating the same placement under the recording's {protocol} protocol for {result['duration_s']:g} s "
             f"({cue_text}, k(t) {', '.join(f'{k} at {t:g} s' for t, k in steps) or 'k = 0'})")
        events = board_decode.emulated_recording(chip, seed, result["duration_s"], steps, cue=cue,
                                                 seed=(recording.metadata or {}).get("seed") or 0)
        emulated = board_decode.decode(placement, events, result["duration_s"], protocol, recording.metadata)
    print("\n".join(board_decode.decode_lines(result, emulated, placement, recording.metadata, origin)))
    for line in board_decode.decode_warnings(result):
        warn(line)
    for path in board_decode.write_decoded(result, args.output, emulated, plot=not args.no_plot, paths_of=paths_of,
                                           metadata=recording.metadata):
        print(f"wrote {path}")
    return EXIT_OK


def cmd_import_biases(args) -> int:
    """A dynapse1utils / netparser / CortexControl bias file -> the spec's targets.dynapse1.biases section;
    chips and cores are those of ringc's bundled DYNAP-SE1 board."""
    from .backends.dynapse1.bias_import import ROLES, parse_core, read_bias_file, spec_section
    from .fileio import write_text

    cores = read_bias_file(args.file, coarse=args.coarse)
    roles = {}
    for given in args.role or []:
        role, _, core = given.partition("=")
        if role not in ROLES:
            raise_input(f"--role {given}: expected ROLE=C{{chip}}c{{core}} with ROLE one of {', '.join(ROLES)}")
        try:
            roles[role] = parse_core(core)
        except ValueError as exc:
            raise_input(f"--role {given}: {exc}")
    if not roles:
        if len(cores) != 1:
            found = ", ".join(f"C{c}c{k}" for c, k in sorted(cores))
            raise_input(f"{args.file} sets {len(cores)} cores ({found}): say which is which, e.g. --role ring=C0c1 "
                        "--role inhibitory=C0c2")
        roles = {"ring": next(iter(cores))}
    text = spec_section(cores, roles, str(args.file))
    if args.output:
        print(f"wrote {write_text(args.output, text)}")
    else:
        print(text, end="")
    return EXIT_OK


def cmd_live(args) -> int:
    """The host loop in real time: velocities in, k(t) to the chip, decoded angles out. Every
    argument, the calibration and the outputs are checked before a board is opened; the cue (where
    the ring starts, and how long velocity is not applied) is said on stderr first."""
    from .backends.dynapse1.experiments import live
    from .errors import BackendError
    from .fileio import check_distinct_outputs

    if args.spec is None and args.placement is None:
        raise_input("ringc live: expected a spec or --placement P (a calibrated placement.json)")
    loaded, session = _chip_session(args, say=lambda line: print(line, file=sys.stderr))
    live.speed_table(session, str(args.placement or args.spec))
    if args.board == "samna" and args.placement is None:
        raise_input("--board samna programs a board from a placement's samna bundle: give --placement DIR/"
                    "placement.json (`ringc compile ... --target dynapse1 -o DIR`)")
    if args.velocity_in != "-" and not args.velocity_in.startswith("udp://"):
        raise_input(f"--velocity-in: expected - (stdin) or udp://HOST:PORT (got {args.velocity_in!r})")
    if args.velocity_in == "-" and (sys.stdin is None or sys.stdin.closed):
        raise_input("--velocity-in -: stdin is closed; pipe 'time [s],velocity [deg/s]' lines into ringc live")
    stats_path = None if args.stats is None else str(args.stats)
    if stats_path == "-" and args.angle_out == "-":
        raise_input("--stats - and --angle-out - both go to stdout; give --stats FILE")
    check_distinct_outputs({"the spec": args.spec, "--placement": args.placement,
                            "--angle-out": None if args.angle_out.startswith("udp://") else args.angle_out,
                            "--stats": None if stats_path is None or stats_path.startswith("udp://") else stats_path})
    cue = live.live_cue(session, args.cue_angle)
    out = live.AngleOutput(args.angle_out, "--angle-out")
    stats_out = live.AngleOutput(stats_path, "--stats") if stats_path else None
    if args.velocity_in == "-":
        lines, origin = live.bounded_lines(sys.stdin), "<stdin>"
    else:
        lines, origin = live.udp_lines(live.udp_socket(args.velocity_in), args.max_gap + live.IDLE_GRACE_S), \
            args.velocity_in
    board = live.SamnaBoard(session, args.placement, cue) if args.board == "samna" else None
    print(live.cue_line(session, cue), file=sys.stderr)
    try:
        stats = live.run_live(session, lines, origin, out.write, board=board, cue=cue, max_gap_s=args.max_gap,
                              say=lambda line: print(line, file=sys.stderr))
    except BrokenPipeError:
        raise BackendError(out.broken()) from None
    finally:
        if board is not None:
            board.close()
        out.close()
    done = out.finish()
    if done:
        print(done, file=sys.stderr)
    summary = stats.summary()
    lat, lag = summary["latency_ms"], summary["lag_ms"]
    print(f"{summary['samples']} samples answered; latency p50 {lat['p50']:.2f} ms, p90 {lat['p90']:.2f} ms, p99 "
          f"{lat['p99']:.2f} ms, max {lat['max']:.2f} ms; loop lag first {lag['first']:.2f} ms, last "
          f"{lag['last']:.2f} ms, max {lag['max']:.2f} ms", file=sys.stderr)
    if stats.held_by_cue:
        print(f"note: {stats.held_by_cue} velocity lines with a non-zero velocity came within the cue's "
              f"{cue.stop_s:g} s and were not applied (the ring was held at the cue)", file=sys.stderr)
    if stats_out is not None:
        import json

        from .fileio import strict_json_value

        try:
            done = stats_out.write_all(json.dumps(strict_json_value(summary), indent=2, allow_nan=False) + "\n")
        finally:
            stats_out.close()
        if done:
            print(done, file=sys.stderr)
    return EXIT_OK


def cmd_calibrate(args) -> int:
    from .backends import get_target
    from .backends.dynapse1.experiments import runs as chip_runs
    from .fileio import write_json
    from .results import public

    if args.spec is None and args.placement is None:
        raise_input("give a spec or --placement FILE")
    chip = args.placement is not None or get_target(args.target).emulated
    given = {"--no-grid": args.no_grid, "--velocity-map": args.velocity_map, "--codegen": args.codegen is not None,
             "--no-boundary": args.no_boundary, "--force": args.force, "--check-trials": args.check_trials is not None,
             "--repetitions": args.repetitions is not None, "--mismatch-seed": args.mismatch_seed is not None,
             "--unchecked": args.unchecked, "--allow-nonlinear": args.allow_nonlinear}
    wrong = [flag for flag in (("--repetitions", "--mismatch-seed", "--unchecked", "--allow-nonlinear") if not chip else
                               ("--no-grid", "--velocity-map", "--codegen", "--no-boundary", "--force",
                                "--check-trials")) if given[flag]]
    if wrong:
        raise_input(f"{', '.join(wrong)}: options of the {'Brian2' if chip else 'DYNAP-SE1'} calibration; this one "
                    f"calibrates {'a chip placement (k -> speed)' if chip else 'a spec on Brian2 (g_sin, the map)'}")
    args.repetitions = 3 if args.repetitions is None else args.repetitions
    if not chip:
        return _calibrate_brian2(args)
    from .progress import Progress

    loaded, session = _chip_session(args)
    earlier = loaded.placement.ring_calibration(session.ring) if args.placement else {}
    progress = Progress("calibrating on the emulator", total=chip_runs.calibration_runs(session, args.repetitions))
    placement, sweep = chip_runs.calibrate(session, args.repetitions, progress=progress)
    progress.close()
    velocity = placement.ring_calibration(session.ring)
    cal = velocity["calibration"]
    print(f"{session.ring}: {velocity['deg_per_s_per_connection']:.1f} deg/s per velocity connection (weighted fit "
          f"over k {chip_runs.ks_text(cal['ks'])}, intercept {cal['intercept_deg_s']:+.1f} deg/s, R^2 "
          f"{cal['r_squared']:.3f}, mismatch seed {session.mismatch_seed})")
    print("\n".join(chip_runs.sweep_lines(sweep)[1:]))
    if cal["problems"] and not args.allow_nonlinear:
        from .errors import NothingMeasured

        raise NothingMeasured(f"speed(k) is not a line ({len(cal['problems'])} problem"
                              f"{'s' if len(cal['problems']) > 1 else ''} above), so "
                              f"{velocity['deg_per_s_per_connection']:.1f} deg/s per connection would misdescribe it; "
                              "nothing was written. Change the mapping (biases, velocity weight) and calibrate again, "
                              "or give --allow-nonlinear to store the measured table anyway (tracking dithers on the "
                              "table; the per-connection gain is then marked linear: false)")
    if cal["problems"]:
        print(f"warning: storing a speed(k) table that is not a line (--allow-nonlinear): calibration.linear is false, "
              f"and its {len(cal['problems'])} problems are stored with it", file=sys.stderr)
    in_place = args.placement and not args.output
    target = Path(args.placement) if in_place else Path(args.output or "ringc-calibration") / "placement.json"
    if earlier.get("deg_per_s_per_connection") is not None and target.exists():
        old = earlier.get("calibration") or {}
        print(f"note: replaces the earlier calibration ({earlier['deg_per_s_per_connection']:.1f} deg/s per connection, "
              f"R^2 {old.get('r_squared', float('nan')):.3f}, mismatch seed {old.get('mismatch_seed', '?')})",
              file=sys.stderr)
    record = {**public(sweep), "mismatch_seed": session.mismatch_seed}
    for path in (placement.write(target), write_json(target.with_name("calibration.json"), record)):
        print(f"wrote {path}")
    return EXIT_OK


def _calibrate_brian2(args) -> int:
    from .experiments.calibration import calibrate_spec, calibrated_yaml
    from .fileio import write_text
    from .spec import load_spec

    spec = load_spec(args.spec)
    if spec.joints and args.joint is None:
        raise_input(f"{args.spec} has {len(spec.joints)} joints ({', '.join(j.name for j in spec.joints)}) and a "
                    "Brian2 calibration fits one ring: give --joint NAME")
    from .experiments.tracking import one_joint

    spec = one_joint(spec, args.joint, str(args.spec))          # refuses --joint on a one-ring spec, too
    if spec.kernel.g_sin == 0:
        raise_input(f"{args.spec}: kernel.g_sin is 0{' for ' + args.joint if args.joint else ''}: no velocity "
                    "coupling, so there is no gain to calibrate (the calibrated spec would say -100 %); set g_sin "
                    "(the paper's 0.13) first")
    from .experiments.trials import study_codegen
    from .progress import Progress

    codegen = _study_codegen(args.codegen)
    from .experiments.calibration import calibration_steps

    boundary = not args.no_boundary
    progress = Progress("calibrating (Brian2 runs; the secant may finish before the total)",
                        total=calibration_steps(not args.no_grid, args.velocity_map, spec=spec, boundary=boundary))
    with study_codegen(codegen):
        calibrated, report = calibrate_spec(spec, grid=not args.no_grid, transfer=args.velocity_map, progress=progress,
                                            boundary=boundary)
    progress.close()
    start, best = report["g_sin"]["start"], report["g_sin"]["best"]
    if "grid" in report:
        b = report["grid"]["best"]
        print(f"grid (g_inh, g_cos): ({b['g_inh']:.4g}, {b['g_cos']:.4g}): peak {b['peak_rate_hz']:.0f} Hz, "
              f"{b['width_neurons']} neurons above half-peak, stable {b['stable']}")
    print(f"velocity gain before: {start['gain']:.4f} (g_sin {start['g_sin']:.5g}), gain error "
          f"{100 * (start['gain'] - 1):+.1f}%")
    print(f"velocity gain after:  {best['gain']:.4f} (g_sin {best['g_sin']:.5g}), gain error "
          f"{100 * (best['gain'] - 1):+.1f}%; fitted through the origin, no intercept applied (a line would have "
          f"{best['intercept_rad_s']:+.4f} rad/s; measured at v = 0: {report['drift_at_rest_rad_s']:+.4f} rad/s)")
    if "boundary" in report:
        from .experiments.boundary_fit import stop_lines

        print("\n".join(stop_lines(report["boundary"])))
    elif spec.joint_limits is not None:
        print("boundary: not fitted (--no-boundary); where the bump stops against the limits was not measured")
    from .experiments import calibration_check as check

    trials = args.check_trials or check.HELDOUT_TRIALS
    with study_codegen(codegen):
        cells = check.compare(spec, calibrated, trials=trials, duration_s=check.HELDOUT_DURATION_S)
    print("\n".join(check.check_lines(cells, trials)))
    report["check"] = check.check_record(cells, trials)
    if check.made_worse(cells) and not args.force:
        from .errors import CalibrationWorse

        untried = [flag for flag, tried in (("--no-grid", args.no_grid), ("--velocity-map", args.velocity_map),
                                            ("--no-boundary", args.no_boundary or spec.joint_limits is None))
                   if not tried]
        force = "give --force to write it anyway (its header then says it is worse)"
        what_next = f"Calibrate with {' or '.join(untried)}, or {force}" if untried else force.capitalize()
        raise CalibrationWorse(f"the calibrated spec tracks the held-out trajectories worse than {args.spec} "
                               f"({check.overall(cells, 'before'):.2f} -> {check.overall(cells, 'after'):.2f} deg, "
                               f"table above); nothing was written. {what_next}")
    from .experiments.calibration import calibrated_suffix

    out = Path(args.output or "ringc-calibration") / f"{spec.name}.{calibrated_suffix(report)}.yaml"
    options = "".join(flag for flag, given in ((f" --joint {args.joint}", args.joint), (" --no-grid", args.no_grid),
                                               (" --velocity-map", args.velocity_map),
                                               (" --no-boundary", args.no_boundary),
                                               (f" --check-trials {args.check_trials}", args.check_trials),
                                               (" --force", args.force))
                      if given)
    replaced = out.exists()
    print(f"wrote {write_text(out, calibrated_yaml(calibrated, report, str(args.spec), options))}"
          + (" (replaced the earlier one)" if replaced else ""))
    return EXIT_OK


def cmd_tune(args) -> int:
    from .backends import EMULATED_TARGET, get_target
    from .backends.dynapse1.experiments import tune as chip_tune
    from .fileio import write_json, write_text
    from .spec import load_spec

    args.target = args.target or EMULATED_TARGET
    if not get_target(args.target).emulated:
        raise_input(f"ringc tune searches a chip mapping on the emulator: give --target {EMULATED_TARGET} "
                    "(or a board .yaml file)")
    from .backends.dynapse1 import load_board

    spec = load_spec(args.spec)
    if spec.joints:
        raise_input(f"{args.spec} has {len(spec.joints)} joints ({', '.join(j.name for j in spec.joints)}); `ringc "
                    "tune` searches one ring's mapping: tune a spec of one joint (its tuned section then goes into "
                    "each joint)")
    board = load_board(args.target)
    from .parallel.distributed import scheduler

    if args.mismatch_seed is not None:
        seeds, held_out_seeds, offset = (args.mismatch_seed,), (args.mismatch_seed,), HELD_OUT_NOISE_OFFSET
        print(f"tuning on the chip it will run on: mismatch seed {args.mismatch_seed}; held out: the same chip with "
              f"other trajectories (seeds {list(chip_tune.REPORT_TRAJECTORY_SEEDS)}) and other noise seeds")
    else:
        seeds, held_out_seeds, offset = chip_tune.TUNE_MISMATCH_SEEDS, chip_tune.REPORT_MISMATCH_SEEDS, 0
        print(f"transfer mode: searching on chips {list(seeds)}, held out on chips {list(held_out_seeds)} (a mapping "
              "tuned on other chips; --mismatch-seed S tunes on the chip it will run on)")
    with scheduler(args.scheduler):
        found = chip_tune.search(spec, board, args.budget * 60.0, log=lambda line: print(line, flush=True),
                                 mismatch_seeds=seeds)
    best = found["best"]
    tuned = chip_tune.apply(spec, chip_tune.candidate_of(spec, best["candidate"]))
    out = Path(args.output or "ringc-tune")
    print(f"best: {best['label']}: MAE {best['mean_mae_deg']:.2f} deg on the tuning set")
    held_out = chip_tune.report_held_out(tuned, board, mismatch_seeds=held_out_seeds, log=print,
                                         noise_offset=offset) if args.report else None
    record = dict(chip_tune.public_record(found), held_out=held_out)
    paths = [write_text(out / f"{spec.name}.tuned.yaml", chip_tune.tuned_yaml(tuned, found, str(args.spec), held_out)),
             write_json(out / "tune.json", record)]
    for path in paths:
        print(f"wrote {path}")
    return EXIT_OK


def cmd_experiment(args) -> int:
    from .experiments import study
    from .experiments.study_outputs import summary_lines, write_experiment
    from .experiments.trials import study_codegen

    experiment = study.EXPERIMENTS[args.name]
    spec = None
    if args.spec:
        from .spec import load_spec

        spec = load_spec(args.spec)
        if spec.joints and args.name != "neck3":
            raise_input(f"{args.spec} has {len(spec.joints)} joints ({', '.join(j.name for j in spec.joints)}); "
                        f"`experiment {args.name}` studies one ring: give one joint's spec, or run `experiment neck3` "
                        "for every joint")
        if args.name == "neck3" and not spec.joints:
            raise_input(f"{args.spec} has one ring: `experiment neck3` studies a spec with joints (icub_neck3)")
    paper_flags = [flag for flag, value in (("--speed", args.speed), ("--amplitude-limited", args.amplitude_limited),
                                            ("--amplitude-wide", args.amplitude_wide)) if value is not None]
    if paper_flags and (args.protocol != "paper" or args.name != "neck"):
        raise_input(f"{', '.join(paper_flags)}: {'options' if len(paper_flags) > 1 else 'an option'} of "
                    f"`ringc experiment neck --protocol paper` (this is `experiment {args.name}"
                    f"{' --protocol paper' if args.protocol == 'paper' else ''}`)")
    paper_options = {key: value for key, value in (
        ("speed_deg_s", args.speed), ("amplitude_deg", {regime: amplitude for regime, amplitude in (
            ("limited", args.amplitude_limited), ("wide", args.amplitude_wide)) if amplitude is not None} or None))
        if value is not None}
    run = experiment.function(args.protocol)
    kwargs = experiment.kwargs(args.trials, args.seed, args.workers, args.duration, spec, args.source,
                               args.calibrate_each, args.protocol, paper_options)
    paper = args.protocol == "paper"
    experiment.precheck(args.trials or (1 if paper else None), args.duration or (14.0 if paper else None), spec,
                        args.workers)
    codegen = _study_codegen(args.codegen)
    from .parallel.distributed import scheduler

    with scheduler(args.scheduler), study_codegen(codegen):
        result = run(**kwargs)
    print("\n".join(summary_lines(result)))
    for path in write_experiment(result, args.output, plot=True):
        print(f"wrote {path}")
    return EXIT_OK


def _study_codegen(given: str | None) -> str:
    """The Brian2 codegen of --codegen, else RINGC_STUDY_CODEGEN, else auto, resolved (auto: cython
    where it builds here) and said on stderr."""
    from .experiments.trials import CODEGENS, resolved_codegen

    value = given if given is not None else os.environ.get("RINGC_STUDY_CODEGEN", "auto")
    if value not in CODEGENS:
        raise_input(f"RINGC_STUDY_CODEGEN: expected one of {', '.join(CODEGENS)} (got {value!r})")
    codegen = resolved_codegen(value)
    print(f"Brian2 code generation: {codegen}" + (" (the first run of a network compiles it, then it is cached)"
                                                 if codegen == "cython" else ""), file=sys.stderr)
    return codegen


def cmd_specs(args) -> int:
    from .spec.bundled import bundled_names, description

    names = bundled_names()
    width = max(map(len, names))
    for name in names:
        print(f"{name:<{width}}  {description(name)}")
    print(f"(use a name wherever a spec path goes, e.g. `ringc check {names[0]}`; `ringc init NAME --from "
          f"{names[0]}` copies one to edit)", file=sys.stderr)
    return EXIT_OK


def cmd_init(args) -> int:
    import re

    from .fileio import write_text
    from .spec import load_spec
    from .spec.bundled import resolve_spec_path, starter_text
    from .spec.loader import parse_spec_text

    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", args.name):
        raise_input(f"NAME: expected an identifier (letters, digits, _; not starting with a digit) (got {args.name!r})")
    source = resolve_spec_path(args.source)
    load_spec(source)                                   # the template itself must be valid
    out = args.output
    if out.suffix not in (".yaml", ".yml"):
        raise_input(f"{out}: expected a .yaml file (a spec is YAML; got {out.suffix or 'no suffix'!r})")
    if out.exists() and not args.force:
        raise_input(f"{out}: exists; give --force to overwrite it, or -o another file")
    text = starter_text(args.name, source)
    if parse_spec_text(text, str(out)).name != args.name:      # a flow-style source: its name is not on a line of its own
        import yaml

        from .spec.units import readable_document

        document = readable_document(load_spec(source).model_dump(mode="json", exclude_defaults=True))
        text = (f"# {args.name}: a ring attractor spec, started from {source.name} by `ringc init` (rewritten from "
                "its flow-style YAML).\n" + yaml.safe_dump({**document, "name": args.name}, sort_keys=False))
    parse_spec_text(text, str(out))                     # and so must what we write
    print(f"wrote {write_text(out, text)} (from {source.name}); check it with `ringc check {out}`")
    return EXIT_OK


def cmd_trajectory(args) -> int:
    import math

    import numpy as np

    from . import cost
    from .spec.csvfile import write_columns
    from .trajectories.neck import neck_trajectory

    cost.check(cost.trajectory(args.duration, args.source or "mujoco"))
    traj = neck_trajectory(args.regime, args.duration, args.seed, args.source)
    out = args.output
    paths = [write_columns(out / "velocity.csv", {"time": ("s", traj.time_s),
                                                  "velocity": ("deg/s", np.degrees(traj.command_rad_s))}),
             write_columns(out / "truth.csv", {"time": ("s", traj.time_s), "angle": ("deg", np.degrees(traj.angle_rad))})]
    start = math.degrees(float(traj.angle_rad[0]))
    print(f"iCub neck yaw, {args.regime} motion, {traj.duration_s:g} s, seed {args.seed}, {traj.source}: "
          f"starts at {start:.4g} deg")
    for path in paths:
        print(f"wrote {path}")
    print(f"next: ringc run icub_neck_yaw --velocity {out / 'velocity.csv'} --truth {out / 'truth.csv'} "
          f"--duration {traj.duration_s:g} --cue-angle {start:.4g} -o run/ --plot")
    return EXIT_OK


def cmd_report(args) -> int:
    from .experiments.study_outputs import report

    for path in report(args.directory):
        print(f"wrote {path}")
    return EXIT_OK


def cmd_demo(args) -> int:
    from .experiments.demo import run_demo

    return run_demo(args.output)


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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ringc", description="Compile spiking ring attractors for joint-angle "
                                     "estimation from a YAML spec (targets: Brian2, DYNAP-SE1).")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"ringc {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an internal error")
    _limit_options(parser)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = _command(sub, "demo", help="compile the default spec, track a known velocity profile, print MAE, save a plot")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-demo"), help="output folder (default ringc-demo)")
    p.set_defaults(func=cmd_demo)

    p = _command(sub, "check", help="validate a spec; with --target dynapse1, place it and print the resource "
                       "report (exit 1 if it does not fit); a placement.json is re-checked")
    p.add_argument("spec", type=Path, help="spec YAML, or a placement.json to re-run the design-rule check on")
    p.add_argument("--target", help="brian2 (default: schema check only), dynapse1, or a board .yaml file")
    p.add_argument("--format", choices=("text", "json"), default="text", help="report format (default text)")
    p.set_defaults(func=cmd_check)

    p = _command(sub, "schema", help="print the spec's JSON Schema (for editor completion)", costly=False)
    p.set_defaults(func=cmd_schema)

    p = _command(sub, "ir", help="print the IR after all passes: summary or exact JSON")
    p.add_argument("spec", type=Path)
    p.add_argument("--json", action="store_true", help="print the IR as JSON (round-trips exactly)")
    p.add_argument("--print-after", metavar="PASS", help="print the IR after this pass (lower, kernels, ...) or "
                   "after every pass (all), instead of the final IR only")
    p.add_argument("--target", help="whose passes to run: brian2 (default), dynapse1 (adds coarsen and "
                   "quantize) or a board .yaml file")
    p.set_defaults(func=cmd_ir)

    p = _command(sub, "compile", help="emit a stand-alone network for a target")
    p.add_argument("spec", type=Path)
    p.add_argument("--target", help="brian2 (default: a Python module), dynapse1 (placement.json, report, "
                   "cAER files) or a DYNAP-SE1 board .yaml file")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-compile"),
                   help="output folder (default ringc-compile)")
    p.add_argument("--profile", type=Path, help="dynapse1: a probe.json of this chip (`ringc probe --cores all`): "
                   "take the neurons nearest each core's median rate, dealt so populations' summed rates match")
    p.set_defaults(func=cmd_compile)

    p = _command(sub, "run", help="simulate a spec (Brian2) or emulate its DYNAP-SE1 placement, decode by PVA")
    p.add_argument("spec", type=Path, nargs="?", help="spec YAML (optional with --placement)")
    p.add_argument("--velocity", type=Path, help="CSV 'time [s],velocity [deg/s]' replacing the spec's velocity "
                   "(of a spec with joints: 'time [s],NAME [deg/s],...', a column per joint)")
    p.add_argument("--joint", help="run one joint of a spec with several (default: every joint, in one network)")
    p.add_argument("--truth", type=Path, help="CSV 'time [s],angle [deg]' with the true joint angle (of a spec "
                   "with joints: 'time [s],NAME [deg],...'); default: score against the commanded angle")
    p.add_argument("--duration", type=SECONDS, help="simulated seconds (default: the spec's)")
    p.add_argument("--cue-angle", type=_number(float, -360, 360, "degrees, a number from -360 to 360"),
                   help="cue the ring at this angle in degrees (default: the spec's cue.angle, or the placement's)")
    p.add_argument("-o", "--output", type=Path, help="output folder for NPZ/CSV/JSON (and the plot)")
    p.add_argument("--plot", action="store_true", help="write figures (run.png like Fig. 2a; protocols like Fig. 3)")
    p.add_argument("--target", help="brian2 (default), dynapse1 (the emulator) or a board .yaml file")
    p.add_argument("--protocol", choices=("drift", "translation", "velocity-sweep", "acceleration"),
                   help="a hardware protocol of the paper (needs --target dynapse1)")
    p.add_argument("--placement", type=Path, help="run this placement.json instead of compiling the spec")
    p.add_argument("--unchecked", action="store_true", help="run a placement that fails the design-rule check "
                   "anyway, as the chip would (default: refuse it with the DRC's words)")
    p.add_argument("--seed", type=SEED, help="Brian2: the simulation seed (default: the spec's simulation.seed)")
    p.add_argument("--mismatch-seed", type=SEED, help="dynapse1: which emulated chip, the seed of its frozen "
                   "mismatch (default: the chip the placement was measured on, its measured_on; "
                   "else the spec's simulation.seed, 0 for a placement file)")
    p.add_argument("--repetitions", type=REPETITIONS, help="repetitions per population (drift 1, velocity-sweep 10)")
    p.add_argument("--encoding", choices=("dither", "round"), help="dynapse1 tracking (default dither): the "
                   "host's k(t), sigma-delta on the calibrated speed(k) table (default) or round(v / gain)")
    p.add_argument("--reanchor", type=REANCHOR_SECONDS, metavar="SECONDS", help="dynapse1 tracking: every SECONDS "
                   "the host silences the ring for 0.3 s and cues it from the true angle for 0.2 s (an absolute "
                   "sensor; off by default)")
    p.add_argument("--compare", action="store_true", help="run Brian2 and the emulator on the same input, "
                   "print both sets of metrics; with --protocol, the protocol on the emulator and on the "
                   "placement's Brian2 twin (the same synapses as ideal LIF)")
    p.set_defaults(func=cmd_run)

    p = _command(sub, "probe", help="chip bring-up: every neuron's rate alone under its core's biases (and at "
                       "0.6 x its DC) on the emulated DYNAP-SE1; writes probe.json and a histogram")
    _chip_input_options(p, "probe")
    p.add_argument("--cores", choices=("used", "all"), default="used", help="the placement's cores (default), or "
                   "all cores of its chips (an unconfigured one under the biases of the core with most neurons)")
    p.add_argument("--duration", type=PROBE_SECONDS, default=2.0, help="seconds per level (default 2)")
    p.add_argument("--dc", type=_bias_value, metavar="COARSE,FINE", help="probe every core at this IF_DC_P "
                   "instead of its own (for layouts without DC drive)")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-probe"), help="output folder (default ringc-probe)")
    p.set_defaults(func=cmd_probe)

    p = _command(sub, "characterize", help="measure every neuron of the cores a ring may use from the host, "
                 "spikes only (f-I curve, efficacy per synapse type, trial-to-trial spread); writes "
                 "characterization.json and a figure")
    _chip_input_options(p, "characterize")
    p.add_argument("--board", choices=("emulator", "samna"), default="emulator", help="the emulated chip (default) "
                   "or a board through samna and the placement's DIR/samna/load_on_board.py")
    p.add_argument("--chip-board", type=Path, help="emulator: the emulated chip's own board file (its bias factors, "
                   "mismatch and noise), while the placement stays compiled for --target: a chip whose numbers the "
                   "host does not know, as a real one's (e.g. a round trip through `ringc fit-board`)")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-characterization"),
                   help="output folder (default ringc-characterization)")
    p.set_defaults(func=cmd_characterize)

    p = _command(sub, "fit-board", help="fit the board file's unknowns (bias factors, mismatch CVs, analog noise) "
                 "to a chip's characterization.json by emulating the same measurement; writes DIR/NAME.yaml, a "
                 "board file --target takes")
    p.add_argument("characterization", type=Path, help="the chip's characterization.json (`ringc characterize`)")
    p.add_argument("spec", type=Path, nargs="?", help="the spec it was characterized for (or --placement)")
    p.add_argument("--placement", type=Path, help="the placement.json it was characterized for")
    p.add_argument("--target", help="the board to start from, kept where nothing is measured (default dynapse1, "
                   "or a board .yaml file)")
    p.add_argument("--name", help="the fitted board's name (default: the starting board's + '_fitted')")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-board"), help="output folder (default ringc-board)")
    p.set_defaults(func=cmd_fit_board)

    p = _command(sub, "trim", help="compile a chip spec for one chip: characterize it, choose the ring's neurons "
                 "and operating point from what was measured, calibrate speed(k), accept or say which check failed; "
                 "writes placement.json, trim_report.json and characterization.json")
    p.add_argument("spec", type=Path, help="spec YAML (a dynapse1 ring)")
    p.add_argument("--target", help="dynapse1 (default) or a board .yaml file")
    p.add_argument("--mismatch-seed", type=SEED, help="which emulated chip (default: the spec's simulation.seed)")
    p.add_argument("--board", choices=("emulator", "samna"), default="emulator", help="the emulated chip (default) "
                   "or the board samna finds (every step through the host interface, as on the emulator)")
    p.add_argument("--characterization", type=Path, help="a characterization.json of this chip (`ringc "
                   "characterize`), instead of measuring again")
    p.add_argument("--rate", type=_number(float, 2.0, 200.0, "Hz, a number from 2 to 200"), default=TRIM_RATE_HZ,
                   help=f"the operating point: the ring's DC where its chosen neurons fire this rate alone (median; "
                   f"default {TRIM_RATE_HZ:g} Hz, about 1.1 x their own onset: the bump does not stand on the noise)")
    p.add_argument("--repetitions", type=REPETITIONS, default=1, help="calibration repetitions per population and k "
                   "(default 1)")
    p.add_argument("--positions", type=_number(int, 1, 1000, "an integer from 1 to 1000"), default=3,
                   help="cued populations per k in the calibration (default 3: with 1 repetition 51 runs of 9 s, "
                   "7.7 min of a board's time for K = 8)")
    p.add_argument("--keep-failed", action="store_true", help="write placement.json even when an acceptance check "
                   "fails (its trim.accepted says false)")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-trim"), help="output folder (default ringc-trim)")
    p.set_defaults(func=cmd_trim)

    p = _command(sub, "calibrate", help="fit the kernel gains (Brian2) or deg/s per velocity connection "
                       "(DYNAP-SE1 emulator)")
    p.add_argument("spec", type=Path, nargs="?", help="spec YAML (optional with --placement)")
    p.add_argument("--target", help="brian2 (default: grid search + g_sin refinement, writes a calibrated "
                   "spec), dynapse1 or a board .yaml file (deg/s per velocity connection, writes the placement)")
    p.add_argument("--placement", type=Path, help="calibrate this placement.json (updated in place unless -o)")
    p.add_argument("--unchecked", action="store_true", help="run a placement that fails the design-rule check "
                   "anyway, as the chip would (default: refuse it with the DRC's words)")
    p.add_argument("--no-grid", action="store_true", help="brian2: refine g_sin only, keep g_inh and g_cos")
    p.add_argument("--velocity-map", action="store_true", help="brian2: also measure the bump's speed-vs-input "
                   "curve and write its inverse as kernel.velocity_map (precompensation)")
    p.add_argument("--no-boundary", action="store_true", help="brian2: keep the spec's joint-limit region as it is "
                   "(default with joint limits: fit out_of_range.margin so the bump stops at each limit)")
    p.add_argument("--check-trials", type=TRIALS, help="brian2: held-out trajectories per regime of "
                   "ringc's protocol in the before/after check (default 5; seeds 1000 on)")
    p.add_argument("--force", action="store_true", help="brian2: write the calibrated spec even when the held-out "
                   "check finds it worse than the spec given (default: refuse, exit 1)")
    p.add_argument("-o", "--output", type=Path, help="folder for the calibrated placement.json (default ringc-calibration)")
    p.add_argument("--repetitions", type=REPETITIONS, help="dynapse1: repetitions per population and k (default 3)")
    p.add_argument("--joint", help="the ring to calibrate, of a spec or placement with several (each stores its own)")
    p.add_argument("--mismatch-seed", type=SEED, help="dynapse1: which emulated chip, the seed of its frozen "
                   "mismatch (default: the chip the placement was measured on, its measured_on; "
                   "else the spec's simulation.seed, 0 for a placement file)")
    p.add_argument("--codegen", choices=("auto", "numpy", "cython"), help="brian2: runtime code generation "
                   "(default auto, or RINGC_STUDY_CODEGEN: cython where it compiles here, else numpy)")
    p.add_argument("--allow-nonlinear", action="store_true", help="dynapse1: store a speed(k) table that is not a "
                   "line (dead zone inside, jump, reversal, R^2 < 0.9) instead of refusing it (exit 1)")
    p.set_defaults(func=cmd_calibrate)

    p = _command(sub, "tune", help="search the DYNAP-SE1 mapping that integrates velocity best on the emulator; "
                       "writes NAME.tuned.yaml")
    p.add_argument("spec", type=Path)
    p.add_argument("--target", help="dynapse1 (default) or a board .yaml file")
    p.add_argument("-o", "--output", type=Path, help="output folder (default ringc-tune)")
    p.add_argument("--mismatch-seed", type=SEED, help="tune on this chip, the one the spec will run on (held out: "
                   "other trajectories and noise seeds on it); without it, the transfer mode: search on chips "
                   "100-101, report on chips 1-5")
    p.add_argument("--budget", type=MINUTES, default=15.0, help="minutes to spend searching (default 15); the "
                   "candidate under way finishes")
    p.add_argument("--no-report", dest="report", action="store_false", help="skip the report on held-out chips "
                   "(seeds 1-5; with --mismatch-seed: that chip, other noise) and trajectories (seeds 0-9), limited and "
                   "wide: about 2 min for a 40-neuron ring")
    p.add_argument("--scheduler", type=_scheduler_address, help="evaluate every candidate as a Dask task: "
                   "'local' or tcp://HOST:PORT (then --budget does not apply)")
    p.set_defaults(func=cmd_tune)

    p = _command(sub, "experiment", help="the paper's simulation study: ring360, neck, neck3 (3 neck joints), size, rate")
    p.add_argument("name", choices=("ring360", "neck", "neck3", "size", "rate"))   # study.EXPERIMENTS (not imported for --help)
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-study"), help="results folder (default ringc-study)")
    p.add_argument("--trials", type=TRIALS, help="trials per condition (defaults: ring360/neck 20, size/rate 5)")
    p.add_argument("--seed", type=SEED, default=0, help="base seed; trial t uses seed + t")
    p.add_argument("--duration", type=SECONDS, help="seconds per trial (ring360 1, others 12)")
    p.add_argument("--spec", type=Path, help="the spec to study (default: the bundled paper/neck spec)")
    p.add_argument("--source", choices=("auto", "mujoco", "numpy"), help="trajectory generator (default auto)")
    p.add_argument("--workers", type=WORKERS, help="parallel processes (default: every core)")
    p.add_argument("--scheduler", type=_scheduler_address, help="run the trials as Dask tasks: 'local' (a "
                   "LocalCluster of --workers processes) or tcp://HOST:PORT of a running Dask scheduler "
                   "(default: forked processes on this machine)")
    p.add_argument("--calibrate-each", action="store_true", help="size: refine g_sin for every N before its trials")
    p.add_argument("--protocol", choices=("study", "paper"), default="study", help="neck, size: 'paper' scores ONE "
                   "trajectory of alternating constant-speed sweeps per regime as the paper's group did (MAE +- SD "
                   "over 50 ms samples, paired tests over samples); 'study' (default): random movements, SD over trials")
    p.add_argument("--speed", type=_number(float, 1, 1000, "deg/s, a number from 1 to 1000"),
                   help="--protocol paper: sweep speed in deg/s (default 60, the paper's)")
    p.add_argument("--amplitude-limited", type=_number(float, 1, 180, "degrees, a number from 1 to 180"),
                   help="--protocol paper: limited sweeps' amplitude in deg (default 26)")
    p.add_argument("--amplitude-wide", type=_number(float, 1, 180, "degrees, a number from 1 to 180"),
                   help="--protocol paper: wide sweeps' amplitude in deg (default: to the joint limits)")
    p.add_argument("--codegen", choices=("auto", "numpy", "cython"), help="Brian2 runtime code generation (default "
                   "auto, or RINGC_STUDY_CODEGEN: cython where it compiles here, else numpy; the same results)")
    p.set_defaults(func=cmd_experiment)

    p = _command(sub, "specs", help="list the bundled specs (usable by name wherever a spec path goes)", costly=False)
    p.set_defaults(func=cmd_specs)

    p = _command(sub, "init", help="write a commented starter spec NAME.yaml, copied from a bundled spec", costly=False)
    p.add_argument("name", help="the new spec's name (an identifier; names generated files)")
    p.add_argument("--from", dest="source", type=Path, default=Path("paper_ring120"),
                   help="spec to start from: a bundled name (`ringc specs`) or a file (default paper_ring120)")
    p.add_argument("-o", "--output", type=Path, help="file to write (default NAME.yaml)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=cmd_init)

    p = _command(sub, "trajectory", help="write an iCub neck trajectory as velocity.csv and truth.csv "
                 "(inputs for `ringc run --velocity ... --truth ...`)")
    p.add_argument("regime", choices=("limited", "wide"), help="limited: within the joint limits; wide: "
                   "commanded past them (the study's two regimes)")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-trajectory"),
                   help="output folder (default ringc-trajectory)")
    p.add_argument("--duration", type=SECONDS, default=12.0, help="seconds (default 12)")
    p.add_argument("--seed", type=SEED, default=0, help="trajectory seed (default 0; the study uses 0..19)")
    p.add_argument("--source", choices=("auto", "mujoco", "numpy"), default="auto",
                   help="generator: MuJoCo model of the neck or the NumPy one (default auto)")
    p.set_defaults(func=cmd_trajectory)

    p = _command(sub, "decode", help="decode a board's recording (samna events: chip_id, core_id, neuron_id, "
                 "timestamp [us]) with its placement: each ring's PVA trace, rates, bump and speeds")
    p.add_argument("--placement", type=Path, required=True, help="the placement.json the board was programmed with")
    p.add_argument("--events", type=Path, required=True, help="recording.csv (load_on_board.py) or an .npz of events")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-decode"), help="output folder (default "
                   "ringc-decode)")
    p.add_argument("--duration", type=SECONDS, help="seconds to decode, events in [0, duration) (default: the "
                   "recorded duration, else to the last event)")
    p.add_argument("--protocol", choices=("translation", "drift", "velocity-sweep", "acceleration", "tracking"),
                   help="what was recorded, for a recording without a '# ringc-recording:' metadata line (default: "
                   "its metadata; without either, no protocol speeds)")
    p.add_argument("--truth", type=Path, help="a tracking recording: the joint's angle (time [s],angle [deg], from the "
                   "trajectory's start) to score it against")
    p.add_argument("--compare", action="store_true", help="also emulate the placement under the recording's protocol "
                   "and duration and print both")
    p.add_argument("--mismatch-seed", type=SEED, help="--compare: which emulated chip (default: the one the placement "
                   "was measured on, else 0)")
    p.add_argument("--unchecked", action="store_true", help="--compare: emulate a placement that fails the "
                   "design-rule check")
    p.add_argument("--no-plot", action="store_true", help="skip decoded.png")
    p.set_defaults(func=cmd_decode)

    p = _command(sub, "live", help="run a calibrated placement in real time: joint velocities in (stdin or UDP), "
                 "k(t) to the emulator (or a board), decoded angles out as they come",
                 epilog="The cue: the placement's FPGA cue (its angle, 1 s; --cue-angle moves it) runs from the "
                 "start; velocity lines less than the cue's duration after the first line's time are answered "
                 "but not applied (the ring is held at the cue). Input lines 'time,velocity' in s and deg/s, or "
                 "the units a first line 'time [s],velocity [rad/s]' names; times must rise, by at most --max-gap "
                 "s a line; the input ends at EOF or after --max-gap + 2 s without a line.")
    p.add_argument("spec", type=Path, nargs="?", help="spec YAML (or give --placement)")
    p.add_argument("--placement", type=Path, help="a calibrated placement.json (`ringc calibrate --placement`)")
    p.add_argument("--target", help=argparse.SUPPRESS)
    p.add_argument("--unchecked", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--board", choices=("emulator", "samna"), default="emulator", help="emulator (default) or a "
                   "DYNAP-SE1 through DIR/samna/load_on_board.py (needs samna)")
    p.add_argument("--velocity-in", default="-", help="- (stdin, default) or udp://HOST:PORT: lines "
                   "'time [s],velocity [deg/s]'")
    p.add_argument("--angle-out", default="-", help="- (stdout, default), udp://HOST:PORT, a FIFO or character "
                   "device (written line by line), or a FILE written at the end: lines 'time [s],angle [deg]'")
    p.add_argument("--cue-angle", type=_number(float, -360, 360, "degrees, a number from -360 to 360"),
                   help="cue the ring at this angle in degrees (default: the placement's cue angle)")
    p.add_argument("--max-gap", type=_number(float, 0.01, 3600, "seconds, a number from 0.01 to 3600"),
                   default=10.0, help="refuse a line whose time is more than this after the previous line's "
                   "(default 10 s: the loop would hold the last velocity that long)")
    p.add_argument("--mismatch-seed", type=SEED, help="which emulated chip (default: the chip the placement was "
                   "measured on, its measured_on; else the spec's simulation.seed, 0 for a placement file)")
    p.add_argument("--joint", help="the ring to run, of a placement with several")
    p.add_argument("--stats", help="write the latency and lag summary (JSON) here (a FILE, a FIFO, -, or "
                   "udp://HOST:PORT)")
    p.set_defaults(func=cmd_live)

    p = _command(sub, "import-biases", help="turn a dynapse1utils (JSON, text), cAER netparser or CortexControl bias "
                 "file (every bias file ringc writes) into the targets.dynapse1.biases section of a spec", costly=False)
    p.add_argument("file", type=Path, help="the bias file (.json, C0c1:(NAME,coarse,fine) lines, netparser's "
                   "U0-C0-NAME-coarse-fine-true lines, or CortexControl's set_bias lines)")
    p.add_argument("--role", action="append", metavar="ROLE=CORE", help="which core is which: ring=C0c1, "
                   "inhibitory=C0c2, unstable=... (default: the file's only core is the ring)")
    p.add_argument("--coarse", choices=("samna", "caer"), default=None, help="the file's coarse numbering: samna "
                   "(7 = largest current; dynapse1utils reads CortexControl files so) or caer (0 = largest) (default: "
                   "the format's own: caer for netparser's U0-C0-NAME-coarse-fine-true lines, samna for the others)")
    p.add_argument("-o", "--output", type=Path, help="write the YAML here (default: print it)")
    p.set_defaults(func=cmd_import_biases)

    p = _command(sub, "report", help="assemble experiment results into report.md and report.html", costly=False)
    p.add_argument("directory", type=Path)
    p.set_defaults(func=cmd_report)
    return parser


def _show_spec_warnings() -> None:
    """A SpecWarning prints as its located text on stderr, once per text (a spec read twice by one
    command warns once); other warnings keep Python's format."""
    import warnings

    from .errors import SpecWarning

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
    from .guard import before_guard, guarded

    _show_spec_warnings()

    args = before_guard(lambda: build_parser().parse_args(argv))
    return guarded(_checked_then_run, args, debug=args.debug)


def _checked_then_run(args) -> int:
    """Output paths are checked before any work (one clear error, exit 2)."""
    from . import cost
    from .fileio import check_output_dir, check_output_file

    cost.LIMITS.memory_gb = getattr(args, "max_memory_gb", None)     # this command's (None: the environment's)
    cost.LIMITS.hours = getattr(args, "max_hours", None)
    cost.LIMITS.resolved()              # RINGC_MAX_* checked like the options, before any work
    if isinstance(getattr(args, "spec", None), Path) and args.spec.suffix != ".json":
        from .spec.bundled import resolve_spec_path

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


if __name__ == "__main__":
    sys.exit(main())
