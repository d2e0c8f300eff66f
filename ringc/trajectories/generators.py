"""Velocity profiles whose true angle is known exactly."""
from __future__ import annotations

import math

import numpy as np

from .signals import VELOCITY_STEP_S, Signal


def piecewise_constant(segments: list[tuple[float, float]], step_s: float = VELOCITY_STEP_S) -> Signal:
    """Signal from consecutive (duration_s, velocity_rad_per_s) segments."""
    values = [np.full(int(round(d / step_s)), v, dtype=float) for d, v in segments]
    return Signal(step_s, np.concatenate(values))


# Demo: still during the 100 ms cue, then moves both ways at 0.5-2 rad/s (29-115 deg/s,
# inside the iCub Gazebo neck limit of 100 deg/s except the last fast sweep), with a pause.
DEMO_SEGMENTS = [(0.1, 0.0), (0.5, 1.0), (0.6, -1.5), (0.3, 0.0), (0.8, 2.0), (0.7, -0.8)]
DEMO_START_DEG = 0.0


def demo_profile() -> tuple[Signal, float]:
    """(velocity signal, start angle in rad) of the `ringc demo` run: 3 s in all."""
    return piecewise_constant(DEMO_SEGMENTS), math.radians(DEMO_START_DEG)
