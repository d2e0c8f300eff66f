"""Pure IR -> IR passes, run in order with verify() after each."""
from __future__ import annotations

from typing import Callable

import networkx as nx

from ..ir.verify import verify
from .boundary import boundary
from .kernels import kernels

Pass = Callable[[nx.DiGraph], nx.DiGraph]
DEFAULT_PASSES: tuple[tuple[str, Pass], ...] = (("kernels", kernels), ("boundary", boundary))


def run_passes(ir: nx.DiGraph, passes=DEFAULT_PASSES) -> nx.DiGraph:
    verify(ir)
    for _name, step in passes:
        ir = verify(step(ir))
    return ir


__all__ = ["run_passes", "kernels", "boundary", "DEFAULT_PASSES"]
