"""Chip results that never read as success when the chip did nothing (issue 33, findings 1-4, 9, 13):
a protocol whose bump was lost says on how many runs and when, and exits 1 when nothing was
measured; a speed(k) table that is not a line says where; calibrate refuses to store it unless
asked; a placement records the chip its profile and calibration were measured on."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from helpers import RING40_SPEC, SPECS, profile_document

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments import runs as chip_runs
from ringc.backends.dynapse1.experiments.protocols import ChipSession, sweep_summary
from ringc.backends.dynapse1.experiments.transfer import transfer_shape
from ringc.cli import main
from ringc.experiments.compare import compare_warnings
from ringc.spec import load_spec


def per_k(means: dict[int, float], ci: float = 1.0, n: int = 10) -> list[dict]:
    return [{"k": k, "mean_deg_s": v, "ci95_half_width_deg_s": ci, "n": n if math.isfinite(v) else 0}
            for k, v in means.items()]


def test_the_issues_table_is_not_a_line_and_says_where():
    """Finding 2: k 1 moved, k 2-5 stood still, k 6-8 ran at 1036-1809 deg/s; the fit used k 1, 6, 7, 8."""
    table = {0: 0.0, 1: 3.8, 2: 0.0, 3: 0.0, 4: -0.1, 5: 0.1, 6: 1037.8, 7: 1404.5, 8: 1805.7}
    shape = transfer_shape(per_k(table), {"ks": [1, 6, 7, 8], "r_squared": 0.994})
    assert not shape["linear"]
    assert any("stops again at k 2..5" in p for p in shape["problems"]), shape


def test_a_dead_zone_then_a_jump_is_named():
    """Finding 3: 0 up to k = 4, then 1105 deg/s at k = 6."""
    table = {0: 0.0, 1: 0.0, 2: 0.1, 3: 0.0, 4: 0.2, 5: 1105.0, 6: 1450.0, 7: 1800.0, 8: 2150.0}
    shape = transfer_shape(per_k(table), {"ks": [5, 6, 7, 8], "r_squared": 0.99})
    assert not shape["linear"]
    assert any("a jump between k 4 and k 5" in p for p in shape["problems"]), shape
    assert "dead zone: k 1..4" in " ".join(shape["notes"])
    assert any("no k moves the bump slower than" in note for note in shape["notes"])


@pytest.mark.parametrize("table, words", [
    ({0: 0.0, 1: 2.0, 2: 4.9, 3: 8.4, 4: 1.0, 5: 14.0}, "stops again at k 4"),
    ({0: 0.0, 1: 5.0, 2: -10.0, 3: 15.0}, "changes sign"),
    ({0: 0.0, 1: 10.0, 2: 20.0, 3: 5.0, 4: 40.0}, "slower with more connections: k 2 20.0 -> k 3 5.0"),
    ({0: 0.0, 1: 0.0, 2: 5.0, 3: 0.2}, "the bump moves (|speed| > 1 deg/s) at 1 k's"),
    ({0: 0.0, 1: float("nan"), 2: 10.0, 3: 20.0, 4: 30.0}, "no speed measured at k 1"),
])
def test_each_way_a_table_fails_to_be_a_line_is_named(table, words):
    shape = transfer_shape(per_k(table), {"ks": [k for k, v in table.items() if k > 0 and abs(v) > 1], "r_squared": 1})
    assert not shape["linear"] and any(words in p for p in shape["problems"]), shape


def test_a_line_with_an_onset_is_a_line():
    """The paper's chip moved from k = 1; a ring whose onset is k = 2 and grows evenly is a line."""
    shape = transfer_shape(per_k({0: 0.0, 1: 0.3, 2: 10.0, 3: 21.0, 4: 29.0, 5: 41.0, 6: 50.0}),
                           {"ks": [2, 3, 4, 5, 6], "r_squared": 0.99})
    assert shape["linear"] and shape["problems"] == [], shape
    assert "dead zone: k 1" in " ".join(shape["notes"])


@pytest.fixture(scope="module")
def ring40():
    return compile_placement(load_spec(RING40_SPEC), load_board()).placement


def test_a_sweep_that_measured_nothing_prints_no_fit_and_says_when_the_bump_died(ring40):
    """Finding 1: 'nan +- nan (0)' at every k and 'nan deg/s per connection, R^2 1.000'."""
    session = ChipSession(ring40, 0)
    ks = list(range(0, 9))
    speeds = {k: [float("nan")] * 3 for k in ks}
    lost = {k: [{"population": q, "lost_at_s": 1.05} for q in range(3)] for k in ks}
    result = sweep_summary(session, ks, 1, [0, 1, 2], speeds, lost)
    text = "\n".join(chip_runs.sweep_lines(result))
    assert "nan" not in text and "R^2" not in text, text
    assert "no fit" in text and "0: no speed (0 of 3 runs): bump lost on 3 of 3 runs" in text
    assert "at 1.1 s just after the cue" in text or "at 1.0 s just after the cue" in text
    why = chip_runs.nothing_measured("velocity-sweep", result)
    assert why and "27 of 27 runs" in why and "nothing was written" in why


def test_drift_is_reported_in_degrees():
    """Finding 9: the drift protocol reported errors in populations (2 = 72 deg) only."""
    result = {"populations": 10, "median_error_populations": [0.0, 1.0, 2.0], "pooled_median_error_populations": 1.0,
              "bump_lost_fraction": 0.0, "cue_population": [0, 5], "last_window_error_per_cue_populations": [2.0, None]}
    text = "\n".join(chip_runs.PROTOCOLS["drift"].lines(result))
    assert "0 deg, 36 deg, 72 deg" in text and "pooled 36 deg" in text and "5: lost" in text, text


def test_compare_warns_when_the_chip_is_no_better_than_a_still_bump_and_its_table_is_not_a_line():
    """Finding 3: the emulator's MAE 109.8 beside 16.95 for a bump that never moves, no warning."""
    result = {"mismatch_seed": 1, "deg_per_s_per_connection": 492.8, "calibration_mismatch_seed": 1,
              "calibration_problems": ["k > 0: a jump between k 4 and k 5"],
              "brian2": {"mae_deg": 3.0, "still_mae_deg": 16.95}, "dynapse1": {"mae_deg": 109.8, "still_mae_deg": 16.95}}
    warnings = compare_warnings(result)
    assert any("DYNAP-SE1 emulator" in w and "no better than a bump that never moves" in w for w in warnings)
    assert not any("Brian2:" in w for w in warnings)
    assert any("not a line" in w and "a jump between k 4 and k 5" in w for w in warnings)


def test_calibrating_a_placement_without_velocity_connections_is_refused(ring40, tmp_path, capsys):
    """Finding 13: `velocity.connections: []` wrote 0.004 deg/s per connection (R^2 0.018), exit 0."""
    document = ring40.document_copy()
    document["velocity"]["connections"] = []
    path = tmp_path / "placement.json"
    path.write_text(json.dumps(document))
    before = path.read_bytes()
    assert main(["calibrate", "--placement", str(path), "--repetitions", "1"]) == 2
    err = capsys.readouterr().err
    assert "no velocity connections" in err and "Traceback" not in err
    assert path.read_bytes() == before and not (tmp_path / "calibration.json").exists()


def test_a_profiled_placement_records_its_chip_and_chip_commands_run_that_chip(tmp_path, capsys):
    """Finding 4: `compile --profile` chose neurons for seed 4, and `run --placement` emulated seed 0."""
    probe = tmp_path / "probe.json"
    probe.write_text(json.dumps(profile_document(seed=4)))
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "--profile", str(probe), "-o",
                 str(tmp_path / "chip")]) == 0
    placement = json.loads((tmp_path / "chip" / "placement.json").read_text())
    assert placement["measured_on"] == {"mismatch_seed": 4, "measurements": {"profile": 4}}
    capsys.readouterr()
    args = ["probe", "--placement", str(tmp_path / "chip" / "placement.json"), "--duration", "0.5", "-o"]
    assert main([*args, str(tmp_path / "p1")]) == 0
    out = capsys.readouterr().out
    assert "mismatch seed 4 (the chip this placement's profile was measured on" in out
    assert main([*args, str(tmp_path / "p2"), "--mismatch-seed", "2"]) == 0
    captured = capsys.readouterr()
    assert "mismatch seed 2 (--mismatch-seed)" in captured.out
    assert "profile was measured on mismatch seed 4; on chip 2 they do not apply" in captured.err


@pytest.mark.long
def test_a_ring_that_dies_after_the_cue_is_exit_1_with_when_and_nothing_written(tmp_path, capsys):
    """Finding 1 through the CLI: the paper's chip on the emulator loses its bump when the cue ends."""
    out = tmp_path / "hw"
    assert main(["run", str(SPECS / "dynapse1_paper_chip.yaml"), "--target", "dynapse1", "--protocol",
                 "velocity-sweep", "--repetitions", "1", "-o", str(out), "--plot"]) == 1
    captured = capsys.readouterr()
    assert "nan" not in captured.out and "R^2" not in captured.out
    assert "bump lost on 10 of 10 runs" in captured.out and "just after the cue" in captured.out
    assert "measured no speed at any k" in captured.err and not out.exists()


ISSUE_TABLE = {-8: -1692.5, -7: -1249.1, -6: -1025.6, -5: -528.9, -4: -289.1, -3: -0.7, -2: 0.0, -1: -0.1, 0: 0.0,
               1: 3.8, 2: 0.0, 3: 0.0, 4: -0.1, 5: 0.1, 6: 1037.8, 7: 1404.5, 8: 1805.7}
"""Finding 2's sweep as `ringc calibrate --placement` measured it on ring40, chip 0 (3 repetitions)."""


def test_calibrate_refuses_a_table_that_is_not_a_line_unless_asked(ring40, tmp_path, capsys, monkeypatch):
    """Finding 2: '248.1 deg/s per connection (k 1..8, R^2 0.994)' from k = 1, 6, 7, 8, intercept -249.
    The sweep's speeds are the issue's (the emulator run is the input here, not what is tested)."""
    rng = np.random.default_rng(0)
    monkeypatch.setattr(chip_runs, "sweep_measure", lambda session, ks, reps, progress, populations: (
        {k: list(ISSUE_TABLE[k] + rng.normal(0, 0.5, 10)) for k in ks}, {k: [] for k in ks}))
    path = ring40.write(tmp_path / "placement.json")
    before = path.read_bytes()
    assert main(["calibrate", "--placement", str(path), "--repetitions", "1"]) == 1
    captured = capsys.readouterr()
    assert "weighted fit over k 1, 6..8" in captured.out and "intercept -2" in captured.out
    assert "NOT a line" in captured.out and "stops again at k 2..5" in captured.out
    assert "--allow-nonlinear" in captured.err and "nothing was written" in captured.err
    assert path.read_bytes() == before and not (tmp_path / "calibration.json").exists()
    assert main(["calibrate", "--placement", str(path), "--repetitions", "1", "--allow-nonlinear"]) == 0
    assert "not a line (--allow-nonlinear)" in capsys.readouterr().err
    stored = json.loads(path.read_text())
    assert stored["velocity"]["calibration"]["linear"] is False and stored["velocity"]["calibration"]["problems"]
    assert stored["measured_on"] == {"mismatch_seed": 0, "measurements": {"calibration": 0}}


@pytest.mark.long
def test_a_long_probe_stops_within_a_second_of_sigterm_and_shows_a_total(tmp_path):
    """Finding 12: `probe --cores all --duration 200` ran a whole level on (58 s) after SIGTERM and
    printed no progress."""
    import signal
    import subprocess
    import sys
    import time

    chip = tmp_path / "chip"
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(chip)]) == 0
    process = subprocess.Popen([sys.executable, "-m", "ringc.cli", "probe", "--placement", str(chip / "placement.json"),
                                "--cores", "all", "--duration", "200", "-o", str(tmp_path / "probe")],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and "emulated chip" not in (process.stdout.readline() or ""):
        pass
    time.sleep(6.0)      # the first progress line comes after 5 s (one every 5 s in a log)
    process.send_signal(signal.SIGTERM)
    sent = time.monotonic()
    _, err = process.communicate(timeout=30)
    assert time.monotonic() - sent < 2.0 and process.returncode == 143, err
    assert "probing 1024 neurons at two levels" in err and "/4000000)" in err and "s left" in err, err
    assert not (tmp_path / "probe").exists()


@pytest.mark.long
def test_tune_goes_on_past_a_candidate_that_holds_no_bump(monkeypatch):
    """Finding 19: `tune dynapse1_paper_chip` ended with exit 1 when its first candidate lost the bump."""
    from ringc.backends.dynapse1.experiments import tune as chip_tune
    from ringc.errors import NothingMeasured

    monkeypatch.setattr(chip_tune, "TUNE_MISMATCH_SEEDS", (100,))
    spec = load_spec(SPECS / "dynapse1_paper_chip.yaml")
    pool = chip_tune.candidates()[:2]
    lines = []
    with pytest.raises(NothingMeasured, match="none of the 2 candidates tried held a bump"):
        chip_tune.search(spec, load_board(), budget_s=1e9, log=lines.append, pool=pool, trajectory_s=3.0)
    assert [line.startswith(f"[{i}/2]") and "measured nothing: chip 100" in line
            for i, line in enumerate(lines, start=1)] == [True, True], lines


def test_a_drift_whose_bump_died_in_the_first_window_measured_no_drift():
    """The paper's chip on the emulator: 91 % of windows lost, 'pooled 0 deg' from the cue's last spikes."""
    result = {"populations": 10, "cue_s": 1.0, "window_s": 0.5, "median_error_populations": [0.0] + [None] * 9,
              "pooled_median_error_populations": 0.0, "bump_lost_fraction": 0.91, "cue_population": [0, 1],
              "last_window_error_per_cue_populations": [None, None], "runs": 2,
              "lost": [{"population": 0, "lost_at_s": 1.05}, {"population": 1, "lost_at_s": 1.1}]}
    assert "bump lost on 2 of 2 runs" in "\n".join(chip_runs.PROTOCOLS["drift"].lines(result))
    why = chip_runs.nothing_measured("drift", result)
    assert why and "measured no drift" in why
    held = {**result, "lost": [{"population": 0, "lost_at_s": 4.0}]}
    assert chip_runs.nothing_measured("drift", held) is None


def test_measurements_from_two_chips_are_named_each_with_its_own_seed(ring40, capsys):
    """A placement profiled on seed 1 and calibrated on seed 2 said its "calibration and profile were
    measured on mismatch seed 2", which is false for the profile."""
    from ringc.cli.chip_session import _mismatch_seed

    placement = ring40.with_measurement("profile", 1).with_measurement("calibration", 2)
    seed, origin = _mismatch_seed(None, None, placement)
    err = capsys.readouterr().err
    assert seed == 2 and "calibration was measured on" in origin and "profile" not in origin
    assert "profile on mismatch seed 1" in err and "do not apply" in err, err


def test_a_held_out_report_keeps_the_chips_that_held_a_bump(monkeypatch):
    """One held-out chip without a bump threw away the others ("measured nothing" for every regime)."""
    from ringc.backends.dynapse1.experiments import tune as chip_tune
    from ringc.errors import NothingMeasured

    def calibrate(session, repetitions, positions):
        if session.mismatch_seed == 7:
            raise NothingMeasured("bump lost on every run")
        return session.placement.with_velocity(deg_per_s_per_connection=100.0, speed_table_deg_s={
            str(k): 100.0 * k for k in range(-8, 9)}), {"weighted_fit": None}

    monkeypatch.setattr(chip_tune, "_calibrate", calibrate)
    monkeypatch.setattr(chip_tune, "track_trajectory", lambda session, traj, seed=0: 10.0 + session.mismatch_seed)
    monkeypatch.setattr(chip_tune, "trajectories", lambda seeds, regime, duration_s: [object()])
    lines = []
    held_out = chip_tune.report_held_out(load_spec(RING40_SPEC), load_board(), mismatch_seeds=(6, 7, 8),
                                         regimes=("limited",), log=lines.append)
    assert [row["mismatch_seed"] for row in held_out["limited"]] == [6, 8]
    assert any("measured nothing on chip 7" in line for line in lines), lines


def test_tune_on_one_chip_searches_and_holds_out_on_that_chip(monkeypatch, tmp_path, capsys):
    """Issue 28: `tune --mismatch-seed S` searches on chip S and holds out other trajectories and noise
    seeds on the same chip; without it the transfer mode (chips 100-101, report on 1-5) says so."""
    from ringc.backends.dynapse1.experiments import tune as chip_tune

    calls = []

    def search(spec, board, budget_s, log=print, pool=None, trajectory_s=12.0, mismatch_seeds=None):
        calls.append(("search", tuple(mismatch_seeds)))
        cand = chip_tune.candidates()[0]
        return {"best": {"candidate": chip_tune.asdict(cand), "label": cand.label(), "mean_mae_deg": 5.0},
                "tried": [], "elapsed_s": 1.0, "trajectory_s": trajectory_s,
                "tune_mismatch_seeds": list(mismatch_seeds)}

    def report(spec, board, mismatch_seeds=(), log=None, noise_offset=0, **_):
        calls.append(("report", tuple(mismatch_seeds), noise_offset))
        return {"limited": []}

    monkeypatch.setattr(chip_tune, "search", search)
    monkeypatch.setattr(chip_tune, "report_held_out", report)
    assert main(["tune", str(RING40_SPEC), "--mismatch-seed", "7", "--budget", "0.01", "-o", str(tmp_path / "a")]) == 0
    assert "tuning on the chip it will run on: mismatch seed 7" in capsys.readouterr().out
    assert calls == [("search", (7,)), ("report", (7,), 1000)]
    calls.clear()
    assert main(["tune", str(RING40_SPEC), "--budget", "0.01", "-o", str(tmp_path / "b")]) == 0
    assert "transfer mode: searching on chips [100, 101]" in capsys.readouterr().out
    assert calls == [("search", (100, 101)), ("report", (1, 2, 3, 4, 5), 0)]
    assert json.loads((tmp_path / "a" / "tune.json").read_text())["tune_mismatch_seeds"] == [7]
