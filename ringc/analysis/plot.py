"""Figure like the paper's Fig. 2a: velocity on top; raster with decoded and true angle below."""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..fileio import write_bytes


def _angle_panel(ax, result, trace, truth_time_s, truth_rad, reference_label: str) -> None:
    """Spikes at their preferred angles, the PVA estimate, the reference angle and the limits."""
    centre = result.joint_centre_rad
    spike_angle = centre + np.mod(result.preferred_angle_rad[result.spike_indices] - centre + np.pi, 2 * np.pi) - np.pi
    ax.scatter(result.spike_times_s, np.degrees(spike_angle), s=0.3, color="0.55", rasterized=True, label="spikes")
    ax.plot(trace.time_s, np.degrees(trace.angle_rad), color="tab:blue", lw=1.5, label="decoded (PVA)")
    if truth_rad is not None:
        ax.plot(truth_time_s, np.degrees(truth_rad), color="tab:red", lw=1.2, ls="--", label=reference_label)
    for limit in result.joint_limits_rad or ():
        ax.axhline(np.degrees(limit), color="k", lw=0.8, ls=":")
    ax.set_ylabel("angle (deg)")
    ax.set_ylim(np.degrees(centre) - 180, np.degrees(centre) + 180)
    ax.legend(loc="upper right", fontsize=8, markerscale=10)


def plot_run(path: str | Path, result, trace, truth_time_s=None, truth_rad=None, title: str = "",
             reference_label: str = "true angle") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_v, ax_r) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [1, 3]})
    v = result.velocity
    t_v = np.arange(len(v.values)) * v.step_s
    ax_v.plot(t_v, np.degrees(v.values), color="tab:green", lw=1.2)
    ax_v.set_ylabel("velocity (deg/s)")
    ax_v.set_title(title)
    _angle_panel(ax_r, result, trace, truth_time_s, truth_rad, reference_label)
    ax_r.set_xlabel("time (s)")
    return save_figure(plt, fig, path)


def plot_joints(path: str | Path, panels: list[tuple]) -> Path:
    """One figure, a panel per joint: (name, result, trace, reference_rad on the trace's times, its label)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.8 * len(panels)), sharex=True, squeeze=False)
    for ax, (name, result, trace, reference_rad, label) in zip(axes[:, 0], panels):
        _angle_panel(ax, result, trace, trace.time_s, reference_rad, label)
        ax.set_title(name, fontsize=9)
    axes[-1, 0].set_xlabel("time (s)")
    return save_figure(plt, fig, path)


def save_figure(plt, fig, path, dpi: int = 110) -> Path:
    """The figure as PNG through fileio (all or nothing, like every output), then closed."""
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    plt.close(fig)
    return write_bytes(path, buffer.getvalue())
