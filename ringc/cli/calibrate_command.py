"""`ringc calibrate`: a Brian2 spec's kernel gains and boundary (checked on held-out
trajectories before anything is written), or a placement's deg/s per velocity connection."""
from __future__ import annotations

import sys
from pathlib import Path

from ..guard import EXIT_OK
from .chip_session import _chip_session
from .options import REPETITIONS, SEED, TRIALS, _command, _study_codegen, raise_input


def cmd_calibrate(args) -> int:
    from ..backends import get_target
    from ..backends.dynapse1.experiments import runs as chip_runs
    from ..fileio import write_json
    from ..results import public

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
    from ..progress import Progress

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
        from ..errors import NothingMeasured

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
    from ..experiments.calibration import calibrate_spec, calibrated_yaml
    from ..fileio import write_text
    from ..spec import load_spec

    spec = load_spec(args.spec)
    if spec.joints and args.joint is None:
        raise_input(f"{args.spec} has {len(spec.joints)} joints ({', '.join(j.name for j in spec.joints)}) and a "
                    "Brian2 calibration fits one ring: give --joint NAME")
    from ..experiments.tracking import one_joint

    spec = one_joint(spec, args.joint, str(args.spec))          # refuses --joint on a one-ring spec, too
    if spec.kernel.g_sin == 0:
        raise_input(f"{args.spec}: kernel.g_sin is 0{' for ' + args.joint if args.joint else ''}: no velocity "
                    "coupling, so there is no gain to calibrate (the calibrated spec would say -100 %); set g_sin "
                    "(the paper's 0.13) first")
    from ..experiments.trials import study_codegen
    from ..progress import Progress

    codegen = _study_codegen(args.codegen)
    from ..experiments.calibration import calibration_steps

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
        from ..experiments.boundary_fit import stop_lines

        print("\n".join(stop_lines(report["boundary"])))
    elif spec.joint_limits is not None:
        print("boundary: not fitted (--no-boundary); where the bump stops against the limits was not measured")
    from ..experiments import calibration_check as check

    trials = args.check_trials or check.HELDOUT_TRIALS
    with study_codegen(codegen):
        cells = check.compare(spec, calibrated, trials=trials, duration_s=check.HELDOUT_DURATION_S)
    print("\n".join(check.check_lines(cells, trials)))
    report["check"] = check.check_record(cells, trials)
    if check.made_worse(cells) and not args.force:
        from ..errors import CalibrationWorse

        untried = [flag for flag, tried in (("--no-grid", args.no_grid), ("--velocity-map", args.velocity_map),
                                            ("--no-boundary", args.no_boundary or spec.joint_limits is None))
                   if not tried]
        force = "give --force to write it anyway (its header then says it is worse)"
        what_next = f"Calibrate with {' or '.join(untried)}, or {force}" if untried else force.capitalize()
        raise CalibrationWorse(f"the calibrated spec tracks the held-out trajectories worse than {args.spec} "
                               f"({check.overall(cells, 'before'):.2f} -> {check.overall(cells, 'after'):.2f} deg, "
                               f"table above); nothing was written. {what_next}")
    from ..experiments.calibration import calibrated_suffix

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


def add_calibrate(sub) -> None:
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
