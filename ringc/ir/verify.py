"""IR invariants, checked after lowering and after every pass.

Every IR object checks itself where it is made (shapes, dtypes, finiteness, sizes that
must agree within a ring); verify() re-runs those checks on a whole IR (one assembled by
hand, or changed behind the frozen fields' backs) and returns it. A failure is a bug in
ringc (IRError), never a user error: the spec layer has already rejected bad input."""
from __future__ import annotations

from dataclasses import fields

from ..errors import IRError
from .network import IR


def _recheck(obj) -> None:
    """Build obj again from its own fields: its __post_init__ checks run once more."""
    type(obj)(**{f.name: getattr(obj, f.name) for f in fields(obj) if f.init})


def verify(ir: IR) -> IR:
    """Raise IRError on the first broken invariant; return the IR unchanged."""
    if not isinstance(ir, IR):
        raise IRError(f"a pass must return an IR, got {type(ir).__name__}")
    for ring in ir.rings:
        for part in (ring.population, ring.drive, ring.cue, ring.velocity, ring.recurrent, ring.readout,
                     *ring.products):
            _recheck(part)
        _recheck(ring)
    _recheck(ir)
    return ir
