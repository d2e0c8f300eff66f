"""Host-side velocity encoding, `ringc tune`, and the outputs of k(t) tracking on the emulator."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from helpers import RING40_SPEC

from ringc.backends.dynapse1.experiments.encoding import HOST_PERIOD_S, k_schedule_dither, k_schedule_round, monotone_table
from ringc.backends.dynapse1.hardware.board import Mismatch
from ringc.cli import main
from ringc.spec import load_spec

TABLE = {-2: -300.0, -1: -100.0, 0: 0.4, 1: 100.0, 2: 300.0}


def mean_commanded_speed(steps, table, start_s, stop_s):
    """Time-average of the table speed of k(t) over [start, stop)."""
    edges = [(start_s, 0)] + [(t, k) for t, k in steps] + [(stop_s, None)]
    total = sum((b[0] - a[0]) * table[a[1]] for a, b in zip(edges, edges[1:]) if a[1] is not None)
    return total / (stop_s - start_s)


@pytest.mark.parametrize("v_deg_s", [30.0, 150.0, -220.0])
def test_dithering_between_two_levels_gives_a_mean_speed_between_theirs(v_deg_s):
    """A constant v between two calibrated levels: the host alternates them so that the mean
    table speed matches v within 15 % (the sigma-delta's error is bounded by one period)."""
    velocity = np.full(10_000, math.radians(v_deg_s))          # 10 s at 1 ms
    steps = k_schedule_dither(velocity, 1e-3, TABLE, start_s=0.0)
    table = dict(zip(*monotone_table(TABLE)))
    levels = {k for _, k in steps}
    assert len(levels) == 2 and all(np.sign(k) in (0, np.sign(v_deg_s)) for k in levels)
    assert mean_commanded_speed(steps, table, 0.0, 10.0) == pytest.approx(v_deg_s, rel=0.15)


def test_dithering_below_the_onset_alternates_stillness_and_the_first_moving_level():
    table = {0: 0.0, 1: 0.0, 2: 0.3, 3: 450.0, 4: 600.0, -1: 0.0, -2: 0.0, -3: -450.0, -4: -600.0}
    steps = k_schedule_dither(np.full(5000, math.radians(45.0)), 1e-3, table, start_s=0.0)
    assert {k for _, k in steps} <= {0, 1, 2, 3}
    assert mean_commanded_speed(steps, dict(zip(*monotone_table(table))), 0.0, 5.0) == pytest.approx(45, rel=0.15)
    # rounding v / gain at 150 deg/s per connection would never leave k = 0
    assert k_schedule_round(np.full(5000, math.radians(45.0)), 1e-3, 150.0, 4, 0.0) == []


def test_a_table_is_made_monotone_and_zero_at_k_zero():
    ks, speeds = monotone_table({-1: 5.0, 0: 3.0, 1: 50.0, 2: 40.0, 3: 120.0})
    assert list(ks) == [-1, 0, 1, 2, 3] and list(speeds) == [0.0, 0.0, 50.0, 50.0, 120.0]
    assert HOST_PERIOD_S == pytest.approx(0.05)


@pytest.mark.long
def test_tune_with_a_tiny_budget_writes_a_spec_that_compiles(tmp_path, capsys, monkeypatch):
    """One candidate (the budget is spent after the first): the paper's mapping, scored, written
    (on one tuning chip here, to keep the test short)."""
    from ringc.backends.dynapse1.experiments import tune as chip_tune

    monkeypatch.setattr(chip_tune, "TUNE_MISMATCH_SEEDS", (100,))
    assert main(["tune", str(RING40_SPEC), "--target", "dynapse1", "--budget", "0.001", "-o", str(tmp_path),
                 "--no-report"]) == 0
    out = capsys.readouterr().out
    assert "[1/" in out and "MAE" in out and "budget" in out
    tuned = tmp_path / "dynapse1_ring40.tuned.yaml"
    assert load_spec(tuned).name == "dynapse1_ring40_tuned" and "0.02 s" not in tuned.read_text()   # not SI floats
    header = tuned.read_text().splitlines()[0]
    assert header.startswith("# Tuned by `ringc tune")
    assert load_spec(tuned).targets.dynapse1.populations == 10
    record = json.loads((tmp_path / "tune.json").read_text())
    assert record["tried"][0]["fits"] and record["tried"][0]["mean_mae_deg"] > 0
    assert main(["check", str(tuned), "--target", "dynapse1"]) == 0


@pytest.mark.long
def test_tracking_writes_spikes_trace_plot_and_warns_about_another_chip(tmp_path, capsys):
    chip = tmp_path / "chip"
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(chip)]) == 0
    placement = json.loads((chip / "placement.json").read_text())
    placement_path = chip / "placement.json"
    assert main(["calibrate", "--placement", str(placement_path), "--repetitions", "1", "--mismatch-seed", "1",
                 "--allow-nonlinear"]) == 0
    placement = json.loads(placement_path.read_text())
    assert placement["velocity"]["calibration"]["mismatch_seed"] == 1
    assert set(placement["velocity"]["speed_table_deg_s"]) == {str(k) for k in range(-8, 9)} - {
        str(k) for k in placement["velocity"]["calibration"]["unmeasured_ks"]}
    velocity = tmp_path / "v.csv"
    velocity.write_text("time [s],velocity [deg/s]\n0,0\n1.5,300\n2.5,0\n")
    capsys.readouterr()
    out = tmp_path / "track"
    assert main(["run", "--target", "dynapse1", "--placement", str(placement_path), "--velocity", str(velocity),
                 "--duration", "3", "--mismatch-seed", "2", "-o", str(out), "--plot"]) == 0
    captured = capsys.readouterr()
    assert "calibration was measured on mismatch seed 1; on chip 2 they do not apply" in captured.err
    errors = json.loads((out / "tracking.json").read_text())["errors"]
    assert f"a bump that never moves from the cue: MAE {errors['still_mae_deg']:.2f} deg" in captured.out
    assert ("no better than a bump that never moves" in captured.err) == (errors["mae_deg"] >= errors["still_mae_deg"])
    for name in ("tracking.json", "spikes.npz", "decoded.csv", "tracking.png"):
        assert (out / name).stat().st_size > 0
    spikes = np.load(out / "spikes.npz")
    assert len(spikes["events"]) == json.loads((out / "tracking.json").read_text())["spikes"] > 0
    assert (out / "decoded.csv").read_text().startswith("time [s],decoded [deg],truth [deg]")


@pytest.mark.long
def test_held_out_report_calibrates_each_chip_and_scores_each_regime():
    from ringc.backends.dynapse1 import load_board
    from ringc.backends.dynapse1.experiments.tune import report_held_out

    report = report_held_out(load_spec(RING40_SPEC), load_board(), mismatch_seeds=(3,), trajectory_seeds=(0,),
                             regimes=("limited",), duration_s=3.0)
    (row,) = report["limited"]
    assert row["mismatch_seed"] == 3 and row["trials"] == 1 and 0 < row["mean_mae_deg"] < 180


def test_dithered_k_moves_a_linear_chip_ring_between_two_levels():
    """On a chip ring whose speed(k) is linear (120 x 1, reach 30 deg, weight 0.1, no mismatch),
    a constant v between the k = 1 and k = 2 levels gives a bump speed between theirs, within
    15 % of v. (On the mismatched chips the bump does not follow: README, DYNAP-SE1 emulator.)"""
    from ringc.analysis.populations import angular_speed
    from ringc.backends.dynapse1 import compile_placement, load_board
    from ringc.backends.dynapse1.experiments import tune as chip_tune
    from ringc.backends.dynapse1.experiments.protocols import ChipSession, sweep_speeds
    from ringc.backends.dynapse1.experiments.runs import track
    from ringc.trajectories.signals import Signal

    spec = chip_tune.apply(load_spec(RING40_SPEC), chip_tune.Candidate(120, 1, 30.0, 0.1, 2))
    board = load_board().model_copy(update={"mismatch": Mismatch.uniform(0.0)})
    placement = compile_placement(spec, board).placement
    levels = {k: float(np.mean(v)) for k, v in sweep_speeds(ChipSession(placement, 1), [1, 2], 1,
                                                              populations=[0, 60]).items()}
    placement = placement.with_velocity(speed_table_deg_s={"0": 0.0, "1": levels[1], "2": levels[2],
                                                           "-1": -levels[1], "-2": -levels[2]})
    v_deg_s = (levels[1] + levels[2]) / 2
    result = track(ChipSession(placement, 1), Signal(1e-3, np.full(8000, math.radians(v_deg_s))), 8.0, 0.0)
    speed = math.degrees(angular_speed(result["_trace"], 2.0, 8.0))
    assert 10.0 < levels[1] < levels[2]
    assert levels[1] < speed < levels[2]
    assert speed == pytest.approx(v_deg_s, rel=0.15)


def test_a_non_finite_speed_table_in_a_placement_is_a_located_input_error(tmp_path, capsys):
    chip = tmp_path / "chip"
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(chip)]) == 0
    path = chip / "placement.json"
    text = path.read_text().replace('"deg_per_s_per_connection":null',
                                    '"deg_per_s_per_connection":null,"speed_table_deg_s":{"0":0.0,"1":NaN}')
    assert "NaN" in text
    path.write_text(text)
    capsys.readouterr()
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    line = next(i for i, row in enumerate(text.splitlines(), start=1) if "NaN" in row)
    assert f"placement.json:{line}:" in err and "NaN" in err, err


def test_the_trajectory_starts_when_the_cue_ends_and_reanchoring_cues_the_true_angle():
    """The joint holds still during the chip's cue: truth and k(t) start at its end; with
    re-anchoring, a cue from the true angle every T s (emulator runs of 3.5 s, ring40)."""
    from ringc.backends.dynapse1 import compile_placement, load_board
    from ringc.backends.dynapse1.experiments import runs as chip_runs
    from ringc.backends.dynapse1.experiments.protocols import ChipSession
    from ringc.backends.dynapse1.hardware.placement import Placement
    from ringc.trajectories.signals import Signal

    placement = compile_placement(load_spec(RING40_SPEC), load_board()).placement
    document = placement.document_copy()
    document["velocity"]["deg_per_s_per_connection"] = 30.0
    session = ChipSession(Placement(document, placement.board), mismatch_seed=1)
    velocity = Signal(1e-3, np.full(2500, math.radians(60.0)))          # 2.5 s at 60 deg/s from its start
    cue_s = session.record["cue_duration_s"]
    result = chip_runs.track(session, velocity, 2.5, math.radians(72.0), encoding="round", reanchor_s=1.0)
    t, true = result["_truth"]          # 72 deg: population 2's angle, where the cue holds the bump
    assert t[0] >= cue_s and np.degrees(true[0]) == pytest.approx(72.0 + 60.0 * (t[0] - cue_s), abs=0.5)
    assert np.degrees(true[-1] - true[0]) == pytest.approx(60.0 * (t[-1] - t[0]), abs=0.5)
    assert min(step_t for step_t, _ in result["_steps"]) >= cue_s
    assert result["_run"].time_s.max() <= cue_s + 2.5 and result["trajectory_start_s"] == cue_s
    # the anchors: cues at cue_s + 1, cue_s + 2 from the true angle there (72 + 60 and 72 + 120 deg)
    angles, starts, lengths = zip(*result["_anchors"])
    assert starts == pytest.approx((cue_s + 1, cue_s + 2)) and set(lengths) == {chip_runs.REANCHOR_CUE_S}
    assert np.degrees(angles) == pytest.approx((72.0 + 60.0, 72.0 + 120.0), abs=0.1)
    trains = session.schedule(0, cue_s=cue_s, later_cues=result["_anchors"]).trains
    assert any(np.any((tr.times_s >= cue_s + 1) & (tr.times_s < cue_s + 1.1)) for tr in trains)
    line = "\n".join(chip_runs.tracking_lines(session, result))
    assert "re-anchored every 1 s (a 0.3 s reset, then a 0.2 s cue)" in line and "from the end of the 1 s cue" in line


def test_an_ei_pool_spec_is_tuned_by_its_weights_drive_and_nmda_time_constant_on_probed_neurons():
    """`ringc tune` of an ei_pool ring keeps its wiring and moves one axis at a time from the
    spec's own setting; each candidate's placement takes the chip's probed typical neurons."""
    from helpers import SPECS

    from ringc.backends.dynapse1 import compile_placement, load_board
    from ringc.backends.dynapse1.experiments import tune as chip_tune

    spec = load_spec(SPECS / "dynapse1_ei_pool.yaml")
    pool = chip_tune.pool_candidates(spec)
    base = pool[0]
    assert (base.nmda_weight, base.gaba_b_weight, base.drive, base.tau_nmda_ms) == (0.04, 0.043, 0.9, 30.0)
    assert all(sum(getattr(c, f) != getattr(base, f) for f in ("nmda_weight", "gaba_b_weight", "drive",
                                                                 "tau_nmda_ms")) == 1 for c in pool[1:])
    tuned = chip_tune.apply(spec, pool[-1])
    d1 = tuned.targets.dynapse1
    assert d1.synapse_tau["NMDA"] == pytest.approx(pool[-1].tau_nmda_ms / 1e3) and d1.weights["AMPA"] == 0.3
    assert chip_tune.candidate_of(spec, {"nmda_weight": 0.05, "gaba_b_weight": 0.04, "drive": 0.9,
                                         "tau_nmda_ms": 30.0}) == chip_tune.PoolCandidate(0.05, 0.04, 0.9, 30.0)
    board = load_board()
    plain = compile_placement(tuned, board).placement
    probed = chip_tune.profiled_placement(tuned, board, plain, 100)

    def ring_ids(placement):
        return sorted((n["chip"], n["core"], n["neuron"]) for n in placement.document["neurons"]
                      if n.get("role", "ring") == "ring")
    assert len(ring_ids(probed)) == len(ring_ids(plain)) == 40 and ring_ids(probed) != ring_ids(plain)
