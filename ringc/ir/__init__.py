"""IR: a networkx.DiGraph of populations, inputs and readouts (see DESIGN.md)."""
from .lower import lower, populations
from .serialize import from_json, to_json
from .verify import verify

__all__ = ["lower", "populations", "verify", "to_json", "from_json"]
