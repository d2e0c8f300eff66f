"""The bias model (targets/dynapse1.yaml `bias_factors`) against what the INI how-to says real
DYNAP-SE1 settings do (BernardMaacaron/JointAttractorNets @66c2b05d,
dynap-se1/dynapse-biases-howtosetup.md; its tuples are (fine, coarse), written here as samna's
(coarse, fine)). Several factors were chosen from these very statements (the board file says
which), so these tests check the chain bias -> current -> emulated behaviour, not the factors'
independence; the how-to's own numbers are the tolerance."""
from __future__ import annotations

import math

import numpy as np
import pytest
from paper_chip import authors_biases, paper_chip_document

from ringc.backends.dynapse1 import Placement, load_board
from ringc.backends.dynapse1.emulator.params import params_at
from ringc.backends.dynapse1.emulator.probe import probe
from ringc.backends.dynapse1.hardware.board import Mismatch

BOARD = load_board()
RING = authors_biases()["ring_core"]
SYN = {"AMPA": 0, "NMDA": 1, "GABA_A": 2, "GABA_B": 3}


def tau_ms(biases: dict, synapse: str | None = None) -> float:
    """The time constant the bias model gives (no mismatch): the soma's, or one synapse's."""
    p = params_at(BOARD, [(0, 1, 10)], [biases], seed=0, mismatch=0.0)
    if synapse is None:
        return 1e3 * float(p.tau_mem_s[0])
    return -1e3 * p.dt_s / math.log(float(p.syn_decay[SYN[synapse], 0]))


def with_biases(**changes) -> dict:
    return {**RING, **{name: list(value) for name, value in changes.items()}}


def one_core_placement(biases: dict) -> Placement:
    """The paper group's placement with its ring core's biases replaced (the probe runs them)."""
    document = paper_chip_document(BOARD)
    document["cores"] = [{"chip": 0, "core": 1, "bias_group": "ring", "biases": biases}]
    document["neurons"] = [r for r in document["neurons"] if r["core"] == 1]
    return Placement(document, BOARD)


def test_tau_255_7_silences_neurons_that_fire_at_a_medium_tau():
    """How-to l.19-20, l.63: TAU1 = (255, 7) switches a neuron off, one that fires at a medium TAU1
    (l.29) under the same DC, on every mismatched neuron. (The how-to's own test DC (200, 3), l.30,
    is 5 nA in this model, above the silenced leak: the board file says why that line is not met.)"""
    dc = (2, 200)
    silenced = probe(one_core_placement(with_biases(IF_TAU1_N=(7, 255))), 1, duration_s=1.0, dc=dc)
    medium = probe(one_core_placement(with_biases(IF_TAU1_N=(4, 128))), 1, duration_s=1.0, dc=dc)
    assert max(n["rate_hz"] for n in silenced.neurons) == 0
    assert np.median([n["rate_hz"] for n in medium.neurons]) > 10


def test_neuron_time_constant_is_about_40_ms_at_a_medium_value():
    """How-to l.27-29: about 40 ms at a medium IF_TAU1_N: coarse 4, fine 100-160 gives 20-80 ms."""
    for fine in (100, 128, 160):
        assert 20 <= tau_ms(with_biases(IF_TAU1_N=(4, fine))) <= 80


@pytest.mark.parametrize("synapse,tau_bias", [("NMDA", "NPDPIE_TAU_S_P"), ("GABA_B", "NPDPII_TAU_S_P")])
def test_slow_synapses_reach_about_100_ms_at_coarse_0_to_3(synapse, tau_bias):
    """How-to l.44-46: small TAU values give long time constants; slow synapses at coarse 0-3,
    about 100 ms. Every coarse 0-3 setting is slower than 80 ms, and coarse 3 spans 100 ms."""
    taus = {(c, f): tau_ms(with_biases(**{tau_bias: (c, f)}), synapse) for c in range(4) for f in (1, 64, 128, 255)}
    assert min(taus.values()) >= 80
    assert taus[3, 255] <= 100 <= taus[3, 64]
    assert all(taus[c, 64] > taus[c + 1, 64] for c in range(3))      # larger coarse: more current, shorter tau


def test_fast_synapse_reaches_about_10_ms():
    """How-to l.46: the fast synapse around 10 ms: the strongest coarse-4 AMPA setting gives 5-20 ms."""
    assert 5 <= tau_ms(with_biases(NPDPIE_TAU_F_P=(4, 255)), "AMPA") <= 20


@pytest.mark.long
def test_stock_refractory_bias_caps_the_rate_at_200_to_300_hz():
    """How-to l.37-38: with a large DC the refractory bias sets the maximum rate, 200-300 Hz; the stock
    IF_RFR_N (4, 128) of every samna example and of the paper group's cores, at IF_DC_P (7, 255)."""
    result = probe(one_core_placement(with_biases(IF_TAU1_N=(4, 128), IF_RFR_N=(4, 128))), 1, duration_s=0.6,
                   dc=(7, 255))
    rates = np.array([n["rate_hz"] for n in result.neurons])
    assert 200 <= np.median(rates) <= 300


def test_the_paper_groups_biases_fire_nothing_without_input():
    """How-to l.6: no spontaneous firing in the absence of input: the paper group's ring and pool cores,
    no DC, analog noise on; at least 95 % of the 512 mismatched neurons below 1 Hz, on 5 chips."""
    for seed in range(1, 6):
        rates = [n["rate_hz"] for n in probe(Placement(paper_chip_document(BOARD), BOARD), seed, duration_s=2.0).neurons]
        assert np.mean(np.array(rates) < 1.0) >= 0.95


def test_a_mismatch_family_at_cv_0_leaves_its_currents_unspread():
    board = BOARD.model_copy(update={"mismatch": Mismatch(synapse_tau=0.0)})
    addresses = [(0, 1, n) for n in range(256)]
    p = params_at(board, addresses, [RING] * 256, seed=2)
    assert np.ptp(p.syn_decay[SYN["NMDA"]]) == 0          # every tau current equal
    assert np.std(p.syn_igain[SYN["NMDA"]]) > 0           # the gain family keeps its 0.2
    assert np.std(p.itau_mem) / np.mean(p.itau_mem) == pytest.approx(0.2, abs=0.03)
