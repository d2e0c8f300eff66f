"""Commands that measure an emulated or real chip and compile for it: probe, characterize,
fit-board, trim, tune."""
from __future__ import annotations

import sys
from pathlib import Path

from ..guard import EXIT_FAILED, EXIT_OK
from .chip_session import _characterized, _chip_host, _emulated_chip_input, _mismatch_seed
from .options import (
    HELD_OUT_NOISE_OFFSET,
    MINUTES,
    PROBE_SECONDS,
    REPETITIONS,
    SEED,
    TRIM_RATE_HZ,
    _bias_value,
    _chip_input_options,
    _command,
    _number,
    _scheduler_address,
    raise_input,
)


def cmd_probe(args) -> int:
    from ..backends.dynapse1.emulator.probe import plot_probe, probe, probe_lines
    from ..backends.dynapse1.experiments.runs import load_chip
    from ..fileio import make_dir, write_json

    _emulated_chip_input(args, "probe measures an emulated chip: --target {target} or a board .yaml file")
    loaded = load_chip(args.spec, args.target, args.placement, unchecked=args.unchecked,
                       warn=lambda line: print(line, file=sys.stderr))
    seed, origin = _mismatch_seed(args.mismatch_seed, loaded.spec, loaded.placement if args.placement else None)
    print(f"emulated chip: mismatch seed {seed} ({origin})")
    from .. import cost
    from ..backends.dynapse1.emulator.probe import probe_cores, probe_steps
    from ..progress import Progress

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


def cmd_characterize(args) -> int:
    """Every neuron of the cores the ring may use, measured from the host with spikes only
    (characterize.py): f-I curves, per-type efficacies, trial-to-trial spread."""
    from ..backends.dynapse1.experiments import characterize as ch
    from ..backends.dynapse1.experiments.runs import load_chip
    from ..fileio import check_output_dir, make_dir, write_json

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
        from ..backends.dynapse1.hardware.placement import Placement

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

    from .. import cost
    from ..backends.dynapse1.experiments import characterize as ch
    from ..backends.dynapse1.experiments import fit_board as fb
    from ..backends.dynapse1.experiments.runs import load_chip
    from ..fileio import check_output_dir, make_dir, transaction, write_text
    from ..progress import Progress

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
    from ..backends.dynapse1.experiments.host_sweep import sweep_through_host
    from ..backends.dynapse1.experiments.protocols import SWEEP_RUN_S, ChipSession, cued_populations
    from ..backends.dynapse1.experiments.runs import calibrate, sweep_lines
    from ..progress import Progress

    board = args.board == "samna"
    loaded = _trim_input(args, board)
    seed, origin = _mismatch_seed(args.mismatch_seed, loaded.spec)
    host = _chip_host(args, loaded, seed)
    print(host.label if board else f"{host.label} ({origin})")
    document = _trim_characterization(args, host, loaded, board)
    point = _trim_operating_point(args, loaded, document)
    trimmed, offset_record, point = _trim_offsets(args, host, point, document)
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
    return _trim_accepted_or_not(args, loaded, host, seed, board, document, point, offset_record, calibrated, sweep)


def _trim_input(args, board: bool):
    """The one-ring chip spec `ringc trim` was given, loaded, after the options that cannot hold are refused."""
    from ..backends import EMULATED_TARGET, get_target
    from ..backends.dynapse1.experiments.runs import load_chip
    from ..fileio import check_output_dir

    args.target = args.target or EMULATED_TARGET
    if not get_target(args.target).emulated:
        raise_input(f"trim measures a DYNAP-SE1: --target {EMULATED_TARGET} or a board .yaml file")
    if board and args.mismatch_seed is not None:
        raise_input("--mismatch-seed picks an emulated chip; a board through samna is the chip it is")
    check_output_dir(args.output)
    loaded = load_chip(args.spec, args.target, None, warn=lambda line: print(line, file=sys.stderr))
    if len(loaded.placement.rings) != 1:
        names = ", ".join(r["name"] for r in loaded.placement.rings)
        raise_input(f"{args.spec} has {len(loaded.placement.rings)} rings ({names}); `ringc trim` trims one ring: give "
                    "a spec of one joint")
    return loaded


def _trim_characterization(args, host, loaded, board: bool) -> dict:
    """--characterization FILE of this chip, or a characterization measured now."""
    from ..backends.dynapse1.experiments import characterize as ch

    if args.characterization is None:
        return _characterized(host, loaded, emulated=not board)
    document = ch.read_characterization(args.characterization, loaded.placement, host.chip)
    print(f"characterization: {args.characterization} ({len(document['neurons'])} neurons, measured on this "
          "chip)")
    return document


def _trim_operating_point(args, loaded, document):
    """The ring's neurons chosen from the characterization, and their cores' DC where they fire --rate alone."""
    from ..backends.dynapse1 import compile_placement
    from ..backends.dynapse1.experiments import trim
    from ..errors import NothingMeasured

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
    return point


def _trim_offsets(args, host, point, document):
    """(placement, offset record or None, operating point) after the offset trims a spec with
    targets.dynapse1.trim.cam_slots asks for (the point unchanged without them)."""
    from ..backends.dynapse1.experiments import offsets
    from ..errors import NothingMeasured

    if not point.placement.rings[0].get("trim_cam_slots"):
        print("offset trims: none (the spec holds no targets.dynapse1.trim.cam_slots)")
        return point.placement, None, point
    print(f"offset trims ({point.placement.rings[0]['trim_synapse']} entries from tonic neurons, up to "
          f"{point.placement.rings[0]['trim_cam_slots']} per ring neuron; each ring neuron alone, "
          f"{offsets.REPEATS} records per round):")
    try:
        result = offsets.offset_trim(host, point.placement, document, args.rate, log=print)
    except ValueError as exc:
        raise NothingMeasured(f"trim: {exc}") from None
    point = result.point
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
    return result.placement, result.record, point


def _trim_accepted_or_not(args, loaded, host, seed, board, document, point, offset_record, calibrated, sweep) -> int:
    """The acceptance checks on the calibration sweep, the files written (placement.json only when
    every check passed, or with --keep-failed) and the exit code."""
    from ..backends.dynapse1.experiments import trim
    from ..backends.dynapse1.hardware.placement import Placement
    from ..fileio import make_dir, write_json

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


def cmd_tune(args) -> int:
    from ..backends import EMULATED_TARGET, get_target
    from ..backends.dynapse1.experiments import tune as chip_tune
    from ..fileio import write_json, write_text
    from ..spec import load_spec

    args.target = args.target or EMULATED_TARGET
    if not get_target(args.target).emulated:
        raise_input(f"ringc tune searches a chip mapping on the emulator: give --target {EMULATED_TARGET} "
                    "(or a board .yaml file)")
    from ..backends.dynapse1 import load_board

    spec = load_spec(args.spec)
    if spec.joints:
        raise_input(f"{args.spec} has {len(spec.joints)} joints ({', '.join(j.name for j in spec.joints)}); `ringc "
                    "tune` searches one ring's mapping: tune a spec of one joint (its tuned section then goes into "
                    "each joint)")
    board = load_board(args.target)
    from ..parallel.distributed import scheduler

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


def add_probe(sub) -> None:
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


def add_characterize(sub) -> None:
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


def add_fit_board(sub) -> None:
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


def add_trim(sub) -> None:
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


def add_tune(sub) -> None:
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
