"""`ringc decode` of a long recording: a 10 min, 1020-neuron recording (about 2 M events, the
issue's case) read from CSV and decoded, against reading the same numbers with a bare
np.loadtxt (the floor of any CSV path) in the same run; and the NPZ form.

    python benchmarks/decode_speed.py [--minutes 10] [--rate-hz 3.3]

The events are synthetic (uniform times, every placed neuron of a full-chip ring at the given
mean rate): decoding does the same work whatever the spikes mean."""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from _say import say  # run as a script: benchmarks/ is on sys.path

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.emulator.chip import SPIKE_DTYPE
from ringc.backends.dynapse1.experiments import board_decode, recording_file
from ringc.spec.loader import parse_spec_text

GOAL_S = 10.0
SPEC = """format: ringc.spec
version: 1
name: full_chip
targets:
  dynapse1: {populations: 255, neurons_per_population: 4}
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--rate-hz", type=float, default=3.3, help="mean rate per neuron (3.3 Hz: ~2 M events)")
    args = parser.parse_args()
    say("placing a 255 x 4 ring on one chip")
    placement = compile_placement(parse_spec_text(SPEC), load_board()).placement
    neurons = np.array([(r["chip"], r["core"], r["neuron"]) for r in placement.neurons])
    duration_s = args.minutes * 60
    rng = np.random.default_rng(0)
    count = int(len(neurons) * args.rate_hz * duration_s)
    who = rng.integers(0, len(neurons), count)
    events = np.zeros(count, SPIKE_DTYPE)
    events["chip"], events["core"], events["neuron"] = neurons[who].T
    events["t_us"] = np.sort(rng.integers(0, int(duration_s * 1e6), count))
    with tempfile.TemporaryDirectory() as folder:
        csv, npz = Path(folder) / "rec.csv", Path(folder) / "rec.npz"
        say(f"writing {count} events")
        recording_file.write_events_csv(csv, events)
        np.savez(npz, events=events)
        say("np.loadtxt alone (the baseline)")
        start = time.perf_counter()
        np.loadtxt(csv, delimiter=",", skiprows=1, dtype=np.int64)
        baseline_s = time.perf_counter() - start
        rows = []
        for label, path in (("CSV", csv), ("NPZ", npz)):
            say(f"read + decode, {label}")
            start = time.perf_counter()
            result = board_decode.decode(placement, recording_file.read_events(path))
            rows.append((label, time.perf_counter() - start, result["rings"]["full_chip"]["spikes"]))
    print(f"{count} events, {len(neurons)} neurons, {duration_s:g} s recorded")
    print(f"{'form':<6}{'read + decode s':>16}{'/ np.loadtxt alone':>20}{'/ 10 s goal':>13}{'spikes decoded':>16}")
    for label, seconds, spikes in rows:
        print(f"{label:<6}{seconds:>16.2f}{seconds / baseline_s:>19.2f}x{seconds / GOAL_S:>12.2f}{spikes:>16}")


if __name__ == "__main__":
    main()
