"""Property tests over random specs that fit DYNAP-SE1: the DRC passes, the raw
CAM/SRAM tables deliver exactly the intended connections, and no table overflows."""
from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.drc import aliased_pairs, derived_connections
from ringc.spec import Spec

BOARD = load_board()
finite = dict(allow_nan=False, allow_infinity=False)
SYN_EXC, SYN_INH = ("AMPA", "NMDA"), ("GABA_A", "GABA_B")


@st.composite
def dynapse1_specs(draw, name="ring"):
    populations = draw(st.integers(3, 40))
    data = {
        "name": name,
        "kernel": {"g_inh": draw(st.floats(-40, 5, **finite)), "g_cos": draw(st.floats(-5, 40, **finite)),
                   "g_sin": draw(st.floats(-1, 1, **finite))},
        "cue": {"angle": f"{draw(st.floats(-360, 360, **finite))!r} deg"},
        "targets": {"dynapse1": {
            "populations": populations,
            "neurons_per_population": draw(st.integers(1, min(8, 1000 // populations))),
            "excitatory_synapse": draw(st.sampled_from(SYN_EXC)),
            "inhibitory_synapse": draw(st.sampled_from(SYN_INH)),
            "layout": draw(st.sampled_from(("sign", "local_global"))),
            "velocity": {"max_connections": draw(st.integers(0, 12)), "synapse": draw(st.sampled_from(SYN_EXC))},
            "cue": {"cam_slots": draw(st.integers(0, 4)), "synapse": draw(st.sampled_from(SYN_EXC))},
            "chips": draw(st.lists(st.sampled_from([0, 1, 2, 3]), min_size=1, max_size=4, unique=True)),
        }},
    }
    if draw(st.booleans()):
        half = draw(st.floats(30.0, 140.0, **finite))
        data["joint_limits"] = {"lower": f"{-half!r} deg", "upper": f"{half!r} deg",
                                "out_of_range": {"margin": f"{draw(st.floats(0.0, 179.0 - half, **finite))!r} deg"}}
    return Spec.model_validate(data)


def assert_sound(compiled):
    assert compiled.fits, [v.line() for v in compiled.errors]
    p = compiled.placement
    json.dumps(p.document, allow_nan=False)     # placement.json is strict JSON: no NaN, no inf
    assert aliased_pairs(p) == {}
    assert derived_connections(p, {}) == p.intended
    for r in p.neurons:
        assert len(r["cam"]) <= BOARD.cam_per_neuron
        assert len(r["sram"]) <= BOARD.usable_sram_per_neuron
    for ring in p.rings:   # W_sym is symmetric, so are its CAM counts
        for counts in (ring["kernel_quantization"]["exc_counts"], ring["kernel_quantization"]["inh_counts"]):
            assert counts[1:] == counts[1:][::-1]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dynapse1_specs())
def test_random_single_ring_fits_and_round_trips(spec):
    assert_sound(compile_placement(spec, BOARD))


@pytest.mark.long
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(dynapse1_specs(), min_size=2, max_size=4))
def test_several_rings_share_the_board_without_clashes(specs):
    specs = [s.model_copy(update={"name": f"ring{i}"}) for i, s in enumerate(specs)]
    compiled = compile_placement(specs, BOARD)
    if not compiled.fits:   # only a refusal for lack of room is acceptable
        assert {v.code for v in compiled.errors} == {"DRC100"}
        return
    assert_sound(compiled)
