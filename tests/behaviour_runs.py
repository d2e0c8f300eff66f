"""The emulator's behaviour on fixed cases, as statistics over noise seeds (issue 29): what the
statistical golden test compares (tests/emulator/test_emulator_behaviour.py) against the reference
stored in tests/data/emulator/behaviour_reference.json (tests/data/emulator/make_golden.py).

Exact spikes are not a requirement: a faster step loop may change its arithmetic (a faster exp,
other noise streams, float32) as long as what the chip *does* stays within the run-to-run spread.
Per case and noise seed: the ring's mean rate, the median ISI CV of its neurons, the bump's speed
over the velocity phase and the size of its drift over the free phase (deg/s, from the PVA trace;
the drift's direction depends on the seed)."""
from __future__ import annotations

import math

import numpy as np
from helpers import RING40_SPEC, SPECS

from ringc.analysis.populations import angular_speed
from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments.protocols import ChipSession
from ringc.spec import load_spec

# name -> (spec, mismatch seed, cue population, k steps, duration s, (free from, to), (moving from, to))
CASES = {
    "ring40_k8": (RING40_SPEC, 1, 2, [(2.0, 8)], 4.0, (1.2, 2.0), (2.5, 4.0)),
    "ei_pool_k8": (SPECS / "dynapse1_ei_pool.yaml", 2, 0, [(2.0, 8)], 4.0, (1.2, 2.0), (2.5, 4.0)),
}
STATISTICS = ("rate_hz", "isi_cv", "free_drift_deg_s", "moving_speed_deg_s")


def _isi_cv_median(run, ring_mask) -> float:
    cvs = []
    index, times = run.neuron_index, run.time_s
    for i in np.flatnonzero(ring_mask):
        t = times[index == i]
        if len(t) >= 4:
            isi = np.diff(t)
            cvs.append(float(np.std(isi) / np.mean(isi)))
    return float(np.median(cvs)) if cvs else 0.0


def case_session(name: str, mismatch_seed: int | None = None) -> ChipSession:
    spec, seed, *_ = CASES[name]
    placement = compile_placement(load_spec(spec), load_board()).placement
    return ChipSession(placement, seed if mismatch_seed is None else mismatch_seed)


def case_statistics(name: str, noise_seeds, session: ChipSession | None = None) -> dict[str, list[float]]:
    """Each statistic of case `name` for every noise seed (also the initial membranes' seed)."""
    _, _, cue, k_steps, duration, free, moving = CASES[name]
    session = session or case_session(name)
    ring = session.population >= 0
    out = {s: [] for s in STATISTICS}
    for seed in noise_seeds:
        run, trace = session.run(duration, cue, k_steps=k_steps, seed=int(seed))
        in_ring = ring[run.neuron_index]
        out["rate_hz"].append(float(in_ring.sum() / (ring.sum() * duration)))
        out["isi_cv"].append(_isi_cv_median(run, ring))
        out["free_drift_deg_s"].append(abs(math.degrees(angular_speed(trace, *free))))
        out["moving_speed_deg_s"].append(math.degrees(angular_speed(trace, *moving)))
    return out


def outside_spread(reference: dict, measured: dict, sigmas: float = 4.0) -> list[str]:
    """The statistics whose mean over the measured seeds differs from the reference mean by more than
    `sigmas` standard errors of the difference (each side's SD / sqrt(its seeds)), with a floor of 2 %
    of the reference mean's magnitude (a statistic with no spread, e.g. a speed of exactly 0)."""
    out = []
    for name, values in measured.items():
        ref = np.asarray(reference[name]["values"], dtype=float)
        got = np.asarray(values, dtype=float)
        se = math.sqrt(np.var(ref, ddof=1) / len(ref) + np.var(got, ddof=1) / len(got))
        limit = sigmas * se + 0.02 * abs(float(np.mean(ref))) + 1e-9
        if abs(float(np.mean(got)) - float(np.mean(ref))) > limit:
            out.append(f"{name}: {np.mean(got):.4g} (seeds {len(got)}) against {np.mean(ref):.4g} +- {limit:.3g}")
    return out
