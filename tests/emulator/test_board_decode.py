"""`ringc decode` (issue 21): a recording in the board's event format decodes to exactly the
trace the emulator computed in process; bad recordings are located errors."""
from __future__ import annotations

import numpy as np
import pytest
from helpers import RING40_SPEC

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments import board_decode, recording_file
from ringc.backends.dynapse1.experiments.protocols import ChipSession, translation
from ringc.cli import main
from ringc.spec import load_spec


@pytest.fixture(scope="module")
def placement():
    return compile_placement(load_spec(RING40_SPEC), load_board()).placement


def test_the_emulators_events_decode_to_exactly_its_own_trace(placement, tmp_path):
    session = ChipSession(placement, mismatch_seed=1)
    result = translation(session)
    run, trace = result["_run"], result["_trace"]
    for path in (recording_file.write_events_csv(tmp_path / "rec.csv", run.events), tmp_path / "rec.npz"):
        if path.suffix == ".npz":
            np.savez(path, events=run.events)
        decoded = board_decode.decode(placement, recording_file.read_events(path), 12.0,
                                      "translation")["rings"][session.ring]
        assert np.array_equal(decoded["_trace"].counts, trace.counts)
        assert np.array_equal(decoded["_trace"].angle_rad, trace.angle_rad, equal_nan=True)
        assert decoded["speed_deg_s"]["translation"] == pytest.approx(
            result["phases"]["translation"]["speed_deg_s"], abs=1e-9)


def test_decode_prints_and_writes_each_ring_and_compares_with_the_emulator(placement, tmp_path, capsys):
    path = placement.write(tmp_path / "placement.json")
    events = ChipSession(placement, 1).run(3.0, 0)[0].events
    recording_file.write_events_csv(tmp_path / "rec.csv", events, recording_file.recording_metadata("drift", 3.0, placement))
    assert main(["decode", "--placement", str(path), "--events", str(tmp_path / "rec.csv"), "-o",
                 str(tmp_path / "out"), "--compare"]) == 0
    out = capsys.readouterr().out
    assert f"{len(events)} events over 3 s" in out and "emulator, same placement and protocol:" in out
    assert (tmp_path / "out" / "dynapse1_ring40.decoded.csv").is_file() and (tmp_path / "out" / "decoded.png").is_file()


@pytest.mark.parametrize("text, where, words", [
    ("chip,core,neuron,t\n0,0,1,5\n", "rec.csv:1:", "expected the header chip_id,core_id,neuron_id,timestamp"),
    ("chip_id,core_id,neuron_id,timestamp [us]\n0,0,1,5\n0,9,1,7\n", "rec.csv:3:", "expected chip 0-15, core 0-3"),
    ("chip_id,core_id,neuron_id,timestamp\n0,0,1,5\n0,0,1,x\n", "rec.csv:3:", "expected four integers per row"),
    ("chip_id,core_id,neuron_id,timestamp\n0,0,1,5\n0,0,1\n", "rec.csv:3:", "expected four integers per row"),
    ("chip_id,core_id,neuron_id,timestamp\n0,0,1,500\n0,0,2,400\n", "rec.csv:3:", "expected events in time order"),
    ("chip_id,core_id,neuron_id,timestamp\n0,0,1,5\n2,1,7,9\n", "rec.csv:3:", "a recording of another placement?"),
])
def test_a_bad_recording_is_a_located_error(placement, tmp_path, capsys, text, where, words):
    path = placement.write(tmp_path / "placement.json")
    (tmp_path / "rec.csv").write_text(text)
    assert main(["decode", "--placement", str(path), "--events", str(tmp_path / "rec.csv"), "-o",
                 str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert where in err and words in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()


def test_a_broken_or_out_of_range_npz_and_an_empty_csv_are_located_errors(placement, tmp_path, capsys):
    path = placement.write(tmp_path / "placement.json")
    (tmp_path / "corrupt.npz").write_bytes(b"PK\x03\x04 not a zip")
    np.savez(tmp_path / "wide.npz", chip_id=np.zeros(2, int), core_id=np.zeros(2, int),
             neuron_id=np.array([1, 65537]), timestamp=np.array([5, 9]))             # 65537 is not neuron 1
    (tmp_path / "empty.csv").write_text("chip_id,core_id,neuron_id,timestamp [us]\n")
    for name, words in (("corrupt.npz", "expected an .npz archive of events"),
                        ("wide.npz", "expected chip 0-15, core 0-3, neuron 0-255"),
                        ("empty.csv", "empty.csv:2: expected at least one event")):
        assert main(["decode", "--placement", str(path), "--events", str(tmp_path / name), "-o",
                     str(tmp_path / "out")]) == 2
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err, (name, err)
    assert not (tmp_path / "out").exists()
