"""Where the emulator's step loop spends its time, in ns per neuron-step, against the machine's
limit for the same arithmetic.

    python benchmarks/emulator_profile.py [--duration 1]

For the paper's 40-neuron ring and a full chip (255 x 4 = 1020 neurons, the ring of
benchmarks/emulator_speed.py), the same compiled step loop (`kernel.run_segment`) runs
- as the chip runs it (cue, analog noise, every CAM delivery);
- without analog noise (the board's membrane noise set to 0);
- without deliveries (an empty delivery table) and without noise: the neurons alone.
The differences are the stages' shares (approximate: a stage left out also changes how often
the neurons fire, which is printed). The limit estimate is a minimal loop over arrays of the
same size doing only the arithmetic every neuron needs every step (four synapse decays, Iin,
one log-space soma step, one noise draw, the threshold), with no branches, so the compiler
vectorises it: what a loop of this shape cannot beat on this machine. Each figure is the
best of 3 runs; the step loop's first call (compiling or loading it) is excluded."""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from emulator_speed import spec_for  # noqa: E402

from ringc.backends.dynapse1 import compile_placement, load_board  # noqa: E402
from ringc.backends.dynapse1.emulator import Chip, HostSchedule, cue_trains  # noqa: E402
from ringc.backends.dynapse1.emulator.chip import new_state  # noqa: E402
from ringc.backends.dynapse1.emulator.kernel import run_segment, seeded_noise  # noqa: E402
from ringc.backends.dynapse1.emulator.params import pulse_slots  # noqa: E402

REPEATS = 3


@numba.njit(error_model="numpy", nogil=True)
def minimal_loop(steps, dt, imem, isyn, decay, idc, tau, itau, gain_ratio, threshold, noise_step, seed):
    """The arithmetic every neuron does every step, branch-free: decays, Iin, the DPI soma's
    log-space step (to 5th order), a 4-uniform normal draw, threshold and reset. Returns spikes."""
    n = imem.shape[0]
    x = np.uint64(seed) | np.uint64(1)
    z = np.zeros(n)
    spikes = 0
    for _ in range(steps):
        for i in range(n):
            total = 0.0
            for _ in range(2):
                x ^= x >> np.uint64(12)
                x ^= x << np.uint64(25)
                x ^= x >> np.uint64(27)
                r = x * np.uint64(2685821657736338717)
                total += (r >> np.uint64(32)) * 2.3283064365386963e-10 + (r & np.uint64(0xFFFFFFFF)) * 2.3283064365386963e-10
            z[i] = (total - 2.0) * 1.7320508075688772
        for t in range(4):
            for i in range(n):
                isyn[t, i] *= decay[t, i]
        for i in range(n):
            im = imem[i]
            iin = max(idc[i] + isyn[0, i] + isyn[1, i] - isyn[3, i], 0.0)
            ig = gain_ratio[i] * itau[i]
            drift = gain_ratio[i] * (iin - isyn[2, i]) - ig - (1.0 + isyn[2, i] / itau[i]) * im
            y = dt * drift / (tau[i] * (im + ig))
            v = im * (1.0 + y * (1.0 + y * (0.5 + y * (0.16666666666666666 + y * (0.041666666666666664
                                                                                  + y * 0.008333333333333333)))))
            v = max(v + noise_step[i] * z[i], 1e-13)
            fired = v > threshold[i]
            imem[i] = 1e-13 if fired else v
            spikes += fired
    return spikes


@numba.njit(parallel=True, nogil=True)
def split_steps(steps, imem):
    """One 0.1 ms step after another, each step's neurons split over every core (prange): the
    per-step fork and join that one chip split over cores pays (a step needs all of the last
    step's spikes). The arithmetic is one multiply-add per neuron, so the time is the barrier."""
    parts = numba.get_num_threads()
    size = (imem.shape[0] + parts - 1) // parts
    for _ in range(steps):
        for part in numba.prange(parts):
            for i in range(part * size, min((part + 1) * size, imem.shape[0])):
                imem[i] = imem[i] * 0.999 + 1e-15
    return imem


def barrier_us(n: int, steps: int) -> float:
    """Microseconds per step of split_steps on n neurons (best of REPEATS), the arithmetic's own share
    (a serial multiply-add, well under 1 ns a neuron) included."""
    imem = np.ones(n)
    split_steps(2, imem)
    best = math.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        split_steps(steps, imem)
        best = min(best, time.perf_counter() - start)
    return best / steps * 1e6


def limit_ns(chip: Chip, steps: int) -> float:
    """The minimal loop's ns per neuron-step on this chip's own parameters."""
    from ringc.backends.dynapse1.emulator.kernel import DECAY, GAIN_RATIO, IDC, ISPKTHR, ITAU_MEM, TAU_MEM

    neuron, synapse, _ = chip.packed
    n = neuron.shape[1]
    noise_step = np.full(n, chip.board.layout.membrane_noise_A * 0.1)
    args = [neuron[IDC].copy(), neuron[TAU_MEM].copy(), neuron[ITAU_MEM].copy(), neuron[GAIN_RATIO].copy(),
            neuron[ISPKTHR].copy(), noise_step]
    minimal_loop(2, chip.dt_s, np.full(n, chip.params.io), np.zeros((4, n)), synapse[DECAY].copy(), *args, 1)
    best = math.inf
    for _ in range(REPEATS):
        imem, isyn = np.full(n, chip.params.io), np.full((4, n), 1e-12)
        start = time.perf_counter()
        minimal_loop(steps, chip.dt_s, imem, isyn, synapse[DECAY].copy(), *args, 1)
        best = min(best, time.perf_counter() - start)
    return best / steps / n * 1e9


def stage_ns(chip: Chip, steps: int, schedule: HostSchedule, noise: bool, deliveries: bool) -> tuple[float, float]:
    """(ns per neuron-step, spikes per neuron per s) of the step loop, this chip, one variant."""
    p, n = chip.params, chip.router.n_neurons
    neuron, synapse, constants = chip.packed
    table = chip.table(0)
    empty = np.zeros(0, dtype=np.int64)
    d = (table.indptr, table.post, table.syn, table.count) if deliveries else \
        (np.zeros(chip.router.n_sources + 1, dtype=np.int64), empty, empty, empty)
    in_step, in_source = chip._batch_inputs([schedule], steps)
    noise_A = chip.board.layout.membrane_noise_A if noise else 0.0
    best, spikes = math.inf, 0
    for _ in range(REPEATS):
        soma, isyn, queued, counters = new_state(n, p.io, pulse_slots(p))
        capacity = n * steps // 5 + 16
        outputs = (np.zeros(capacity, dtype=np.int64), np.zeros(capacity, dtype=np.int64))
        start = time.perf_counter()
        spikes = run_segment(steps, 0, chip.dt_s, seeded_noise([1], n), noise_A, soma, isyn, queued, counters, neuron,
                             synapse, constants, d, (in_step, in_source), outputs, 0)
        best = min(best, time.perf_counter() - start)
    return best / steps / n * 1e9, spikes / (steps * chip.dt_s) / n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="emulated seconds per run (default 1)")
    args = parser.parse_args()
    board = load_board()
    print(f"this machine: {os.cpu_count()} cores; the step loop runs one chip copy on one core")
    print(f"{'case':<26}{'variant':<30}{'ns/neuron-step':>15}{'share':>8}{'Hz/neuron':>11}", flush=True)
    for label, spec in (("paper ring 10 x 4 = 40", spec_for(10, 4)), ("full chip 255 x 4 = 1020", spec_for(255, 4))):
        placement = compile_placement(spec, board).placement
        chip = Chip(placement, mismatch_seed=1)
        schedule = HostSchedule(trains=cue_trains(placement, spec.name, math.pi / 2, 0.0, 1.0))
        chip.run(0.01, schedule)                      # compile or load the step loop
        steps = int(round(args.duration / chip.dt_s))
        full, rate = stage_ns(chip, steps, schedule, True, True)
        quiet, rate_quiet = stage_ns(chip, steps, schedule, False, True)
        alone, rate_alone = stage_ns(chip, steps, schedule, False, False)
        limit = limit_ns(chip, steps)
        rows = (("as the chip runs it", full, 1.0, rate),
                ("analog noise (full - no noise)", full - quiet, (full - quiet) / full, rate_quiet),
                ("deliveries and pulses", quiet - alone, (quiet - alone) / full, rate_alone),
                ("neurons alone, no noise", alone, alone / full, rate_alone))
        for name, ns, share, hz in rows:
            print(f"{label:<26}{name:<30}{ns:>15.1f}{share:>7.0%}{hz:>11.1f}", flush=True)
        emulated = chip.dt_s / (full * 1e-9 * chip.router.n_neurons)      # emulated s per wall s
        at_limit = chip.dt_s / (limit * 1e-9 * chip.router.n_neurons)
        print(f"{label:<26}{'limit estimate (minimal loop)':<30}{limit:>15.1f}   the step loop takes "
              f"{full / limit:.1f}x the limit; {emulated:.1f} emulated s per wall s (at the limit {at_limit:.1f}) "
              f"on one core; independent runs on all {os.cpu_count()} cores at most {os.cpu_count()}x that",
              flush=True)
        cores = numba.get_num_threads()
        barrier = barrier_us(chip.router.n_neurons, steps)
        per_step_us = limit * 1e-3 * chip.router.n_neurons / cores + barrier
        print(f"{label:<26}{'one copy split over cores':<30}{'':>15}   a step's fork and join over {cores} cores "
              f"(Numba prange, {numba.threading_layer()}) takes {barrier:.2f} us; with the limit's arithmetic split "
              f"{cores} ways a step takes {per_step_us:.2f} us: at most {chip.dt_s / (per_step_us * 1e-6):.1f} "
              f"emulated s per wall s", flush=True)

if __name__ == "__main__":
    main()
