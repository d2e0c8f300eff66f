"""`ringc calibrate` on a bounded spec places the out-of-range region so the bump stops at each
limit (issue 31: the bundled region stopped it 2-4 deg short)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import NECK_SPEC, SPECS

from ringc.experiments.boundary_fit import (
    STOP_TOLERANCE_DEG,
    Stop,
    fit_margin,
    margin_candidates,
    minimax_key,
    stalled,
    stop_lines,
    with_margin,
)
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
