"""The chip's routing rule, written once: who sends which tag into which core.

A spike of neuron n goes, for each SRAM entry, to every core in `core_mask`
on `target_chip`, with tag virtual_core*256 + n; FPGA generator g sends tag g
to its target chip and core mask (DESIGN.md, facts 1.2-1.6). The router, the
placer and the design-rule check all read the tables through this function."""
from __future__ import annotations

from collections.abc import Iterator

CORES_OF_MASK = tuple(tuple(c for c in range(4) if mask >> c & 1) for mask in range(16))


def sent_tags(neurons: list[dict], generators: list[dict], cores_per_chip: int = 4) -> Iterator[tuple[int, int, int, int]]:
    """(target chip, core, tag, source) for every delivery the tables make. Source i is
    neurons[i] for i < len(neurons), else generators[i - len(neurons)]. One item per SRAM
    entry: two entries of one neuron reaching the same core deliver twice."""
    for i, r in enumerate(neurons):
        for s in r["sram"]:
            tag = s["virtual_core"] * 256 + r["neuron"]
            for core in CORES_OF_MASK[s["core_mask"] & 15]:
                if core < cores_per_chip:
                    yield s["target_chip"], core, tag, i
    for j, g in enumerate(generators):
        for core in CORES_OF_MASK[g["core_mask"] & 15]:
            if core < cores_per_chip:
                yield g["target_chip"], core, g["tag"], len(neurons) + j
