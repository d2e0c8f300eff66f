"""Population vector average (PVA) decoding of ring spikes (paper, Readout).

theta_hat(t) = arg sum_{spikes s in (t - window, t]} exp(i theta_{neuron(s)}),
reported as a joint angle in (centre - pi, centre + pi]; NaN where the window
holds no spike."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ir.lower import wrap_angle


@dataclass(frozen=True)
class AngleTrace:
    time_s: np.ndarray
    angle_rad: np.ndarray   # NaN where no spikes
    strength: np.ndarray    # |mean resultant vector| in [0, 1]; 1 = all spikes at one angle
    spike_count: np.ndarray


def pva(spike_times_s, spike_indices, preferred_angle_rad, duration_s, window_s, step_s,
        centre_rad: float = 0.0) -> AngleTrace:
    times = np.asarray(spike_times_s, dtype=float)
    order = np.argsort(times, kind="stable")
    times = times[order]
    vectors = np.exp(1j * np.asarray(preferred_angle_rad)[np.asarray(spike_indices, dtype=int)[order]])
    cumulative = np.concatenate([[0.0], np.cumsum(vectors)])
    grid = np.arange(1, int(np.floor(duration_s / step_s + 1e-9)) + 1) * step_s
    hi = np.searchsorted(times, grid + 1e-12, side="right")
    lo = np.searchsorted(times, grid - window_s + 1e-12, side="right")
    total = cumulative[hi] - cumulative[lo]
    count = hi - lo
    with np.errstate(invalid="ignore", divide="ignore"):
        strength = np.where(count > 0, np.abs(total) / np.maximum(count, 1), 0.0)
    angle = np.where(count > 0, centre_rad + wrap_angle(np.angle(total) - centre_rad), np.nan)
    return AngleTrace(grid, angle, strength, count)


def decode_result(result) -> AngleTrace:
    """PVA of a backend RunResult with the window and step from the spec's readout."""
    return pva(result.spike_times_s, result.spike_indices, result.preferred_angle_rad, result.duration_s,
               result.pva_window_s, result.readout_step_s, result.joint_centre_rad)
