"""Batched trials vs one network per trial, in one run: the neck experiment and `ringc calibrate`.

    python benchmarks/study_speed.py [--trials 20] [--duration 12] [--workers 2] [--skip-calibrate] [--dask]
    python benchmarks/study_speed.py --against-plain [--trials 10] [--duration 6]

neck: the paper's neck experiment (limited and wide, bounded and unbounded rings, MuJoCo
trajectories when installed), once as ringc runs it (trials batched into one Brian2 network
per worker) and once one network per trial over the same worker pool. Prints the wall times,
their ratio and the largest difference of any trial's MAE (0 when noise is off: the same spikes).
calibrate: `calibrate_spec` on the neck spec (grid, g_sin refinement, transfer curve), batched
vs each point in its own network.
--dask: the same neck study as Dask tasks on a local cluster (`--scheduler local`) of 1 worker and
of 2 workers, one thread each; the wall times include starting each cluster (a few seconds), as a
user's run does. Prints their ratio and whether both gave the same results.
--against-plain: `ringc experiment neck --trials T --duration D` as a user runs it (a subprocess:
imports, trajectories, decoding and outputs included) against the hand-written Brian2 numpy ring
of benchmarks/brian2_speed.py (the same N = 120 model) run once for D s in the same session: the
per-run throughput ratio (4 T runs of D s in the study's wall time, against one run's)."""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from _say import say  # run as a script: benchmarks/ is on sys.path

ROOT = Path(__file__).resolve().parent.parent
GOALS_S = {"neck": 45.0, "calibrate": 15.0}     # issue 12, full form, 2 cores


def neck_trials(trials: int, duration_s: float):
    from ringc.experiments.study import NECK_SPEC, unbounded
    from ringc.experiments.trials import Trial, bundled_spec
    from ringc.trajectories.neck import neck_trajectory

    spec = bundled_spec(NECK_SPEC)
    out = []
    for regime in ("limited", "wide"):
        trajs = [neck_trajectory(regime, duration_s, seed) for seed in range(trials)]
        out += [Trial(s, t) for t in trajs for s in (spec, unbounded(spec))]
    return out


def time_neck(trials: int, duration_s: float, workers: int) -> tuple[float, float, float]:
    from ringc.experiments.trials import run_trial, run_trials
    from ringc.parallel.pool import pool_map

    jobs = neck_trials(trials, duration_s)
    start = time.perf_counter()
    batched = run_trials(jobs, workers, "neck", progress=False)
    batched_s = time.perf_counter() - start
    start = time.perf_counter()
    single = list(pool_map(run_trial, jobs, workers))
    single_s = time.perf_counter() - start
    diff = max(abs(a["mae_deg"] - b["mae_deg"]) for a, b in zip(batched, single))
    return batched_s, single_s, diff


def time_dask(trials: int, duration_s: float) -> tuple[float, float, bool]:
    """(1-worker s, 2-worker s, same MAEs) of the neck study's trials as Dask tasks."""
    from ringc.experiments.trials import run_trials
    from ringc.parallel.distributed import scheduler

    jobs = neck_trials(trials, duration_s)
    seconds, maes = [], []
    for workers in (1, 2):
        start = time.perf_counter()
        with scheduler("local"):
            results = run_trials(jobs, workers, "neck", progress=False)
        seconds.append(time.perf_counter() - start)
        maes.append([r["mae_deg"] for r in results])
        print(f"  dask, {workers} worker(s): {seconds[-1]:.1f} s", flush=True)
    return seconds[0], seconds[1], maes[0] == maes[1]


def time_against_plain(trials: int, duration_s: float) -> tuple[float, float, int]:
    """(study wall s, one plain run's wall s, the study's runs)."""
    import subprocess
    import sys
    import tempfile

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from brian2_speed import measure

    plain = measure("plain", "numpy", duration_s)
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "ringc.cli", "experiment", "neck", "--trials", str(trials), "--duration",
                        str(duration_s), "-o", out], check=True, capture_output=True)
        study_s = time.perf_counter() - start
    return study_s, plain["build_s"] + plain["run_s"], 4 * trials


def time_calibrate() -> tuple[float, float, float]:
    from ringc.experiments import calibration
    from ringc.spec import load_spec

    spec = load_spec(ROOT / "specs" / "icub_neck_yaw.yaml")
    batched_runs = calibration.constant_velocity_runs
    start = time.perf_counter()
    batched, _ = calibration.calibrate_spec(spec, transfer=True, boundary=False)   # the kernel fits only
    batched_s = time.perf_counter() - start
    calibration.constant_velocity_runs = lambda runs, duration_s: [x for r in runs for x in batched_runs([r], duration_s)]
    try:
        start = time.perf_counter()
        single, _ = calibration.calibrate_spec(spec, transfer=True, boundary=False)
        single_s = time.perf_counter() - start
    finally:
        calibration.constant_velocity_runs = batched_runs
    return batched_s, single_s, abs(batched.kernel.g_sin - single.kernel.g_sin)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--duration", type=float, default=12.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--skip-calibrate", action="store_true")
    parser.add_argument("--dask", action="store_true", help="only the neck study on Dask: 1 worker vs 2")
    parser.add_argument("--against-plain", action="store_true", help="only the study against the hand-written "
                        "script's per-run throughput")
    args = parser.parse_args()
    if args.against_plain:
        say("the study, then the hand-written numpy ring")
        study_s, plain_s, runs = time_against_plain(args.trials, args.duration)
        print(f"`ringc experiment neck --trials {args.trials} --duration {args.duration:g}`: {runs} runs in {study_s:.1f} s "
              f"({study_s / runs:.2f} s per run); the hand-written numpy ring: {plain_s:.2f} s per run; per-run "
              f"throughput {plain_s * runs / study_s:.1f}x (goal 10x)")
        return
    if args.dask:
        say("the neck study on Dask: 1 worker, then 2")
        one, two, same = time_dask(args.trials, args.duration)
        print(f"neck {args.trials} trials x 2 regimes x 2 rings, {args.duration:g} s on Dask: 1 worker {one:.1f} s, "
              f"2 workers {two:.1f} s, speed-up {one / two:.2f}x (goal 1.6x); same results: {same}")
        return
    print(f"{'case':<44}{'batched s':>10}{'one by one s':>14}{'speed-up':>10}{'max diff':>10}")
    say(f"neck study, batched then one network per trial ({args.trials} trials, {args.duration:g} s)")
    rows = [(f"neck {args.trials} trials x 2 regimes x 2 rings, {args.duration:g} s", "neck",
             time_neck(args.trials, args.duration, args.workers))]
    if not args.skip_calibrate:
        say("calibrate icub_neck_yaw, batched then one network per run")
        rows.append(("calibrate icub_neck_yaw (grid, g_sin, map)", "calibrate", time_calibrate()))
    full = args.trials == 20 and args.duration == 12.0
    for label, key, (batched, single, diff) in rows:
        print(f"{label:<44}{batched:>10.1f}{single:>14.1f}{single / batched:>9.1f}x{diff:>10.3g}")
        if key == "calibrate" or full:
            print(f"  {key}: batched / {GOALS_S[key]:g} s goal = {batched / GOALS_S[key]:.2f}")


if __name__ == "__main__":
    main()
