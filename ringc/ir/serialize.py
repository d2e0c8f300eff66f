"""Exact JSON form of the IR. Floats are written with repr (shortest exact
form), arrays as {"__ndarray__": dtype, "shape", "data"}, so to_json(from_json(x))
== x and arrays compare bit-for-bit."""
from __future__ import annotations

import json
from typing import Any

import networkx as nx
import numpy as np

from ..errors import IRError


def _encode(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return {"__ndarray__": str(value.dtype), "shape": list(value.shape), "data": value.ravel().tolist()}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    return value


def _decode(value: Any) -> Any:
    if isinstance(value, dict):
        if "__ndarray__" in value:
            return np.asarray(value["data"], dtype=value["__ndarray__"]).reshape(value["shape"])
        return {k: _decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_decode(v) for v in value]
    return value


def to_dict(ir: nx.DiGraph) -> dict:
    return {
        "graph": _encode(dict(ir.graph)),
        "nodes": [{"id": n, **_encode(d)} for n, d in ir.nodes(data=True)],
        "edges": [{"source": s, "target": t, **_encode(d)} for s, t, d in ir.edges(data=True)],
    }


def from_dict(data: dict) -> nx.DiGraph:
    try:
        ir = nx.DiGraph(**_decode(data["graph"]))
        for node in data["nodes"]:
            attrs = _decode({k: v for k, v in node.items() if k != "id"})
            ir.add_node(node["id"], **attrs)
        for edge in data["edges"]:
            attrs = _decode({k: v for k, v in edge.items() if k not in ("source", "target")})
            ir.add_edge(edge["source"], edge["target"], **attrs)
    except (KeyError, TypeError, ValueError) as exc:
        raise IRError(f"malformed IR JSON: {exc}") from None
    return ir


def to_json(ir: nx.DiGraph, indent: int | None = None) -> str:
    return json.dumps(to_dict(ir), indent=indent, allow_nan=False)


def from_json(text: str) -> nx.DiGraph:
    return from_dict(json.loads(text))
