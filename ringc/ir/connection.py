"""The ring's recurrent connection: its gains, and the weight matrices the `kernels` pass makes."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import IRError
from .checks import check_matrix, frozen_array, set_frozen
from .products import Product


@dataclass(frozen=True, eq=False)
class Recurrent:
    """All-to-all connection of a ring onto itself:

        W[post, pre] = g_inh + g_cos cos(dtheta) + v(t) g_sin sin(dtheta),  dtheta = theta_post - theta_pre

    (paper: -16.46, 15.86, 0.13). A spike adds spike_scale W[post, pre] to I_syn of post;
    spike_scale = kappa / tau_syn, times 1/N if normalisation is "1/N"; kappa is charge_per_spike,
    times (N / reference_neurons)^exponent with a kernel.charge_scaling.
    `modulator` names the velocity input that v(t) comes from."""

    g_inh: float
    g_cos: float
    g_sin: float
    spike_scale: float
    normalisation: str
    modulator: str

    def __post_init__(self):
        if self.normalisation not in ("1/N", "none"):
            raise IRError(f"recurrent: normalisation must be '1/N' or 'none', got {self.normalisation!r}")
        if not np.all(np.isfinite([self.g_inh, self.g_cos, self.g_sin, self.spike_scale])):
            raise IRError("recurrent: gains and spike_scale must be finite")


@dataclass(frozen=True, eq=False)
class Kernel(Product):
    """The `kernels` pass's product, [post, pre] matrices: W_sym = g_inh + g_cos cos(dtheta);
    W_asym_pos and W_asym_neg = g_sin sin(dtheta), the couplings used for v > 0 and v < 0
    (equal until the `boundary` pass scales them by a+(theta_pre) and a-(theta_pre))."""

    W_sym: np.ndarray
    W_asym_pos: np.ndarray
    W_asym_neg: np.ndarray
    on_edge: ClassVar[tuple[str, ...]] = ("W_sym", "W_asym_pos", "W_asym_neg")

    def __post_init__(self):
        for name in self.on_edge:
            set_frozen(self, name, frozen_array(getattr(self, name)))

    def check(self, ring) -> None:
        for name in self.on_edge:
            check_matrix(f"{ring.name}: kernel", name, getattr(self, name), (ring.size, ring.size))
