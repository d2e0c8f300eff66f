"""Property tests over random valid specs: the IR's JSON form and the spec's YAML form round-trip."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from ringc import build_ir
from ringc.ir import Kernel, from_json, to_json
from ringc.spec import Spec, parse_spec_text

finite = dict(allow_nan=False, allow_infinity=False)


@st.composite
def specs(draw) -> Spec:
    data = {
        "name": "prop_ring",
        "ring": {"neurons": draw(st.integers(3, 150)),
                 "neuron": {"drive": draw(st.floats(0.5, 4.0, **finite)),
                            "tau_syn": f"{draw(st.floats(1.0, 50.0, **finite))!r} ms"}},
        "kernel": {"g_inh": draw(st.floats(-40, 0, **finite)), "g_cos": draw(st.floats(0, 40, **finite)),
                   "g_sin": draw(st.floats(-1, 1, **finite))},
        "cue": {"angle": f"{draw(st.floats(-360, 360, **finite))!r} deg"},
    }
    if draw(st.booleans()):
        half = draw(st.floats(20.0, 170.0, **finite))
        centre = draw(st.floats(half - 180.0 + 1e-6, 180.0 - half, **finite))   # limits within (-180, 180]
        data["joint_limits"] = {
            "lower": f"{centre - half!r} deg", "upper": f"{centre + half!r} deg",
            "attenuation": {"ramp_width": f"{draw(st.floats(1.0, half / 2, **finite))!r} deg",
                            "zero_inside": f"{draw(st.floats(0.0, half / 2, **finite))!r} deg"},
            "out_of_range": {"margin": f"{draw(st.floats(0.0, 179.0 - half, **finite))!r} deg"},
        }
    return Spec.model_validate(data)


@settings(max_examples=40, deadline=None)
@given(specs())
def test_ir_json_round_trip_is_exact(spec):
    ir = build_ir(spec)
    text = to_json(ir)
    assert to_json(from_json(text)) == text
    assert ir.ring("prop_ring").product(Kernel).W_sym.shape == (spec.ring.neurons, spec.ring.neurons)


@pytest.mark.filterwarnings("ignore::ringc.errors.SpecWarning")     # random specs: tiny rings, zero gains
@settings(max_examples=40, deadline=None)
@given(specs())
def test_spec_yaml_round_trip(spec):
    text = yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False)
    assert parse_spec_text(text) == spec


@settings(max_examples=40, deadline=None)
@given(specs())
def test_in_range_neurons_lie_within_limits(spec):
    ring = build_ir(spec).ring("prop_ring")
    pop = ring.population
    if spec.joint_limits is None:
        assert pop.in_range.all()
        return
    lo, hi = spec.joint_limits.lower, spec.joint_limits.upper
    joint = pop.joint_centre_rad + np.angle(np.exp(1j * (pop.preferred_angle_rad - pop.joint_centre_rad)))
    assert np.array_equal(pop.in_range, (joint >= lo - 1e-9) & (joint <= hi + 1e-9))   # a neuron at a limit is in
    assert not (ring.unstable & pop.in_range).any()
    assert math.isclose(pop.joint_centre_rad, (lo + hi) / 2)
