"""The placement's FPGA cue moved to another angle: the same generators and schedule, the Gaussian
rates recentred (plan.cue_rates, the compiler's rule). What `ringc live --cue-angle` preloads and
what a calibration through the host interface cues each population with."""
from __future__ import annotations

import math

import numpy as np

from ..plan import cue_rates


def moved_schedule(generator: dict, rate_hz: float, peak_hz: float, tick_s: float, isi_max_ticks: int) -> dict:
    """A cue generator's schedule at another rate, by the compiler's rule (route._cue_generators):
    a rate below 1% of the peak or the FPGA's slowest ISI stays silent."""
    if rate_hz < max(0.01 * peak_hz, 1.0 / (isi_max_ticks * tick_s)):
        rate_hz = 0.0
    ticks = int(round(1.0 / (rate_hz * tick_s))) if rate_hz > 0 else 0
    return {**generator, "schedule": {**generator["schedule"], "rate_hz": round(rate_hz, 6), "isi_ticks": ticks}}


def ring_cue_generators(placement, ring: str) -> list[dict]:
    """The ring's cue generators that play a schedule (an idle one is not moved)."""
    return [g for g in placement.spike_generators if g.get("role") == "cue" and g.get("ring") == ring
            and g.get("schedule") and g.get("population") is not None]


def cue_generators_at(placement, ring: str, angle_deg: float) -> list[dict]:
    """Every spike generator of the placement, the ring's cue ones recentred at angle_deg."""
    record = placement.ring(ring)
    fpga = placement.board.fpga
    peak = float(record["cue_peak_rate_hz"])
    rates = cue_rates(np.asarray(record["population_angle_deg"]), math.radians(angle_deg), peak,
                      math.radians(record["cue_width_deg"]))
    cue = ring_cue_generators(placement, ring)
    return [moved_schedule(g, float(rates[g["population"]]), peak, fpga.tick_s, fpga.isi_max_ticks) if g in cue else g
            for g in placement.spike_generators]
