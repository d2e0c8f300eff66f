"""Placement: assign every ring neuron a (chip, core, neuron) and a virtual core.

Rules (facts 1.4, 1.5, 6.1):
- a core has one bias set, so a core only holds neurons whose role needs the
  same biases (several rings may share a core when their biases agree);
- populations are never split across cores (a cue generator then targets one core), nor is
  an inhibitory pool (a block of its own role, after the ring's populations);
- neuron 0 of core 0 is never used, on any chip (an empty CAM listens to tag 0);
- a ring stays on one chip when it can. Otherwise it spreads over chips in
  cores of its own, each with a distinct virtual core id: tags carry no chip
  id, so two neurons of one ring on different chips must differ in
  (virtual core, neuron); a source with tag 0 is avoided as well. Chips of one
  column are tried first (routes across columns are a hardware hazard).
A ring that still does not fit is refused (DRC100) with the numbers it lacks."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .hardware.board import Board
from .plan import RingPlan
from .profile import deal_by_rate, typical_first
from .violations import ERROR, Violation


@dataclass
class Core:
    chip: int
    core: int
    free: list[int]
    bias_key: tuple | None = None
    owner: str | None = None          # a ring that holds the core exclusively (spread over chips)
    roles: set = field(default_factory=set)


@dataclass
class Placed:
    """Per ring neuron: chip, core, neuron id, virtual core."""

    chip: np.ndarray
    core: np.ndarray
    neuron: np.ndarray
    virtual_core: np.ndarray


def board_cores(board: Board, profile: dict | None = None) -> dict[tuple[int, int], Core]:
    """Every core's free neuron ids, in id order, or with a profile the most typical first (profile.py)."""
    out = {}
    for chip in board.chip_ids:
        for core in range(board.cores_per_chip):
            first = 1 if core == 0 else 0
            free = list(range(first, board.neurons_per_core))
            out[chip, core] = Core(chip, core, typical_first(free, chip, core, profile) if profile else free)
    return out


def _role_groups(plan: RingPlan) -> list[tuple[str, list[int]]]:
    """Blocks (plan.blocks: populations, then the pool) of each role, in ring order."""
    groups: dict[str, list[int]] = {}
    for b, (role, _, _) in enumerate(plan.blocks()):
        groups.setdefault(role, []).append(b)
    return list(groups.items())


def _try_single_chip(plan: RingPlan, cores: dict, chip: int) -> dict | None:
    """Block -> (core, ids) on one chip, sharing cores with equal biases; None if it does not fit."""
    blocks = plan.blocks()
    free = {c.core: list(c.free) for (ch, _), c in cores.items() if ch == chip}
    keys = {c.core: c.bias_key for (ch, _), c in cores.items() if ch == chip}
    owners = {c.core: c.owner for (ch, _), c in cores.items() if ch == chip}
    out = {}
    for role, members in _role_groups(plan):
        key = plan.bias_key(role)
        for b in members:
            size = blocks[b][2]
            for core in sorted(free):
                if owners[core] is None and keys[core] in (None, key) and len(free[core]) >= size:
                    out[b] = (core, free[core][:size])
                    free[core] = free[core][size:]
                    keys[core] = key
                    break
            else:
                return None
    return out


def _column_order(board: Board, allowed: list[int]) -> list[int]:
    return sorted(allowed, key=lambda c: (board.chip(c).x, board.chip(c).y, c))


def _try_spread(plan: RingPlan, cores: dict, board: Board) -> tuple[dict | None, str]:
    """Block -> (chip, core, ids, virtual core) in empty cores over several chips."""
    blocks = plan.blocks()
    empty = [cores[ch, co] for ch in _column_order(board, plan.allowed_chips)
             for co in range(board.cores_per_chip) if cores[ch, co].bias_key is None and cores[ch, co].owner is None]
    out, used, chips = {}, [], []
    for role, members in _role_groups(plan):
        i = 0
        while i < len(members):
            if len(used) == min(board.cores_per_chip, 1 << (board.tag_bits - 8)) or not empty:
                return None, "cores"
            core = empty.pop(0)
            virtual = len(used)
            used.append(core)
            if core.chip not in chips:
                chips.append(core.chip)
            usable = [n for n in core.free if not (virtual == 0 and n == 0)]
            while i < len(members) and len(usable) >= blocks[members[i]][2]:
                size = blocks[members[i]][2]
                out[members[i]] = (core.chip, core.core, usable[:size], virtual)
                usable = usable[size:]
                i += 1
    if len(chips) > board.usable_sram_per_neuron:
        return None, "sram"
    return out, ""


def _refusal(plan: RingPlan, cores: dict, board: Board, reason: str) -> Violation:
    m = plan.neurons_per_population
    free_allowed = sum(len(c.free) for (ch, _), c in cores.items()
                       if ch in plan.allowed_chips and c.bias_key is None and c.owner is None)
    per_ring_max = min(board.cores_per_chip, 1 << (board.tag_bits - 8)) * board.neurons_per_core - 1
    capacity = min(free_allowed, per_ring_max)
    capacity -= capacity % m
    if reason == "sram":
        message = (f"ring {plan.name!r} ({plan.all_neurons} neurons) would need more chips than a neuron can reach "
                   f"({board.usable_sram_per_neuron} usable SRAM entries)")
        remedy = "allow chips with more free cores, or free SRAM 0 in the board file (usable_sram_per_neuron)"
        return Violation("DRC100", ERROR, message, where=f"ring {plan.name}", used=len(plan.allowed_chips),
                         limit=board.usable_sram_per_neuron, remedy=remedy)
    lacks = plan.all_neurons - capacity
    pool = f" + a pool of {plan.pool_size}" if plan.pool_size else ""
    message = (f"ring {plan.name!r} needs {plan.all_neurons} neurons ({plan.populations} populations x {m}{pool}); "
               f"chips {plan.allowed_chips} offer {capacity} for it (a ring over several chips uses at most "
               f"{min(board.cores_per_chip, 4)} cores, one per virtual core id; neuron 0 of core 0 is never used): "
               f"it lacks {max(lacks, 1)} neurons")
    fewer = max(1, capacity // m)
    remedy = (f"use at most {fewer} populations of {m} (targets.dynapse1.populations) or fewer neurons per "
              f"population, or allow more chips (targets.dynapse1.chips)")
    return Violation("DRC100", ERROR, message, where=f"ring {plan.name}", used=plan.all_neurons, limit=capacity,
                     remedy=remedy)


def _dealt(layout: dict, profile: dict, populations: int) -> dict:
    """The layout with each core's populations re-dealt in snake order of rate (profile.deal_by_rate);
    a pool (block `populations`) keeps the typical neurons it was given."""
    by_core: dict[tuple, dict[int, list[int]]] = {}
    for p, (chip, core, ids, _virtual) in layout.items():
        if p < populations:
            by_core.setdefault((chip, core), {})[p] = list(ids)
    out = dict(layout)
    for (chip, core), ids_by_population in by_core.items():
        for p, ids in deal_by_rate(ids_by_population, chip, core, profile).items():
            out[p] = (chip, core, ids, layout[p][3])
    return out


def place(plans: list[RingPlan], board: Board, profile: dict | None = None) \
        -> tuple[dict[str, Placed], dict, list[Violation]]:
    """Assign neurons ring by ring (in spec order); returns placements, the core table and refusals.
    With a profile ((chip, core, neuron) -> rate alone, `ringc probe`), the most typical neurons
    are taken and dealt so that populations in a core have balanced summed rates."""
    cores = board_cores(board, profile)
    placed, refusals = {}, []
    for plan in plans:
        blocks = plan.blocks()
        n = plan.all_neurons
        chip_of, core_of = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        neuron_of, virtual_of = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        layout = None
        for chip in _column_order(board, plan.allowed_chips):
            single = _try_single_chip(plan, cores, chip)
            if single is not None:
                layout = {p: (chip, core, ids, core) for p, (core, ids) in single.items()}
                exclusive = False
                break
        if layout is None:
            layout, reason = _try_spread(plan, cores, board)
            exclusive = True
            if layout is None:
                refusals.append(_refusal(plan, cores, board, reason))
                continue
        if profile:
            layout = _dealt(layout, profile, plan.populations)
        for b, (chip, core, ids, virtual) in layout.items():
            role, first, size = blocks[b]
            rows = slice(first, first + size)
            chip_of[rows], core_of[rows], neuron_of[rows], virtual_of[rows] = chip, core, ids, virtual
            slot = cores[chip, core]
            slot.free = [x for x in slot.free if x not in set(ids)]
            slot.bias_key = plan.bias_key(role)
            slot.roles.add((plan.name, role))
            if exclusive:
                slot.owner = plan.name
        placed[plan.name] = Placed(chip_of, core_of, neuron_of, virtual_of)
    return placed, cores, refusals
