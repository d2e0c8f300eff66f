"""The chip's digital layer, exactly: SRAM -> target cores -> CAM tag match.

A spike of neuron n (or FPGA generator g) is sent, for each SRAM entry, to the
cores in `core_mask` on `target_chip` with tag virtual_core*256 + n (generator:
tag g); every CAM entry in those cores holding that tag gives one pulse of its
synapse type (DESIGN.md, facts 1.2-1.4). Nothing here reads `connections`:
aliasing, idle velocity slots and hand edits act exactly as on the chip.

Sources are numbered neurons first (placement order), then generators; a neuron placed
twice (an --unchecked placement) is addressed by its first record."""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from ..hardware.placement import Placement

SYN_INDEX = {"AMPA": 0, "NMDA": 1, "GABA_A": 2, "GABA_B": 3}


@dataclass(frozen=True)
class Deliveries:
    """CSR by source: pulses from source s go to post[indptr[s]:indptr[s+1]] as
    `count` pulses of synapse type `syn` (SYN_INDEX)."""

    indptr: np.ndarray
    post: np.ndarray
    syn: np.ndarray
    count: np.ndarray


class Router:
    """The delivery tables of a Placement, from its raw CAM/SRAM tables and its indexes
    (`index`, `arriving`: built once by the Placement, shared with the design-rule check)."""

    def __init__(self, placement: Placement):
        neurons = placement.neurons
        self.n_neurons = len(neurons)
        self.generator_ids = [g["id"] for g in placement.spike_generators]
        self.n_sources = self.n_neurons + len(self.generator_ids)
        self.index = placement.index
        arriving = placement.arriving
        self.arriving = arriving
        # the host can only write CAM slots that exist (a hand-edited placement run with
        # --unchecked may name others: those writes fail on the chip and are skipped here)
        self.velocity = [v for v in placement.velocity_connections if tuple(v["neuron"]) in self.index
                         and 0 <= v["cam_slot"] < len(neurons[self.index[tuple(v["neuron"])]]["cam"])]
        slots = defaultdict(set)
        for v in self.velocity:
            slots[self.index[tuple(v["neuron"])]].add(v["cam_slot"])
        self.velocity_slots = slots
        self.static = defaultdict(int)     # (source, post, syn) -> pulses, from every non-velocity CAM entry
        self.idle = {}                     # (post, slot) -> (tag, syn) of a velocity slot while idle
        for i, r in enumerate(neurons):
            here = arriving.get((r["chip"], r["core"]), {})
            for slot, c in enumerate(r["cam"]):
                if slot in slots[i]:
                    self.idle[i, slot] = (c["tag"], c["syn"])
                    continue
                for s in here.get(c["tag"], ()):
                    self.static[s, i, SYN_INDEX[c["syn"]]] += 1
        self.core_of = [(r["chip"], r["core"]) for r in neurons]

    def velocity_entries(self, k: int) -> list[dict]:
        """The connections present for k: |k| >= rank and sign(k) == direction."""
        if k == 0:
            return []
        direction = 1 if k > 0 else -1
        return [v for v in self.velocity if v["direction"] == direction and v["rank"] <= abs(k)]

    def deliveries(self, k: int = 0) -> Deliveries:
        """The delivery table with velocity slots written for k (idle slots keep their idle tag)."""
        table = dict(self.static)
        written = {(self.index[tuple(v["neuron"])], v["cam_slot"]): (v["tag"], v["syn"])
                   for v in self.velocity_entries(k)}
        for (post, slot), (tag, syn) in {**self.idle, **written}.items():
            for s in self.arriving.get(self.core_of[post], {}).get(tag, ()):
                key = (s, post, SYN_INDEX[syn])
                table[key] = table.get(key, 0) + 1
        return _csr(table, self.n_sources)


def _csr(table: dict, n_sources: int) -> Deliveries:
    if not table:
        empty = np.zeros(0, dtype=np.int64)
        return Deliveries(np.zeros(n_sources + 1, dtype=np.int64), empty, empty, empty)
    keys = np.array(list(table.keys()), dtype=np.int64)
    counts = np.array(list(table.values()), dtype=np.int64)
    order = np.lexsort((keys[:, 2], keys[:, 1], keys[:, 0]))
    keys, counts = keys[order], counts[order]
    indptr = np.searchsorted(keys[:, 0], np.arange(n_sources + 1)).astype(np.int64)
    return Deliveries(indptr, keys[:, 1].copy(), keys[:, 2].copy(), counts)
