"""Passes: named, pure IR -> IR steps, run in order with verify() after each.

A target owns its pipeline (a tuple of Pass); the generic passes live here, a
target's own passes live with the target (DYNAP-SE1: backends/dynapse1/coarsen.py,
quantize.py). `ringc ir SPEC --print-after NAME|all` shows the IR after a pass."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..ir.network import IR
from ..ir.verify import verify
from .boundary import boundary
from .kernels import kernels


@dataclass(frozen=True)
class Pass:
    """One pass: a name (for --print-after, goldens and errors) and a pure function IR -> new IR
    (the IR is frozen: a pass builds changed rings with dataclasses.replace)."""

    name: str
    apply: Callable[[IR], IR]


KERNELS = Pass("kernels", kernels)
BOUNDARY = Pass("boundary", boundary)
GENERIC_PIPELINE: tuple[Pass, ...] = (KERNELS, BOUNDARY)


def run_passes(ir: IR, passes: tuple[Pass, ...] = GENERIC_PIPELINE, after=None) -> IR:
    """Run `passes` in order; `after(pass_name, ir)` sees the IR after each (for --print-after)."""
    verify(ir)
    if after:
        after("lower", ir)
    for step in passes:
        ir = verify(step.apply(ir))
        if after:
            after(step.name, ir)
    return ir


__all__ = ["Pass", "run_passes", "kernels", "boundary", "KERNELS", "BOUNDARY", "GENERIC_PIPELINE"]
