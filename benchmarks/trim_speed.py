"""The chip-calibration command of a ring (`ringc trim`'s steps: characterize -> choose -> operating
point -> offset trims where the spec holds trim slots -> speed(k) calibration), wall time per step
and the chip time a board would spend (its records one after another), against the budget (issue
28: <= 5 min wall, <= 10 min of chip time) and against the chain it replaces, in the same run:
`ringc probe --cores all` + `compile --profile` + `ringc calibrate` (10 cued populations x 3
repetitions).

    python benchmarks/trim_speed.py [--spec specs/dynapse1_ring40.yaml] [--mismatch-seed 1]
    python benchmarks/trim_speed.py --spec specs/dynapse1_ring120_trim.yaml      # with offset trims"""
from __future__ import annotations

import argparse
import time

from _say import say  # run as a script: benchmarks/ is on sys.path

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.emulator.probe import probe
from ringc.backends.dynapse1.experiments import characterize as ch
from ringc.backends.dynapse1.experiments import offsets, trim
from ringc.backends.dynapse1.experiments.host import EmulatorHost
from ringc.backends.dynapse1.experiments.protocols import SWEEP_RUN_S, ChipSession, cued_populations
from ringc.backends.dynapse1.experiments.runs import calibrate, calibration_runs
from ringc.backends.dynapse1.experiments.tune import PROBE_DC
from ringc.spec import load_spec

WALL_BUDGET_S, CHIP_BUDGET_S = 300.0, 600.0


def timed(what: str, call):
    say(what)
    start = time.perf_counter()
    out = call()
    return out, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", default="specs/dynapse1_ring40.yaml")
    parser.add_argument("--mismatch-seed", type=int, default=1)
    args = parser.parse_args()
    spec, board, seed = load_spec(args.spec), load_board(), args.mismatch_seed
    plain = compile_placement(spec, board).placement

    document, t_char = timed("characterize (30 records)", lambda: ch.characterize(EmulatorHost(board, seed), plain))
    point, t_choose = timed("choose + operating point", lambda: trim.set_operating_point(
        compile_placement(spec, board, profile=trim.excitability_profile(document)).placement, document))
    trimmed, t_offsets, offsets_chip = point.placement, 0.0, 0.0
    if trimmed.rings[0].get("trim_cam_slots"):
        result, t_offsets = timed("offset trims", lambda: offsets.offset_trim(
            EmulatorHost(board, seed, first_trial=100), point.placement, document, trim.TRIM_RATE_HZ))
        trimmed, offsets_chip = result.placement, result.record["chip_time_s"]
    session = ChipSession(trimmed, seed)
    populations = cued_populations(session, 3)
    _, t_cal = timed("calibrate, 3 cued populations x 1 repetition",
                     lambda: calibrate(session, repetitions=1, populations=populations))
    trim_wall = t_char + t_choose + t_offsets + t_cal
    calibration_chip = (2 * session.max_k + 1) * len(populations) * SWEEP_RUN_S
    trim_chip = document["design"]["chip_time_s"] + offsets_chip + calibration_chip

    def old_chain():
        result = probe(plain, seed, "all", dc=PROBE_DC)
        profile = {(n["chip"], n["core"], n["neuron"]): n["rate_hz"] for n in result.neurons}
        profiled = ChipSession(compile_placement(spec, board, profile=profile).placement, seed)
        return calibrate(profiled, repetitions=3), calibration_runs(profiled, 3)

    (_, old_runs), old_wall = timed("baseline: probe --cores all + compile --profile + calibrate (10 x 3)", old_chain)
    old_chip = 2 * 2.0 + old_runs * SWEEP_RUN_S          # the probe: 2 levels of 2 s for the whole board

    print(f"{args.spec}, mismatch seed {seed}")
    print("step                         wall s   chip s")
    print(f"characterize                 {t_char:6.1f}   {document['design']['chip_time_s']:6.0f}")
    print(f"choose + operating point     {t_choose:6.1f}        0")
    print(f"offset trims                 {t_offsets:6.1f}   {offsets_chip:6.0f}")
    print(f"calibrate (3 x 1)            {t_cal:6.1f}   {calibration_chip:6.0f}")
    print(f"trim, all                    {trim_wall:6.1f}   {trim_chip:6.0f}   "
          f"({trim_wall / WALL_BUDGET_S:.2f} of the {WALL_BUDGET_S / 60:g} min wall budget, "
          f"{trim_chip / CHIP_BUDGET_S:.2f} of the {CHIP_BUDGET_S / 60:g} min chip budget)")
    print(f"baseline (probe + profile + calibrate 10 x 3) {old_wall:6.1f}   {old_chip:6.0f}   "
          f"(trim / baseline: wall {trim_wall / old_wall:.2f}x, chip time {trim_chip / old_chip:.2f}x)")


if __name__ == "__main__":
    main()
