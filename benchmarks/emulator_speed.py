"""Emulated seconds per wall second of the DYNAP-SE1 emulator against the same
ring in Brian2 (numpy runtime), as ratios in one run.

    python benchmarks/emulator_speed.py [--duration 5] [--against REV]

Cases: the paper's 40-neuron placement (10 populations x 4), and a full chip
(255 populations x 4 = 1020 neurons on chip 0, every core). Brian2 runs the
spec's LIF ring of the same size with the same kernel (the compiler's other
target), cue and no velocity. Each case also runs the emulator with the DPI
synapse's linear-regime limit (`layout.synapse_model: linear`, the emulator before
the full DPI), so the full synapse's cost is a ratio measured in the same run. The
emulator's first call compiles its step loop (Numba, cached on disk); it is timed
separately and excluded; each rate is the best of 3 runs. `--against REV` also runs the emulator of git revision REV (a
temporary worktree, a subprocess) on the same cases in the same run, e.g. `--against eb7087d`
for the emulator before the full DPI synapse and the bias model."""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _say import say  # noqa: E402  (run as a script: benchmarks/ is on sys.path)

from ringc import compile as ringc_compile
from ringc.backends.dynapse1 import Placement, compile_placement, load_board
from ringc.backends.dynapse1.emulator import Chip, HostSchedule, cue_trains
from ringc.spec import Spec


def spec_for(populations: int, m: int) -> Spec:
    return Spec.model_validate({"name": f"ring{populations * m}", "ring": {"neurons": populations * m},
                                "targets": {"dynapse1": {"populations": populations, "neurons_per_population": m,
                                                         "chips": [0]}}})


def emulator_rate(spec: Spec, board, duration_s: float, synapse_model: str = "full_dpi") -> tuple[float, float, int]:
    placement = compile_placement(spec, board).placement
    if synapse_model != board.layout.synapse_model:
        other = board.model_copy(update={"layout": board.layout.model_copy(update={"synapse_model": synapse_model})})
        placement = Placement(placement.document, other)
    chip = Chip(placement, mismatch_seed=1)
    schedule = HostSchedule(trains=cue_trains(placement, spec.name, math.pi / 2, 0.0, 1.0))
    start = time.perf_counter()
    chip.run(0.01, schedule)
    first = time.perf_counter() - start
    best = math.inf
    for _ in range(REPEATS):          # the best of REPEATS: the machine's other load only slows a run down
        start = time.perf_counter()
        run = chip.run(duration_s, schedule, noise_seed=1)
        best = min(best, time.perf_counter() - start)
    return duration_s / best, first, len(run.events)


def brian2_rate(spec: Spec, duration_s: float) -> float:
    model = ringc_compile(spec, target="brian2")
    model.run(0.01)
    start = time.perf_counter()
    model.run(duration_s)
    return duration_s / (time.perf_counter() - start)


REPEATS = 3

BASELINE_CODE = """
import json, sys
sys.path.insert(0, "benchmarks")
import emulator_speed as bench
from ringc.backends.dynapse1 import load_board
board = load_board()
print(json.dumps([max(bench.emulator_rate(spec, board, {duration})[0] for _ in range({repeats}))
                  for spec in (bench.spec_for(10, 4), bench.spec_for(255, 4))]))
"""


def baseline_rates(revision: str, duration_s: float) -> list[float]:
    """Emulated s per wall s of revision's emulator on the two cases (its own benchmark's functions)."""
    repo = Path(__file__).resolve().parent.parent
    folder = tempfile.mkdtemp(prefix="ringc-baseline-")
    subprocess.run(["git", "worktree", "add", "--detach", folder, revision], cwd=repo, check=True, capture_output=True)
    try:
        out = subprocess.run([sys.executable, "-c", BASELINE_CODE.format(duration=duration_s, repeats=REPEATS)], cwd=folder,
                             env={**os.environ, "PYTHONPATH": folder}, check=True, capture_output=True, text=True)
        return json.loads(out.stdout.strip().splitlines()[-1])
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", folder], cwd=repo, capture_output=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0, help="emulated seconds per case (default 5)")
    parser.add_argument("--against", metavar="REV", help="also time the emulator of this git revision")
    args = parser.parse_args()
    board = load_board()
    if args.against:
        say(f"the emulator of {args.against} (a git worktree)")
    baseline = baseline_rates(args.against, args.duration) if args.against else None
    print(f"this machine: {os.cpu_count()} cores")
    print(f"{'case':<26}{'emulator sim s/wall s':>22}{'linear synapse':>15}{'full cost':>10}"
          f"{'Brian2 sim s/wall s':>21}{'ratio':>8}{'spikes':>9}")
    cases = (("paper ring 10 x 4 = 40", spec_for(10, 4)), ("full chip 255 x 4 = 1020", spec_for(255, 4)))
    for j, (label, spec) in enumerate(cases):
        say(f"{label}: emulator (DPI, linear synapse), then Brian2")
        emu, first, spikes = emulator_rate(spec, board, args.duration)
        linear, _, _ = emulator_rate(spec, board, args.duration, "linear")
        b2 = brian2_rate(spec, min(args.duration, 2.0))
        print(f"{label:<26}{emu:>22.1f}{linear:>15.1f}{linear / emu:>9.2f}x{b2:>21.2f}{emu / b2:>8.1f}{spikes:>9}",
              flush=True)
        if baseline:
            print(f"{'':<26}{args.against} emulator: {baseline[j]:.1f} sim s/wall s, this one costs "
                  f"{baseline[j] / emu:.2f}x its time")
    print(f"(first emulator call, incl. compiling or loading the step loop: {first:.2f} s)")
    say("independent runs: one thread, then every core")
    one, every = independent_runs(board, 1), independent_runs(board, os.cpu_count() or 1)
    print(f"independent runs (12 runs of the paper ring, 3 s, ChipSession.run_many): {one:.2f} s on one thread, "
          f"{every:.2f} s on {os.cpu_count()} cores: {one / every:.2f}x (goal 1.8x on 2 cores)")


def independent_runs(board, threads: int) -> float:
    """Wall seconds of 12 independent runs (batches of chip copies) on `threads` threads."""
    from ringc.backends.dynapse1.experiments import protocols

    session = protocols.ChipSession(compile_placement(spec_for(10, 4), board).placement, 1)
    jobs = [(q % 10, [(1.5, 4)], q) for q in range(12)]
    saved = (protocols.THREADS, protocols.BATCH_NEURONS)
    protocols.THREADS, protocols.BATCH_NEURONS = threads, 44 * 3     # 4 batches of 3 copies: work for every core
    try:
        best = math.inf
        for _ in range(REPEATS):
            start = time.perf_counter()
            session.run_many(3.0, jobs)
            best = min(best, time.perf_counter() - start)
        return best
    finally:
        protocols.THREADS, protocols.BATCH_NEURONS = saved


if __name__ == "__main__":
    main()
