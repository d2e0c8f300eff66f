"""Decoding a chip ring from its populations (the paper's hardware analysis).

Spike counts per population in consecutive windows; the angle by PVA over
population angles; the peak-firing population; statistics for the protocols:
mean +- t*SEM and the inverse-variance weighted line fit (w = 1/SEM^2)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .metrics import LineFit, line_fit


@dataclass(frozen=True)
class PopulationTrace:
    time_s: np.ndarray          # window starts
    counts: np.ndarray          # [window, population]
    angle_rad: np.ndarray       # PVA over populations (nan where silent)
    population_angle_rad: np.ndarray

    @property
    def peak_population(self) -> np.ndarray:
        return np.where(self.counts.sum(axis=1) > 0, self.counts.argmax(axis=1), -1)


def population_trace(spike_time_s, spike_population, population_angle_rad, duration_s: float,
                     window_s: float = 0.05) -> PopulationTrace:
    return _trace(np.floor(np.asarray(spike_time_s) / window_s).astype(np.int64), spike_population,
                  population_angle_rad, duration_s, window_s)


def events_trace(timestamp_us, spike_population, population_angle_rad, duration_s: float,
                 window_s: float = 0.05) -> PopulationTrace:
    """population_trace of samna-like events (integer us timestamps, as a board records them):
    windows counted in whole microseconds, so the emulator's events and a board's recording of
    the same spikes decode alike (no float rounding at a window's edge)."""
    window_us = int(round(window_s * 1e6))
    return _trace(np.asarray(timestamp_us, dtype=np.int64) // window_us, spike_population, population_angle_rad,
                  duration_s, window_s)


def _trace(w: np.ndarray, spike_population, population_angle_rad, duration_s: float,
           window_s: float) -> PopulationTrace:
    """Spike counts per window index w and population, and their PVA."""
    n_windows = int(round(duration_s / window_s))
    angles = np.asarray(population_angle_rad)
    counts = np.zeros((n_windows, len(angles)), dtype=np.int64)
    keep = (w >= 0) & (w < n_windows)
    np.add.at(counts, (w[keep], np.asarray(spike_population)[keep]), 1)
    vector = counts @ np.exp(1j * angles)
    angle = np.where(counts.sum(axis=1) > 0, np.angle(vector), np.nan)
    return PopulationTrace(np.arange(n_windows) * window_s, counts, angle, angles)


def population_distance(a, b, populations: int) -> np.ndarray:
    """Circular distance in populations."""
    d = np.abs(np.asarray(a) - np.asarray(b)) % populations
    return np.minimum(d, populations - d)


def angular_speed(trace: PopulationTrace, t_start_s: float, t_stop_s: float) -> float:
    """rad/s: slope of a line fit to the unwrapped PVA angle over [t_start, t_stop] (nan if silent)."""
    keep = (trace.time_s >= t_start_s) & (trace.time_s <= t_stop_s) & np.isfinite(trace.angle_rad)
    if keep.sum() < 3:
        return float("nan")
    return line_fit(trace.time_s[keep], np.unwrap(trace.angle_rad[keep])).slope


@dataclass(frozen=True)
class MeanCI:
    mean: float
    sem: float
    half_width: float   # t_{0.975, n-1} * SEM
    n: int


def mean_ci(values, confidence: float = 0.95) -> MeanCI:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    n = len(v)
    if n == 0:
        return MeanCI(float("nan"), float("nan"), float("nan"), 0)
    # Student's t quantile from scipy.special (the same function scipy.stats.t.ppf calls), imported
    # here: scipy.stats takes 1-1.5 s to import in every chip command, scipy.special about 0.3 s
    from scipy.special import stdtrit

    sem = float(v.std(ddof=1) / np.sqrt(n)) if n > 1 else 0.0
    t = float(stdtrit(n - 1, 0.5 + confidence / 2)) if n > 1 else 0.0
    return MeanCI(float(v.mean()), sem, t * sem, n)


def weighted_fit(x, means, sems) -> LineFit:
    """Inverse-variance weighted line fit, w = 1/SEM^2 (a zero SEM gets the largest finite weight)."""
    sems = np.asarray(sems, dtype=float)
    positive = sems[sems > 0]
    floor = positive.min() if len(positive) else 1.0
    return line_fit(np.asarray(x, float), np.asarray(means, float), weights=1.0 / np.maximum(sems, floor) ** 2)
