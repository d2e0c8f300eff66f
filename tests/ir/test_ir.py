"""Lowering, passes and the IR's JSON form."""
from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import fields, replace

import numpy as np
import pytest
from helpers import SPECS

from ringc import build_ir
from ringc.backends import product_types
from ringc.errors import InputError, IRError
from ringc.ir import Drive, Kernel, Limits, from_json, lower, to_json, verify
from ringc.passes import Pass, run_passes
from ringc.passes.boundary import attenuation_minus, attenuation_plus, boundary
from ringc.spec import load_spec
from ringc.spec.models import ChargeScaling


def test_lowering_builds_one_ring_with_inputs_and_readout(paper_spec):
    ir = verify(lower(paper_spec))
    assert ir.ring_names == ["paper_ring120"]
    ring = ir.ring("paper_ring120")
    assert ring.products == () and ring.boundary is None
    assert np.allclose(ring.population.preferred_angle_rad, 2 * np.pi * np.arange(120) / 120)
    cue = ring.cue.current
    assert np.argmax(cue) == 30 and cue.max() == pytest.approx(3.0)  # 90 deg = neuron 30
    assert ring.recurrent.modulator == "paper_ring120.velocity" and ring.readout.method == "pva"


def test_kernels_follow_the_paper(paper_spec):
    ring = build_ir(paper_spec).ring("paper_ring120")
    kernel = ring.product(Kernel)
    w_sym, w_asym = kernel.W_sym, kernel.W_asym_pos
    post, pre = 10, 40  # theta_post - theta_pre = -90 deg
    assert w_sym[post, post] == pytest.approx(-16.46 + 15.86)
    assert w_sym[post, pre] == pytest.approx(-16.46)
    assert w_asym[post, pre] == pytest.approx(0.13 * math.sin(math.radians(-90)))
    assert (w_sym < 0).all(), "g_inh + g_cos < 0: every recurrent weight inhibits"
    assert np.array_equal(kernel.W_asym_pos, kernel.W_asym_neg)
    assert ring.recurrent.spike_scale == pytest.approx(0.020 / 0.010 / 120)


def test_attenuation_is_piecewise_linear():
    up, lo = math.radians(50), math.radians(-50)
    zero, ramp = math.radians(10), math.radians(20)
    angles = np.radians([-90, 0, 20, 30, 40, 45, 90])
    assert np.allclose(attenuation_plus(angles, up, zero, ramp), [1, 1, 1, 0.5, 0, 0, 0])
    assert np.allclose(attenuation_minus(-angles, lo, zero, ramp), [1, 1, 1, 0.5, 0, 0, 0])


def test_a_negative_zero_inside_puts_the_zero_past_the_limit(neck_spec):
    limits = neck_spec.joint_limits
    past = neck_spec.model_copy(update={"joint_limits": limits.model_copy(update={
        "attenuation": limits.attenuation.model_copy(update={"zero_inside": math.radians(-20)})})})
    ring = build_ir(past).ring("icub_neck_yaw")
    joint_deg = np.degrees(np.angle(np.exp(1j * ring.population.preferred_angle_rad)))
    a_plus = ring.product(Limits).a_plus
    assert np.all(a_plus[(joint_deg > 20) & (joint_deg <= 65 + 1e-9)] == 1.0)      # ramp 5 deg, ending at 70 deg
    assert np.all(a_plus[(joint_deg >= 70 - 1e-9) & (joint_deg < 180)] == 0.0)


def test_a_zero_beyond_the_out_of_range_arc_is_refused(tmp_path, capsys):
    from ringc.cli import main

    text = (SPECS / "icub_neck_yaw.yaml").read_text().replace("zero_inside: 0 deg", "zero_inside: -140 deg")
    assert "zero_inside: -140 deg" in text
    (tmp_path / "far.yaml").write_text(text)
    assert main(["check", str(tmp_path / "far.yaml")]) == 2
    assert "expected attenuation.zero_inside > -130 deg" in capsys.readouterr().err


def test_boundary_pass_masks_range_and_lowers_drive(neck_spec):
    ring = build_ir(neck_spec).ring("icub_neck_yaw")
    joint_deg = np.degrees(np.angle(np.exp(1j * ring.population.preferred_angle_rad)))
    assert np.array_equal(ring.population.in_range, np.abs(joint_deg) <= 50 + 1e-9)
    drive = ring.drive.current
    assert np.allclose(drive[np.abs(joint_deg) > 82 + 1e-9], 2.5 - 1.6)
    assert np.allclose(drive[np.abs(joint_deg) <= 82 - 1e-9], 2.5)
    kernel = ring.product(Kernel)
    pre_beyond_upper = joint_deg >= 50 - 1e-9
    assert np.all(kernel.W_asym_pos[:, pre_beyond_upper & (joint_deg < 180)] == 0)
    assert not np.array_equal(kernel.W_asym_pos, kernel.W_asym_neg)
    assert np.array_equal(ring.unstable, ring.product(Limits).unstable) and ring.unstable.any()


def test_unbounded_spec_is_untouched_by_boundary(paper_spec):
    ring = build_ir(paper_spec).ring("paper_ring120")
    assert ring.population.in_range.all() and ring.product(Limits) is None
    assert np.all(ring.drive.current == 2.5)


@pytest.mark.parametrize("spec_name", ["paper_spec", "neck_spec", "ring40_spec"])
@pytest.mark.parametrize("target", ["brian2", "dynapse1"])
def test_json_round_trip_is_exact(spec_name, target, request):
    ir = build_ir(request.getfixturevalue(spec_name), target)
    text = to_json(ir)
    back = from_json(text, product_types())
    assert to_json(back) == text
    for ring, back_ring in zip(ir.rings, back.rings):
        assert {type(p) for p in back_ring.products} == {type(p) for p in ring.products}   # typed again
        for product in ring.products:
            for f in fields(product):
                value = getattr(product, f.name)
                if isinstance(value, np.ndarray):
                    got = getattr(back_ring.product(type(product)), f.name)
                    assert np.array_equal(got, value) and got.dtype == value.dtype


def test_the_ir_is_frozen_and_passes_leave_their_input_alone(neck_spec):
    lowered = lower(neck_spec)
    before = to_json(lowered)
    passed = run_passes(lowered)
    assert to_json(lowered) == before, "a pass changed its input"
    ring = passed.rings[0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        ring.name = "other"
    with pytest.raises(ValueError, match="read-only"):
        ring.product(Kernel).W_sym[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        ring.drive.current[0] = 0.0
    with pytest.raises(TypeError):
        ring.velocity.source["kind"] = "constant"


def test_verify_and_the_constructors_catch_broken_ir(paper_spec, neck_spec):
    ir = build_ir(paper_spec)
    ring = ir.rings[0]
    with pytest.raises(IRError, match=r"W_sym must have shape \[post, pre\] = \(120, 120\)"):
        ring.with_product(Kernel(W_sym=np.zeros((3, 3)), W_asym_pos=np.zeros((3, 3)), W_asym_neg=np.zeros((3, 3))))
    with pytest.raises(IRError, match=r"drive.current: expected shape \(120,\)"):
        replace(ring, drive=Drive(current=np.ones(7)))
    with pytest.raises(IRError, match="non-finite"):
        Drive(current=np.array([1.0, np.nan]))
    with pytest.raises(IRError, match="ring names must be unique"):
        replace(ir, rings=(ring, ring))
    with pytest.raises(IRError, match="a pass must return an IR"):
        run_passes(ir, (Pass("broken", lambda ir: None),))
    with pytest.raises(IRError, match="needs the Kernel product"):
        boundary(lower(neck_spec))
    sneaky = build_ir(paper_spec)
    object.__setattr__(sneaky.rings[0].population, "threshold", -5.0)     # behind the frozen field's back
    with pytest.raises(IRError, match="threshold must exceed reset"):
        verify(sneaky)


def test_ir_json_that_is_not_an_ir_is_refused(paper_spec):
    data = json.loads(to_json(build_ir(paper_spec)))
    data["graph"]["format"] = "something.else"
    with pytest.raises(IRError, match="not a ringc.ir v1 document"):
        from_json(json.dumps(data))
    data = json.loads(to_json(build_ir(paper_spec)))
    data["nodes"][0]["mystery"] = 1
    with pytest.raises(IRError, match=r"unknown attributes \['mystery'\]"):
        from_json(json.dumps(data))


def test_a_neuron_at_a_limit_is_in_range_and_not_unstable_even_with_no_margin():
    """Found by hypothesis (12 neurons, limits +-30 deg, margin 0): the neuron at +30 deg was
    both in range and in the unstable region; the limit's tolerance holds for both."""
    from ringc.spec.models import Spec

    spec = Spec.model_validate({"name": "ring", "ring": {"neurons": 12},
                                "joint_limits": {"lower": "-30 deg", "upper": "30 deg",
                                                 "out_of_range": {"margin": "0 deg"}}})
    ring = build_ir(spec).rings[0]
    at_limit = np.isclose(np.abs(np.degrees(np.angle(np.exp(1j * ring.population.preferred_angle_rad)))), 30)
    assert at_limit.sum() == 2 and ring.population.in_range[at_limit].all() and not ring.unstable[at_limit].any()


def test_the_ir_reads_its_json_without_asking_any_target(paper_spec):
    """No import circle: the IR layer never imports the backends (a target's products are
    passed in by the caller that knows the targets)."""
    import subprocess
    import sys

    text = to_json(build_ir(paper_spec))
    code = ("import sys; from ringc.ir.serialize import from_json; "
            "ir = from_json(sys.stdin.read()); "
            "assert 'ringc.backends' not in sys.modules, 'the IR imported the backends'; print(len(ir.rings))")
    done = subprocess.run([sys.executable, "-c", code], input=text, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "1", done.stderr


@pytest.mark.parametrize("neurons", [60, 120, 240])
def test_charge_scaling_sets_the_per_spike_charge_of_each_ring_size(neurons):
    """kernel.charge_scaling: kappa (N / reference)^exponent, so the spike scale is
    kappa (N / 120)^0.5 / tau_syn / N; without it kappa is the same at every N."""
    base = load_spec(SPECS / "icub_neck_yaw.yaml")
    sized = base.model_copy(update={"ring": base.ring.model_copy(update={"neurons": neurons}),
                                    "kernel": base.kernel.model_copy(update={"charge_scaling": None})})
    scaled = sized.model_copy(update={"kernel": sized.kernel.model_copy(update={
        "charge_scaling": ChargeScaling(reference_neurons=120, exponent=0.5)})})
    kappa, tau = 0.020, sized.ring.neuron.tau_syn
    assert build_ir(sized).rings[0].recurrent.spike_scale == pytest.approx(kappa / tau / neurons)
    assert build_ir(scaled).rings[0].recurrent.spike_scale == pytest.approx(kappa * (neurons / 120) ** 0.5 / tau / neurons)


def test_charge_scaling_is_checked_when_the_spec_is_read(tmp_path):
    text = (SPECS / "icub_neck_yaw.yaml").read_text().replace(
        "  charge_per_spike: 20 ms # ring-models 4.1\n",
        "  charge_per_spike: 20 ms # ring-models 4.1\n  charge_scaling: {reference_neurons: 120, exponent: 5}\n")
    (tmp_path / "bad.yaml").write_text(text)
    with pytest.raises(InputError, match=r"kernel\.charge_scaling\.exponent"):
        load_spec(tmp_path / "bad.yaml")
