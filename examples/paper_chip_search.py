"""Search the board's unknowns for a model under which the paper group's chip configuration
(`tests/paper_chip.py`: their network and biases) does what their chip did.

    python examples/paper_chip_search.py [--points 120] [--seed 0] [--target BOARD.yaml]
    python examples/paper_chip_search.py --scan excitatory_weight_factor   # one unknown over its range
    python examples/paper_chip_search.py --grid     # outside the ranges: NMDA gain x weight x inhibition

Fitted part of their published behaviour (NOTEBOOK, paper): the cue phase (a 500 Hz FPGA cue onto
one population evokes 53-59 events in the 2 s from its onset) and the bump held after the cue (a
bump of at most 5 of 10 populations, at 1-30 Hz per neuron, from 1 s to 5 s after the cue; their
chip: about 1 Hz). Held out: the speeds at k = 1..8 (not run here: no point gets that far, see
README). Points are drawn log-uniformly inside each unknown's range (hardware/unknowns.py) for the
seven bias factors that act on this network, the rest of the board as bundled; each point runs on
emulated chip 1, the points that pass on chips 2 and 3 too. The runs go over both cores."""
from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from paper_chip import CUE_S, cued_run, paper_chip_placement  # noqa: E402

from ringc.backends.dynapse1 import load_board  # noqa: E402
from ringc.backends.dynapse1.hardware.unknowns import BY_NAME, with_values  # noqa: E402

SEARCHED = ("excitatory_weight_factor", "inhibitory_weight_factor", "synapse_tau_factor", "pulse_factor",
            "gain_factor", "leak_factor", "refractory_factor")
CUE_START_S = 1.0
CHIP_CUE_EVENTS = (53, 59)


def behaviour(board, seed: int) -> dict:
    """Cue events in the 2 s from onset, and the held bump (the xfail test's criterion)."""
    run = cued_run(paper_chip_placement(board), seed, CUE_START_S + CUE_S + 5.0, CUE_START_S)
    cue = int(np.sum((run.time_s >= CUE_START_S) & (run.time_s < CUE_START_S + 2.0)))
    late = (run.time_s >= CUE_START_S + CUE_S + 1.0)
    rates = np.bincount(run.neuron_index[late], minlength=44)[:40] / 4.0
    by_population = rates.reshape(10, 4).mean(axis=1)
    top = by_population.max()
    bump = by_population >= 0.5 * top if top > 0 else np.zeros(10, bool)
    held = bool(bump.any() and bump.sum() <= 5 and 1.0 <= by_population[bump].mean() <= 30.0)
    return {"cue": cue, "held": held, "bump_populations": int(bump.sum()) if top > 0 else 0,
            "bump_hz": float(by_population[bump].mean()) if top > 0 else 0.0}


GRID_NMDA_GAIN = (0.1, 0.03, 0.01, 0.003)      # x the board's NPDPIE_THR_S_P factor
GRID_EXC_WEIGHT = (3.0, 10.0, 30.0, 100.0)     # x PS_WEIGHT_EXC_S_N's (the NMDA weight)
GRID_INHIBITION = (10.0, 30.0, 100.0)          # x both GABA_B factors, PS_WEIGHT_INH_S_N and NPDPII_THR_S_P


def scaled(board, nmda_gain: float, exc_weight: float, inhibition: float):
    """The board with the NMDA synapse's gain and weight and the GABA_B synapse's weight and gain
    scaled apart from the other synapses (the bundled board ties all eight TAU/THR factors and all
    four weights): the question is whether any such split gives a held low-rate bump."""
    data = board.model_dump(mode="python")
    factors = data["bias_factors"]
    for name, scale in (("NPDPIE_THR_S_P", nmda_gain), ("PS_WEIGHT_EXC_S_N", exc_weight),
                        ("PS_WEIGHT_INH_S_N", inhibition), ("NPDPII_THR_S_P", inhibition)):
        factors[name] = factors.get(name, 1.0) * scale
    return type(board).model_validate(data)


def split_grid(base) -> None:
    """Every grid point on emulated chip 1; the points that hold a localised bump (at most 6 of 10
    populations at half the peak or more), and the lowest rate among them."""
    points = [(g, w, i) for g in GRID_NMDA_GAIN for w in GRID_EXC_WEIGHT for i in GRID_INHIBITION]
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda p: behaviour(scaled(base, *p), 1), points))
    local = [(p, r) for p, r in zip(points, results) if 0 < r["bump_populations"] <= 6]
    for (g, w, i), r in local:
        print(f"NMDA gain x{g:g}, NMDA weight x{w:g}, GABA_B x{i:g}: {r['cue']} cue events, after the cue "
              f"{r['bump_populations']} of 10 populations at {r['bump_hz']:.1f} Hz")
    silent = sum(r["bump_populations"] == 0 for r in results)
    lowest = f"{min(r['bump_hz'] for _, r in local):.1f} Hz" if local else "none (no localised bump)"
    print(f"{len(points)} points: {len(local)} localised, {silent} silent, {len(points) - len(local) - silent} more "
          f"than 6 populations on; held by the 1-30 Hz criterion: {sum(r['held'] for r in results)}; lowest "
          f"localised rate: {lowest}")


def cue_ok(events: int) -> bool:
    return CHIP_CUE_EVENTS[0] / 1.5 <= events <= CHIP_CUE_EVENTS[1] * 1.5


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=120)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--target", default="dynapse1", help="the board the other unknowns come from")
    parser.add_argument("--scan", choices=SEARCHED, help="instead: this unknown alone, 40 values over its range")
    parser.add_argument("--grid", action="store_true",
                        help="instead: the NMDA gain and weight and the GABA_B strength scaled apart, beyond the ranges")
    args = parser.parse_args()
    base = load_board(args.target)
    if args.grid:
        split_grid(base)
        return
    if args.scan:
        u = BY_NAME[args.scan]
        grid = np.geomspace(u.low, u.high, 40)
        with ThreadPoolExecutor(max_workers=2) as pool:
            results = list(pool.map(lambda v: behaviour(with_values(base, {args.scan: float(v)}), 1), grid))
        for v, r in zip(grid, results):
            print(f"{args.scan} {v:.3g}: {r['cue']} cue events, after the cue {r['bump_populations']} of 10 "
                  f"populations at or above half the peak ({r['bump_hz']:.1f} Hz), held {r['held']}")
        return
    rng = np.random.default_rng(args.seed)
    points = [{name: float(np.exp(rng.uniform(np.log(BY_NAME[name].low), np.log(BY_NAME[name].high))))
               for name in SEARCHED} for _ in range(args.points)]
    boards = [with_values(base, p) for p in points]
    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda b: behaviour(b, 1), boards))
    print(f"{len(points)} points on chip 1 in {time.perf_counter() - start:.0f} s")
    cue = [cue_ok(r["cue"]) for r in results]
    held = [r["held"] for r in results]
    both = [c and h for c, h in zip(cue, held)]
    silent = sum(r["bump_populations"] == 0 for r in results)
    all_on = sum(r["bump_populations"] > 5 for r in results)
    print(f"cue within 1.5x of 53-59 events: {sum(cue)}; bump held: {sum(held)}; both: {sum(both)}; "
          f"after the cue silent: {silent}, more than half the ring on: {all_on}")
    for j in [j for j in range(len(points)) if held[j]][:10]:
        others = [behaviour(boards[j], seed) for seed in (2, 3)]
        values = ", ".join(f"{k.replace('_factor', '')} {v:.3g}" for k, v in points[j].items())
        print(f"  held on chip 1 ({results[j]['cue']} cue events, {results[j]['bump_hz']:.1f} Hz): {values}; "
              f"chips 2, 3: " + "; ".join(f"{o['cue']} events, held {o['held']}" for o in others))


if __name__ == "__main__":
    main()
