"""A ring (one joint: its population, inputs, recurrent connection, readout and the products
the passes add) and the IR (every ring of one network, with the simulation's clock and seed).
Several rings are independent: no connection joins two of them."""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, ClassVar

import numpy as np

from ..errors import IRError
from .checks import check_vector
from .connection import Recurrent
from .inputs import Cue, Drive, VelocityInput
from .population import Population
from .products import Boundary, Limits, Product
from .readout import Readout


@dataclass(frozen=True, eq=False)
class Ring:
    """One joint's ring attractor. `boundary` is the spec's rule for a bounded joint (None:
    unbounded); `products` are the passes' additions, in the order they were added, at most
    one of each type (`product(Kernel)` finds one). `seed` seeds the ring's own draws (its
    initial membranes); None: the IR's seed (a ring lowered alone)."""

    name: str
    population: Population
    drive: Drive
    cue: Cue
    velocity: VelocityInput
    recurrent: Recurrent
    readout: Readout
    boundary: Boundary | None = None
    products: tuple[Product, ...] = ()
    seed: int | None = None

    def __post_init__(self):
        n = self.size
        check_vector(f"{self.name}.drive", "current", self.drive.current, n, "f")
        check_vector(f"{self.name}.cue", "current", self.cue.current, n, "f")
        if (self.boundary is None) != (self.population.joint_limits_rad is None):
            raise IRError(f"ring {self.name!r}: a boundary rule needs joint limits and joint limits a rule")
        if self.recurrent.modulator != self.node_id("velocity"):
            raise IRError(f"ring {self.name!r}: modulator {self.recurrent.modulator!r} is not its velocity input")
        types = [type(p) for p in self.products]
        if len(set(types)) != len(types):
            raise IRError(f"ring {self.name!r}: a product type appears twice: {[t.__name__ for t in types]}")
        for product in self.products:
            product.check(self)

    @property
    def size(self) -> int:
        return self.population.size

    def node_id(self, part: str | None = None) -> str:
        """The JSON form's node id of the population (part None) or of an input or readout."""
        return self.name if part is None else f"{self.name}.{part}"

    def product(self, kind: type) -> Product | None:
        return next((p for p in self.products if isinstance(p, kind)), None)

    def require(self, kind: type, by: str):
        """The product `kind`, or IRError naming the pass `by` that needs it."""
        found = self.product(kind)
        if found is None:
            raise IRError(f"ring {self.name!r}: {by} needs the {kind.__name__} product (run its pass first)")
        return found

    def with_product(self, product: Product) -> "Ring":
        """This ring with `product` added (replacing one of the same type in place)."""
        kind = type(product)
        if self.product(kind) is None:
            return replace(self, products=self.products + (product,))
        return replace(self, products=tuple(product if isinstance(p, kind) else p for p in self.products))

    def without(self, *kinds: type) -> "Ring":
        return replace(self, products=tuple(p for p in self.products if not isinstance(p, kinds)))

    def renamed(self, name: str) -> "Ring":
        """The same ring under another name (its velocity input's name follows)."""
        return replace(self, name=name, recurrent=replace(self.recurrent, modulator=f"{name}.velocity"))

    @property
    def unstable(self) -> np.ndarray:
        """Per neuron, in the unstable region (all False on a ring without Limits)."""
        limits = self.product(Limits)
        return np.zeros(self.size, dtype=bool) if limits is None else limits.unstable


@dataclass(frozen=True, eq=False)
class IR:
    """Every ring of one network; dt_s and duration_s are the simulation's, seed its random draws."""

    FORMAT: ClassVar[str] = "ringc.ir"
    VERSION: ClassVar[int] = 1

    name: str
    dt_s: float
    duration_s: float
    seed: int
    rings: tuple[Ring, ...]

    def __post_init__(self):
        object.__setattr__(self, "rings", tuple(self.rings))
        if not self.rings:
            raise IRError("an IR needs at least one ring")
        names = [r.name for r in self.rings]
        if len(set(names)) != len(names):
            raise IRError(f"ring names must be unique, got {names}")
        if not (self.dt_s > 0 and self.duration_s > 0):
            raise IRError("dt_s and duration_s must be positive")

    def ring(self, name: str) -> Ring:
        for ring in self.rings:
            if ring.name == name:
                return ring
        raise IRError(f"no ring {name!r} in IR {self.name!r} (rings: {[r.name for r in self.rings]})")

    @property
    def ring_names(self) -> list[str]:
        return [r.name for r in self.rings]

    def map_rings(self, change: Callable[[Ring], Ring]) -> "IR":
        """A new IR with change(ring) for every ring (the form of most passes)."""
        return replace(self, rings=tuple(change(r) for r in self.rings))


def join(irs: list[IR], name: str, ring_names: list[str] | None = None) -> IR:
    """Several IRs' rings as one network (several joints, or B trials of one ring): each ring
    keeps its own seed (its IR's, unless it had one), ring_names renames them (trials of one
    spec share its name). The IRs must share dt; the network runs as long as the longest."""
    if len({ir.dt_s for ir in irs}) > 1:
        raise IRError(f"rings in one network need one time step, got {sorted({ir.dt_s for ir in irs})} s")
    rings = [replace(ring, seed=ir.seed if ring.seed is None else ring.seed) for ir in irs for ring in ir.rings]
    if ring_names is not None:
        rings = [ring.renamed(new) for ring, new in zip(rings, ring_names, strict=True)]
    return IR(name=name, dt_s=irs[0].dt_s, duration_s=max(ir.duration_s for ir in irs), seed=irs[0].seed,
              rings=tuple(rings))
