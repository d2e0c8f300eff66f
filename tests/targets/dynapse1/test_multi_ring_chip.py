"""A placement of several rings (issue 22): one-ring chip commands need --joint, and each ring's
calibration is its own (before, `calibrate` did the first ring and `run --joint` of another used
that ring's table without a word)."""
from __future__ import annotations

import json

import pytest
from helpers import SPECS

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.cli import main
from ringc.spec import load_spec

NECK3 = SPECS / "icub_neck3.yaml"


@pytest.fixture(scope="module")
def placement():
    return compile_placement(load_spec(NECK3), load_board()).placement


@pytest.mark.parametrize("argv", [["calibrate", "--repetitions", "1"], ["run", "--protocol", "drift"],
                                  ["live"]])
def test_a_one_ring_command_on_several_rings_asks_for_the_joint(placement, tmp_path, capsys, argv):
    path = placement.write(tmp_path / "placement.json")
    assert main([argv[0], "--placement", str(path), *argv[1:]]) == 2
    assert "this placement has 3 rings (neck_pitch, neck_roll, neck_yaw)" in capsys.readouterr().err
    assert json.loads(path.read_text()) == placement.document          # untouched


def test_each_ring_keeps_its_own_calibration(placement, tmp_path, capsys):
    table = {str(k): 100.0 * k for k in range(-8, 9)}
    yaw = placement.with_ring_calibration("neck_yaw", deg_per_s_per_connection=100.0, speed_table_deg_s=table,
                                          calibration={"mismatch_seed": 0})
    both = yaw.with_ring_calibration("neck_pitch", deg_per_s_per_connection=50.0, speed_table_deg_s=table,
                                     calibration={"mismatch_seed": 0})
    assert both.ring_calibration("neck_yaw")["deg_per_s_per_connection"] == 100.0
    assert both.ring_calibration("neck_pitch")["deg_per_s_per_connection"] == 50.0
    assert both.ring_calibration("neck_roll") == {}
    path = both.write(tmp_path / "placement.json")
    velocity = tmp_path / "v.csv"
    velocity.write_text("time [s],velocity [deg/s]\n0,0\n1.2,30\n")
    assert main(["run", "--placement", str(path), "--joint", "neck_roll", "--velocity", str(velocity),
                 "--duration", "1.5"]) == 2
    assert "no velocity calibration" in capsys.readouterr().err
    assert main(["run", "--placement", str(path), "--joint", "neck_yaw", "--velocity", str(velocity),
                 "--duration", "1.5"]) == 0
    assert "neck_yaw on the emulated chip" in capsys.readouterr().out
