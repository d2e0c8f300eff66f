"""The host's velocity encoding: a velocity trace v(t) -> the schedule k(t) of
velocity connections it writes into the chip's CAM slots, one decision per
host period.

- `round`: k = round(v / gain), the paper's proportional rule (needs a linear
  speed(k); on a ring with an onset it does nothing below it).
- `dither`: first-order sigma-delta on the *measured* speed(k) table: each
  period the host picks, of the two calibrated levels around v, the one that
  brings the commanded angle (sum of table speeds x period) closest to the
  integral of v. The bump's mean speed then follows v between levels, including
  below the onset, where it alternates between standing still and the first
  moving level."""
from __future__ import annotations

import math

import numpy as np

from ....errors import InputError

HOST_PERIOD_S = 0.05   # how often the host rewrites velocity CAM slots
ENCODINGS = ("dither", "round")


def monotone_table(table_deg_s: dict[int, float]) -> tuple[np.ndarray, np.ndarray]:
    """(k levels, speeds) sorted by k, speeds made non-decreasing (a running max from k = 0
    upwards and a running min downwards), with k = 0 pinned at speed 0 (no connections,
    no commanded motion): a dithering host must never pick a level whose sign is wrong."""
    ks = np.array(sorted(table_deg_s), dtype=np.int64)
    speeds = np.array([float(table_deg_s[k]) for k in ks])
    if 0 not in ks:
        raise InputError("a speed(k) table needs k = 0")
    zero = int(np.flatnonzero(ks == 0)[0])
    speeds[zero] = 0.0
    speeds[zero:] = np.maximum.accumulate(np.maximum(speeds[zero:], 0.0))
    speeds[:zero + 1] = np.minimum.accumulate(np.minimum(speeds[:zero + 1], 0.0)[::-1])[::-1]
    return ks, speeds


def _period_means(velocity_rad_s: np.ndarray, step_s: float, start_s: float, host_period_s: float):
    per = max(1, int(round(host_period_s / step_s)))
    for i in range(0, len(velocity_rad_s), per):
        t = i * step_s
        if t >= start_s:
            yield t, math.degrees(float(np.mean(velocity_rad_s[i:i + per]))), per * step_s


def changes_only(decisions) -> list[tuple[float, int]]:
    steps, last = [], 0
    for t, k in decisions:
        if k != last:
            steps.append((t, k))
            last = k
    return steps


def k_schedule_round(velocity_rad_s: np.ndarray, step_s: float, deg_per_s_per_connection: float, max_k: int,
                     start_s: float, host_period_s: float = HOST_PERIOD_S) -> list[tuple[float, int]]:
    """k(t) = round(v / gain), clipped to +-K, as (time, k) changes."""
    if not deg_per_s_per_connection or not math.isfinite(deg_per_s_per_connection):
        raise InputError("the placement has no velocity calibration")
    return changes_only((t, int(np.clip(round(v / deg_per_s_per_connection), -max_k, max_k)))
                        for t, v, _ in _period_means(velocity_rad_s, step_s, start_s, host_period_s))


class DitherEncoder:
    """The sigma-delta of k_schedule_dither one host period at a time (the live host loop's):
    decide(v) picks, of the two calibrated levels around v, the one that brings the commanded
    angle closest to the integral of v, and carries the remainder to the next period."""

    def __init__(self, table_deg_s: dict[int, float], host_period_s: float = HOST_PERIOD_S):
        self.ks, self.speeds = monotone_table(table_deg_s)
        self.period_s = host_period_s
        self.error_deg = 0.0          # integral of v minus the angle commanded so far

    def decide(self, v_deg_s: float, period_s: float | None = None) -> int:
        period = self.period_s if period_s is None else period_s
        want = self.error_deg + v_deg_s * period
        upper = int(np.clip(np.searchsorted(self.speeds, v_deg_s), 0, len(self.ks) - 1))
        lower = max(upper - 1, 0)
        choice = min({lower, upper}, key=lambda j: (abs(want - self.speeds[j] * period), abs(self.ks[j])))
        self.error_deg = want - self.speeds[choice] * period
        return int(self.ks[choice])


def k_schedule_dither(velocity_rad_s: np.ndarray, step_s: float, table_deg_s: dict[int, float], start_s: float,
                      host_period_s: float = HOST_PERIOD_S) -> list[tuple[float, int]]:
    """Sigma-delta over the calibrated levels (module docstring), as (time, k) changes."""
    encoder = DitherEncoder(table_deg_s, host_period_s)
    return changes_only((t, encoder.decide(v, period))
                        for t, v, period in _period_means(velocity_rad_s, step_s, start_s, host_period_s))
