"""Fixed emulator runs whose spikes are stored (tests/data/emulator/golden_spikes.npz) so a
faster step loop can be checked to give exactly the spikes of the loop it replaces."""
from __future__ import annotations

import math

import numpy as np
from helpers import RING40_SPEC, SPECS

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.emulator import Chip, HostSchedule, cue_trains
from ringc.spec import load_spec


def _events(run) -> np.ndarray:
    e = run.events
    return np.stack([e["t_us"], e["chip"], e["core"], e["neuron"]]).astype(np.int64)


def golden_runs():
    """(name, [4, spikes] array of t_us, chip, core, neuron) for: the ring40 sign layout (1 s,
    cue, analog noise), the ei_pool ring (full DPI synapse, NMDA gating, pool; k = 4 after the
    cue) and a batch of two copies of it with other k and noise seeds."""
    board = load_board()
    spec = load_spec(RING40_SPEC)
    placement = compile_placement(spec, board).placement
    schedule = HostSchedule(trains=cue_trains(placement, spec.name, math.pi / 2, 0.0, 0.5))
    yield "ring40", _events(Chip(placement, mismatch_seed=1).run(1.0, schedule, noise_seed=1))
    pool_spec = load_spec(SPECS / "dynapse1_ei_pool.yaml")
    pool = compile_placement(pool_spec, board).placement
    chip = Chip(pool, mismatch_seed=2)
    cue = cue_trains(pool, pool_spec.name, 0.0, 0.0, 0.72)
    first = HostSchedule(k_steps=[(0.72, 4)], trains=cue)
    yield "ei_pool_k4", _events(chip.run(1.5, first, noise_seed=3))
    second = HostSchedule(k_steps=[(0.72, -8), (1.2, 2)], trains=cue, resets=[(1.3, 1.4, ((0, 0),))])
    for b, run in enumerate(chip.run_batch(1.5, [first, second], [None, 7], [3, 4])):
        yield f"ei_pool_batch{b}", _events(run)
