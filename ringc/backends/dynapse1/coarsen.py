"""Pass `coarsen`: an N-neuron ring -> P populations x M neurons (DYNAP-SE1 mapping).

The paper maps its ring onto the chip as 10 populations of 4 neurons. Every
neuron of population p takes the population's angle 2 pi p / P, so the later
`kernels` and `boundary` passes evaluate W_sym, W_asym and a+/a- at population
angles. Neuron k belongs to population k // M (`population` on the node).
With normalisation 1/N the per-spike scale follows the new neuron count."""
from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np

from ...ir import IR, Kernel, Limits, Ring
from ...ir.lower import cue_current, preferred_angles
from .products import Coarsening


def population_angles(populations: int, neurons_per_population: int) -> np.ndarray:
    """theta of each neuron: its population's angle 2 pi p / P, repeated M times."""
    return np.repeat(preferred_angles(populations), neurons_per_population)


def coarsen_ring(ring: Ring, populations: int, neurons_per_population: int) -> Ring:
    size = populations * neurons_per_population
    angles = population_angles(populations, neurons_per_population)
    cue = ring.cue
    recurrent = ring.recurrent
    if recurrent.normalisation == "1/N":
        recurrent = replace(recurrent, spike_scale=recurrent.spike_scale * ring.size / size)
    coarse = replace(
        ring.without(Kernel, Limits),      # made again at population angles by the later passes
        population=replace(ring.population, size=size, preferred_angle_rad=angles, in_range=None),
        drive=replace(ring.drive, current=np.full(size, float(np.mean(ring.drive.current)))),
        cue=replace(cue, current=cue_current(angles, cue.angle_rad, cue.amplitude, cue.width_rad)),
        recurrent=recurrent)
    return coarse.with_product(Coarsening(population=np.repeat(np.arange(populations), neurons_per_population),
                                          populations=populations, neurons_per_population=neurons_per_population))


def coarsen(ir: IR, populations: int, neurons_per_population: int) -> IR:
    from ... import cost

    cost.check(cost.dense_ir(populations * neurons_per_population))
    return ir.map_rings(lambda ring: coarsen_ring(ring, populations, neurons_per_population))


def coarsen_pass(populations: int, neurons_per_population: int):
    """coarsen() with its sizes bound, for a pass list."""
    return functools.partial(coarsen, populations=populations, neurons_per_population=neurons_per_population)
