"""DYNAP-SE1's products on the IR: the coarse populations of the `coarsen` pass and the integer
synapse counts of the `quantize` pass (the chip has no per-synapse weight)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ...errors import IRError
from ...ir.checks import check_matrix, check_vector, frozen_array, set_frozen
from ...ir.products import Product


@dataclass(frozen=True, eq=False)
class Coarsening(Product):
    """The `coarsen` pass's product (DYNAP-SE1 mapping): `populations` P groups of
    `neurons_per_population` M neurons; `population[i]` = i // M is neuron i's group."""

    population: np.ndarray
    populations: int
    neurons_per_population: int
    on_node: ClassVar[tuple[str, ...]] = ("population", "populations", "neurons_per_population")

    def __post_init__(self):
        set_frozen(self, "population", frozen_array(self.population))

    def check(self, ring) -> None:
        if self.populations * self.neurons_per_population != ring.size:
            raise IRError(f"{ring.name}: coarsening {self.populations} x {self.neurons_per_population} != {ring.size} neurons")
        check_vector("coarsening", "population", self.population, ring.size, "iu")
        if not np.array_equal(self.population, np.arange(ring.size) // self.neurons_per_population):
            raise IRError("coarsening: population[i] must be i // neurons_per_population")


@dataclass(frozen=True, eq=False)
class KernelFit:
    """How well integer counts realise the ideal [post, pre-population] kernel (row 0 shown)."""

    relative_rms_error: float
    correlation: float
    max_abs_error: float
    ideal_profile: tuple[float, ...]
    realised_profile: tuple[float, ...]
    exc_counts: tuple[int, ...]
    inh_counts: tuple[int, ...]

    def __post_init__(self):
        for name in ("ideal_profile", "realised_profile", "exc_counts", "inh_counts"):
            set_frozen(self, name, tuple(getattr(self, name)))

    def as_dict(self) -> dict:
        return {"relative_rms_error": self.relative_rms_error, "correlation": self.correlation,
                "max_abs_error": self.max_abs_error, "ideal_profile": list(self.ideal_profile),
                "realised_profile": list(self.realised_profile), "exc_counts": list(self.exc_counts),
                "inh_counts": list(self.inh_counts)}


@dataclass(frozen=True, eq=False)
class Quantisation(Product):
    """The `quantize` pass's product (DYNAP-SE1 has no per-synapse weight, strength = number of
    identical synapses): W_sym ~ (count_exc - count_inh) unit_weight, [post, pre] integer
    multiplicities within cam_budget per neuron; velocity_connections rows (post, direction
    +1/-1, rank, pre) switched on in rank order as |v| grows."""

    velocity_coupling_per_rad_s: float
    count_exc: np.ndarray
    count_inh: np.ndarray
    unit_weight: float
    kernel_split: str
    cam_budget: int
    velocity_connections: np.ndarray
    kernel_quantization: KernelFit
    on_edge: ClassVar[tuple[str, ...]] = ("velocity_coupling_per_rad_s", "count_exc", "count_inh", "unit_weight",
                                          "kernel_split", "cam_budget", "velocity_connections", "kernel_quantization")

    def __post_init__(self):
        for name in ("count_exc", "count_inh", "velocity_connections"):
            set_frozen(self, name, frozen_array(getattr(self, name)))
        if isinstance(self.kernel_quantization, dict):
            set_frozen(self, "kernel_quantization", KernelFit(**self.kernel_quantization))

    def check(self, ring) -> None:
        shape = (ring.size, ring.size)
        check_matrix(f"{ring.name}: quantisation", "count_exc", self.count_exc, shape, "iu")
        check_matrix(f"{ring.name}: quantisation", "count_inh", self.count_inh, shape, "iu")
        rows = self.velocity_connections
        if rows.ndim != 2 or rows.shape[1] != 4 or rows.dtype.kind not in "iu":
            raise IRError(f"quantisation: velocity_connections must be integer rows of 4, got {rows.shape} {rows.dtype}")

    def attrs(self) -> dict:
        return {**super().attrs(), "kernel_quantization": self.kernel_quantization.as_dict()}
