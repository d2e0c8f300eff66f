"""Bounded ring (iCub neck yaw, -50..+50 deg): stops at the limits, holds no bump out of range."""
from __future__ import annotations

import numpy as np
import pytest
from helpers import decoded_deg, decoded_many, with_cue

VELOCITIES = [0.3, 1.0, 3.0, -0.3, -1.0, -3.0]
OUT_OF_RANGE_CUES = [75.0, 180.0, 260.0]


@pytest.fixture(scope="module")
def pushed(neck_spec):
    """The bounded ring pushed at each constant velocity for 4 s (one network, a ring each)."""
    return dict(zip(VELOCITIES, decoded_many([(neck_spec, v) for v in VELOCITIES], 4.0)))


@pytest.fixture(scope="module")
def cued_outside(neck_spec):
    return dict(zip(OUT_OF_RANGE_CUES, decoded_many([(with_cue(neck_spec, c), 0.0) for c in OUT_OF_RANGE_CUES], 1.5)))


@pytest.mark.long
@pytest.mark.parametrize("velocity", VELOCITIES)
def test_constant_velocity_stops_at_the_limit(pushed, velocity):
    time_s, angle = pushed[velocity]
    limit = 50.0 * np.sign(velocity)
    final = angle[time_s > 3.5]
    assert np.abs(final - limit).max() <= 10.0, final
    assert np.ptp(final) < 3.0, "bump still moving"
    # never settles in the out-of-range region (1.5 deg allows the PVA's discretisation)
    assert np.abs(angle[time_s > 2.0]).max() <= 51.5


@pytest.mark.parametrize("cue_deg", OUT_OF_RANGE_CUES)
def test_cue_out_of_range_does_not_hold(cued_outside, cue_deg):
    time_s, angle = cued_outside[cue_deg]
    settled = angle[time_s > 1.0]
    assert np.isfinite(settled).all()
    assert np.abs(settled).max() <= 51.5, settled


def test_cue_in_range_holds(neck_spec):
    time_s, angle = decoded_deg(with_cue(neck_spec, 30.0), 2.0, velocity=0.0)
    assert np.abs(angle[time_s > 0.15] - 30.0).max() <= 3.0
