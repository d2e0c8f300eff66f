"""Lowering, passes and the IR's JSON form."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ringc import build_ir
from ringc.errors import IRError
from ringc.ir import from_json, lower, to_json, verify
from ringc.passes.boundary import attenuation_minus, attenuation_plus


def test_lowering_builds_one_ring_with_inputs_and_readout(paper_spec):
    ir = verify(lower(paper_spec))
    kinds = {n: d["kind"] for n, d in ir.nodes(data=True)}
    assert kinds == {"paper_ring120": "population", "paper_ring120.drive": "drive", "paper_ring120.cue": "cue",
                     "paper_ring120.velocity": "velocity", "paper_ring120.readout": "readout"}
    pop = ir.nodes["paper_ring120"]
    assert np.allclose(pop["preferred_angle_rad"], 2 * np.pi * np.arange(120) / 120)
    cue = ir.edges["paper_ring120.cue", "paper_ring120"]["current"]
    assert np.argmax(cue) == 30 and cue.max() == pytest.approx(3.0)  # 90 deg = neuron 30


def test_kernels_follow_the_paper(paper_spec):
    ir = build_ir(paper_spec)
    edge = ir.edges["paper_ring120", "paper_ring120"]
    w_sym, w_asym = edge["W_sym"], edge["W_asym_pos"]
    post, pre = 10, 40  # theta_post - theta_pre = -90 deg
    assert w_sym[post, post] == pytest.approx(-16.46 + 15.86)
    assert w_sym[post, pre] == pytest.approx(-16.46)
    assert w_asym[post, pre] == pytest.approx(0.13 * math.sin(math.radians(-90)))
    assert (w_sym < 0).all(), "g_inh + g_cos < 0: every recurrent weight inhibits"
    assert np.array_equal(edge["W_asym_pos"], edge["W_asym_neg"])
    assert edge["spike_scale"] == pytest.approx(0.020 / 0.010 / 120)


def test_attenuation_is_piecewise_linear():
    up, lo = math.radians(50), math.radians(-50)
    zero, ramp = math.radians(10), math.radians(20)
    angles = np.radians([-90, 0, 20, 30, 40, 45, 90])
    assert np.allclose(attenuation_plus(angles, up, zero, ramp), [1, 1, 1, 0.5, 0, 0, 0])
    assert np.allclose(attenuation_minus(-angles, lo, zero, ramp), [1, 1, 1, 0.5, 0, 0, 0])


def test_boundary_pass_masks_range_and_lowers_drive(neck_spec):
    ir = build_ir(neck_spec)
    pop = ir.nodes["icub_neck_yaw"]
    joint_deg = np.degrees(np.angle(np.exp(1j * pop["preferred_angle_rad"])))
    assert np.array_equal(pop["in_range"], np.abs(joint_deg) <= 50 + 1e-9)
    drive = ir.nodes["icub_neck_yaw.drive"]["current"]
    assert np.allclose(drive[np.abs(joint_deg) > 82 + 1e-9], 2.5 - 1.6)
    assert np.allclose(drive[np.abs(joint_deg) <= 82 - 1e-9], 2.5)
    edge = ir.edges["icub_neck_yaw", "icub_neck_yaw"]
    pre_beyond_upper = joint_deg >= 50 - 1e-9
    assert np.all(edge["W_asym_pos"][:, pre_beyond_upper & (joint_deg < 180)] == 0)
    assert not np.array_equal(edge["W_asym_pos"], edge["W_asym_neg"])


def test_unbounded_spec_is_untouched_by_boundary(paper_spec):
    ir = build_ir(paper_spec)
    assert ir.nodes["paper_ring120"]["in_range"].all()
    assert np.all(ir.nodes["paper_ring120.drive"]["current"] == 2.5)


@pytest.mark.parametrize("spec_name", ["paper_spec", "neck_spec"])
def test_json_round_trip_is_exact(spec_name, request):
    ir = build_ir(request.getfixturevalue(spec_name))
    text = to_json(ir)
    back = from_json(text)
    assert to_json(back) == text
    for node, data in ir.nodes(data=True):
        for key, value in data.items():
            if isinstance(value, np.ndarray):
                assert np.array_equal(back.nodes[node][key], value) and back.nodes[node][key].dtype == value.dtype
    for s, t, data in ir.edges(data=True):
        for key, value in data.items():
            if isinstance(value, np.ndarray):
                assert np.array_equal(back.edges[s, t][key], value)


def test_verify_catches_broken_ir(paper_spec):
    ir = build_ir(paper_spec)
    broken = ir.copy()
    broken.edges["paper_ring120", "paper_ring120"]["W_sym"] = np.zeros((3, 3))
    with pytest.raises(IRError, match="W_sym must be finite with shape"):
        verify(broken)
    broken = ir.copy()
    broken.remove_node("paper_ring120.drive")
    with pytest.raises(IRError, match="has no drive"):
        verify(broken)
    broken = ir.copy()
    broken.add_edge("paper_ring120.readout", "paper_ring120", kind="current")
    with pytest.raises(IRError, match="cannot join readout to population"):
        verify(broken)
