"""Population vector average, numpy only. ringc decodes with it, and `ringc compile
--target brian2` copies this file verbatim into the generated module, so a script
that imports the module decodes exactly as ringc does without installing ringc.

theta_hat(t) = arg sum_{spikes s in (t - window, t]} exp(i theta_{neuron(s)}) at
t = step, 2 step, ..., reported in (centre - pi, centre + pi]; NaN where the
window holds no spike."""
import numpy as np


def decode(spike_times_s, spike_indices, preferred_angle_rad, duration_s, window_s=0.05, step_s=0.01,
           centre_rad=0.0):
    """(time_s, angle_rad, strength, spike_count) arrays of the PVA trace."""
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
    offset = np.angle(total) - centre_rad
    wrapped = np.pi - np.mod(np.pi - offset, 2 * np.pi)          # into (-pi, pi]
    angle = np.where(count > 0, centre_rad + wrapped, np.nan)
    return grid, angle, strength, count
