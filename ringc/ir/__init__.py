"""IR: frozen dataclasses, one per concept (population.py, inputs.py, connection.py,
readout.py, products.py), assembled into Rings and an IR (network.py); lowered from the
spec (lower.py), checked (verify.py), written as exact JSON (serialize.py)."""
from .connection import Kernel, Recurrent
from .inputs import Cue, Drive, VelocityInput, VelocityMap
from .lower import lower
from .network import IR, Ring, join
from .population import Population
from .products import Boundary, Limits, Product, Projections
from .readout import Readout
from .serialize import from_json, to_json
from .verify import verify

__all__ = ["IR", "Ring", "Population", "Drive", "Cue", "VelocityInput", "VelocityMap", "Recurrent", "Readout",
           "Boundary", "Kernel", "Limits", "Product", "Projections", "join", "lower", "verify", "to_json", "from_json"]
