"""Velocity precompensation (kernel.velocity_map): the network is fed input(v)."""
from __future__ import annotations

import numpy as np
import pytest
from helpers import decoded_deg

from ringc.analysis import bump_velocity
from ringc.backends.brian2 import emit_module
from ringc.backends.brian2.network_code import precompensate
from ringc.cli import main
from ringc.experiments.calibration import velocity_map
from ringc.spec.models import VelocityMap

DOUBLE = {"joint_rad_s": [-1.0, 0.0, 1.0], "input_rad_s": [-2.0, 0.0, 2.0]}


def test_precompensate_interpolates_and_extends_by_the_end_ratio():
    joint, given = [-1.0, 0.0, 0.2, 1.0], [-1.5, 0.0, 0.5, 1.5]
    out = precompensate([0.0, 0.1, 0.6, 2.0, -3.0], joint, given)
    assert out == pytest.approx([0.0, 0.25, 1.0, 3.0, -4.5])
    assert precompensate([0.3, -0.2]) == pytest.approx([0.3, -0.2])     # no map: v itself


def test_map_from_a_curve_with_a_dead_zone_skips_the_points_that_do_not_move():
    m = velocity_map([0.05, 0.1, 0.35, 1.0], [0.0, 0.0, 0.3, 1.1])
    assert m == {"joint_rad_s": [-1.1, -0.3, 0.0, 0.3, 1.1], "input_rad_s": [-1.0, -0.35, 0.0, 0.35, 1.0]}
    VelocityMap(**m)   # a valid spec value


def test_a_map_that_does_not_increase_is_a_located_spec_error(tmp_path, capsys):
    spec = tmp_path / "bad.yaml"
    spec.write_text("format: ringc.spec\nversion: 1\nname: bad\nkernel:\n  velocity_map:\n"
                    "    joint_rad_s: [-1, 1, 0.5]\n    input_rad_s: [-1, 1, 2]\n")
    assert main(["check", str(spec)]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml:6" in err and "must increase" in err


def test_a_doubling_map_is_the_plain_ring_at_twice_the_input_and_reaches_the_generated_module(paper_spec, tmp_path):
    doubled = paper_spec.model_copy(update={"kernel": paper_spec.kernel.model_copy(update={
        "velocity_map": VelocityMap(**DOUBLE)})})
    t_plain, plain = decoded_deg(paper_spec, 1.2, velocity=1.6)
    t_doubled, mapped = decoded_deg(doubled, 1.2, velocity=0.8)
    assert np.array_equal(t_plain, t_doubled) and np.allclose(plain, mapped, equal_nan=True)
    assert bump_velocity(t_doubled, np.radians(mapped), 0.4, 1.2).slope > 1.2   # it moved, ~2 x 0.8 rad/s
    from ringc import build_ir
    from ringc.trajectories.signals import velocity_signal

    paths = emit_module(build_ir(doubled), velocity_signal(doubled), tmp_path, "test")
    weights = np.load(next(p for p in paths if p.suffix == ".npz"))
    assert list(weights["velocity_map_input_rad_s"]) == DOUBLE["input_rad_s"]


def test_transfer_curve_rises_with_the_input_and_inverts_to_a_valid_map(paper_spec):
    from ringc.experiments.calibration import transfer_curve

    inputs = (0.5, 1.5)
    speeds = transfer_curve(paper_spec, inputs, duration_s=1.5, cue_offsets=(0.0,))
    assert 0.2 < speeds[0] < speeds[1]
    table = VelocityMap(**velocity_map(inputs, speeds))
    assert table.input_rad_s[-1] == 1.5 and table.joint_rad_s[-1] == pytest.approx(speeds[1])
    assert velocity_map(inputs, [0.0, 0.0]) is None      # a bump that never moves: no map
