"""Every published DYNAP-SE1 measurement or statement about silicon that ringc knows, each with its
source and the test that the bundled board (targets/dynapse1.yaml) reproduces it, in one list.

Sources (short keys of ../shared/reference/dynapse1-facts.md): HOWTO = the INI how-to
(BernardMaacaron/JointAttractorNets @66c2b05d dynap-se1/dynapse-biases-howtosetup.md, "l.N" its
lines); NOTEBOOK = the paper group's Int_Dynapse_RA_Velocity.ipynb (printed counts) and the paper
(shared/paper); RP-SE1 = Rockpool's SE1 bias generator (synsense/rockpool devices/dynapse/biasgen.py);
D1CONST = INI's dynapse1constants (LINEAR_BIAS_MAX); PARAMS-INI = the samna example bias sets.
A fact the board does not reproduce is listed as such, with a strict xfail test: it must fail for
as long as the listing says so."""
from __future__ import annotations

import importlib.util
import sys
from dataclasses import dataclass

import numpy as np
import pytest
from helpers import ROOT
from test_bias_model import BOARD, one_core_placement, with_biases

from ringc.backends.dynapse1.emulator.probe import probe


@dataclass(frozen=True)
class Fact:
    statement: str
    source: str
    test: str                 # FILE::FUNCTION, FILE below tests/
    reproduced: bool = True


FACTS = (
    Fact("a neuron's time constant is about 40 ms at a medium IF_TAU1_N", "HOWTO l.27-29",
         "targets/dynapse1/test_bias_model.py::test_neuron_time_constant_is_about_40_ms_at_a_medium_value"),
    Fact("slow synapses (NMDA, GABA_B) reach about 100 ms at TAU coarse 0-3", "HOWTO l.44-46",
         "targets/dynapse1/test_bias_model.py::test_slow_synapses_reach_about_100_ms_at_coarse_0_to_3"),
    Fact("the fast synapse reaches about 10 ms", "HOWTO l.46",
         "targets/dynapse1/test_bias_model.py::test_fast_synapse_reaches_about_10_ms"),
    Fact("the stock refractory bias (4, 128) caps the rate at 200-300 Hz", "HOWTO l.37-38, PARAMS-INI",
         "targets/dynapse1/test_bias_model.py::test_stock_refractory_bias_caps_the_rate_at_200_to_300_hz"),
    Fact("IF_TAU1_N (7, 255) switches a neuron off", "HOWTO l.19-20, l.63",
         "targets/dynapse1/test_bias_model.py::test_tau_255_7_silences_neurons_that_fire_at_a_medium_tau"),
    Fact("no spontaneous firing without input (the group's biases)", "HOWTO l.6, NOTEBOOK",
         "targets/dynapse1/test_bias_model.py::test_the_paper_groups_biases_fire_nothing_without_input"),
    Fact("IF_DC_P (3, 200) is subthreshold", "HOWTO l.30",
         "targets/dynapse1/test_silicon_facts.py::test_howto_dc_3_200_is_subthreshold", reproduced=False),
    Fact("the samna 'DC on' set (IF_DC_P (2, 150)) makes neurons fire", "PARAMS-INI",
         "targets/dynapse1/test_silicon_facts.py::test_the_samna_dc_on_set_makes_neurons_fire"),
    Fact("coarse 0-7 give at most 15 pA, 105 pA, 820 pA, 6.5 nA, 50 nA, 400 nA, 3.2 uA, 24 uA (7 the largest)",
         "RP-SE1, D1CONST LINEAR_BIAS_MAX 24e8 = 24 uA x 1e14",
         "targets/dynapse1/test_silicon_facts.py::test_the_coarse_current_table_is_rockpools_and_d1consts"),
    Fact("a 500 Hz FPGA cue onto one population evokes 53-59 events in 2 s (their network and biases)",
         "NOTEBOOK (printed counts); the weight factor was fitted to it, so this is a fit, not a check",
         "emulator/test_paper_chip.py::test_the_cue_evokes_as_many_events_as_on_the_chip_on_held_out_seeds"),
    Fact("their chip holds the cued bump at about 1 Hz and moves it 2.0-26.3 deg/s at k = 1..8", "NOTEBOOK, paper",
         "emulator/test_paper_chip.py::test_the_cued_bump_holds_5_s_at_1_to_30_hz_on_each_held_out_chip", reproduced=False),
)


def _test_function(fact: Fact):
    file, function = fact.test.split("::")
    path = ROOT / "tests" / file
    spec = importlib.util.spec_from_file_location(f"facts_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # a dataclass in it looks its module up there
    spec.loader.exec_module(module)
    return getattr(module, function)


def test_every_fact_names_a_test_and_says_whether_the_board_reproduces_it():
    """The listing cannot drift from the tests: each named test exists; one listed as not reproduced
    is a strict xfail (it fails while it says so), one listed as reproduced is not an xfail."""
    for fact in FACTS:
        function = _test_function(fact)
        marks = [m for m in getattr(function, "pytestmark", []) if m.name == "xfail"]
        assert bool(marks) == (not fact.reproduced), fact
        assert all(m.kwargs.get("strict") for m in marks), fact


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="not reproduced: IF_DC_P keeps factor 1 (Rockpool, "
                   "the samna 'DC on' set), under which (3, 200) is 5 nA, far above a neuron's onset "
                   "(targets/dynapse1.yaml says why)")
def test_howto_dc_3_200_is_subthreshold():
    """HOWTO l.30: IF_DC_P (200, 3) (fine, coarse) is subthreshold: no neuron fires at the medium leak."""
    result = probe(one_core_placement(with_biases(IF_TAU1_N=(4, 128))), 1, duration_s=0.5, dc=(3, 200))
    assert max(n["rate_hz"] for n in result.neurons) == 0


def test_the_samna_dc_on_set_makes_neurons_fire():
    """PARAMS-INI 'DC on': IF_DC_P (2, 150) with the example set's leak IF_TAU1_N (4, 80) is meant to make
    neurons fire: most of a mismatched core fires."""
    result = probe(one_core_placement(with_biases(IF_TAU1_N=(4, 80))), 1, duration_s=0.5, dc=(2, 150))
    assert np.mean([n["rate_hz"] > 1.0 for n in result.neurons]) > 0.5


def test_the_coarse_current_table_is_rockpools_and_d1consts():
    assert BOARD.coarse_max_current_A == [1.5e-11, 1.05e-10, 8.2e-10, 6.5e-09, 5.0e-08, 4.0e-07, 3.2e-06, 2.4e-05]
    assert BOARD.coarse_max_current_A[-1] * 1e14 == pytest.approx(24e8)       # D1CONST LINEAR_BIAS_MAX
    assert BOARD.coarse_convention == "samna_7_is_max"
