"""The IR's JSON form: {"graph": {...}, "nodes": [...], "edges": [...]}, one population,
drive, cue, velocity and readout node per ring and its current, recurrent and spike edges;
a product's fields are attributes of the population node or the recurrent edge. Floats are
written with repr (shortest exact form), arrays as {"__ndarray__": dtype, "shape", "data"},
so to_json(from_json(x)) == x and arrays compare bit-for-bit. The same form (before
encoding) is what `ringc ir` summarises."""
from __future__ import annotations

import json
from typing import Any

import numpy as np

from ..errors import IRError
from .checks import thawed
from .connection import Kernel, Recurrent
from .inputs import Cue, Drive, VelocityInput, VelocityMap
from .network import IR, Ring
from .population import Population
from .products import Boundary, Limits, Product, Projections
from .readout import Readout

GENERIC_PRODUCTS: tuple[type[Product], ...] = (Kernel, Limits, Projections)
POPULATION_FIELDS = ("size", "preferred_angle_rad", "tau_m_s", "tau_syn_s", "refractory_s", "threshold", "reset",
                     "noise_sigma", "initial_v", "joint_limits_rad", "joint_centre_rad", "in_range")
RECURRENT_FIELDS = ("modulator", "g_inh", "g_cos", "g_sin", "spike_scale", "normalisation")


def _fields(obj, names) -> dict:
    return {name: thawed(getattr(obj, name)) for name in names}


def ring_form(ring: Ring) -> tuple[list[dict], list[dict]]:
    """(nodes, edges) of one ring in the JSON form's layout (values not yet encoded)."""
    pop = {"id": ring.name, "kind": "population", **_fields(ring.population, POPULATION_FIELDS)}
    if ring.boundary is not None:
        pop["boundary"] = ring.boundary.as_dict()
    if ring.seed is not None:
        pop["seed"] = ring.seed
    recurrent = {"source": ring.name, "target": ring.name, "kind": "recurrent",
                 **_fields(ring.recurrent, RECURRENT_FIELDS)}
    for product in ring.products:
        attrs = product.attrs()
        pop.update({k: attrs[k] for k in product.on_node})
        recurrent.update({k: attrs[k] for k in product.on_edge})
    cue, velocity = ring.cue, ring.velocity
    nodes = [pop,
             {"id": ring.node_id("drive"), "kind": "drive", "current": ring.drive.current},
             {"id": ring.node_id("cue"), "kind": "cue", **_fields(cue, ("angle_rad", "start_s", "duration_s",
                                                                         "amplitude", "width_rad"))},
             {"id": ring.node_id("velocity"), "kind": "velocity", "unit": velocity.unit,
              "source": thawed(velocity.source),
              "precompensation": None if velocity.precompensation is None else velocity.precompensation.as_dict()},
             {"id": ring.node_id("readout"), "kind": "readout",
              **_fields(ring.readout, ("method", "window_s", "step_s"))}]
    edges = [recurrent,
             {"source": ring.name, "target": ring.node_id("readout"), "kind": "spikes"},
             {"source": ring.node_id("drive"), "target": ring.name, "kind": "current"},
             {"source": ring.node_id("cue"), "target": ring.name, "kind": "current", "current": cue.current}]
    return nodes, edges


def graph_form(ir: IR) -> dict:
    nodes, edges = [], []
    for ring in ir.rings:
        n, e = ring_form(ring)
        nodes += n
        edges += e
    graph = {"format": IR.FORMAT, "version": IR.VERSION, "name": ir.name, "dt_s": ir.dt_s,
             "duration_s": ir.duration_s, "seed": ir.seed}
    return {"graph": graph, "nodes": nodes, "edges": edges}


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


def to_dict(ir: IR) -> dict:
    return _encode(graph_form(ir))


def _ring(name: str, nodes: dict, edges: dict, product_types: tuple[type[Product], ...]) -> Ring:
    pop = dict(nodes[name])
    recurrent = dict(edges[(name, name, "recurrent")])
    # a product's position: where its first field was among the population's (or the edge's) attributes
    node_order = {k: i for i, k in enumerate(pop)}
    edge_order = {k: i for i, k in enumerate(recurrent)}
    boundary = pop.pop("boundary", None)
    seed = pop.pop("seed", None)
    products = []
    for kind in product_types:
        if kind.keys() and all(k in pop for k in kind.on_node) and all(k in recurrent for k in kind.on_edge):
            position = (0, node_order[kind.on_node[0]]) if kind.on_node else (1, edge_order[kind.on_edge[0]])
            attrs = {**{k: pop.pop(k) for k in kind.on_node}, **{k: recurrent.pop(k) for k in kind.on_edge}}
            products.append((position, kind.from_attrs(attrs)))
    population = Population(**{k: pop.pop(k) for k in POPULATION_FIELDS})
    recurrent_fields = {k: recurrent.pop(k) for k in RECURRENT_FIELDS}
    left = sorted(set(pop) - {"id", "kind"}) + sorted(set(recurrent) - {"source", "target", "kind"})
    if left:
        raise IRError(f"ring {name!r}: unknown attributes {left}")
    cue = dict(nodes[f"{name}.cue"])
    velocity = nodes[f"{name}.velocity"]
    readout = nodes[f"{name}.readout"]
    vmap = velocity["precompensation"]
    return Ring(
        name=name, population=population,
        drive=Drive(current=nodes[f"{name}.drive"]["current"]),
        cue=Cue(**{k: cue[k] for k in ("angle_rad", "start_s", "duration_s", "amplitude", "width_rad")},
                current=edges[(f"{name}.cue", name, "current")]["current"]),
        velocity=VelocityInput(unit=velocity["unit"], source=velocity["source"],
                               precompensation=None if vmap is None else VelocityMap(**vmap)),
        recurrent=Recurrent(**recurrent_fields),
        readout=Readout(**{k: readout[k] for k in ("method", "window_s", "step_s")}),
        boundary=None if boundary is None else Boundary(**boundary),
        products=tuple(p for _, p in sorted(products, key=lambda x: x[0])), seed=seed)


def from_dict(data: dict, product_types=()) -> IR:
    """The IR of a JSON form. product_types: the target products it may hold beyond the generic
    ones (`ringc.backends.product_types()` for every registered target's); the IR does not ask the
    backends itself, so it depends on no target."""
    kinds = GENERIC_PRODUCTS + tuple(product_types)
    try:
        graph = _decode(data["graph"])
        if (graph.get("format"), graph.get("version")) != (IR.FORMAT, IR.VERSION):
            raise IRError(f"not a {IR.FORMAT} v{IR.VERSION} document (got {graph.get('format')!r} v{graph.get('version')!r})")
        nodes = {n["id"]: _decode(n) for n in data["nodes"]}
        edges = {(e["source"], e["target"], e["kind"]): _decode(e) for e in data["edges"]}
        rings = tuple(_ring(node_id, nodes, edges, kinds) for node_id, node in nodes.items()
                      if node["kind"] == "population")
        return IR(name=graph["name"], dt_s=graph["dt_s"], duration_s=graph["duration_s"], seed=graph["seed"],
                  rings=rings)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise IRError(f"malformed IR JSON: {exc!r}") from None


def to_json(ir: IR, indent: int | None = None) -> str:
    return json.dumps(to_dict(ir), indent=indent, allow_nan=False)


def from_json(text: str, product_types=()) -> IR:
    return from_dict(json.loads(text), product_types)
