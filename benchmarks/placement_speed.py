"""Placement + design-rule check of a full DYNAP-SE1 board, against the paper's 40-neuron ring.

    python benchmarks/placement_speed.py [--rings 16] [--runs 3]

Full board: 16 rings x 25 populations x 10 neurons = 4000 neurons on 4 chips
(every core used). Prints median wall seconds per stage, the full board's time
against the 2 s budget (exit status 1 when over it) and the 1 s goal, and its cost per
neuron against the 40-neuron ring's."""
from __future__ import annotations

import argparse
import statistics
import time

from _say import say  # run as a script: benchmarks/ is on sys.path

from ringc.backends.dynapse1 import check_placement, compile_placement, load_board
from ringc.backends.dynapse1.hardware.placement import Placement
from ringc.spec import Spec

BUDGET_S = 2.0     # the full board must place and check within this (exit 1 if not)
GOAL_S = 1.0       # issue 12: quiet machine


def ring(name: str, populations: int, neurons_per_population: int) -> Spec:
    return Spec.model_validate({"name": name, "targets": {"dynapse1": {
        "populations": populations, "neurons_per_population": neurons_per_population}}})


def timed(specs, board, runs: int) -> tuple[float, float, int, int]:
    compile_s, drc_s = [], []
    for _ in range(runs):
        start = time.perf_counter()
        compiled = compile_placement(specs, board)      # passes, placement, routing and the DRC
        compile_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        violations = check_placement(Placement(compiled.placement.document, board))   # the DRC alone, fresh indexes
        drc_s.append(time.perf_counter() - start)
    assert compiled.fits and not [v for v in violations if v.severity == "error"]
    cams = sum(len(r["cam"]) for r in compiled.placement.neurons)
    return statistics.median(compile_s), statistics.median(drc_s), len(compiled.placement.neurons), cams


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rings", type=int, default=16)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    board = load_board()
    say(f"compile + DRC of the paper ring, then of {args.rings} rings on a full board ({args.runs} runs each)")
    small = timed([ring("paper", 10, 4)], board, args.runs)
    full = timed([ring(f"joint{i}", 25, 10) for i in range(args.rings)], board, args.runs)
    print(f"{'case':<28}{'neurons':>8}{'CAM entries':>12}{'compile+DRC s':>15}{'DRC alone s':>13}")
    for label, (c, d, n, cams) in (("paper ring 10 x 4", small), (f"full board {args.rings} rings", full)):
        print(f"{label:<28}{n:>8}{cams:>12}{c:>15.3f}{d:>13.3f}")
    c_small, _, n_small, _ = small
    c_full, _, n_full, _ = full
    print(f"full board / {BUDGET_S:g} s budget: {c_full / BUDGET_S:.2f}; / {GOAL_S:g} s goal: {c_full / GOAL_S:.2f}")
    print(f"cost per neuron, full board / paper ring: {(c_full / n_full) / (c_small / n_small):.2f}")
    if c_full > BUDGET_S:
        raise SystemExit(f"over budget: the full board took {c_full:.2f} s (budget {BUDGET_S:g} s)")


if __name__ == "__main__":
    main()
