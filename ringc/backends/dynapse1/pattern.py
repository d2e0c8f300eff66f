"""Explicit CAM patterns: the ring the way the paper's group wired it on silicon.

Their chip (github BernardMaacaron/JointAttractorNets, Int_Dynapse_RA_Velocity.ipynb, read for
facts only) is an excitatory ring of 10 populations x 4 with an inhibitory pool of 4 on a core of
its own: within a population AMPA x1 between every two neurons, NMDA x2 from every neuron of
populations p+-1 and x1 from p+-2, GABA_B x2 from populations p+4..p+6; every ring neuron
excites each pool neuron (NMDA x1), each pool neuron inhibits every ring neuron (GABA_B x1).
Velocity is NMDA from the population directly behind, k connections per post neuron in a
fixed table. `targets.dynapse1.recurrent`, `pool` and `velocity.pattern: neighbour` write
exactly that; these functions turn them into [post, pre] multiplicities and velocity rows."""
from __future__ import annotations

import math

import numpy as np


def pattern_counts(pattern: dict[int, dict[str, int]], populations: int, neurons_per_population: int) \
        -> dict[str, np.ndarray]:
    """Synapse type -> [post, pre] CAM entries of the ring: offset d gives every post neuron of
    population p `count` entries from each neuron of populations p+d and p-d (one set where they
    coincide, d = 0 or P/2; d = 0 leaves the neuron itself out)."""
    m = neurons_per_population
    n = populations * m
    population = np.arange(n) // m
    # circular offset of each (post, pre) pair, in populations: 0..P//2
    d = np.abs(population[:, None] - population[None, :]) % populations
    d = np.minimum(d, populations - d)
    out: dict[str, np.ndarray] = {}
    for offset, counts in sorted(pattern.items()):
        mask = d == offset       # an offset beyond P // 2 matches nothing (the spec refuses it)
        if offset == 0:
            np.fill_diagonal(mask, False)
        for syn, count in counts.items():
            if count:
                out.setdefault(syn, np.zeros((n, n), dtype=np.int64))
                out[syn] += mask * int(count)
    return out


def neighbour_velocity(populations: int, neurons_per_population: int, max_connections: int) -> np.ndarray:
    """Velocity rows (post, direction, rank, pre) of the paper group's table: rank r of post
    neuron q (within its population p) comes from neuron (q - r + 1) mod M of population
    p - direction (direction +1: from behind, so the bump moves forward). k = 1 one-to-one,
    k = M all-to-all, k > M repeats the table (the group's k = 5..8 with M = 4)."""
    m = neurons_per_population
    n = populations * m
    post = np.arange(n)
    p, q = post // m, post % m
    rows = []
    for direction in (1, -1):
        behind = (p - direction) % populations
        for rank in range(1, max_connections + 1):
            pre = behind * m + (q - (rank - 1)) % m
            rows.append(np.stack([post, np.full(n, direction), np.full(n, rank), pre], axis=1))
    if not rows:
        return np.zeros((0, 4), dtype=np.int64)
    table = np.concatenate(rows).astype(np.int64)
    return table[np.lexsort((table[:, 2], table[:, 1], table[:, 0]))]


def pool_counts(ring_size: int, pool_size: int, from_ring: dict[str, int], to_ring: dict[str, int],
                pool_cam: int) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """(pool <- ring [pool, ring], ring <- pool [ring, pool]) CAM entries per synapse type.

    A pool neuron listens to every ring neuron when its CAM holds them; otherwise to an even
    share: pool neuron j to ring neurons i with i = j mod s, s = ceil(entries needed / pool_cam),
    so the pool as a whole still hears the whole ring (with at least s pool neurons)."""
    per_ring_neuron = sum(from_ring.values())
    stride = max(1, math.ceil(ring_size * per_ring_neuron / pool_cam)) if pool_cam > 0 else 1
    listens = ((np.arange(ring_size)[None, :] % stride) == (np.arange(pool_size)[:, None] % stride)).astype(np.int64)
    into_pool = {syn: listens * int(c) for syn, c in from_ring.items() if c}
    onto_ring = {syn: np.full((ring_size, pool_size), int(c), dtype=np.int64) for syn, c in to_ring.items() if c}
    return into_pool, onto_ring


def projections_of(ring, options, cam_per_neuron: int):
    """The ring's Projections (ringc.ir): from the explicit `recurrent` pattern, or the quantised
    kernel's excitatory and inhibitory counts; the pool's from `pool`."""
    from ...ir import Projections
    from .products import Coarsening, Quantisation

    coarse = ring.require(Coarsening, "the populations pass")
    if options.recurrent is not None:
        ring_counts = pattern_counts(options.recurrent, coarse.populations, coarse.neurons_per_population)
    else:
        counts = ring.require(Quantisation, "the populations pass")
        ring_counts = {options.excitatory_synapse: np.asarray(counts.count_exc),
                       options.inhibitory_synapse: np.asarray(counts.count_inh)}
    out = {Projections.key("ring", "ring", syn): c for syn, c in ring_counts.items() if c.any()}
    pool_size, pool_drive = 0, 0.0
    if options.pool is not None:
        pool_size, pool_drive = options.pool.neurons, float(options.pool.drive)
        into_pool, onto_ring = pool_counts(ring.size, pool_size, options.pool.from_ring, options.pool.to_ring,
                                           cam_per_neuron)
        out.update({Projections.key("ring", "pool", syn): c for syn, c in into_pool.items()})
        out.update({Projections.key("pool", "ring", syn): c for syn, c in onto_ring.items()})
    return ring.with_product(Projections(pool_size=pool_size, pool_drive=pool_drive, projections=out))


def populations_pass(options, cam_per_neuron: int):
    """Pass `populations`: every ring's Projections (projections_of)."""
    return lambda ir: ir.map_rings(lambda ring: projections_of(ring, options, cam_per_neuron))
