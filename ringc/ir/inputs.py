"""What drives a ring: the constant drive, the cue that starts the bump, the velocity input."""
from __future__ import annotations

import types
from dataclasses import dataclass

import numpy as np

from ..errors import IRError
from .checks import check_values, frozen_array, frozen_mapping, set_frozen


@dataclass(frozen=True, eq=False)
class Drive:
    """I_drive[i]: a constant current into every neuron, at or above threshold so a bump
    survives on inhibitory recurrence alone (g_inh + g_cos < 0); lowered in the unstable region."""

    current: np.ndarray

    def __post_init__(self):
        set_frozen(self, "current", frozen_array(self.current))
        check_values("drive", "current", self.current, "f")


@dataclass(frozen=True, eq=False)
class Cue:
    """I_cue[i] = amplitude exp(-d_i^2 / (2 width^2)) for start_s <= t < start_s + duration_s,
    d_i the distance on the ring from neuron i's preferred angle to angle_rad: the brief
    current that starts the bump at the true angle (paper: 100 ms)."""

    angle_rad: float
    start_s: float
    duration_s: float
    amplitude: float
    width_rad: float
    current: np.ndarray

    def __post_init__(self):
        set_frozen(self, "current", frozen_array(self.current))
        check_values("cue", "current", self.current, "f")
        if self.duration_s < 0 or self.width_rad <= 0:
            raise IRError("cue: duration must be >= 0 and width > 0")


@dataclass(frozen=True, eq=False)
class VelocityMap:
    """Precompensation: joint velocity -> the velocity input that moves the bump at that speed
    (piecewise linear through the points; measured by `ringc calibrate`)."""

    joint_rad_s: tuple[float, ...]
    input_rad_s: tuple[float, ...]

    def __post_init__(self):
        set_frozen(self, "joint_rad_s", tuple(float(v) for v in self.joint_rad_s))
        set_frozen(self, "input_rad_s", tuple(float(v) for v in self.input_rad_s))
        if len(self.joint_rad_s) != len(self.input_rad_s) or len(self.joint_rad_s) < 2:
            raise IRError("velocity map: joint_rad_s and input_rad_s need the same length, at least 2")

    def as_dict(self) -> dict:
        return {"joint_rad_s": list(self.joint_rad_s), "input_rad_s": list(self.input_rad_s)}


@dataclass(frozen=True, eq=False)
class VelocityInput:
    """v(t), the joint velocity in `unit`, that scales the asymmetric coupling
    v(t) g_sin sin(theta_post - theta_pre). `source` is the spec's velocity section
    (none, constant, a CSV, a generator), kept as given."""

    unit: str
    source: types.MappingProxyType
    precompensation: VelocityMap | None = None

    def __post_init__(self):
        set_frozen(self, "source", frozen_mapping(self.source))
        if self.unit != "rad/s":
            raise IRError(f"velocity: unit must be 'rad/s', got {self.unit!r}")
