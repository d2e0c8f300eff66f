"""`ringc live` (issue 21): velocities in, k(t) to the chip in real time, angles out as they come;
bad input is exit 2 with nothing written. (Latency is measured by benchmarks/live_latency.py.)"""
from __future__ import annotations

import sys
import time

import numpy as np
import pytest
from helpers import RING40_SPEC

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments.live import SamnaBoard, run_live
from ringc.backends.dynapse1.experiments.protocols import ChipSession
from ringc.cli import main
from ringc.spec import load_spec

TABLE = {str(k): 250.0 * k for k in range(-8, 9)}      # a linear speed(k): the loop's mechanics, not a calibration


@pytest.fixture(scope="module")
def placement():
    return compile_placement(load_spec(RING40_SPEC), load_board()).placement.with_velocity(
        deg_per_s_per_connection=250.0, speed_table_deg_s=TABLE)


def paced(lines, period_s):
    for line in lines:
        time.sleep(period_s)
        yield line


def test_every_sample_is_answered_in_order_and_velocity_moves_the_bump(placement):
    session = ChipSession(placement, mismatch_seed=1)
    samples = [f"{i * 0.01:.2f},{0 if i < 120 else 2000}" for i in range(200)]    # k = 8: past the onset
    out = []
    stats = run_live(session, paced(["time [s],velocity [deg/s]", *samples], 0.01), "<test>", out.append)
    assert out[0] == "time [s],angle [deg]" and len(out) == 201
    times = [float(line.split(",")[0]) for line in out[1:]]
    assert times == [round(i * 0.01, 2) for i in range(200)]
    angles = np.array([float(line.split(",")[1]) for line in out[1:]])
    held, moved = angles[100:120], angles[-10:]
    assert np.all(np.isfinite(held)) and np.all(np.isfinite(moved))
    assert np.ptp(np.unwrap(np.radians(angles[110:]))) > np.radians(20)     # k > 0 after 1.2 s: the bump travels
    assert stats.summary()["samples"] == 200 and len(stats.lags_ms) > 0


def test_live_refuses_an_empty_or_bad_input_and_writes_nothing(placement, tmp_path, capsys, monkeypatch):
    path = placement.write(tmp_path / "placement.json")
    out = tmp_path / "angles.csv"
    monkeypatch.setattr(sys, "stdin", __import__("io").StringIO(""))
    assert main(["live", "--placement", str(path), "--angle-out", str(out)]) == 2
    assert "the input closed before the first" in capsys.readouterr().err and not out.exists()
    monkeypatch.setattr(sys, "stdin", __import__("io").StringIO("0,1\n0.01,fast\n"))
    assert main(["live", "--placement", str(path), "--angle-out", str(out)]) == 2
    assert "<stdin>:2: expected 'time [s],velocity [deg/s]' as two numbers (got '0.01,fast')" in capsys.readouterr().err
    assert not out.exists()
    monkeypatch.setattr(sys, "stdin", None)
    assert main(["live", "--placement", str(path)]) == 2
    assert "stdin is closed" in capsys.readouterr().err


def test_live_without_a_speed_table_or_samna_says_what_to_do(placement, tmp_path, capsys, monkeypatch):
    uncalibrated = compile_placement(load_spec(RING40_SPEC), load_board()).placement.write(tmp_path / "p.json")
    monkeypatch.setattr(sys, "stdin", __import__("io").StringIO("0,1\n"))
    assert main(["live", "--placement", str(uncalibrated)]) == 2
    assert "run `ringc calibrate --placement P` first" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "samna", None)              # not importable
    calibrated = placement.write(tmp_path / "calibrated.json")
    assert main(["live", "--placement", str(calibrated), "--board", "samna"]) == 2
    assert "samna is not importable here" in capsys.readouterr().err
    for address in ("udp://localhost", "udp://:abc", "udp://[::1]:9000", "udp://127.0.0.1:99999"):
        assert main(["live", "--placement", str(calibrated), "--velocity-in", address]) == 2
        assert "expected udp://HOST:PORT with a port 1-65535" in capsys.readouterr().err, address


def test_the_samna_board_rewrites_the_velocity_slots_as_k_changes(placement, tmp_path, monkeypatch):
    from pathlib import Path

    from ringc.backends.dynapse1.compile import Compiled
    from ringc.backends.dynapse1.emit import emit_placement

    standin = Path(__file__).parents[1] / "samna_standin"
    monkeypatch.syspath_prepend(str(standin))
    for name in [m for m in sys.modules if m == "samna" or m.startswith("samna.")]:
        monkeypatch.delitem(sys.modules, name)
    emit_placement(Compiled(placement, []), tmp_path)
    session = ChipSession(placement, mismatch_seed=1)
    board = SamnaBoard(session, tmp_path / "placement.json")
    try:
        run_live(session, paced([f"{i * 0.01:.2f},{0 if i < 110 else 500}" for i in range(140)], 0.01), "<test>",
                 lambda line: None, board=board)
    finally:
        board.close()
    import samna.device

    applies = samna.device.LAST_MODEL.applied
    assert len(applies) >= 2 and applies[-1] != applies[0]        # configure, then k > 0 written
    for name in [m for m in sys.modules if m == "samna" or m.startswith("samna.")]:
        sys.modules.pop(name, None)
