"""The statistical golden test (issue 29): the emulator's behaviour on fixed cases (the ring's rate,
its neurons' ISI CV, the bump's drift without velocity and its speed at k = 8, for the sign ring40
and the ei_pool ring with NMDA gating and its pool) stays within the spread of the reference's 12
noise seeds (tests/data/emulator/behaviour_reference.json), measured here on 6 other noise seeds.
It replaces the exact-spike golden test: the step loop may change its arithmetic (a faster exp,
other noise streams, float32) where the independent ODE tests (test_emulator_dpi.py) and this
behaviour allow. A deliberately broken kernel (a DC 5 % off, synapses 15 % weaker) fails it."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from behaviour_runs import CASES, case_session, case_statistics, outside_spread

import ringc.backends.dynapse1.emulator.chip as chip_module
from ringc.backends.dynapse1.emulator import kernel

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "emulator" / "behaviour_reference.json"
HELD_OUT_SEEDS = range(100, 106)


@pytest.fixture(scope="module")
def reference():
    return json.loads(REFERENCE.read_text())["cases"]


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_emulator_behaves_as_the_reference_within_its_spread(reference, name):
    measured = case_statistics(name, HELD_OUT_SEEDS)
    assert measured["rate_hz"] and min(measured["rate_hz"]) > 1.0, "the case must be active to mean something"
    assert outside_spread(reference[name], measured) == []


def _broken(row_of: str, index: int, factor: float):
    """run_segment with one row of the packed parameters scaled: an arithmetic change in the kernel
    of that size (the step loop is compiled; its inputs are what a change in it would alter)."""
    original = kernel.run_segment

    def run_segment(n_steps, first_step, dt, noise, noise_A, soma, isyn, queued, counters, neuron, synapse,
                    constants, deliveries, inputs, outputs, n_out):
        neuron, synapse = neuron.copy(), synapse.copy()
        (neuron if row_of == "neuron" else synapse)[index] *= factor
        return original(n_steps, first_step, dt, noise, noise_A, soma, isyn, queued, counters,
                        np.ascontiguousarray(neuron), np.ascontiguousarray(synapse), constants, deliveries, inputs,
                        outputs, n_out)

    return run_segment


@pytest.mark.parametrize("row_of, index, factor", [("neuron", kernel.IDC, 1.05), ("synapse", kernel.W_RATIO, 0.85)])
def test_a_broken_kernel_falls_outside_the_spread(reference, monkeypatch, row_of, index, factor):
    monkeypatch.setattr(chip_module, "run_segment", _broken(row_of, index, factor))
    failures = [f for name in CASES for f in outside_spread(reference[name],
                                                             case_statistics(name, HELD_OUT_SEEDS, case_session(name)))]
    assert failures, f"a kernel with {row_of} row {index} x {factor} passed as the reference"
