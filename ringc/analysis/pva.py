"""Population vector average (PVA) decoding of ring spikes (paper, Readout).

theta_hat(t) = arg sum_{spikes s in (t - window, t]} exp(i theta_{neuron(s)}),
reported as a joint angle in (centre - pi, centre + pi]; NaN where the window
holds no spike."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .pva_core import decode


@dataclass(frozen=True)
class AngleTrace:
    time_s: np.ndarray
    angle_rad: np.ndarray   # NaN where no spikes
    strength: np.ndarray    # |mean resultant vector| in [0, 1]; 1 = all spikes at one angle
    spike_count: np.ndarray


def pva(spike_times_s, spike_indices, preferred_angle_rad, duration_s, window_s, step_s,
        centre_rad: float = 0.0) -> AngleTrace:
    return AngleTrace(*decode(spike_times_s, spike_indices, preferred_angle_rad, duration_s, window_s, step_s,
                              centre_rad))


def decode_result(result) -> AngleTrace:
    """PVA of a backend RunResult with the window and step from the spec's readout."""
    return pva(result.spike_times_s, result.spike_indices, result.preferred_angle_rad, result.duration_s,
               result.pva_window_s, result.readout_step_s, result.joint_centre_rad)
