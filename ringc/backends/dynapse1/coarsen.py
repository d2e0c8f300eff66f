"""Pass `coarsen`: an N-neuron ring -> P populations x M neurons (DYNAP-SE1 mapping).

The paper maps its ring onto the chip as 10 populations of 4 neurons. Every
neuron of population p takes the population's angle 2 pi p / P, so the later
`kernels` and `boundary` passes evaluate W_sym, W_asym and a+/a- at population
angles. Neuron k belongs to population k // M (`population` on the node).
With normalisation 1/N the per-spike scale follows the new neuron count."""
from __future__ import annotations

import functools

import networkx as nx
import numpy as np

from ...ir.lower import cue_current, preferred_angles


def population_angles(populations: int, neurons_per_population: int) -> np.ndarray:
    """theta of each neuron: its population's angle 2 pi p / P, repeated M times."""
    return np.repeat(preferred_angles(populations), neurons_per_population)


def coarsen(ir: nx.DiGraph, populations: int, neurons_per_population: int) -> nx.DiGraph:
    from ... import cost

    out = ir.copy()
    size = populations * neurons_per_population
    cost.check(cost.dense_ir(size))
    for node, pop in list(out.nodes(data=True)):
        if pop["kind"] != "population":
            continue
        old_size = pop["size"]
        angles = population_angles(populations, neurons_per_population)
        out.nodes[node].update(size=size, preferred_angle_rad=angles, in_range=np.ones(size, dtype=bool),
                               population=np.repeat(np.arange(populations), neurons_per_population),
                               populations=populations, neurons_per_population=neurons_per_population)
        for src in out.predecessors(node):
            source = out.nodes[src]
            if source["kind"] == "drive":
                source["current"] = np.full(size, float(np.mean(source["current"])))
            elif source["kind"] == "cue":
                out.edges[src, node]["current"] = cue_current(angles, source["angle_rad"], source["amplitude"],
                                                              source["width_rad"])
        if out.has_edge(node, node):
            edge = out.edges[node, node]
            if edge.get("normalisation", "1/N") == "1/N":
                edge["spike_scale"] = edge["spike_scale"] * old_size / size
            for name in ("W_sym", "W_asym_pos", "W_asym_neg"):
                edge.pop(name, None)
    return out


def coarsen_pass(populations: int, neurons_per_population: int):
    """coarsen() with its sizes bound, for a pass list."""
    return functools.partial(coarsen, populations=populations, neurons_per_population=neurons_per_population)
