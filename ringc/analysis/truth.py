"""A run's ground truth: the joint angle over time (read from a truth.csv), and the check that the
cue starts the bump where the truth is. Used by Brian2 tracking (experiments/tracking.py) and by
the chip's tracking (backends/dynapse1/experiments/runs.py) alike."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..spec.csvfile import read_signal


@dataclass(frozen=True)
class Truth:
    time_s: np.ndarray
    angle_rad: np.ndarray

    def at(self, time_s: np.ndarray) -> np.ndarray:
        return np.interp(time_s, self.time_s, np.unwrap(self.angle_rad))


CUE_TRUTH_TOLERANCE_DEG = 10.0


def cue_truth_warning(cue_angle_rad: float, cue_start_s: float, truth: Truth | None) -> str | None:
    """The bump starts where the cue puts it: a truth that starts elsewhere makes every error large."""
    if truth is None:
        return None
    at_cue = float(truth.at(np.array([cue_start_s]))[0])
    gap = abs(math.degrees(float(np.angle(np.exp(1j * (at_cue - cue_angle_rad))))))
    if gap <= CUE_TRUTH_TOLERANCE_DEG:
        return None
    return (f"warning: the truth is at {math.degrees(at_cue):.1f} deg when the cue starts, but the spec cues the ring "
            f"at {math.degrees(cue_angle_rad):.1f} deg ({gap:.0f} deg apart): the bump starts at the cue; give "
            f"--cue-angle {math.degrees(at_cue):.4g} (or set cue.angle in the spec)")


def read_truth(path: str | Path) -> Truth:
    time_s, angle = read_signal(path, "time", "angle", "angle")
    return Truth(time_s, angle)
