"""`ringc calibrate` on a bounded spec places the out-of-range region so the bump stops at each
limit (issue 31: the bundled region stopped it 2-4 deg short)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import NECK_SPEC, SPECS

from ringc import build_ir
from ringc.experiments import boundary_fit, trials
from ringc.experiments.boundary_fit import (
    STOP_TOLERANCE_DEG,
    Stop,
    _stops,
    approaches,
    fit_margin,
    margin_candidates,
    minimax_key,
    shortfall,
    stalled,
    stop_lines,
    with_margin,
)
from ringc.ir import Limits
from ringc.spec import load_spec


def test_every_candidate_margin_puts_the_region_edge_halfway_between_two_neurons():
    spec = load_spec(NECK_SPEC)                     # 120 neurons every 3 deg, limits +-50 deg, margin 32 deg
    candidates = np.degrees(margin_candidates(spec))
    past = np.arange(1.0, 130.0, 3.0)               # neurons at 51, 54, ... deg: 1, 4, 7, ... deg past the limit
    gaps = [np.min(np.abs(past - m)) for m in candidates]
    assert np.allclose(gaps, 1.5) and len(set(np.round(candidates, 6))) == len(candidates)
    assert 32.5 in np.round(candidates, 6) and 35.5 in np.round(candidates, 6)
    assert candidates.min() >= 16.0 and candidates.max() < 48.0       # 0.5 to 1.5 x the spec's margin


def test_the_fit_compares_the_worst_stop_first_then_the_next():
    def stops(*past):
        return [Stop("upper", 30.0 * (i + 1), p, 1.0) for i, p in enumerate(past)]

    assert minimax_key(stops(-10.0, 0.2, 0.3)) < minimax_key(stops(-10.0, 2.0, 0.1))
    assert minimax_key(stops(0.9, -0.9)) < minimax_key(stops(0.1, 1.2))
    assert minimax_key(stops(float("nan"), 0.0)) > minimax_key(stops(50.0, 0.0))


def test_an_approach_left_far_short_is_named_as_stalled():
    after = [Stop("upper", 30.0, -10.6, 0.7).__dict__, Stop("upper", 60.0, 1.4, 1.0).__dict__]
    assert stalled(after, spacing_deg=6.0) == ["30 deg/s (upper)"]
    report = {"speeds_deg_s": [30.0, 60.0], "tolerance_deg": 1.0, "spacing_deg": 6.0, "within_tolerance": False,
              "candidates": [{"margin_rad": 0.5}, {"margin_rad": 0.65}, {"margin_rad": 0.8}],
              "before": {"margin_rad": 0.56, "worst_deg": 10.6, "stops": after},
              "after": {"margin_rad": 0.65, "worst_deg": 10.6, "stops": after}}
    assert "NOT within 1 deg" in stop_lines(report)[-1] and "stalled short of the limit at 30 deg/s" in stop_lines(report)[-1]


@pytest.mark.long
def test_the_fitted_margin_stops_the_bump_within_a_degree_of_both_limits():
    # the recommended spec's kernel (g_sin and map fitted) with the region it had before the fit
    spec = with_margin(load_spec(SPECS / "icub_neck_yaw_calibrated_map.yaml"), math.radians(32.0))
    fitted, report = fit_margin(spec, speeds_deg_s=(30.0, 120.0))      # the slowest and fastest approach
    before = [s["past_limit_deg"] for s in report["before"]["stops"]]
    after = [s["past_limit_deg"] for s in report["after"]["stops"]]
    assert max(before) < -1.5                             # the bundled 32 deg stops it short at every speed
    assert max(abs(x) for x in after) <= STOP_TOLERANCE_DEG and report["within_tolerance"]
    assert {s["limit"] for s in report["after"]["stops"]} == {"upper", "lower"}
    assert fitted.joint_limits.out_of_range.margin == report["after"]["margin_rad"] != spec.joint_limits.out_of_range.margin
    assert math.degrees(fitted.joint_limits.out_of_range.margin) in np.degrees(margin_candidates(spec))


def _limits(spec, lower_deg: float, upper_deg: float, margin_deg: float):
    limits = spec.joint_limits.model_copy(update={
        "lower": math.radians(lower_deg), "upper": math.radians(upper_deg),
        "out_of_range": spec.joint_limits.out_of_range.model_copy(update={"margin": math.radians(margin_deg)})})
    return spec.model_copy(update={"joint_limits": limits})


def _unstable(spec) -> tuple:
    return tuple(build_ir(spec).rings[0].product(Limits).unstable)


@pytest.mark.parametrize("lower, upper, margin", [(-31.0, 70.0, 30.0), (100.0, 170.0, 40.0), (-47.0, 50.0, 32.0)])
def test_the_candidates_are_every_region_once_on_asymmetric_limits(lower, upper, margin):
    spec = _limits(load_spec(NECK_SPEC), lower, upper, margin)
    masks = [_unstable(with_margin(spec, m)) for m in margin_candidates(spec)]
    assert len(set(masks)) == len(masks)                                     # each a region of its own
    fine = np.radians(np.arange(0.5 * margin + 0.01, min(1.5 * margin, 180 - (upper - lower) / 2) - 0.01, 0.25))
    assert {_unstable(with_margin(spec, m)) for m in fine} <= set(masks)     # and none missed


def test_a_window_without_spikes_does_not_erase_the_stop():
    t = np.arange(0.0, 3.0, 0.01)
    angle = np.radians(np.minimum(60.0 * t, 49.5))
    angle[0] = angle[120] = np.nan
    past, ratio = _stops(t, angle, 0.0, 3.0, math.radians(50.0), 1, 60.0)
    assert past == pytest.approx(-0.5) and 0.9 < ratio <= 1.0
    down, _ = _stops(t, -angle, 0.0, 3.0, math.radians(-50.0), -1, 60.0)     # the lower limit: the same sign rule
    assert down == pytest.approx(-0.5)


def test_the_fit_takes_the_margin_whose_stops_are_nearest_across_networks(monkeypatch):
    """A stand-in for the Brian2 runs: every approach stops (margin - 35.5 deg) past its limit, so
    35.5 deg must win, whatever the networks the runs are split into."""
    spec = load_spec(NECK_SPEC)
    calls = []

    def fake_runs(runs, duration_s):
        calls.append(len(runs))
        out = []
        for s, v in runs:
            limit = s.joint_limits.upper if v > 0 else s.joint_limits.lower
            past = math.degrees(s.joint_limits.out_of_range.margin) - 35.5 + abs(math.degrees(v)) / 100.0
            t = np.arange(0.0, duration_s + 0.1, 0.01)
            final = limit + math.copysign(math.radians(past), v)
            angle = np.clip(v * t, min(0.0, final), max(0.0, final))
            out.append((None, type("Trace", (), {"time_s": t, "angle_rad": angle})(), 0.1))
        return out

    monkeypatch.setattr(trials, "constant_velocity_runs", fake_runs)
    monkeypatch.setattr(boundary_fit, "MAX_BATCH_SYNAPSES", 120 ** 2 * 5)        # 5 rings a network
    steps = []
    fitted, report = fit_margin(spec, progress=lambda *a: steps.append(1))
    runs = (1 + len(margin_candidates(spec))) * len(approaches(spec))
    assert sum(calls) == runs and max(calls) == 5 and len(steps) == len(calls) == boundary_fit.boundary_steps(spec)
    assert math.degrees(report["after"]["margin_rad"]) == pytest.approx(35.5)
    assert [s["limit"] for s in report["after"]["stops"]] == ["upper"] * 4 + ["lower"] * 4
    assert [round(s["past_limit_deg"], 6) for s in report["after"]["stops"]] == [0.3, 0.6, 0.9, 1.2] * 2
    lines = boundary_fit.header_lines(report)
    assert "32.0 -> 35.5 deg" in lines[0] and "within 1 deg" in lines[1]


def test_a_miss_says_why_as_far_as_the_measurement_goes():
    stops = [Stop("upper", 30.0, float("nan"), float("nan")).__dict__, Stop("upper", 60.0, 1.4, 1.0).__dict__]
    report = {"spacing_deg": 3.0, "candidates": [{"margin_rad": 0.5}, {"margin_rad": 0.6}, {"margin_rad": 0.7}],
              "after": {"margin_rad": 0.6, "stops": stops}}
    assert "nothing was measured there" in shortfall(report)[0]
    report["after"]["stops"] = stops[1:]
    assert shortfall(report) == ["the region's edge moves one neuron at a time, so a margin alone gets no nearer on "
                                 "this ring"]
    report["after"]["margin_rad"] = 0.7
    assert "end of the range searched" in shortfall(report)[0]
