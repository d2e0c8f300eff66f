"""Figures of the hardware protocols, like the paper's Fig. 3."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _figure(*shape, **kw):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt, *plt.subplots(*shape, **kw)


def _save(plt, fig, path) -> Path:
    from .plot import save_figure

    return save_figure(plt, fig, path)


def plot_drift(path, result: dict) -> Path:
    plt, fig, ax = _figure(figsize=(7, 3.5))
    data = [[e for e in window if np.isfinite(e)] for window in result["error_populations"]]
    labels = [f"{a:g}-{b:g}" for a, b in result["windows_s"]]
    ax.boxplot(data)
    ax.set_xticks(range(1, len(labels) + 1), labels, rotation=30, fontsize=8)
    ax.set_xlabel("time after cue offset (s)")
    ax.set_ylabel("peak-population error (populations)")
    ax.set_title(f"drift: {result['cued_populations']} cued populations, pooled")
    return _save(plt, fig, path)


def _raster(ax, run, session) -> None:
    """Spikes by population, the neurons of a population stacked within its row."""
    pop = session.population[run.neuron_index]
    m = session.record["neurons_per_population"]
    local = np.array([r["neuron"] for r in session.placement.neurons])[run.neuron_index] % m
    ax.scatter(run.time_s, pop + local / m, s=0.4, color="k", rasterized=True)


def plot_raster(path, run, session, title: str, k_steps=()) -> Path:
    plt, fig, ax = _figure(figsize=(9, 3.5))
    _raster(ax, run, session)
    for t, k in k_steps:
        ax.axvline(t, color="tab:red", lw=0.6, ls=":")
        ax.text(t, session.populations + 0.1, f"k={k}", fontsize=7, color="tab:red")
    ax.set_ylim(0, session.populations + 0.6)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("population")
    ax.set_title(title)
    return _save(plt, fig, path)


def plot_velocity_sweep(path, result: dict) -> Path:
    plt, fig, ax = _figure(figsize=(5, 4))
    ks = [x["k"] for x in result["per_k"]]
    mean = [x["mean_deg_s"] for x in result["per_k"]]
    ci = [x["ci95_half_width_deg_s"] for x in result["per_k"]]
    ax.errorbar(ks, mean, yerr=ci, fmt="o", color="k", capsize=3, label="mean +- 95% CI")
    for name, style in (("weighted_fit", "tab:blue"), ("weighted_fit_moving", "tab:red")):
        fit = result.get(name)
        if fit:
            xs = np.array(fit.get("ks", ks), dtype=float)
            ax.plot(xs, fit["slope_deg_s_per_connection"] * xs + fit["intercept_deg_s"], color=style,
                    label=f"{name.replace('_', ' ')}: R^2 {fit['r_squared']:.3f}")
    ax.set_xlabel("velocity connections k")
    ax.set_ylabel("bump angular velocity (deg/s)")
    ax.legend(fontsize=7)
    return _save(plt, fig, path)


def plot_tracking(path, result: dict, session) -> Path:
    """Raster (top) and decoded angle vs truth (bottom) of a k(t) tracking run on the chip."""
    plt, fig, axes = _figure(figsize=(9, 6), nrows=2)
    _raster(axes[0], result["_run"], session)
    axes[0].set_ylabel("population")
    axes[0].set_title(f"{session.ring} on the emulated chip (mismatch seed {session.mismatch_seed})")
    trace, (t_true, true) = result["_trace"], result["_truth"]
    axes[1].plot(trace.time_s, np.degrees(trace.angle_rad), ".", ms=1.5, color="tab:blue", label="decoded (PVA)")
    axes[1].plot(t_true, np.degrees(true), color="k", lw=1, label="truth")
    axes[1].set_xlabel("time (s)")
    axes[1].set_ylabel("angle (deg)")
    axes[1].legend(fontsize=7)
    return _save(plt, fig, path)
