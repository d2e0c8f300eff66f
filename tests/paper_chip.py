"""The paper group's working DYNAP-SE1 network as a ringc placement: a reference
configuration known to hold a bump on silicon, to check the emulator against.

Read from github BernardMaacaron/JointAttractorNets (facts only, no code): the network of
Int_Dynapse_RA_Velocity.ipynb (set-up cell, 10 x 4 ring) and the biases of
params_all_cores.py (tests/data/paper_chip/biases.yaml, verbatim with their lines).
- Ring: chip 0 core 1, neuron ids 48-92 without the ones the notebook lists as broken
  (51, 71, 80, 88, 91), 4 per population in order. Inhibitory pool: chip 0 core 2, 4-7.
- Per ring neuron (56 CAM entries): AMPA x1 from each FPGA cue generator of its population
  (ids 2-11, one per population); AMPA x1 from each other neuron of its population; NMDA x2
  from every neuron of populations +-1 and x1 from +-2; GABA_B x2 from every neuron of
  populations +4, +5, +6 (the notebook adds +-4, +-5, +-6, which coincide in pairs on a ring of
  10); GABA_B x1 from each pool neuron. Per pool neuron: NMDA x1 from all 40 ring neurons.
- No DC input (IF_DC_P 0 on both cores): the bump is sustained by excitation.
- Velocity (host-written NMDA from the population behind, slots 56-63): rank r adds, for the
  post neuron q of population i, pre neuron (q - (r - 1)) mod 4 of population i - 1 (k = 1
  one-to-one, 2-3 shifted copies, 4 all-to-all, 5-8 all-to-all plus 1-4 repeats), as in the
  notebook's patterns; direction -1 mirrors it from population i + 1 in the same slots.

`python tests/paper_chip.py` writes tests/data/paper_chip/placement.json (the board embedded);
a test checks that file equals what this module builds with the bundled board.
`python tests/paper_chip.py --fit-weights` repeats the fit of the board's weight factor: the
events of the 2 s from the onset of the group's cue (500 Hz, 0.72 s, one population; their chip
printed 53-59) on mismatch seeds 1-5, for a grid of factors."""
from __future__ import annotations

import json
from pathlib import Path

import yaml

from ringc.backends.dynapse1 import Placement, load_board

DATA = Path(__file__).resolve().parent / "data" / "paper_chip"
BROKEN = {51, 71, 80, 88, 91}
RING_IDS = [n for n in range(48, 93) if n not in BROKEN]
POOL_IDS = [4, 5, 6, 7]
GENERATOR_IDS = list(range(2, 12))
POPULATIONS, PER_POPULATION = 10, 4
RING_CORE, POOL_CORE = 1, 2
VELOCITY_SLOTS = 8
IDLE_TAG = 1023            # core 3 neuron 255: sent by nothing on this board


def authors_biases() -> dict[str, dict[str, list[int]]]:
    return yaml.safe_load((DATA / "biases.yaml").read_text())


def population_ids(p: int) -> list[int]:
    return RING_IDS[PER_POPULATION * (p % POPULATIONS):PER_POPULATION * (p % POPULATIONS + 1)]


def _tag(core: int, neuron: int) -> int:
    return core * 256 + neuron


def paper_chip_document(board=None) -> dict:
    board = board or load_board()
    biases = authors_biases()
    neurons, connections, velocity = [], [], []

    def connect(pre, post, syn, count, cam):
        cam.extend([{"tag": _tag(pre[1], pre[2]) if isinstance(pre, tuple) else int(pre.split(":")[1]),
                     "syn": syn}] * count)
        connections.append({"pre": list(pre) if isinstance(pre, tuple) else pre, "post": list(post), "syn": syn,
                            "count": count})

    for p in range(POPULATIONS):
        for q, nid in enumerate(population_ids(p)):
            post, cam = (0, RING_CORE, nid), []
            connect(f"gen:{GENERATOR_IDS[p]}", post, "AMPA", 1, cam)
            for other in population_ids(p):
                if other != nid:
                    connect((0, RING_CORE, other), post, "AMPA", 1, cam)
            for offset, count in ((-2, 1), (-1, 2), (1, 2), (2, 1)):
                for pre in population_ids(p + offset):
                    connect((0, RING_CORE, pre), post, "NMDA", count, cam)
            for offset in (4, 5, 6):
                for pre in population_ids(p + offset):
                    connect((0, RING_CORE, pre), post, "GABA_B", 2, cam)
            for pre in POOL_IDS:
                connect((0, POOL_CORE, pre), post, "GABA_B", 1, cam)
            first_slot = len(cam)
            cam.extend([{"tag": IDLE_TAG, "syn": "NMDA"}] * VELOCITY_SLOTS)
            for direction in (1, -1):
                behind = population_ids(p - direction)
                for rank in range(1, VELOCITY_SLOTS + 1):
                    pre = behind[(q - (rank - 1)) % PER_POPULATION]
                    velocity.append({"neuron": list(post), "cam_slot": first_slot + rank - 1,
                                     "tag": _tag(RING_CORE, pre), "pre": [0, RING_CORE, pre], "syn": "NMDA",
                                     "direction": direction, "rank": rank})
            neurons.append({"chip": 0, "core": RING_CORE, "neuron": nid, "role": "ring", "ring": "paper_chip",
                            "population": p, "angle_deg": 36.0 * p, "bias_group": "ring", "cam": cam,
                            "sram": [{"target_chip": 0, "core_mask": (1 << RING_CORE) | (1 << POOL_CORE),
                                      "virtual_core": RING_CORE, "sx": 0, "dx": 0, "sy": 0, "dy": 0}]})
    for nid in POOL_IDS:
        post, cam = (0, POOL_CORE, nid), []
        for pre in RING_IDS:
            connect((0, RING_CORE, pre), post, "NMDA", 1, cam)
        neurons.append({"chip": 0, "core": POOL_CORE, "neuron": nid, "role": "inhibitory", "ring": "paper_chip",
                        "population": None, "angle_deg": None, "bias_group": "pool", "cam": cam,
                        "sram": [{"target_chip": 0, "core_mask": 1 << RING_CORE, "virtual_core": POOL_CORE,
                                  "sx": 0, "dx": 0, "sy": 0, "dy": 0}]})
    generators = [{"id": g, "tag": g, "target_chip": 0, "core_mask": 1 << RING_CORE, "role": "cue",
                   "ring": "paper_chip", "population": p, "schedule": None} for p, g in enumerate(GENERATOR_IDS)]
    ring = {"name": "paper_chip", "populations": POPULATIONS, "neurons_per_population": PER_POPULATION,
            "population_angle_deg": [36.0 * p for p in range(POPULATIONS)], "excitatory_synapse": "NMDA",
            "inhibitory_synapse": "GABA_B", "velocity_synapse": "NMDA", "velocity_max_connections": VELOCITY_SLOTS,
            "cue_synapse": "AMPA", "cue_cam_slots": 1, "cue_angle_deg": 0.0, "cue_peak_rate_hz": 500.0,
            "cue_width_deg": 18.0, "cue_duration_s": 0.72, "unit_weight": 1.0, "layout": "ei_pool",
            "source": biases["source"]}
    cores = [{"chip": 0, "core": RING_CORE, "bias_group": "ring", "biases": biases["ring_core"]},
             {"chip": 0, "core": POOL_CORE, "bias_group": "pool", "biases": biases["inhibitory_core"]}]
    return {"format": "ringc.dynapse1.placement", "version": 1, "spec": "paper_chip",
            "target": board.record(), "rings": [ring], "neurons": neurons, "cores": cores,
            "spike_generators": generators, "velocity": {"connections": velocity}, "connections": connections,
            "unplaced": []}


def paper_chip_placement(board=None) -> Placement:
    board = board or load_board()
    return Placement(paper_chip_document(board), board)


WEIGHT_BIASES = ("PS_WEIGHT_EXC_F_N", "PS_WEIGHT_EXC_S_N", "PS_WEIGHT_INH_F_N", "PS_WEIGHT_INH_S_N")


CUE_S, CUE_RATE_HZ = 0.72, 500.0      # the group's cue: ~500 Hz for 0.72 s (notebook: 334 spikes), one population


def cued_run(placement: Placement, seed: int, duration_s: float, start_s: float = 1.0, population: int = 3):
    """The group's cue onto one population from start_s, on the chip of mismatch seed `seed`."""
    import numpy as np

    from ringc.backends.dynapse1.emulator import Chip, HostSchedule, Train

    cue = Train(GENERATOR_IDS[population], np.arange(start_s, start_s + CUE_S, 1 / CUE_RATE_HZ))
    return Chip(placement, mismatch_seed=seed).run(duration_s, HostSchedule(trains=[cue]), noise_seed=seed)


def cue_events(placement: Placement, seed: int, start_s: float = 1.0) -> int:
    """Events of the 2 s from the onset of the group's cue."""
    import numpy as np

    return int(np.sum(cued_run(placement, seed, start_s + 2.0, start_s).time_s >= start_s))


def fit_weights(grid=(2.5e-4, 3e-4, 3.5e-4, 3.75e-4, 4e-4, 5e-4), seeds=range(1, 6)) -> None:
    import numpy as np

    board = load_board()
    for factor in grid:
        trial = board.model_copy(update={"bias_factors": {**board.bias_factors, **{b: factor for b in WEIGHT_BIASES}}})
        events = [cue_events(paper_chip_placement(trial), seed) for seed in seeds]
        print(f"weight factor {factor:.3g}: events {events}, median {np.median(events):g} (chip: 53-59)")


if __name__ == "__main__":
    import sys

    if "--fit-weights" in sys.argv:
        fit_weights()
    else:
        (DATA / "placement.json").write_text(json.dumps(paper_chip_document(), indent=1) + "\n")
        print(f"wrote {DATA / 'placement.json'}")
