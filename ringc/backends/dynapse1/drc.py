"""Design-rule check of a Placement (its raw tables, through the indexes it holds).

Each rule is one small function over the raw tables; `drc()` runs them all and
collects every violation. Tags reach cores as routing.sent_tags says; every
CAM entry in a core holding an arriving tag delivers one pulse of its
synapse type (DESIGN.md, facts 1.2-1.6, 6)."""
from __future__ import annotations

import operator
from collections import Counter, defaultdict

import numpy as np

from .hardware.board import BIAS_NAMES, bias_problem, hop_target
from .hardware.placement import Placement, key_of
from .violations import ERROR, WARNING, Violation, hw_name

TAG_SYN = operator.itemgetter("tag", "syn")


def label(p: Placement, source) -> str:
    """What a source or neuron is for, in the user's words (ring, population, angle)."""
    if isinstance(source, str):
        gen = next((g for g in p.spike_generators if f"gen:{g['id']}" == source), None)
        if gen and "population" in gen:
            return (f"{gen.get('role', 'input')} generator {gen['id']} for ring {gen.get('ring')} "
                    f"population {gen['population']}")
        return f"spike generator {source[4:]}"
    r = p.records.get(tuple(source))
    if r is None or "ring" not in r:
        return ""
    if r.get("population") is None or r.get("angle_deg") is None:      # a pool or tonic neuron
        return f"{r.get('role', 'neuron')}" + (f" of ring {r['ring']}" if r.get("ring") else "")
    return f"ring {r['ring']} population {r['population']} ({r['angle_deg']:g} deg)"


def hw(source) -> str:
    return source if isinstance(source, str) else hw_name(*source)


# --- rules -----------------------------------------------------------------------------------------

def rule_neuron_ids(p: Placement) -> list[Violation]:
    b = p.board
    out, seen, per_core = [], Counter(), Counter()
    for r in p.neurons:
        k = key_of(r)
        seen[k] += 1
        per_core[k[:2]] += 1
        if r["chip"] not in b.chip_ids or not 0 <= r["core"] < b.cores_per_chip or not 0 <= r["neuron"] < b.neurons_per_core:
            out.append(Violation("DRC101", ERROR, f"neuron {hw_name(*k)} is not on board {b.name!r} "
                                 f"(chips {b.chip_ids}, cores 0..{b.cores_per_chip - 1}, neurons 0..{b.neurons_per_core - 1})",
                                 where=label(p, k), hw=hw_name(*k), remedy="re-run ringc compile for this board"))
    for k, n in seen.items():
        if n > 1:
            out.append(Violation("DRC101", ERROR, f"neuron {hw_name(*k)} is placed {n} times", where=label(p, k),
                                 hw=hw_name(*k), used=n, limit=1, remedy="give each ring neuron its own id"))
    for (chip, core), n in per_core.items():
        if n > b.neurons_per_core:
            out.append(Violation("DRC101", ERROR, f"core {hw_name(chip, core)} holds more neurons than it has",
                                 hw=hw_name(chip, core), used=n, limit=b.neurons_per_core,
                                 remedy="spread the populations over more cores"))
    return out


def rule_cam_fan_in(p: Placement) -> list[Violation]:
    limit = p.board.cam_per_neuron
    out = []
    inputs = {g["tag"] for g in p.spike_generators}
    trim = {x["name"]: (x.get("trim_cam_slots", 0), x.get("trim_synapse")) for x in p.rings}
    for r in p.neurons:
        slots, syn = trim.get(r.get("ring"), (0, None)) if r.get("role") in RING_ROLES else (0, None)
        # the trim reserve counts as used until `ringc trim` fills it (its entries are of the trim type)
        filled = sum(1 for c in r["cam"] if c["syn"] == syn)
        pending = max(0, slots - filled)
        used = len(r["cam"]) + pending
        if used > limit:
            k = key_of(r)
            reserve = len(p.velocity_slots_of(k))
            n_input = sum(1 for i, c in enumerate(r["cam"]) if c["tag"] in inputs and i not in p.velocity_slots_of(k))
            out.append(Violation(
                "DRC102", ERROR, f"CAM overflow for {hw_name(*k)}: {used} CAM entries requested "
                f"({len(r['cam']) - reserve - n_input - filled} recurrent, {n_input} input, {reserve} velocity "
                "reserve" + (f", {filled + pending} trim reserve" if slots else "") + f"), "
                f"{limit} exist", where=label(p, k), hw=hw_name(*k), used=used, limit=limit,
                remedy="lower targets.dynapse1.velocity.max_connections, cue.cam_slots or trim.cam_slots, or "
                       "recompile (quantize fits the recurrent kernel into what is left)"))
    return out


def rule_sram_count(p: Placement) -> list[Violation]:
    limit = p.board.usable_sram_per_neuron
    out = []
    for r in p.neurons:
        if len(r["sram"]) > limit:
            k = key_of(r)
            chips = sorted({s["target_chip"] for s in r["sram"]})
            out.append(Violation(
                "DRC103", ERROR, f"SRAM limit for {hw_name(*k)}: routes to chips {chips} need "
                f"{len(r['sram'])} SRAM entries, {limit} usable (SRAM {p.board.reserved_sram} kept for monitoring)",
                where=label(p, k), hw=hw_name(*k), used=len(r["sram"]), limit=limit,
                remedy="keep the neuron's targets on fewer chips, or set usable_sram_per_neuron in the board file"))
    return out


def rule_sram_one_per_chip(p: Placement) -> list[Violation]:
    out = []
    for r in p.neurons:
        counts = Counter(s["target_chip"] for s in r["sram"])
        for chip, n in counts.items():
            if n > 1:
                k = key_of(r)
                out.append(Violation("DRC104", ERROR, f"{hw_name(*k)} has {n} SRAM entries for chip {chip}",
                                     where=label(p, k), hw=hw_name(*k), used=n, limit=1,
                                     remedy="merge them: OR the core masks into one entry"))
    return out


def rule_sram_geometry(p: Placement) -> list[Violation]:
    b = p.board
    out = []
    for r in p.neurons:
        if r["chip"] not in b.chip_ids:
            continue  # DRC101
        k = key_of(r)
        for s in r["sram"]:
            problems = []
            if s["target_chip"] not in b.chip_ids:
                problems.append(f"target chip {s['target_chip']} is not on the board")
            elif hop_target(b, r["chip"], s["sx"], s["dx"], s["sy"], s["dy"]) != s["target_chip"]:
                problems.append(f"hop fields sx={s['sx']} dx={s['dx']} sy={s['sy']} dy={s['dy']} do not lead "
                                f"from chip {r['chip']} to chip {s['target_chip']}")
            if max(s["dx"], s["dy"]) > b.max_hops:
                problems.append(f"a hop count above {b.max_hops}")
            if not 0 < s["core_mask"] < (1 << b.cores_per_chip):
                problems.append(f"core mask {s['core_mask']} (expected 1..{(1 << b.cores_per_chip) - 1})")
            if not 0 <= s["virtual_core"] < (1 << (b.tag_bits - 8)):
                problems.append(f"virtual core {s['virtual_core']}")
            for problem in problems:
                out.append(Violation("DRC105", ERROR, f"SRAM entry of {hw_name(*k)}: {problem}", where=label(p, k),
                                     hw=hw_name(*k), remedy="derive sx/dx/sy/dy from the board geometry "
                                     "(ringc compile does)"))
    return out


def aliased_pairs(p: Placement) -> dict[tuple[int, int, int], list]:
    """(chip, core, tag) -> sources, where 2+ sources send the tag into a core with a listener
    and the listeners are not all meant to receive every one of them equally (facts 1.4)."""
    shared = {(chip, core, tag): p.senders(chip, core, tag) for (chip, core), tags in p.arriving.items()
              for tag, sources in tags.items() if len(set(sources)) > 1}
    if not shared:
        return {}
    listeners: dict[tuple[int, int, int], list] = {}
    for r in p.neurons:
        k = key_of(r)
        skip = p.velocity_slots_of(k)
        for (tag, syn), n in Counter((c["tag"], c["syn"]) for i, c in enumerate(r["cam"]) if i not in skip).items():
            if (r["chip"], r["core"], tag) in shared:
                listeners.setdefault((r["chip"], r["core"], tag), []).append((k, syn, n))
    out = {}
    for (chip, core, tag), sources in shared.items():
        if (chip, core, tag) not in listeners:
            continue
        deliberate = all(p.intended.get((s, k, syn), 0) == n
                         for k, syn, n in listeners[chip, core, tag] for s in sources)
        if not deliberate:
            out[chip, core, tag] = sources
    return out


def rule_cam_clash(p: Placement, aliased) -> list[Violation]:
    out = []
    for (chip, core, tag), sources in sorted(aliased.items(), key=lambda x: x[0]):
        names = ", ".join(f"{hw(s)} ({label(p, s)})" if label(p, s) else hw(s) for s in sources)
        out.append(Violation(
            "DRC106", ERROR, f"CAM clash at {hw_name(chip, core)}: tag {tag} (virtual core {tag // 256}, neuron "
            f"{tag % 256}) comes from {len(sources)} sources: {names}; its listeners cannot tell them apart",
            hw=hw_name(chip, core), used=len(sources), limit=1,
            remedy="give one source another neuron id or virtual core, or stop routing it into this core"))
    return out


def rule_neuron_zero(p: Placement) -> list[Violation]:
    out = []
    for r in p.neurons:
        if not r["sram"]:
            continue
        k = key_of(r)
        if r["core"] == 0 and r["neuron"] == 0:
            why = "neuron 0 of core 0"
        elif r["neuron"] == 0 and any(s["virtual_core"] == 0 for s in r["sram"]):
            why = "a source sending tag 0 (virtual core 0, neuron 0)"
        else:
            continue
        out.append(Violation("DRC107", ERROR, f"{hw_name(*k)} is {why}: every empty CAM listens to tag 0, so "
                             f"its spikes would reach unused synapses", where=label(p, k), hw=hw_name(*k),
                             remedy="never use neuron 0 of core 0 as a source (cAER netparser, netgen)"))
    for g in p.spike_generators:
        if g["tag"] == 0:
            out.append(Violation("DRC107", ERROR, "spike generator with tag 0 (core 0, neuron 0)",
                                 hw=f"gen:{g['id']}", where=label(p, f"gen:{g['id']}"),
                                 remedy="use another generator id"))
    return out


def rule_bias_sets(p: Placement) -> list[Violation]:
    out = []
    records = Counter((c["chip"], c["core"]) for c in p.cores)
    groups = {(c["chip"], c["core"]): c for c in p.cores}
    used: dict[tuple[int, int], set] = {}
    for r in p.neurons:
        used.setdefault((r["chip"], r["core"]), set()).add(r.get("bias_group", ""))
    for core_key, bias_groups in sorted(used.items()):
        name = hw_name(*core_key)
        n = records.get(core_key, 0)
        if n != 1:
            out.append(Violation("DRC108", ERROR, f"core {name} has {n} bias sets; a core has exactly one",
                                 hw=name, used=n, limit=1,
                                 remedy="write one `cores` record per used core"))
            continue
        if len(bias_groups) > 1 or groups[core_key].get("bias_group", "") not in bias_groups:
            out.append(Violation("DRC108", ERROR, f"core {name} shares one bias set between neurons that need "
                                 f"different ones ({', '.join(sorted(bias_groups))}; core set "
                                 f"{groups[core_key].get('bias_group')!r})", hw=name,
                                 remedy="put roles with different biases in different cores"))
    for c in p.cores:
        name = hw_name(c["chip"], c["core"])
        missing = [b for b in BIAS_NAMES if b not in c["biases"]]
        if missing:
            out.append(Violation("DRC108", ERROR, f"core {name} lacks biases {missing}", hw=name,
                                 used=len(c["biases"]) - len(set(c["biases"]) - set(BIAS_NAMES)), limit=len(BIAS_NAMES),
                                 remedy="list all 25 biases"))
        for bias, value in c["biases"].items():
            problem = bias_problem(p.board, bias, value)
            if problem:
                out.append(Violation("DRC108", ERROR, f"core {name} bias {bias}: {problem}", hw=name,
                                     remedy="coarse 0..7 (7 = largest, samna), fine 0..255"))
    return out


def rule_spike_generators(p: Placement) -> list[Violation]:
    f, b = p.board.fpga, p.board
    gens = p.spike_generators
    out = []
    if len(gens) > f.spike_generators:
        out.append(Violation("DRC109", ERROR, "more spike generators than the FPGA has", used=len(gens),
                             limit=f.spike_generators, remedy="share generators between populations"))
    ids = Counter(g["id"] for g in gens)
    events = 0.0
    for g in gens:
        name = f"gen:{g['id']}"
        where = label(p, name)
        if ids[g["id"]] > 1:
            out.append(Violation("DRC109", ERROR, f"spike generator id {g['id']} is used {ids[g['id']]} times",
                                 hw=name, where=where, remedy="one record per generator"))
        if not 0 <= g["id"] < f.spike_generators or g["tag"] != g["id"]:
            out.append(Violation("DRC109", ERROR, f"spike generator {g['id']} must have an id in "
                                 f"0..{f.spike_generators - 1} and send tag == id (got tag {g['tag']})",
                                 hw=name, where=where, remedy="recompile"))
        if g["target_chip"] not in b.chip_ids or not 0 < g["core_mask"] < (1 << b.cores_per_chip):
            out.append(Violation("DRC109", ERROR, f"spike generator {g['id']} targets chip {g['target_chip']} "
                                 f"core mask {g['core_mask']}, not on the board", hw=name, where=where,
                                 remedy="target a chip of the board and a core mask 1..15"))
        sched = g.get("schedule") or {}
        rate = sched.get("rate_hz", 0.0)
        if rate > 0:
            ticks = sched.get("isi_ticks", 0)
            if not 1 <= ticks <= f.isi_max_ticks:
                out.append(Violation("DRC109", ERROR, f"spike generator {g['id']}: ISI of {ticks} ticks "
                                     f"({f.tick_s * 1e6:g} us each) is outside 1..{f.isi_max_ticks}", hw=name,
                                     where=where, used=ticks, limit=f.isi_max_ticks,
                                     remedy="raise the rate or the board's isi_base"))
            events += rate * max(0.0, sched.get("stop_s", 0.0) - sched.get("start_s", 0.0))
    if events > f.max_stimulus_events:
        out.append(Violation("DRC109", ERROR, "the preloaded FPGA stimulus is too long", used=int(events),
                             limit=f.max_stimulus_events, remedy="shorten the cue or lower its rate"))
    return out


def derived_connections(p: Placement, aliased) -> defaultdict:
    """(pre, post, syn) -> pulses per spike, from the raw CAM and SRAM tables (velocity slots excluded).
    A plain dict of counts, so comparing it with `intended` runs at C speed."""
    derived = defaultdict(int)
    names = p.source_names
    for r in p.neurons:
        k = key_of(r)
        skip = p.velocity_slots_of(k)
        arriving = p.arriving.get((r["chip"], r["core"]), {})
        cam = r["cam"] if not skip else [c for i, c in enumerate(r["cam"]) if i not in skip]
        for (tag, syn), n in Counter(map(TAG_SYN, cam)).items():
            if aliased and (r["chip"], r["core"], tag) in aliased:
                continue
            for s in arriving.get(tag, ()):
                derived[names[s], k, syn] += n
    return derived


def rule_round_trip(p: Placement, aliased) -> list[Violation]:
    intended = p.intended_keys
    derived_fast = p.derived_keys(set(aliased)) if intended is not None else None
    if derived_fast is not None and all(np.array_equal(a, b) for a, b in zip(intended, derived_fast)):
        return []           # the integer keys agree: nothing to report (else the dicts say what differs)
    derived = derived_connections(p, aliased)
    excused = {(core[0], core[1], s) for core, sources in aliased.items() for s in sources}
    out = []
    if derived == p.intended:
        return []
    different = [k for k in derived.keys() | p.intended.keys() if derived.get(k, 0) != p.intended.get(k, 0)]
    for (pre, post, syn) in sorted(different, key=str):
        if (post[0], post[1], pre) in excused:
            continue
        want, got = p.intended.get((pre, post, syn), 0), derived.get((pre, post, syn), 0)
        what = "missing" if got < want else "extra"
        out.append(Violation("DRC110", ERROR, f"{what} synapses {hw(pre)} -> {hw_name(*post)} ({syn}): the "
                             f"tables deliver {got} pulses per spike, `connections` wants {want}",
                             where=f"{label(p, pre)} -> {label(p, post)}", hw=f"{hw(pre)}->{hw_name(*post)}",
                             used=got, limit=want, remedy="recompile; do not edit CAM/SRAM by hand"))
    return out


def rule_velocity_slots(p: Placement, aliased) -> list[Violation]:
    """Idle slots listen to a tag nothing sends into the core; a set slot's tag
    comes from exactly its pre (a clash already reported as DRC106 is not repeated);
    per direction, one CAM slot holds one connection (the host sets a slot for k > 0 or
    for k < 0, never both at once)."""
    out = []
    holders = Counter((tuple(v["neuron"]), v["cam_slot"], v["direction"]) for v in p.velocity_connections)
    for (post, slot, direction), n in sorted((key, n) for key, n in holders.items() if n > 1):
        out.append(Violation("DRC111", ERROR, f"{n} velocity connections of direction {direction:+d} share CAM "
                             f"slot {slot} of {hw_name(*post)}: one slot holds one connection", where=label(p, post),
                             hw=hw_name(*post), used=n, limit=1, remedy="recompile"))
    records, senders_of = p.records, p.senders
    for v in p.velocity_connections:
        post = tuple(v["neuron"])
        r = records.get(post)
        name = hw_name(*post) if r is None or not 0 <= v["cam_slot"] < len(r["cam"]) else None
        if name is not None:
            out.append(Violation("DRC111", ERROR, f"velocity connection rank {v['rank']} names CAM slot "
                                 f"{v['cam_slot']} of {name}, which does not exist", hw=name, remedy="recompile"))
            continue
        idle = r["cam"][v["cam_slot"]]
        live = senders_of(post[0], post[1], idle["tag"])
        senders = senders_of(post[0], post[1], v["tag"])
        ok = not live and (senders == [tuple(v["pre"])] or (post[0], post[1], v["tag"]) in aliased)
        if ok:
            continue               # the common case: no message to build
        name = hw_name(*post)
        if live:
            out.append(Violation("DRC111", ERROR, f"idle velocity slot {v['cam_slot']} of {name} listens to tag "
                                 f"{idle['tag']}, which {', '.join(map(hw, live))} sends into the core: it is never idle",
                                 where=label(p, post), hw=name, remedy="hold idle slots on a tag nothing emits"))
        if senders != [tuple(v["pre"])] and (post[0], post[1], v["tag"]) not in aliased:
            out.append(Violation("DRC111", ERROR, f"velocity connection {hw_name(*v['pre'])} -> {name} "
                                 f"(direction {v['direction']:+d}, rank {v['rank']}) would deliver from "
                                 f"{[hw(s) for s in senders] or 'nobody'}", where=label(p, post), hw=name,
                                 remedy="route the pre neuron into the post's core with a unique tag"))
    return out


KERNEL_RMS_WARNING = 0.2   # relative RMS error of the realised kernel above which `check` warns


def rule_kernel(p: Placement) -> list[Violation]:
    """A ring needs its recurrent kernel on the chip: no recurrent synapse at all is an
    error (the bump cannot form, whatever else fits); a coarse realisation a warning."""
    ring_neurons = {k: r["ring"] for k, r in p.records.items() if r.get("role") in RING_ROLES}
    recurrent = _recurrent_synapses(p, ring_neurons)
    out = []
    for ring in p.rings:
        name = ring["name"]
        quality = ring.get("kernel_quantization") or {}
        ideal = max((abs(x) for x in quality.get("ideal_profile") or [0.0]), default=0.0)
        unit = abs(ring.get("unit_weight") or 0.0)      # 0: no CAM entry was left for the kernel
        wanted = ideal > 0 and (unit == 0 or ideal >= 0.5 * unit)        # a kernel worth one synapse
        if wanted and name in set(ring_neurons.values()) and not recurrent.get(name):
            out.append(Violation("DRC112", ERROR, f"ring {name} has no recurrent synapses: its kernel is not on the "
                                 "chip, so no bump can form", where=f"ring {name}",
                                 remedy="lower targets.dynapse1.velocity.max_connections or cue.cam_slots to leave "
                                        "CAM entries for the kernel"))
        rms = quality.get("relative_rms_error")
        if isinstance(rms, (int, float)) and rms > KERNEL_RMS_WARNING and recurrent.get(name):
            out.append(Violation("DRC202", WARNING, f"ring {name}: the realised kernel differs from the spec's by "
                                 f"{100 * rms:.0f}% RMS (correlation {quality.get('correlation', float('nan')):.2f})",
                                 where=f"ring {name}", remedy="fewer populations or more CAM entries for the kernel "
                                 "(a smaller velocity reserve), or layout: sign"))
    return out


RING_ROLES = ("ring", "unstable")   # a bounded ring's out-of-range neurons are part of its kernel


def _recurrent_synapses(p: Placement, ring_neurons: dict) -> Counter:
    """ring -> `connections` entries from one of its neurons (in range or not) to another."""
    table = p.intended_keys
    if table is None:
        return Counter(ring_neurons[post] for (pre, post, _), n in p.intended.items()
                       if n and not isinstance(pre, str) and pre in ring_neurons and post in ring_neurons)
    n = len(p.neurons)
    keys, counts = table
    pre, post = (keys // 4) // n, (keys // 4) % n
    names = [p.neurons[i].get("ring") if p.neurons[i].get("role") in RING_ROLES and p.index.get(key_of(p.neurons[i])) == i
             else None for i in range(n)]
    role = np.array([x is not None for x in names] + [False])
    mine = (counts > 0) & role[np.minimum(pre, n)] & role[post]
    return Counter(names[i] for i in post[mine].tolist())


def rule_netparser(p: Placement) -> list[Violation]:
    from .caer import netparser_problem

    problem = netparser_problem(p)
    return [Violation("DRC204", WARNING, f"network.txt is not written: {problem}")] if problem else []


def rule_column_crossing(p: Placement) -> list[Violation]:
    if not p.board.hazardous_column_crossing:
        return []
    pairs = Counter()
    for r in p.neurons:
        for s in r["sram"]:
            if r["chip"] in p.board.chip_ids and s["target_chip"] in p.board.chip_ids and \
                    p.board.chip(r["chip"]).x != p.board.chip(s["target_chip"]).x:
                pairs[r["chip"], s["target_chip"]] += 1
    return [Violation("DRC201", WARNING, f"{n} neurons route from chip {a} to chip {b}, across the board's "
                      f"columns (netgen: connections between left chips [0,2] and right chips [1,3] "
                      f"\"will make chips die\")", hw=f"U{a}->U{b}", used=n,
                      remedy="keep each ring within one column (targets.dynapse1.chips)")
            for (a, b), n in sorted(pairs.items())]


def drc(p: Placement) -> list[Violation]:
    """Every violation of every rule (errors and warnings), in rule order."""
    aliased = aliased_pairs(p)
    return [*rule_neuron_ids(p), *rule_cam_fan_in(p), *rule_sram_count(p), *rule_sram_one_per_chip(p),
            *rule_sram_geometry(p), *rule_cam_clash(p, aliased), *rule_neuron_zero(p), *rule_bias_sets(p),
            *rule_spike_generators(p), *rule_round_trip(p, aliased), *rule_velocity_slots(p, aliased),
            *rule_kernel(p), *rule_column_crossing(p), *rule_netparser(p)]
