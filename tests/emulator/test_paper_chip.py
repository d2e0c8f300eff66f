"""The paper group's working chip configuration (tests/paper_chip.py: their network and their
biases verbatim) on the emulator: the check of the bias model against silicon.

The board's weight factor was fitted on mismatch seeds 1-5 to one number the group printed (the
cue phase's 53-59 events); these tests use seeds 6-10."""
from __future__ import annotations

import json

import numpy as np
import pytest
from paper_chip import CUE_S, DATA, cue_events, cued_run, paper_chip_document, paper_chip_placement

from ringc.backends.dynapse1 import check_placement

HELD_OUT_SEEDS = (6, 7, 8, 9, 10)
CUE_START_S = 1.0
CHIP_CUE_EVENTS = (53, 59)                               # events in the 2 s from cue onset, 40 + 4 neurons


def run(seed: int, duration_s: float):
    return cued_run(paper_chip_placement(), seed, duration_s, CUE_START_S)


def test_the_cue_evokes_as_many_events_as_on_the_chip_on_held_out_seeds():
    """The group's chip: 53-59 events in the 2 s from cue onset; the median of 5 held-out chips
    within a factor 1.5 of that range, and nothing before the cue."""
    events = [cue_events(paper_chip_placement(), seed, start_s=CUE_START_S) for seed in HELD_OUT_SEEDS]
    assert CHIP_CUE_EVENTS[0] / 1.5 <= np.median(events) <= CHIP_CUE_EVENTS[1] * 1.5, events
    before = [int(np.sum(run(seed, CUE_START_S).time_s < CUE_START_S)) for seed in HELD_OUT_SEEDS]
    assert before == [0] * len(HELD_OUT_SEEDS)


def test_the_bundled_placement_file_is_the_builders_and_passes_the_design_rules():
    assert json.loads((DATA / "placement.json").read_text()) == paper_chip_document()
    assert check_placement(paper_chip_placement()) == []


@pytest.mark.long
@pytest.mark.xfail(strict=True, reason="missed goal (README, DYNAP-SE1 emulator): with one factor for the four "
                   "weight biases the group's GABA_B (TAU (5,37), W (5,41)) has Iw < Itau, so inhibition is inert "
                   "and the ring is bistable, silent or all on")
def test_the_cued_bump_holds_5_s_at_1_to_30_hz_on_each_held_out_chip():
    for seed in HELD_OUT_SEEDS:
        r = run(seed, CUE_START_S + CUE_S + 6.0)
        late = r.time_s >= CUE_START_S + CUE_S + 1.0                 # 5 s, from 1 s after the cue
        rates = np.bincount(r.neuron_index[late], minlength=44)[:40] / 5.0
        by_population = rates.reshape(10, 4).mean(axis=1)
        bump = by_population >= 0.5 * by_population.max() if by_population.max() > 0 else np.zeros(10, bool)
        assert bump.any() and bump.sum() <= 5                        # a bump, not the whole ring
        assert 1.0 <= by_population[bump].mean() <= 30.0


@pytest.mark.long
def test_the_groups_wiring_with_ringcs_biases_holds_a_localised_bump_on_held_out_chips():
    """specs/dynapse1_ei_pool.yaml (layout ei_pool, biases derived from its weights; tuned on chip
    100): a cue at any of 3 populations leaves a bump of at most 5 of 10 populations above half its
    peak, at 1-100 Hz per bump neuron, that stays in one place for 4 s without velocity (chips 1-3)."""
    from helpers import SPECS

    from ringc.backends.dynapse1 import compile_placement, load_board
    from ringc.backends.dynapse1.experiments.protocols import ChipSession
    from ringc.spec import load_spec

    placement = compile_placement(load_spec(SPECS / "dynapse1_ei_pool.yaml"), load_board()).placement
    for seed in (1, 2, 3):
        session = ChipSession(placement, mismatch_seed=seed)
        for q in (0, 3, 7):
            run, trace = session.run(6.0, q, seed=seed)
            late = trace.time_s >= 1.0
            counts = trace.counts[late].sum(axis=0)
            bump = counts >= 0.5 * counts.max()
            assert counts.max() > 0 and bump.sum() <= 5, (seed, q, counts)
            per_neuron_hz = counts[bump].mean() / session.record["neurons_per_population"] / 5.0
            assert 1.0 <= per_neuron_hz <= 100.0, (seed, q, per_neuron_hz)
            # it stays where it settles (frozen mismatch may move it from the cue first: README)
            angles = trace.angle_rad[late & (trace.time_s >= 2.0)]
            spread = np.degrees(np.sqrt(-2 * np.log(np.abs(np.nanmean(np.exp(1j * angles))))))
            assert spread <= 36.0, (seed, q, spread)              # within one population's spacing
