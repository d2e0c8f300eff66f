"""Multi-joint specs: one ring per joint, the top level their defaults, one network and one board."""
from __future__ import annotations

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


def test_run_takes_one_joint(capsys):
    assert main(["run", str(NECK3)]) == 2
    assert "expected --joint NAME" in capsys.readouterr().err
    assert main(["run", str(NECK3), "--joint", "neck_roll", "--duration", "0.3"]) == 0
