"""Products: what a pass adds to a ring (the kernel, the boundary maps, a target's own, such as
DYNAP-SE1's coarsening and integer counts). A product is a frozen dataclass with the names of
the fields it writes on the population node and on the recurrent edge of the IR's JSON form;
`check(ring)` checks it against the ring it is added to. Targets declare their products
(`Target.products`), so the IR itself names none of a target's."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar

import numpy as np

from ..errors import IRError
from .checks import check_vector, frozen_array, set_frozen, thawed


class Product:
    """Base of every product. on_node / on_edge: its fields, in the order the JSON form lists them."""

    on_node: ClassVar[tuple[str, ...]] = ()
    on_edge: ClassVar[tuple[str, ...]] = ()

    def check(self, ring) -> None:
        """Raise IRError if this product does not fit `ring` (sizes, matrix shapes)."""

    def attrs(self) -> dict:
        """The JSON form's attributes (frozen values thawed)."""
        return {f.name: thawed(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_attrs(cls, attrs: dict):
        return cls(**{f.name: attrs[f.name] for f in fields(cls)})

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        return cls.on_node + cls.on_edge


@dataclass(frozen=True, eq=False)
class Boundary:
    """A bounded joint's rule (paper, bounded ring): a+(theta), used when v > 0, is 1 up to
    theta_l - zero_inside - ramp_width, falls linearly to 0 at theta_l - zero_inside and is 0
    beyond; a-(theta) mirrors it at theta_0 (a negative zero_inside puts the zero past the
    limit). Neurons more than out_of_range_margin past a limit form the unstable region:
    out_of_range_drive_offset is added to their drive."""

    ramp_width_rad: float
    zero_inside_rad: float
    out_of_range_drive_offset: float
    out_of_range_margin_rad: float

    def __post_init__(self):
        if self.ramp_width_rad <= 0 or self.out_of_range_margin_rad < 0 or not -math.pi < self.zero_inside_rad <= math.pi:
            raise IRError("boundary: ramp width must be positive, margin non-negative, zero_inside in (-pi, pi]")

    def as_dict(self) -> dict:
        return {"ramp_width_rad": self.ramp_width_rad, "zero_inside_rad": self.zero_inside_rad,
                "out_of_range_drive_offset": self.out_of_range_drive_offset,
                "out_of_range_margin_rad": self.out_of_range_margin_rad}


@dataclass(frozen=True, eq=False)
class Limits(Product):
    """The `boundary` pass's product, per neuron: in the unstable region, a+(theta_i), a-(theta_i)
    (the in-range mask is on the population)."""

    unstable: np.ndarray
    a_plus: np.ndarray
    a_minus: np.ndarray
    on_node: ClassVar[tuple[str, ...]] = ("unstable", "a_plus", "a_minus")

    def __post_init__(self):
        for name in ("unstable", "a_plus", "a_minus"):
            set_frozen(self, name, frozen_array(getattr(self, name)))

    def check(self, ring) -> None:
        for name, kinds in (("unstable", "b"), ("a_plus", "f"), ("a_minus", "f")):
            check_vector("limits", name, getattr(self, name), ring.size, kinds)
        if np.any(self.unstable & ring.population.in_range):
            raise IRError("limits: a neuron cannot be both in range and unstable")


@dataclass(frozen=True, eq=False)
class Projections(Product):
    """The populations of a ring and the typed projections between them (DESIGN, "Populations of
    a ring"): the ring's own neurons and, where the target builds one, an inhibitory pool of
    pool_size neurons with its own constant input (pool_drive, threshold units above reset).
    projections: "PRE->POST SYN" (PRE, POST: ring or pool; SYN a synapse type) -> [post, pre]
    integer multiplicities, each entry one synapse's unit of weight. A target lowers the kernel
    into it (DYNAP-SE1: quantised counts, or an explicit CAM pattern and pool), so the structure
    a chip runs is in the IR, not only in the target's tables."""

    pool_size: int
    pool_drive: float
    projections: dict
    on_edge: ClassVar[tuple[str, ...]] = ("pool_size", "pool_drive", "projections")

    def __post_init__(self):
        set_frozen(self, "projections", {k: frozen_array(np.asarray(v)) for k, v in self.projections.items()})

    @staticmethod
    def key(pre: str, post: str, synapse: str) -> str:
        return f"{pre}->{post} {synapse}"

    def between(self, pre: str, post: str) -> dict[str, np.ndarray]:
        """Synapse type -> [post, pre] counts of the projections from `pre` to `post`."""
        head = f"{pre}->{post} "
        return {k[len(head):]: v for k, v in self.projections.items() if k.startswith(head)}

    def check(self, ring) -> None:
        sizes = {"ring": ring.size, "pool": int(self.pool_size)}
        for name, counts in self.projections.items():
            pre, _, rest = name.partition("->")
            post, _, syn = rest.partition(" ")
            if pre not in sizes or post not in sizes or not syn:
                raise IRError(f"projections: expected 'PRE->POST SYN' with ring or pool (got {name!r})")
            if counts.shape != (sizes[post], sizes[pre]) or counts.dtype.kind not in "iu" or np.any(counts < 0):
                raise IRError(f"projections: {name} must be non-negative integers of shape "
                              f"{(sizes[post], sizes[pre])} (got {counts.shape} {counts.dtype})")
