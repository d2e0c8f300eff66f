"""The velocity sweep through the host interface (host.py), so `ringc trim` calibrates speed(k) the
same way on the emulator and on a board: per k, cued population and repetition, the placement with
its FPGA cue moved to that population (cue.cue_generators_at) is applied and recorded for the sweep's
length with k(t) = 0 until 2 s, k until SWEEP_FIT_S[1], 0 after (the host rewrites the velocity CAM
slots: samna's set_velocity on a board); the bump's speed is the line fit to its unwrapped PVA trace
over SWEEP_FIT_S, as protocols.sweep_measure does with the emulator's batched runs. Returns what
sweep_measure returns, so protocols.sweep_summary and runs.calibrate's table and checks apply.

Differences from `ringc calibrate` (ChipSession): the cue is the placement's own FPGA cue (the one a
board plays), not the emulator session's LIF-relay trains; on the emulator host the records run on
every core (record_each), on a board one after another (SWEEP_RUN_S each)."""
from __future__ import annotations

import math

from ....analysis.populations import angular_speed
from ..hardware.placement import Placement
from .board_decode import ring_trace
from .cue import cue_generators_at
from .host import ChipHost, record_each
from .protocols import SWEEP_FIT_S, SWEEP_RUN_S, bump_lost_at


def cued_configuration(placement: Placement, ring: str, population: int) -> Placement:
    """The placement with its cue moved to one population's angle."""
    angle = float(placement.ring(ring)["population_angle_deg"][population])
    document = placement.document_copy()
    document["spike_generators"] = cue_generators_at(placement, ring, angle)
    return Placement(document, placement.board)


def sweep_through_host(host: ChipHost, placement: Placement, ring: str, ks, populations: list[int],
                       repetitions: int, progress=None) -> tuple[dict[int, list[float]], dict[int, list[dict]]]:
    """(speeds in deg/s per k, nan where the bump was not there to measure; the runs that lost the
    bump per k: {"population", "lost_at_s"}), as protocols.sweep_measure."""
    jobs = [(k, q) for k in ks for q in populations for _ in range(repetitions)]
    configurations = {q: cued_configuration(placement, ring, q) for q in populations}
    recordings = record_each(host, [configurations[q] for _, q in jobs], SWEEP_RUN_S, progress,
                             [[(2.0, k), (SWEEP_FIT_S[1], 0)] for k, _ in jobs])
    speeds, lost = {k: [] for k in ks}, {k: [] for k in ks}
    for (k, q), events in zip(jobs, recordings):
        trace = ring_trace(placement, events, ring, SWEEP_RUN_S)
        speeds[k].append(math.degrees(angular_speed(trace, *SWEEP_FIT_S)))
        at = bump_lost_at(trace, SWEEP_RUN_S)
        if at is not None:
            lost[k].append({"population": q, "lost_at_s": round(at, 3)})
    return speeds, lost
