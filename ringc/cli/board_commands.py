"""Commands for a board's files and recordings: decode, live, import-biases."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..guard import EXIT_OK
from .chip_session import _chip_session, _mismatch_seed
from .options import SECONDS, SEED, _command, _number, raise_input


def cmd_decode(args) -> int:
    """A board's (or the emulator's) recorded events -> each ring's trace, rates, bump and what its
    protocol measures: the protocol from the recording's metadata line, else --protocol (a tracking
    recording decoded as a translation reported a "baseline" speed). --compare emulates the same
    protocol and duration on the placement, after its design-rule check."""
    from ..backends.dynapse1.experiments import board_decode, recording_file
    from ..backends.dynapse1.experiments.runs import load_chip
    from ..backends.dynapse1.hardware.placement_file import load_placement

    def warn(line):
        print(line, file=sys.stderr)

    placement = load_placement(args.placement)
    paths_of = board_decode.output_paths(placement, args.output, args.placement)
    recording = recording_file.read_recording(args.events)
    recording_file.check_recording(recording, placement, args.placement)
    for line in recording_file.placement_warnings(recording, placement, args.placement):
        warn(line)
    protocol, origin = recording_file.recorded_protocol(recording, args.protocol)
    if args.truth is not None and protocol != "tracking":
        raise_input(f"--truth {args.truth}: a truth scores a tracking recording ({args.events} is "
                    f"{'a ' + protocol if protocol else 'of an unknown protocol'} run; --protocol tracking if it is one)")
    chip, steps = None, None
    if args.compare:
        steps = board_decode.compare_k_steps(recording, protocol, placement)
        from ..backends import EMULATED_TARGET

        chip = load_chip(None, EMULATED_TARGET, args.placement, unchecked=args.unchecked, warn=warn).placement
    result = board_decode.decode(placement, recording.events, args.duration, protocol, recording.metadata)
    if args.truth is not None:
        from ..analysis.truth import read_truth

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


def cmd_live(args) -> int:
    """The host loop in real time: velocities in, k(t) to the chip, decoded angles out. Every
    argument, the calibration and the outputs are checked before a board is opened; the cue (where
    the ring starts, and how long velocity is not applied) is said on stderr first."""
    from ..backends.dynapse1.experiments import live, live_input
    from ..errors import BackendError
    from ..fileio import check_distinct_outputs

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
        lines, origin = live_input.bounded_lines(sys.stdin), "<stdin>"
    else:
        lines, origin = live_input.udp_lines(live_input.udp_socket(args.velocity_in), args.max_gap + live_input.IDLE_GRACE_S), \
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

        from ..fileio import strict_json_value

        try:
            done = stats_out.write_all(json.dumps(strict_json_value(summary), indent=2, allow_nan=False) + "\n")
        finally:
            stats_out.close()
        if done:
            print(done, file=sys.stderr)
    return EXIT_OK


def cmd_import_biases(args) -> int:
    """A dynapse1utils / netparser / CortexControl bias file -> the spec's targets.dynapse1.biases section;
    chips and cores are those of ringc's bundled DYNAP-SE1 board."""
    from ..backends.dynapse1.bias_import import ROLES, parse_core, read_bias_file, spec_section
    from ..fileio import write_text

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


def add_decode(sub) -> None:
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


def add_live(sub) -> None:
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


def add_import_biases(sub) -> None:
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
