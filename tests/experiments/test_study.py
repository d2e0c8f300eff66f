"""The simulation study in its short form: trajectories, calibration, experiments, report.
The full runs are the documented commands in README; these check the pipeline and the
direction of each effect."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from helpers import NECK_SPEC, PAPER_SPEC

from ringc.cli import main
from ringc.experiments import study
from ringc.experiments.calibration import calibrated_yaml, refine_g_sin, velocity_gain
from ringc.spec import load_spec, parse_spec_text
from ringc.trajectories.neck import PHASES, mujoco_neck, neck_trajectory, numpy_neck, read_trajectory, write_trajectory

LIMIT = math.radians(50.0)


@pytest.mark.parametrize("make", [numpy_neck, mujoco_neck])
def test_limited_motion_stays_inside_and_wide_motion_presses_on_the_limits(make):
    limited, wide = make("limited", 8.0, 1), make("wide", 8.0, 1)
    assert np.abs(limited.angle_rad).max() < LIMIT - math.radians(5)
    assert (limited.phase == PHASES.index("limit")).sum() == 0
    assert np.abs(wide.angle_rad).max() > LIMIT - math.radians(1)
    assert np.abs(wide.angle_rad).max() < LIMIT + math.radians(1)      # the joint stops at its range
    at_limit = wide.phase == PHASES.index("limit")
    assert at_limit.sum() > 200 and np.all(wide.command_rad_s[at_limit] != 0)   # commands continue there
    assert np.degrees(np.abs(wide.command_rad_s).max()) <= 100.0 + 1e-9         # Gazebo neck limit


def test_target_commands_integrate_to_the_true_angle_inside_the_range():
    traj = numpy_neck("limited", 8.0, 2)
    integrated = np.cumsum(traj.command_rad_s) * 1e-3
    assert abs(integrated[-1] - traj.angle_rad[-1]) < math.radians(0.5)
    assert np.degrees(np.abs(integrated - traj.angle_rad).max()) > 1.0   # but not sample by sample: no ramps


def test_mujoco_follows_the_minimum_jerk_reference_within_a_few_degrees():
    a, b = numpy_neck("limited", 6.0, 4), mujoco_neck("limited", 6.0, 4)
    assert np.degrees(np.abs(a.angle_rad - b.angle_rad).max()) < 5.0
    assert np.array_equal(a.command_rad_s, b.command_rad_s)


def test_the_mujoco_neck_is_the_step_by_step_simulation():
    """The rollout in C gives exactly the angles of MuJoCo stepped one control at a time (sample i:
    the angle after i steps, the actuator's target of step i the reference's sample i)."""
    import mujoco

    from ringc.trajectories.neck import NECK_MJCF, STEP_S, _mujoco_follow

    limits = (-LIMIT, LIMIT)
    reference = np.clip(np.cumsum(np.random.default_rng(3).normal(0.0, 0.01, 3000)), *limits)
    model = mujoco.MjModel.from_xml_string(NECK_MJCF.format(dt=STEP_S, lo=-LIMIT, hi=LIMIT, kp=100.0, kv=2.0))
    data = mujoco.MjData(model)
    stepped = []
    for target in reference:
        stepped.append(float(data.qpos[0]))
        data.ctrl[0] = target
        mujoco.mj_step(model, data)
    followed = _mujoco_follow(mujoco, reference, limits)
    assert np.array_equal(followed, stepped) and np.abs(followed).max() > 0.1     # it moved, exactly alike


def test_trajectory_csv_round_trip(tmp_path):
    traj = neck_trajectory("wide", 4.0, 3, source="numpy")
    back = read_trajectory(write_trajectory(tmp_path / "neck.csv", traj))
    assert np.allclose(back.angle_rad, traj.angle_rad) and np.allclose(back.command_rad_s, traj.command_rad_s)
    assert np.array_equal(back.phase, traj.phase)
    assert (tmp_path / "neck.csv").read_text().splitlines()[0].startswith("time [s],angle [deg],velocity [deg/s]")


@pytest.mark.long
def test_g_sin_refinement_moves_the_gain_towards_one():
    spec = load_spec(PAPER_SPEC)
    velocities = (0.7, 1.4)
    before, _, _ = velocity_gain(spec, velocities, duration_s=2.0)
    refined = refine_g_sin(spec, velocities, max_steps=1)
    assert abs(refined["best"]["gain"] - 1.0) < abs(before - 1.0)
    assert refined["best"]["g_sin"] < spec.kernel.g_sin          # the uncalibrated gain is above 1
    report = {"velocities_rad_s": list(velocities), "g_sin": refined}
    calibrated = spec.model_copy(update={"kernel": spec.kernel.model_copy(update={"g_sin": refined["best"]["g_sin"]})})
    text = calibrated_yaml(calibrated, report, "specs/paper_ring120.yaml")
    assert text.startswith("# Calibrated by") and "gain" in text.splitlines()[3]
    assert parse_spec_text(text).kernel.g_sin == refined["best"]["g_sin"]


def test_ring360_tracks_the_instantaneous_velocity_within_5_deg():
    result = study.ring360(trials=3, seed=0, workers=2)
    assert result["mae_deg"]["n"] == 3 and result["mae_deg"]["mean"] < 5.0


@pytest.fixture(scope="module")
def neck_short():
    return study.neck(trials=3, duration_s=4.0, spec=load_spec(NECK_SPEC), workers=2)


@pytest.mark.long
def test_bounded_ring_beats_unbounded_in_wide_motion(neck_short):
    wide = neck_short["regimes"]["wide"]
    bounded = [r["mae_deg"] for r in wide["per_trial"]["bounded"]]
    unbounded = [r["mae_deg"] for r in wide["per_trial"]["unbounded"]]
    assert all(b < u for b, u in zip(bounded, unbounded))
    assert wide["paired"]["n"] == 3 and 0.0 <= wide["paired"]["t_test_p"] <= 1.0
    assert wide["phase_mae_deg"]["unbounded"]["limit"]["mean"] > wide["phase_mae_deg"]["bounded"]["limit"]["mean"]
    assert len(wide["window_mae_deg"]["bounded"]) == 4


def test_experiment_cli_writes_results_and_the_report(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["experiment", "ring360", "--trials", "2", "-o", str(out), "--workers", "1"]) == 0
    result = json.loads((out / "ring360.json").read_text())
    assert result["trials"] == 2 and result["seeds"] == [0, 1] and (out / "ring360.png").stat().st_size > 0
    assert main(["report", str(out)]) == 0
    md = (out / "report.md").read_text()
    assert "| ring360 MAE | < 5 deg |" in md and (out / "report.html").read_text().startswith("<!doctype html>")
    assert main(["report", str(tmp_path / "empty")]) == 2


@pytest.mark.long
def test_small_rings_and_low_rates_track_worse():
    """The direction of the size and rate effects (full sweeps: README)."""
    spec = load_spec(NECK_SPEC)
    sizes = study.size(sizes=(20, 120), trials=2, duration_s=4.0, spec=spec, source="numpy", workers=2)
    small, paper = sizes["per_size"]
    assert (small["neurons"], paper["neurons"]) == (20, 120)
    assert small["mae_deg"]["mean"] > paper["mae_deg"]["mean"]
    rates = study.rate(drives=(1.3, 2.5), trials=2, duration_s=4.0, spec=spec, source="numpy", workers=2)
    low, high = rates["per_drive"]
    assert low["peak_rate_hz"]["mean"] < high["peak_rate_hz"]["mean"]     # the drive sets the rate
    assert low["mae_deg"]["mean"] > high["mae_deg"]["mean"]


@pytest.mark.long
def test_results_json_is_strict_json(neck_short, tmp_path):
    """No NaN in files: the limited regime has no `limit` phase, and says so with null."""
    from ringc.experiments.study_outputs import write_experiment

    (path,) = write_experiment(neck_short, tmp_path, plot=False)

    def refuse(name):
        raise ValueError(f"non-standard JSON constant {name}")

    data = json.loads(path.read_text(), parse_constant=refuse)
    assert data["regimes"]["limited"]["phase_mae_deg"]["bounded"]["limit"]["mean"] is None


@pytest.mark.long
def test_batched_trials_equal_the_one_by_one_runs(neck_spec):
    """run_trials puts trials in one network per worker; each trial's result is the one of
    its own network (noise off: the same spikes, so the same numbers)."""
    from ringc.experiments.study import unbounded
    from ringc.experiments.trials import Trial, batches, run_batch, run_trial

    trajs = [numpy_neck("wide", 2.0, seed) for seed in (5, 6)]
    trials = [Trial(neck_spec, trajs[0]), Trial(unbounded(neck_spec), trajs[1]), Trial(neck_spec, trajs[1])]
    batched = run_batch(trials)
    for trial, together in zip(trials, batched):
        alone = run_trial(trial)
        assert together["mae_deg"] == alone["mae_deg"] and together["window_mae_deg"] == alone["window_mae_deg"]
        assert np.array_equal(together["_trace"][1], alone["_trace"][1], equal_nan=True)
    assert batches(trials, workers=2) == [[0, 1], [2]]


@pytest.mark.long
def test_neck3_reports_every_joint_bounded_and_unbounded(tmp_path):
    """The 3-DOF neck (short form): per joint and regime, bounded and unbounded MAE."""
    from ringc.experiments.study import neck3
    from ringc.experiments.study_outputs import summary_lines, write_experiment

    result = neck3(trials=2, duration_s=2.0, workers=1, source="numpy")
    for regime in ("limited", "wide"):
        joints = result["regimes"][regime]["joints"]
        assert list(joints) == ["neck_pitch", "neck_roll", "neck_yaw"]
        for x in joints.values():
            assert x["bounded"]["n"] == 2 and np.isfinite(x["bounded"]["mean"]) and np.isfinite(x["unbounded"]["mean"])
    assert len(summary_lines(result)) == 6
    names = {p.name for p in write_experiment(result, tmp_path)}
    assert names == {"neck3.json", "neck3.png"}
    from ringc.cli import main

    assert main(["report", str(tmp_path)]) == 0          # refused before: "no ring360/neck/size/rate.json"
    md = (tmp_path / "report.md").read_text()
    assert all(f"neck3 {regime}, {joint}: bounded / unbounded" in md for regime in ("limited", "wide")
               for joint in ("neck_pitch", "neck_roll", "neck_yaw"))
    assert "![neck3](neck3.png)" in md and "Short form" in md


def test_one_worker_runs_the_full_neck_study_as_one_network_within_the_memory_limit(neck_spec):
    """`experiment neck --workers 1` puts all 80 trials (20 x 2 regimes x 2 rings) in one network of
    9600 neurons; its cost check counts the rings' own synapses (80 x 120^2), not 9600^2 (which
    refused it: "would take about 9.64 GiB")."""
    from ringc.backends.brian2.model import batch_model
    from ringc.experiments.trials import Trial, batches, trial_spec, trial_velocity

    trials = [Trial(neck_spec, numpy_neck("limited", 0.05, seed)) for seed in range(80)]
    (group,) = batches(trials, workers=1)
    names = [f"trial{i}" for i in group]
    model = batch_model([trial_spec(trials[i]) for i in group], names,
                        {name: trial_velocity(trials[i]) for name, i in zip(names, group)})
    results = model.run_all(0.002)
    assert len(group) == 80 and len(results) == 80


def test_the_study_codegen_comes_from_the_option_or_the_environment(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    assert main(["experiment", "ring360", "--trials", "1", "--duration", "0.3", "--workers", "1",
                 "--codegen", "numpy", "-o", str(out)]) == 0
    assert "Brian2 code generation: numpy" in capsys.readouterr().err
    monkeypatch.setenv("RINGC_STUDY_CODEGEN", "fortran")
    assert main(["experiment", "ring360", "--trials", "1", "--duration", "0.3", "-o", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "RINGC_STUDY_CODEGEN: expected one of auto, numpy, cython (got 'fortran')" in err
    assert not (tmp_path / "x").exists()
