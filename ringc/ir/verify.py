"""IR invariants, checked after lowering and after every pass.

A failure is a bug in ringc (IRError), never a user error: the spec layer has
already rejected bad input."""
from __future__ import annotations

import networkx as nx
import numpy as np

from ..errors import IRError

REQUIRED = {
    "population": {"size", "preferred_angle_rad", "tau_m_s", "tau_syn_s", "refractory_s", "threshold", "reset",
                   "noise_sigma", "initial_v", "in_range", "joint_limits_rad", "joint_centre_rad"},
    "drive": {"current"},
    "cue": {"angle_rad", "start_s", "duration_s", "amplitude", "width_rad"},
    "velocity": {"unit", "source"},
    "readout": {"method", "window_s", "step_s"},
}
EDGE_ENDS = {  # edge kind -> (allowed source kinds, allowed target kinds)
    "current": ({"drive", "cue"}, {"population"}),
    "recurrent": ({"population"}, {"population"}),
    "spikes": ({"population"}, {"readout"}),
}
MATRICES = ("W_sym", "W_asym_pos", "W_asym_neg")
COUNTS = ("count_exc", "count_inh")   # synapse multiplicities from the `quantize` pass


def _vector(ir, owner, name, value, size, dtype=None):
    arr = np.asarray(value)
    if arr.shape != (size,):
        raise IRError(f"{owner}.{name}: expected shape ({size},), got {arr.shape}")
    if dtype is not None and arr.dtype != dtype:
        raise IRError(f"{owner}.{name}: expected dtype {dtype}, got {arr.dtype}")
    if arr.dtype != bool and not np.all(np.isfinite(arr)):
        raise IRError(f"{owner}.{name}: contains non-finite values")


def verify(ir: nx.DiGraph) -> nx.DiGraph:
    """Raise IRError on the first broken invariant; return the IR unchanged."""
    for key in ("format", "version", "name", "dt_s", "duration_s", "seed"):
        if key not in ir.graph:
            raise IRError(f"graph attribute {key!r} missing")
    for node, data in ir.nodes(data=True):
        kind = data.get("kind")
        if kind not in REQUIRED:
            raise IRError(f"node {node!r}: unknown kind {kind!r}")
        missing = REQUIRED[kind] - set(data)
        if missing:
            raise IRError(f"node {node!r}: missing {sorted(missing)}")
        if kind == "population":
            n = data["size"]
            _vector(ir, node, "preferred_angle_rad", data["preferred_angle_rad"], n)
            _vector(ir, node, "in_range", data["in_range"], n, dtype=bool)
            if not data["threshold"] > data["reset"]:
                raise IRError(f"node {node!r}: threshold must exceed reset")
    for src, dst, data in ir.edges(data=True):
        kind = data.get("kind")
        if kind not in EDGE_ENDS:
            raise IRError(f"edge {src!r}->{dst!r}: unknown kind {kind!r}")
        sources, targets = EDGE_ENDS[kind]
        if ir.nodes[src]["kind"] not in sources or ir.nodes[dst]["kind"] not in targets:
            raise IRError(f"edge {src!r}->{dst!r}: kind {kind!r} cannot join {ir.nodes[src]['kind']} to {ir.nodes[dst]['kind']}")
        if kind == "current":
            size = ir.nodes[dst]["size"]
            value = ir.nodes[src]["current"] if ir.nodes[src]["kind"] == "drive" else data.get("current")
            _vector(ir, f"{src}->{dst}", "current", value, size)
        if kind == "recurrent":
            modulator = data.get("modulator")
            if modulator is not None and ir.nodes.get(modulator, {}).get("kind") != "velocity":
                raise IRError(f"edge {src!r}->{dst!r}: modulator {modulator!r} is not a velocity node")
            shape = (ir.nodes[dst]["size"], ir.nodes[src]["size"])
            for name in MATRICES:
                if name in data:
                    w = np.asarray(data[name])
                    if w.shape != shape or not np.all(np.isfinite(w)):
                        raise IRError(f"edge {src!r}->{dst!r}: {name} must be finite with shape [post, pre] = {shape}")
            for name in COUNTS:
                if name in data:
                    c = np.asarray(data[name])
                    if c.shape != shape or c.dtype.kind not in "iu" or np.any(c < 0):
                        raise IRError(f"edge {src!r}->{dst!r}: {name} must be non-negative integers [post, pre] = {shape}")
    for node, data in ir.nodes(data=True):
        if data["kind"] == "population" and not any(
                ir.nodes[s]["kind"] == "drive" for s in ir.predecessors(node)):
            raise IRError(f"population {node!r} has no drive")
    return ir
