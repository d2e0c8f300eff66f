"""How the ring's state is read: the population vector average."""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import IRError


@dataclass(frozen=True, eq=False)
class Readout:
    """theta_hat(t) = arg sum_i r_i(t) exp(j theta_i), r_i the spike count of neuron i in the
    window_s before t, evaluated every step_s (paper: population vector average)."""

    method: str
    window_s: float
    step_s: float

    def __post_init__(self):
        if self.method != "pva":
            raise IRError(f"readout: method must be 'pva', got {self.method!r}")
        if self.window_s <= 0 or self.step_s <= 0:
            raise IRError("readout: window and step must be positive")
