"""The Brian2 twin of a placement (experiments/twin.py): the chip's synapses as ideal LIF."""
from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import RING40_SPEC

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments.twin import twin_session
from ringc.backends.dynapse1.hardware.placement import Placement
from ringc.spec import load_spec

BOARD = load_board()


def test_a_neuron_without_synapses_fires_at_the_lif_rate_of_its_drive():
    """tau_m dv/dt = -v + I, threshold 1, reset 0, refractory t_ref: rate 1 / (t_ref + tau_m ln(I / (I - 1)))
    (written here from the LIF equation); the ring40 placement with every synapse removed."""
    spec = load_spec(RING40_SPEC)
    placement = compile_placement(spec, BOARD).placement
    document = placement.document_copy()
    document["connections"], document["velocity"]["connections"] = [], []
    twin = twin_session(spec, Placement(document, BOARD))
    run, _ = twin.run(2.0, 0, cue_s=0.1, seed=3)
    late = run.time_s >= 1.0
    rates = np.bincount(run.neuron_index[late], minlength=40) / 1.0
    drive, tau, t_ref = 2.5, spec.ring.neuron.tau_m, spec.ring.neuron.refractory
    expected = 1.0 / (t_ref + tau * math.log(drive / (drive - 1.0)))
    assert rates == pytest.approx(np.full(40, expected), abs=1.5)       # a spike more or less in 1 s


@pytest.mark.long
def test_the_twin_of_the_papers_mapping_holds_its_bump_and_moves_it_both_ways_at_full_k():
    """ring40 (DC drive + GABA_B): still without velocity connections, moving forward at k = K and
    backward at k = -K, as on the emulated chip (README: the onset is the network's, not the DPI's)."""
    from ringc.analysis.populations import angular_speed

    spec = load_spec(RING40_SPEC)
    twin = twin_session(spec, compile_placement(spec, BOARD).placement)
    ks = (0, twin.max_k, -twin.max_k)
    runs = twin.run_many(6.0, [(3, [(2.0, k)], 1) for k in ks])
    speeds = [math.degrees(angular_speed(trace, 2.5, 6.0)) for _, trace in runs]
    still = runs[0][1].counts[50:].sum(axis=0)
    assert abs(speeds[0]) < 1.0 and (still > 0.5 * still.max()).sum() <= 3
    assert speeds[1] > 100.0 and speeds[2] < -100.0


def test_a_twin_of_a_spec_without_lif_weights_is_refused_before_any_run(capsys):
    from helpers import SPECS

    from ringc.cli import main

    assert main(["run", str(SPECS / "dynapse1_paper_chip.yaml"), "--target", "dynapse1", "--protocol",
                 "translation", "--compare"]) == 2
    captured = capsys.readouterr()
    assert "needs targets.dynapse1.weights for AMPA, GABA_B, NMDA" in captured.err
    assert "translation:" not in captured.out                 # the emulator did not run first
