"""What the chip commands share: the emulated chip or board a command works on (a spec's or a
placement's), its mismatch seed and the words that name it, and the placement's Brian2 twin."""
from __future__ import annotations

import sys
from pathlib import Path

from ..guard import EXIT_OK
from .options import raise_input


def _chip_session(args, say=print):
    """say: where the mismatch-seed line goes (stderr where stdout is a data stream)."""
    from ..backends import EMULATED_TARGET
    from ..backends.dynapse1.experiments.protocols import ChipSession
    from ..backends.dynapse1.experiments.runs import load_chip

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
    from ..backends.dynapse1.experiments.twin import twin_session

    if loaded.spec is None:
        raise_input("--protocol with --compare runs the placement's Brian2 twin, whose LIF parameters come from "
                    "the spec: give the spec (not only --placement)")
    return twin_session(loaded.spec, loaded.placement, session.ring)


def _run_twin(args, twin, out) -> list:
    """The protocol again on the placement's Brian2 twin (ideal LIF, the same synapses)."""
    from ..backends.dynapse1.experiments import runs as chip_runs
    from ..progress import Progress

    progress = Progress(f"{args.protocol} runs on the Brian2 twin",
                        total=chip_runs.protocol_runs(args.protocol, twin, args.repetitions))
    result = chip_runs.run_protocol(args.protocol, twin, args.repetitions, progress=progress)
    progress.close()
    print("Brian2 twin (the same neurons and synapses as ideal LIF in threshold units, no mismatch):")
    print("\n".join(chip_runs.protocol_lines(args.protocol, result)))
    if not out:
        return []
    from ..fileio import write_json
    from ..results import public

    return [write_json(out / f"{args.protocol}.twin.json", public(result))]


def _run_chip(args) -> int:
    from ..backends.dynapse1.experiments import runs as chip_runs

    loaded, session = _chip_session(args)
    out = Path(args.output) if args.output else None
    if args.protocol:
        from ..progress import Progress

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
            from ..errors import NothingMeasured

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
        from ..analysis.metrics import still_warning

        warning = still_warning(result["errors"])
        if warning:
            print(warning, file=sys.stderr)
        paths = chip_runs.write_tracking(result, session, out, args.plot) if out else []
    for path in paths:
        print(f"wrote {path}")
    return EXIT_OK


def _emulated_chip_input(args, refusal: str, missing: str = "give a spec or --placement FILE") -> None:
    """The input checks of a command that measures or fits a DYNAP-SE1 (probe, characterize,
    fit-board): --target defaults to the emulated board and must be one (refusal: the message,
    {target} its name), a spec or --placement must be given, and not both."""
    from ..backends import EMULATED_TARGET, get_target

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
    from ..backends.dynapse1 import load_board
    from ..backends.dynapse1.experiments.host import EmulatorHost, samna_host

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
    from .. import cost
    from ..backends.dynapse1.experiments import characterize as ch
    from ..progress import Progress

    neurons = len(ch.plan_cores(loaded.placement)) * loaded.board.neurons_per_core
    if emulated:
        cost.check(cost.emulator_runs(neurons, ch.RUN_S, ch.run_count()))
    progress = Progress(f"characterizing {neurons} neurons ({ch.run_count()} records of {ch.RUN_S:g} s)",
                        total=ch.run_count())
    document = ch.characterize(host, loaded.placement, progress=progress)
    progress.close()
    print("\n".join(ch.characterization_lines(document)))
    return document
