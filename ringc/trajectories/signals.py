"""Velocity inputs as sampled signals on a regular grid, and the true angle
they imply. Samples are held until the next one (zero-order hold): the robot's
target-velocity commands are piecewise constant."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..spec.csvfile import read_signal
from ..spec.models import ConstantVelocity, CsvVelocity, ListVelocity, NoVelocity, Spec

VELOCITY_STEP_S = 1e-3  # grid of the velocity TimedArray; commands change far slower


@dataclass(frozen=True)
class Signal:
    """values[k] holds over [k*step_s, (k+1)*step_s); the last value holds afterwards."""

    step_s: float
    values: np.ndarray

    def at(self, time_s: np.ndarray) -> np.ndarray:
        k = np.clip(np.floor(np.asarray(time_s) / self.step_s + 1e-9).astype(int), 0, len(self.values) - 1)
        return self.values[k]


def hold_on_grid(time_s: np.ndarray, values: np.ndarray, duration_s: float, step_s: float = VELOCITY_STEP_S) -> Signal:
    """Zero-order-hold samples (time_s, values) onto a grid covering duration_s; 0 before the first sample."""
    grid = np.arange(int(np.ceil(duration_s / step_s + 1e-9))) * step_s
    index = np.searchsorted(time_s, grid + 1e-12, side="right") - 1
    sampled = np.where(index >= 0, values[np.clip(index, 0, None)], 0.0)
    return Signal(step_s, sampled.astype(float))


def velocity_signal(spec: Spec, spec_path: str | Path | None = None, duration_s: float | None = None) -> Signal:
    """The spec's velocity input in rad/s on a regular grid."""
    duration_s = spec.simulation.duration if duration_s is None else duration_s
    v = spec.velocity
    if isinstance(v, NoVelocity):
        return Signal(VELOCITY_STEP_S, np.zeros(max(1, int(np.ceil(duration_s / VELOCITY_STEP_S)))))
    if isinstance(v, ConstantVelocity):
        start = spec.cue.start + spec.cue.duration if v.start is None else v.start
        return hold_on_grid(np.array([0.0, start]), np.array([0.0, v.value]), duration_s)
    if isinstance(v, ListVelocity):
        times = np.arange(len(v.values)) * v.step
        return hold_on_grid(times, np.array(v.values), duration_s)
    if isinstance(v, CsvVelocity):
        base = Path(spec_path).parent if spec_path else Path.cwd()
        time_s, vel = read_velocity_csv(base / v.file, v.time_column, v.velocity_column)
        return hold_on_grid(time_s, vel, duration_s)
    raise AssertionError(f"unhandled velocity kind {v!r}")


def read_velocity_csv(path: str | Path, time_column: str = "time", velocity_column: str = "velocity"):
    return read_signal(path, time_column, velocity_column, "angular velocity")


def integrate_angle(start_rad: float, velocity: Signal, time_s: np.ndarray, start_s: float = 0.0) -> np.ndarray:
    """True angle of a joint that starts at start_rad at start_s and follows the velocity exactly."""
    cumulative = np.concatenate([[0.0], np.cumsum(velocity.values) * velocity.step_s])
    grid_t = np.arange(len(cumulative)) * velocity.step_s
    angle_at = lambda t: np.interp(t, grid_t, cumulative)  # noqa: E731  (exact for piecewise-constant v)
    return start_rad + angle_at(np.asarray(time_s)) - angle_at(start_s)


def commanded_angle(start_rad: float, velocity: Signal, time_s: np.ndarray,
                    limits_rad: tuple[float, float] | None = None) -> np.ndarray:
    """The angle a joint reaches when it follows the velocity command exactly from start_rad at 0 s,
    stopping at its limits (a real joint does: the command into a limit moves nothing, the reverse
    command leaves it at once). The reference a run is scored against when no truth is given."""
    steps = velocity.values * velocity.step_s
    if limits_rad is None:
        angle = start_rad + np.concatenate([[0.0], np.cumsum(steps)])
    else:
        lower, upper = limits_rad
        angle = np.empty(len(steps) + 1)
        angle[0] = current = min(max(start_rad, lower), upper)
        for k, step in enumerate(steps, start=1):      # clamped each step: no closed form
            current = min(max(current + step, lower), upper)
            angle[k] = current
    grid_t = np.arange(len(angle)) * velocity.step_s
    return np.interp(np.asarray(time_s), grid_t, angle)
