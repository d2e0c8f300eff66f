"""Routing: fill CAMs and SRAMs, pick spike-generator and idle tags, and write
the Placement (the placement.json document DESIGN.md specifies, and its board).

- CAM of a ring neuron, in slot order: recurrent excitatory and inhibitory
  entries (one per unit of multiplicity), then the cue generator's entries, then
  the K velocity slots. A velocity slot holds an idle tag that nothing emits
  into its core; the host writes the pre neuron's tag into it to add the
  connection (facts 1.2; DESIGN `velocity`). Every CAM entry ringc does not
  write keeps the chip's cleared state: tag 0, and the synapse type of the
  clearing tool (libcaer's clear-CAM writes type 0 = GABA_B; samna's default
  Dynapse1Synapse is NMDA). Either way it listens to tag 0, which is why
  neuron 0 of core 0 is never a source (DRC107).
- SRAM of a source: one entry per target chip, core_mask = OR of its target
  cores there, virtual core from placement, hop/sign fields from the board.
- Spike generator g has tag g (samna models it as chip 0, core g//256,
  neuron g%256); its id is chosen so that no neuron sends that tag into the
  cores it targets, and never tag 0."""
from __future__ import annotations

import numpy as np

from .hardware.board import Board, hops
from .hardware.placement import FORMAT, VERSION, Placement
from .hardware.routing import sent_tags
from .place import Placed
from .plan import RingPlan


def _neuron_records(plan: RingPlan, placed: Placed) -> list[dict]:
    """Ring neurons with their population and angle, then the pool's (no population)."""
    m = plan.neurons_per_population
    groups = {role: plan.bias_group(role) for role in set(plan.role)}
    chip, core, neuron = placed.chip.tolist(), placed.core.tolist(), placed.neuron.tolist()
    angle = np.round(plan.angle_deg, 6).tolist()
    return [{"chip": chip[i], "core": core[i], "neuron": neuron[i], "role": plan.role[i], "ring": plan.name,
             "population": i // m if i < plan.size else None, "angle_deg": angle[i] if i < plan.size else None,
             "bias_group": groups[plan.role[i]], "cam": [], "sram": []}
            for i in range(plan.all_neurons)]


def _static_connections(plan: RingPlan, placed: Placed, records: list[dict]) -> list[dict]:
    """`connections` entries of the recurrent synapses (kernel or pattern, and the pool's), and
    the CAM entries they occupy: per post neuron in synapse-type order, as plan.connections()."""
    out = []
    tags = (placed.virtual_core * 256 + placed.neuron).tolist()
    where = np.stack([placed.chip, placed.core, placed.neuron], axis=1).tolist()
    for syn, posts, pres, multiplicity in plan.connections():
        entry = {t: {"tag": t, "syn": syn} for t in set(tags)}     # one record per (tag, syn), shared
        posts, pres, multiplicity = posts.tolist(), pres.tolist(), multiplicity.tolist()
        for i, j, k in zip(posts, pres, multiplicity):
            records[i]["cam"] += [entry[tags[j]]] * k
        out += [{"pre": where[j], "post": where[i], "syn": syn, "count": k} for i, j, k in zip(posts, pres, multiplicity)]
    return out


def _arriving_tags(neurons: list[dict], generators: list[dict]) -> dict[tuple[int, int], set[int]]:
    """(chip, core) -> the tags something sends into it."""
    out: dict[tuple[int, int], set[int]] = {}
    for chip, core, tag, _ in sent_tags(neurons, generators):
        out.setdefault((chip, core), set()).add(tag)
    return out


def _fill_sram(board: Board, records: list[dict], targets: dict[int, set[tuple[int, int]]],
               virtual: dict[int, int]) -> None:
    """One SRAM entry per target chip with the OR of its cores (netgen/CortexControl rule)."""
    for index, dests in targets.items():
        r = records[index]
        for chip in sorted({c for c, _ in dests}):
            mask = 0
            for c, core in dests:
                if c == chip:
                    mask |= 1 << core
            r["sram"].append({"target_chip": chip, "core_mask": mask, "virtual_core": virtual[index],
                              **hops(board, r["chip"], chip)})


def build_placement(board: Board, plans: list[RingPlan], placed: dict[str, Placed], cores: dict,
                    spec_name: str, unplaced: list[dict]) -> Placement:
    records, connections, velocity, generators, rings = [], [], [], [], []
    offsets = {}
    for plan in plans:
        if plan.name not in placed:
            continue
        offsets[plan.name] = len(records)
        ring_records = _neuron_records(plan, placed[plan.name])
        connections += _static_connections(plan, placed[plan.name], ring_records)
        records += ring_records
    # SRAM: every neuron reaches the cores of its static and velocity posts.
    targets: dict[int, set] = {}
    virtual: dict[int, int] = {}
    for plan in plans:
        if plan.name not in placed:
            continue
        p, base = placed[plan.name], offsets[plan.name]
        for j in range(plan.all_neurons):
            virtual[base + j] = int(p.virtual_core[j])
        static = plan.connections()
        posts = np.concatenate([c[1] for c in static] or [np.zeros(0, np.int64)])
        pres = np.concatenate([c[2] for c in static] or [np.zeros(0, np.int64)])
        if len(plan.velocity):
            posts = np.concatenate([posts, plan.velocity[:, 0]])
            pres = np.concatenate([pres, plan.velocity[:, 3]])
        # distinct (pre, post chip, post core) triples: each adds a core to the pre's SRAM
        cores_per_chip = board.cores_per_chip
        chips = int(p.chip.max()) + 1 if plan.all_neurons else 1
        # distinct (pre, post chip, post core) as one integer each (a 1-D unique sorts far faster)
        code = np.unique((pres * chips + p.chip[posts]) * cores_per_chip + p.core[posts])
        for j, chip, core in zip((code // (chips * cores_per_chip)).tolist(),
                                 ((code // cores_per_chip) % chips).tolist(), (code % cores_per_chip).tolist()):
            targets.setdefault(base + j, set()).add((chip, core))
    _fill_sram(board, records, targets, virtual)
    arriving = _arriving_tags(records, [])
    taken_generator_tags: set[int] = set()
    for plan in plans:
        if plan.name not in placed:
            continue
        generators += _cue_generators(board, plan, placed[plan.name], records, offsets[plan.name], arriving,
                                      taken_generator_tags, connections)
    for core_key, tags in _arriving_tags([], generators).items():
        arriving.setdefault(core_key, set()).update(tags)
    for plan in plans:
        if plan.name not in placed:
            continue
        velocity += _velocity_slots(board, plan, placed[plan.name], records, offsets[plan.name], arriving)
        rings.append(_ring_record(plan))
    used_cores = sorted({(r["chip"], r["core"]) for r in records})
    plan_of = {p.name: p for p in plans}
    core_records = []
    for chip, core in used_cores:
        ring, role = sorted(cores[chip, core].roles)[0]
        plan = plan_of[ring]
        core_records.append({"chip": chip, "core": core, "bias_group": plan.bias_group(role),
                             "biases": {k: list(v) for k, v in plan.biases[role].items()}})
    return Placement({
        "format": FORMAT, "version": VERSION, "spec": spec_name,
        "target": board.record(),
        "rings": rings, "neurons": records, "cores": core_records,
        "spike_generators": generators,
        "velocity": {"connections": velocity, "deg_per_s_per_connection": None},
        "connections": connections,
        "unplaced": unplaced,
    }, board)


def _free_tag(board: Board, forbidden: set[int], highest_first: bool = False) -> int | None:
    order = range(board.n_tags - 1, 0, -1) if highest_first else range(1, board.n_tags)
    return next((t for t in order if t not in forbidden), None)


def _cue_generators(board, plan, placed, records, base, arriving, taken, connections) -> list[dict]:
    """One FPGA generator per population, rates Gaussian around the cue angle."""
    slots = plan.options.cue.cam_slots
    if slots == 0:
        return []
    out = []
    m = plan.neurons_per_population
    tick_s = board.fpga.tick_s
    for q in range(plan.populations):
        first = q * m
        chip, core = int(placed.chip[first]), int(placed.core[first])
        forbidden = arriving.get((chip, core), set()) | taken
        tag = _free_tag(board, forbidden)
        if tag is None or tag >= board.fpga.spike_generators:
            continue   # DRC110 reports the missing cue connections
        taken.add(tag)
        rate = float(plan.cue_rates_hz[q])
        slowest_hz = 1.0 / (board.fpga.isi_max_ticks * tick_s)   # a 16-bit ISI; slower needs dummy events
        if rate < max(0.01 * plan.options.cue.peak_rate, slowest_hz):
            rate = 0.0   # the Gaussian's tail: this generator stays silent for this cue angle
        isi_ticks = int(round(1.0 / (rate * tick_s))) if rate > 0 else 0
        out.append({"id": tag, "tag": tag, "target_chip": chip, "core_mask": 1 << core, "role": "cue",
                    "ring": plan.name, "population": q,
                    "schedule": {"kind": "regular", "start_s": plan.cue_start_s,
                                 "stop_s": plan.cue_start_s + plan.options.cue.duration,
                                 "rate_hz": round(rate, 6), "isi_ticks": isi_ticks}})
        for i in range(first, first + m):
            records[base + i]["cam"].extend([{"tag": tag, "syn": plan.options.cue.synapse}] * slots)
            connections.append({"pre": f"gen:{tag}", "post": [chip, core, int(placed.neuron[i])],
                                "syn": plan.options.cue.synapse, "count": slots})
    return out


def _velocity_slots(board, plan, placed, records, base, arriving) -> list[dict]:
    """K idle CAM slots per neuron; each (direction, rank) names the slot and the tag to write."""
    k = plan.options.velocity.max_connections
    syn = plan.options.velocity.synapse
    first_slot = []
    for i in range(plan.size):
        r = records[base + i]
        # the highest tag nothing sends into this core (0 if none is left: DRC111 reports it)
        idle = _free_tag(board, arriving.get((r["chip"], r["core"]), set()), highest_first=True) or 0
        first_slot.append(len(r["cam"]))
        r["cam"] += [{"tag": idle, "syn": syn}] * k
    where = np.stack([placed.chip, placed.core, placed.neuron], axis=1).tolist()
    tags = (placed.virtual_core * 256 + placed.neuron).tolist()
    return [{"neuron": where[post], "cam_slot": first_slot[post] + rank - 1, "tag": tags[pre], "pre": where[pre],
             "syn": syn, "direction": direction, "rank": rank}
            for post, direction, rank, pre in plan.velocity.tolist()]


def _ring_record(plan: RingPlan) -> dict:
    """What the report, the emulator and PVA decoding over populations need to know of a ring."""
    q = plan.kernel_quantization
    return {
        "name": plan.name, "populations": plan.populations, "neurons_per_population": plan.neurons_per_population,
        "population_angle_deg": [round(float(a), 6) for a in plan.angle_deg[::plan.neurons_per_population]],
        "excitatory_synapse": plan.options.excitatory_synapse, "inhibitory_synapse": plan.options.inhibitory_synapse,
        "velocity_synapse": plan.options.velocity.synapse, "velocity_max_connections": plan.options.velocity.max_connections,
        "cue_synapse": plan.options.cue.synapse, "cue_cam_slots": plan.options.cue.cam_slots,
        "cue_angle_deg": round(plan.cue_angle_deg, 6),
        "cue_peak_rate_hz": plan.options.cue.peak_rate, "cue_width_deg": round(float(np.degrees(plan.options.cue.width)), 6),
        "cue_duration_s": plan.options.cue.duration,
        "layout": plan.options.layout, "recurrent_pattern": _pattern_record(plan.options.recurrent),
        "pool_neurons": plan.pool_size, "unit_weight": plan.unit_weight,
        "velocity_weight": plan.options.velocity.weight, "velocity_pattern": plan.options.velocity.pattern,
        # the Brian2 velocity (rad/s) whose sin coupling one connection's weight equals: the
        # speed one connection should give, before pinning by the lattice and mismatch
        "velocity_rad_s_per_connection": None if plan.options.recurrent is not None else
        _ratio(plan.options.velocity.weight * plan.unit_weight, plan.velocity_coupling_per_rad_s),
        "kernel_quantization": q,
        # CAM slots `ringc trim` may fill with trim entries of their own type (absent: no trim reserve)
        **({"trim_cam_slots": plan.options.trim.cam_slots, "trim_synapse": plan.options.trim.synapse}
           if plan.options.trim.cam_slots else {}),
    }


def _pattern_record(pattern: dict | None) -> dict | None:
    """The spec's CAM pattern with offsets as text (JSON object keys)."""
    return None if pattern is None else {str(d): dict(counts) for d, counts in sorted(pattern.items())}


def _ratio(numerator: float, denominator: float) -> float | None:
    """numerator / denominator, or None where it is not a finite number (JSON has no inf)."""
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        value = np.float64(numerator) / np.float64(denominator) if denominator else np.inf
    return float(value) if np.isfinite(value) else None
