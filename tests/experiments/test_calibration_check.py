"""A calibration cannot make its spec worse (issue 31): `ringc calibrate` compares the spec before
and after on held-out trajectories of both protocols and refuses a worse result unless forced."""
from __future__ import annotations

import math

import pytest
from helpers import SPECS

from ringc.cli import main
from ringc.experiments import calibration
from ringc.experiments import calibration_check as check
from ringc.experiments.boundary_fit import with_margin
from ringc.experiments.calibration_check import Cell
from ringc.spec import load_spec
from ringc.trajectories.neck import PAPER_SPEED_DEG_S


def test_the_held_out_runs_are_not_the_evaluations():
    spec = load_spec(SPECS / "icub_neck_yaw.yaml")
    runs = check.heldout_trials(spec, trials=2, duration_s=3.0, source="numpy")
    assert [(p, r) for p, r, _, _ in runs] == [("ringc", "limited")] * 2 + [("ringc", "wide")] * 2 + \
        [("paper", "limited"), ("paper", "wide")]
    assert not set(check.heldout_seeds(5)) & set(range(20))        # the study and its report use seeds 0-19
    assert check.HELDOUT_SPEED_DEG_S != PAPER_SPEED_DEG_S           # the paper protocol's evaluation: 60 deg/s
    unbounded = spec.model_copy(update={"joint_limits": None})
    assert {p for p, _, _, _ in check.heldout_trials(unbounded, 1, 3.0, "numpy")} == {"ringc"}


def test_the_verdict_is_the_mean_over_cells_and_each_worse_cell_is_marked():
    traded = [Cell("ringc", "limited", 5.0, 5.5), Cell("ringc", "wide", 9.0, 7.0),
              Cell("paper", "limited", 6.0, 6.0), Cell("paper", "wide", 13.0, 12.0)]
    assert not check.made_worse(traded)
    lines = check.check_lines(traded, 5)
    assert lines[1].endswith("worse") and not lines[2].endswith("worse") and "not worse" in lines[-1]
    lost = [Cell("ringc", "limited", 5.0, 5.5), Cell("ringc", "wide", 9.0, 9.1)]
    assert check.made_worse(lost) and "WORSE" in check.check_lines(lost, 5)[-1]
    assert check.check_record(lost, 2)["seeds"] == [1000, 1001] and check.check_record(lost, 2)["worse"]


def test_a_bump_that_dies_never_passes_the_check():
    died = [Cell("ringc", "limited", 5.0, float("nan"), 1.0, 0.0), Cell("ringc", "wide", 9.0, 4.0)]
    assert check.made_worse(died) and died[0].worse
    halved = [Cell("ringc", "limited", 5.0, 3.0, 1.0, 0.5), Cell("ringc", "wide", 9.0, 4.0)]
    assert check.made_worse(halved)
    assert "decoded 100 % -> 50 % of samples" in check.check_lines(halved, 5)[1]


@pytest.mark.long
def test_a_calibration_that_tracks_worse_is_refused_unless_forced(tmp_path, capsys, monkeypatch):
    spec = tmp_path / "small.yaml"
    spec.write_text((SPECS / "icub_neck_yaw.yaml").read_text().replace("name: icub_neck_yaw", "name: small")
                    .replace("neurons: 120", "neurons: 60"))

    def stops(past):
        return [{"limit": limit, "speed_deg_s": v, "past_limit_deg": past, "approach_speed_ratio": 0.9}
                for limit in ("upper", "lower") for v in (30.0, 120.0)]

    def overshooting(given, boundary=True, **_):
        """A stand-in fit that triples g_sin (the bump runs three times too fast), with a boundary
        report of the fit's form (the fit itself: test_boundary_fit)."""
        g = given.kernel.g_sin
        report = {"velocities_rad_s": [1.0], "drift_at_rest_rad_s": 0.0,
                  "g_sin": {"start": {"g_sin": g, "gain": 1.0, "intercept_rad_s": 0.0},
                            "best": {"g_sin": 3 * g, "gain": 3.0, "intercept_rad_s": 0.0}}}
        if boundary:
            report["boundary"] = {"speeds_deg_s": [30.0, 120.0], "tolerance_deg": 1.0, "spacing_deg": 6.0,
                                  "within_tolerance": True, "candidates": [{"margin_rad": 0.56}, {"margin_rad": 0.62}],
                                  "before": {"margin_rad": 0.56, "worst_deg": 3.0, "stops": stops(-3.0)},
                                  "after": {"margin_rad": 0.62, "worst_deg": 0.5, "stops": stops(0.5)}}
        fitted = given.model_copy(update={"kernel": given.kernel.model_copy(update={"g_sin": 3 * g})})
        return (with_margin(fitted, 0.62) if boundary else fitted), report

    monkeypatch.setattr(calibration, "calibrate_spec", overshooting)
    monkeypatch.setattr(check, "HELDOUT_DURATION_S", 2.0)          # shorter held-out runs: the verdict is the point
    monkeypatch.setattr(check, "HELDOUT_PAPER_DURATION_S", 2.0)
    out = tmp_path / "cal"
    argv = ["calibrate", str(spec), "--no-grid", "--check-trials", "1", "-o", str(out)]
    assert main(argv) == 1
    captured = capsys.readouterr()
    assert "WORSE than the spec before calibration" in captured.out and "nothing was written" in captured.err
    assert "RINGC-E304" in captured.err and not out.exists()
    assert "Calibrate with --velocity-map or --no-boundary, or give --force" in captured.err
    assert "boundary before: out_of_range.margin 32.1 deg" in captured.out
    assert "boundary after: out_of_range.margin 35.5 deg" in captured.out and "within 1 deg" in captured.out
    assert main([*argv, "--force"]) == 0
    written = (out / "small.calibrated.yaml").read_text()
    assert "WORSE, written with --force" in written and "--force`" in written.splitlines()[0]
    assert "joint_limits.out_of_range.margin 32.1 -> 35.5 deg: the bump stops -3.00..-3.00 -> +0.50..+0.50" in written
    written_spec = load_spec(out / "small.calibrated.yaml")
    assert math.isclose(written_spec.kernel.g_sin, 3 * 0.13)
    assert math.isclose(written_spec.joint_limits.out_of_range.margin, 0.62, rel_tol=1e-6)
