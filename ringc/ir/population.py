"""The ring's neurons: one LIF population, and the joint it encodes."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import IRError
from .checks import check_vector, frozen_array, set_frozen


@dataclass(frozen=True, eq=False)
class Population:
    """N leaky integrate-and-fire neurons with preferred angles on the ring:

        tau_m dv/dt = -v + I_drive + I_cue(t) + I_syn + noise_sigma sqrt(tau_m) xi(t)
        tau_syn dI_syn/dt = -I_syn        (each presynaptic spike adds spike_scale W[post, pre])
        v > threshold: spike, v <- reset, held for refractory_s

    (paper, Methods; currents in units of the threshold-to-reset span). `initial_v` is
    "reset" (every v starts at reset) or "uniform" (v drawn in [reset, threshold)).
    The joint: its limits in rad (None: an unbounded joint) and the centre of the limits,
    around which a neuron's ring angle is unwrapped to a joint angle; `in_range[i]`: neuron i's
    joint angle lies within the limits (all True until the `boundary` pass)."""

    size: int
    preferred_angle_rad: np.ndarray
    tau_m_s: float
    tau_syn_s: float
    refractory_s: float
    threshold: float
    reset: float
    noise_sigma: float
    initial_v: str
    joint_limits_rad: tuple[float, float] | None
    joint_centre_rad: float
    in_range: np.ndarray | None = None

    def __post_init__(self):
        if not (isinstance(self.size, int) and self.size > 0):
            raise IRError(f"population size must be a positive int, got {self.size!r}")
        set_frozen(self, "preferred_angle_rad", frozen_array(self.preferred_angle_rad))
        set_frozen(self, "in_range", frozen_array(np.ones(self.size, dtype=bool) if self.in_range is None
                                                  else self.in_range, bool))
        if self.joint_limits_rad is not None:
            set_frozen(self, "joint_limits_rad", tuple(self.joint_limits_rad))
        check_vector("population", "preferred_angle_rad", self.preferred_angle_rad, self.size, "f")
        check_vector("population", "in_range", self.in_range, self.size, "b")
        if not self.threshold > self.reset:
            raise IRError("population: threshold must exceed reset")
        if min(self.tau_m_s, self.tau_syn_s) <= 0 or self.refractory_s < 0 or self.noise_sigma < 0:
            raise IRError("population: time constants must be positive, refractory and noise non-negative")
        if self.initial_v not in ("reset", "uniform"):
            raise IRError(f"population: initial_v must be 'reset' or 'uniform', got {self.initial_v!r}")
