"""Figure like the paper's Fig. 2a: velocity on top; raster with decoded and true angle below."""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..fileio import write_bytes


def plot_run(path: str | Path, result, trace, truth_time_s=None, truth_rad=None, title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_v, ax_r) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [1, 3]})
    v = result.velocity
    t_v = np.arange(len(v.values)) * v.step_s
    ax_v.plot(t_v, np.degrees(v.values), color="tab:green", lw=1.2)
    ax_v.set_ylabel("velocity (deg/s)")
    ax_v.set_title(title)
    centre = result.joint_centre_rad
    spike_angle = centre + np.mod(result.preferred_angle_rad[result.spike_indices] - centre + np.pi, 2 * np.pi) - np.pi
    ax_r.scatter(result.spike_times_s, np.degrees(spike_angle), s=0.3, color="0.55", rasterized=True, label="spikes")
    ax_r.plot(trace.time_s, np.degrees(trace.angle_rad), color="tab:blue", lw=1.5, label="decoded (PVA)")
    if truth_rad is not None:
        ax_r.plot(truth_time_s, np.degrees(truth_rad), color="tab:red", lw=1.2, ls="--", label="true angle")
    for limit in result.joint_limits_rad or ():
        ax_r.axhline(np.degrees(limit), color="k", lw=0.8, ls=":")
    ax_r.set_ylabel("angle (deg)")
    ax_r.set_xlabel("time (s)")
    ax_r.set_ylim(np.degrees(centre) - 180, np.degrees(centre) + 180)
    ax_r.legend(loc="upper right", fontsize=8, markerscale=10)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    return write_bytes(path, buffer.getvalue())
