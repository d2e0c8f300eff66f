"""The paper's study: experiment, trajectory, report."""
from __future__ import annotations

from pathlib import Path

from ..guard import EXIT_OK
from .options import SECONDS, SEED, TRIALS, WORKERS, _command, _number, _scheduler_address, _study_codegen, raise_input


def cmd_experiment(args) -> int:
    from ..experiments import study
    from ..experiments.study_outputs import summary_lines, write_experiment
    from ..experiments.trials import study_codegen

    experiment = study.EXPERIMENTS[args.name]
    spec = None
    if args.spec:
        from ..spec import load_spec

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
    from ..parallel.distributed import scheduler

    with scheduler(args.scheduler), study_codegen(codegen):
        result = run(**kwargs)
    print("\n".join(summary_lines(result)))
    for path in write_experiment(result, args.output, plot=True):
        print(f"wrote {path}")
    return EXIT_OK


def cmd_trajectory(args) -> int:
    import math

    import numpy as np

    from .. import cost
    from ..spec.csvfile import write_columns
    from ..trajectories.neck import neck_trajectory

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
    from ..experiments.study_outputs import report

    for path in report(args.directory):
        print(f"wrote {path}")
    return EXIT_OK


def add_experiment(sub) -> None:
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


def add_trajectory(sub) -> None:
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


def add_report(sub) -> None:
    p = _command(sub, "report", help="assemble experiment results into report.md and report.html", costly=False)
    p.add_argument("directory", type=Path)
    p.set_defaults(func=cmd_report)
