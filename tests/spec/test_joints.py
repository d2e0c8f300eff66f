"""Multi-joint specs: one ring per joint, the top level their defaults, one network and one board."""
from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import SPECS

import ringc
from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.cli import main
from ringc.errors import SpecError
from ringc.spec import load_spec, parse_spec_text

NECK3 = SPECS / "icub_neck3.yaml"


def test_each_joint_is_a_ring_with_its_own_limits_and_velocity():
    spec = load_spec(NECK3)
    joints = spec.joint_specs()
    assert [j.name for j in joints] == ["neck_pitch", "neck_roll", "neck_yaw"]
    assert [round(np.degrees(j.joint_limits.lower)) for j in joints] == [-40, -20, -50]
    assert all(j.ring == spec.ring and j.kernel == spec.kernel for j in joints)      # inherited
    ir = ringc.build_ir(spec)
    assert ir.ring_names == ["neck_pitch", "neck_roll", "neck_yaw"]
    assert [r.population.joint_limits_rad for r in ir.rings] == [(j.joint_limits.lower, j.joint_limits.upper)
                                                                for j in joints]


@pytest.mark.long
def test_the_three_rings_run_as_one_network_and_stop_at_their_own_limits():
    spec = load_spec(NECK3)
    model = ringc.compile(spec)
    results = model.run_all(2.0)
    final = {name: np.degrees(trace.angle_rad[-1]) for name, trace in ringc.decode(results).items()}
    assert 10 < final["neck_pitch"] <= 22 + 2        # pushed up at 20 deg/s, held at its +22 deg limit
    assert -20 - 2 <= final["neck_roll"] < -10       # pushed down at 10 deg/s, held at -20 deg
    assert 40 < final["neck_yaw"] <= 50 + 2          # pushed up at 60 deg/s, held at +50 deg


def test_all_joints_go_on_one_board():
    placement = compile_placement(load_spec(NECK3), load_board()).placement
    assert [r["name"] for r in placement.rings] == ["neck_pitch", "neck_roll", "neck_yaw"]


def test_a_joint_name_twice_is_a_located_error():
    text = NECK3.read_text().replace("name: neck_roll", "name: neck_pitch")
    with pytest.raises(SpecError, match="distinct joint names"):
        parse_spec_text(text, "neck3.yaml")


def test_run_of_a_robot_runs_every_joint_in_one_network_and_scores_each(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(NECK3), "--duration", "1.0", "-o", str(out), "--plot"]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary) == ["neck_pitch", "neck_roll", "neck_yaw"]
    for name, joint in summary.items():
        assert joint["reference"] == "commanded"      # no --truth: the velocity integrated, held at the limits
        assert joint["errors"]["mae_deg"] < joint["errors"]["still_mae_deg"], name
        assert (out / name / "decoded.csv").read_text().startswith("time [s],angle [deg],commanded_angle [deg]")
        assert f"{name}: 1 s simulated" in printed
    assert summary["neck_yaw"]["errors"]["mae_deg"] < 8.0          # 60 deg/s for 0.9 s, then held at +50
    assert (out / "run.png").stat().st_size > 10_000                # one figure, a panel per joint
    assert main(["run", str(NECK3), "--joint", "neck_roll", "--duration", "0.3"]) == 0


def test_a_robot_truth_needs_a_column_per_joint(tmp_path, capsys):
    truth = tmp_path / "truth.csv"
    truth.write_text("time [s],neck_pitch [deg],neck_yaw [deg]\n0,0,0\n1,10,10\n")
    assert main(["run", str(NECK3), "--truth", str(truth)]) == 2
    err = capsys.readouterr().err
    assert "truth.csv:1" in err and "expected a column 'neck_roll' with an angle unit" in err, err


def test_the_commanded_angle_stops_at_the_limits_and_leaves_them_at_once():
    from ringc.trajectories.signals import Signal, commanded_angle

    step = 1e-3
    velocity = np.r_[np.full(1000, 1.0), np.full(500, -1.0)]          # rad/s: 1 s up, 0.5 s down
    t = np.arange(1501) * step
    got = commanded_angle(0.0, Signal(step, velocity), t, limits_rad=(-0.2, 0.6))
    expected = np.where(t <= 0.6, t, np.where(t <= 1.0, 0.6, 0.6 - (t - 1.0)))     # written from the motion
    assert np.allclose(got, expected, atol=1e-9)
    assert np.allclose(commanded_angle(0.1, Signal(step, velocity), t), 0.1 + np.minimum(t, 2.0 - t), atol=1e-9)
