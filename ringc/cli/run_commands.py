"""Commands that build and run a network: demo, compile, run (Brian2, or the emulated chip)."""
from __future__ import annotations

import sys
from pathlib import Path

from ..guard import EXIT_OK
from .chip_session import _run_chip
from .options import REANCHOR_SECONDS, REPETITIONS, SECONDS, SEED, _command, _number, raise_input


def cmd_demo(args) -> int:
    from ..experiments.demo import run_demo

    return run_demo(args.output)


def cmd_compile(args) -> int:
    from ..backends import get_target
    from ..spec import load_spec

    spec = load_spec(args.spec)
    target = get_target(args.target)
    if args.profile is None:
        paths, status = target.emit(spec, args.spec, args.target or target.name, args.output)
    else:
        from ..backends.dynapse1.profile import load_profile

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
    from ..backends import EMULATED_TARGET, get_target

    if args.placement and args.target is None:
        args.target = EMULATED_TARGET                    # a placement file runs on the emulated chip
    target = get_target(args.target)
    if args.spec is None and not (args.placement and target.emulated):
        raise_input(f"give a spec (or --target {EMULATED_TARGET} --placement FILE)")
    if args.plot and not args.output:
        print("note: --plot draws into the output folder: give -o DIR (nothing will be drawn)", file=sys.stderr)

    if args.compare and not args.protocol:
        from ..experiments.compare import compare, compare_lines, compare_warnings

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

    from ..experiments.tracking import run_joints, run_tracking, summary_lines, write_joint_outputs, write_outputs
    from ..spec import load_spec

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


def add_demo(sub) -> None:
    p = _command(sub, "demo", help="compile the default spec, track a known velocity profile, print MAE, save a plot")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-demo"), help="output folder (default ringc-demo)")
    p.set_defaults(func=cmd_demo)


def add_compile(sub) -> None:
    p = _command(sub, "compile", help="emit a stand-alone network for a target")
    p.add_argument("spec", type=Path)
    p.add_argument("--target", help="brian2 (default: a Python module), dynapse1 (placement.json, report, "
                   "cAER files) or a DYNAP-SE1 board .yaml file")
    p.add_argument("-o", "--output", type=Path, default=Path("ringc-compile"),
                   help="output folder (default ringc-compile)")
    p.add_argument("--profile", type=Path, help="dynapse1: a probe.json of this chip (`ringc probe --cores all`): "
                   "take the neurons nearest each core's median rate, dealt so populations' summed rates match")
    p.set_defaults(func=cmd_compile)


def add_run(sub) -> None:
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
