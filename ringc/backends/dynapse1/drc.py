"""Design-rule check of a placement (the dict of placement.json).

Each rule is one small function over the raw tables; `drc()` runs them all and
collects every violation. Tags reach cores as routing.sent_tags says; every
CAM entry in a core holding an arriving tag delivers one pulse of its
synapse type (DESIGN.md, facts 1.2-1.6, 6)."""
from __future__ import annotations

from collections import Counter, defaultdict
from dataclasses import dataclass, field

from .board import BIAS_NAMES, Board, bias_problem, hop_target
from .routing import sent_tags
from .violations import ERROR, WARNING, Violation, hw_name

Key = tuple  # (chip, core, neuron)


@dataclass
class Tables:
    """Indexes over the placement, built once and shared by the rules."""

    board: Board
    placement: dict
    records: dict[Key, dict] = field(default_factory=dict)
    arriving: dict[tuple[int, int], dict[int, list]] = field(default_factory=dict)
    velocity_slots: dict[Key, set[int]] = field(default_factory=dict)
    intended: defaultdict = field(default_factory=lambda: defaultdict(int))   # (pre, post, syn) -> count

    def label(self, source) -> str:
        if isinstance(source, str):
            gen = next((g for g in self.placement["spike_generators"] if f"gen:{g['id']}" == source), None)
            if gen and "population" in gen:
                return (f"{gen.get('role', 'input')} generator {gen['id']} for ring {gen.get('ring')} "
                        f"population {gen['population']}")
            return f"spike generator {source[4:]}"
        r = self.records.get(tuple(source))
        if r is None or "ring" not in r:
            return ""
        return f"ring {r['ring']} population {r['population']} ({r['angle_deg']:g} deg)"


def hw(source) -> str:
    return source if isinstance(source, str) else hw_name(*source)


def key_of(record: dict) -> Key:
    return record["chip"], record["core"], record["neuron"]


def build_tables(placement: dict, board: Board) -> Tables:
    t = Tables(board=board, placement=placement)
    for r in placement["neurons"]:
        t.records.setdefault(key_of(r), r)
    neurons, generators = placement["neurons"], placement["spike_generators"]
    names = [key_of(r) for r in neurons] + [f"gen:{g['id']}" for g in generators]
    for chip, core, tag, source in sent_tags(neurons, generators, board.cores_per_chip):
        t.arriving.setdefault((chip, core), {}).setdefault(tag, []).append(names[source])
    for v in placement["velocity"]["connections"]:
        t.velocity_slots.setdefault(tuple(v["neuron"]), set()).add(v["cam_slot"])
    for c in placement["connections"]:
        pre = c["pre"] if isinstance(c["pre"], str) else tuple(c["pre"])
        t.intended[pre, tuple(c["post"]), c["syn"]] += c["count"]
    return t


def _sources(t: Tables, chip: int, core: int, tag: int) -> list:
    """Distinct sources sending `tag` into (chip, core). `arriving` itself keeps one item per
    delivery: two SRAM entries of one neuron reaching the same core deliver twice."""
    return list(dict.fromkeys(t.arriving.get((chip, core), {}).get(tag, [])))


# --- rules -----------------------------------------------------------------------------------------

def rule_neuron_ids(t: Tables) -> list[Violation]:
    b = t.board
    out, seen, per_core = [], Counter(), Counter()
    for r in t.placement["neurons"]:
        k = key_of(r)
        seen[k] += 1
        per_core[k[:2]] += 1
        if r["chip"] not in b.chip_ids or not 0 <= r["core"] < b.cores_per_chip or not 0 <= r["neuron"] < b.neurons_per_core:
            out.append(Violation("DRC101", ERROR, f"neuron {hw_name(*k)} is not on board {b.name!r} "
                                 f"(chips {b.chip_ids}, cores 0..{b.cores_per_chip - 1}, neurons 0..{b.neurons_per_core - 1})",
                                 where=t.label(k), hw=hw_name(*k), remedy="re-run ringc compile for this board"))
    for k, n in seen.items():
        if n > 1:
            out.append(Violation("DRC101", ERROR, f"neuron {hw_name(*k)} is placed {n} times", where=t.label(k),
                                 hw=hw_name(*k), used=n, limit=1, remedy="give each ring neuron its own id"))
    for (chip, core), n in per_core.items():
        if n > b.neurons_per_core:
            out.append(Violation("DRC101", ERROR, f"core {hw_name(chip, core)} holds more neurons than it has",
                                 hw=hw_name(chip, core), used=n, limit=b.neurons_per_core,
                                 remedy="spread the populations over more cores"))
    return out


def rule_cam_fan_in(t: Tables) -> list[Violation]:
    limit = t.board.cam_per_neuron
    out = []
    inputs = {g["tag"] for g in t.placement["spike_generators"]}
    for r in t.placement["neurons"]:
        used = len(r["cam"])
        if used > limit:
            k = key_of(r)
            reserve = len(t.velocity_slots.get(k, ()))
            n_input = sum(1 for i, c in enumerate(r["cam"]) if c["tag"] in inputs and i not in t.velocity_slots.get(k, ()))
            out.append(Violation(
                "DRC102", ERROR, f"CAM overflow for {hw_name(*k)}: {used} CAM entries requested "
                f"({used - reserve - n_input} recurrent, {n_input} input, {reserve} velocity reserve), "
                f"{limit} exist", where=t.label(k), hw=hw_name(*k), used=used, limit=limit,
                remedy="lower targets.dynapse1.velocity.max_connections or cue.cam_slots, or recompile "
                       "(quantize fits the recurrent kernel into what is left)"))
    return out


def rule_sram_count(t: Tables) -> list[Violation]:
    limit = t.board.usable_sram_per_neuron
    out = []
    for r in t.placement["neurons"]:
        if len(r["sram"]) > limit:
            k = key_of(r)
            chips = sorted({s["target_chip"] for s in r["sram"]})
            out.append(Violation(
                "DRC103", ERROR, f"SRAM limit for {hw_name(*k)}: routes to chips {chips} need "
                f"{len(r['sram'])} SRAM entries, {limit} usable (SRAM {t.board.reserved_sram} kept for monitoring)",
                where=t.label(k), hw=hw_name(*k), used=len(r["sram"]), limit=limit,
                remedy="keep the neuron's targets on fewer chips, or set usable_sram_per_neuron in the board file"))
    return out


def rule_sram_one_per_chip(t: Tables) -> list[Violation]:
    out = []
    for r in t.placement["neurons"]:
        counts = Counter(s["target_chip"] for s in r["sram"])
        for chip, n in counts.items():
            if n > 1:
                k = key_of(r)
                out.append(Violation("DRC104", ERROR, f"{hw_name(*k)} has {n} SRAM entries for chip {chip}",
                                     where=t.label(k), hw=hw_name(*k), used=n, limit=1,
                                     remedy="merge them: OR the core masks into one entry"))
    return out


def rule_sram_geometry(t: Tables) -> list[Violation]:
    b = t.board
    out = []
    for r in t.placement["neurons"]:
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
            for p in problems:
                out.append(Violation("DRC105", ERROR, f"SRAM entry of {hw_name(*k)}: {p}", where=t.label(k),
                                     hw=hw_name(*k), remedy="derive sx/dx/sy/dy from the board geometry "
                                     "(ringc compile does)"))
    return out


def aliased_pairs(t: Tables) -> dict[tuple[int, int, int], list]:
    """(chip, core, tag) -> sources, where 2+ sources send the tag into a core with a listener
    and the listeners are not all meant to receive every one of them equally (facts 1.4)."""
    shared = {(chip, core, tag): list(dict.fromkeys(sources)) for (chip, core), tags in t.arriving.items()
              for tag, sources in tags.items() if len(set(sources)) > 1}
    if not shared:
        return {}
    listeners: dict[tuple[int, int, int], list] = {}
    for r in t.placement["neurons"]:
        k = key_of(r)
        skip = t.velocity_slots.get(k, set())
        for (tag, syn), n in Counter((c["tag"], c["syn"]) for i, c in enumerate(r["cam"]) if i not in skip).items():
            if (r["chip"], r["core"], tag) in shared:
                listeners.setdefault((r["chip"], r["core"], tag), []).append((k, syn, n))
    out = {}
    for (chip, core, tag), sources in shared.items():
        if (chip, core, tag) not in listeners:
            continue
        deliberate = all(t.intended.get((s, k, syn), 0) == n
                         for k, syn, n in listeners[chip, core, tag] for s in sources)
        if not deliberate:
            out[chip, core, tag] = sources
    return out


def rule_cam_clash(t: Tables, aliased) -> list[Violation]:
    out = []
    for (chip, core, tag), sources in sorted(aliased.items(), key=lambda x: x[0]):
        names = ", ".join(f"{hw(s)} ({t.label(s)})" if t.label(s) else hw(s) for s in sources)
        out.append(Violation(
            "DRC106", ERROR, f"CAM clash at {hw_name(chip, core)}: tag {tag} (virtual core {tag // 256}, neuron "
            f"{tag % 256}) comes from {len(sources)} sources: {names}; its listeners cannot tell them apart",
            hw=hw_name(chip, core), used=len(sources), limit=1,
            remedy="give one source another neuron id or virtual core, or stop routing it into this core"))
    return out


def rule_neuron_zero(t: Tables) -> list[Violation]:
    out = []
    for r in t.placement["neurons"]:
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
                             f"its spikes would reach unused synapses", where=t.label(k), hw=hw_name(*k),
                             remedy="never use neuron 0 of core 0 as a source (cAER netparser, netgen)"))
    for g in t.placement["spike_generators"]:
        if g["tag"] == 0:
            out.append(Violation("DRC107", ERROR, "spike generator with tag 0 (core 0, neuron 0)",
                                 hw=f"gen:{g['id']}", where=t.label(f"gen:{g['id']}"),
                                 remedy="use another generator id"))
    return out


def rule_bias_sets(t: Tables) -> list[Violation]:
    out = []
    records = Counter((c["chip"], c["core"]) for c in t.placement["cores"])
    groups = {(c["chip"], c["core"]): c for c in t.placement["cores"]}
    used: dict[tuple[int, int], set] = {}
    for r in t.placement["neurons"]:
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
    for c in t.placement["cores"]:
        name = hw_name(c["chip"], c["core"])
        missing = [b for b in BIAS_NAMES if b not in c["biases"]]
        if missing:
            out.append(Violation("DRC108", ERROR, f"core {name} lacks biases {missing}", hw=name,
                                 used=len(c["biases"]) - len(set(c["biases"]) - set(BIAS_NAMES)), limit=len(BIAS_NAMES),
                                 remedy="list all 25 biases"))
        for bias, value in c["biases"].items():
            problem = bias_problem(t.board, bias, value)
            if problem:
                out.append(Violation("DRC108", ERROR, f"core {name} bias {bias}: {problem}", hw=name,
                                     remedy="coarse 0..7 (7 = largest, samna), fine 0..255"))
    return out


def rule_spike_generators(t: Tables) -> list[Violation]:
    f, b = t.board.fpga, t.board
    gens = t.placement["spike_generators"]
    out = []
    if len(gens) > f.spike_generators:
        out.append(Violation("DRC109", ERROR, "more spike generators than the FPGA has", used=len(gens),
                             limit=f.spike_generators, remedy="share generators between populations"))
    ids = Counter(g["id"] for g in gens)
    events = 0.0
    for g in gens:
        name = f"gen:{g['id']}"
        where = t.label(name)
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


def derived_connections(t: Tables, aliased) -> defaultdict:
    """(pre, post, syn) -> pulses per spike, from the raw CAM and SRAM tables (velocity slots excluded).
    A plain dict of counts, so comparing it with `intended` runs at C speed."""
    derived = defaultdict(int)
    for r in t.placement["neurons"]:
        k = key_of(r)
        skip = t.velocity_slots.get(k, ())
        arriving = t.arriving.get((r["chip"], r["core"]), {})
        cam = r["cam"] if not skip else [c for i, c in enumerate(r["cam"]) if i not in skip]
        for (tag, syn), n in Counter((c["tag"], c["syn"]) for c in cam).items():
            if aliased and (r["chip"], r["core"], tag) in aliased:
                continue
            for s in arriving.get(tag, ()):
                derived[s, k, syn] += n
    return derived


def rule_round_trip(t: Tables, aliased) -> list[Violation]:
    derived = derived_connections(t, aliased)
    excused = {(core[0], core[1], s) for core, sources in aliased.items() for s in sources}
    out = []
    if derived == t.intended:
        return []
    different = [k for k in derived.keys() | t.intended.keys() if derived.get(k, 0) != t.intended.get(k, 0)]
    for (pre, post, syn) in sorted(different, key=str):
        if (post[0], post[1], pre) in excused:
            continue
        want, got = t.intended.get((pre, post, syn), 0), derived.get((pre, post, syn), 0)
        what = "missing" if got < want else "extra"
        out.append(Violation("DRC110", ERROR, f"{what} synapses {hw(pre)} -> {hw_name(*post)} ({syn}): the "
                             f"tables deliver {got} pulses per spike, `connections` wants {want}",
                             where=f"{t.label(pre)} -> {t.label(post)}", hw=f"{hw(pre)}->{hw_name(*post)}",
                             used=got, limit=want, remedy="recompile; do not edit CAM/SRAM by hand"))
    return out


def rule_velocity_slots(t: Tables, aliased) -> list[Violation]:
    """Idle slots listen to a tag nothing sends into the core; a set slot's tag
    comes from exactly its pre (a clash already reported as DRC106 is not repeated);
    per direction, one CAM slot holds one connection (the host sets a slot for k > 0 or
    for k < 0, never both at once)."""
    out = []
    holders = Counter((tuple(v["neuron"]), v["cam_slot"], v["direction"]) for v in t.placement["velocity"]["connections"])
    for (post, slot, direction), n in sorted(holders.items()):
        if n > 1:
            out.append(Violation("DRC111", ERROR, f"{n} velocity connections of direction {direction:+d} share CAM "
                                 f"slot {slot} of {hw_name(*post)}: one slot holds one connection", where=t.label(post),
                                 hw=hw_name(*post), used=n, limit=1, remedy="recompile"))
    for v in t.placement["velocity"]["connections"]:
        post = tuple(v["neuron"])
        r = t.records.get(post)
        name = hw_name(*post)
        if r is None or not 0 <= v["cam_slot"] < len(r["cam"]):
            out.append(Violation("DRC111", ERROR, f"velocity connection rank {v['rank']} names CAM slot "
                                 f"{v['cam_slot']} of {name}, which does not exist", hw=name, remedy="recompile"))
            continue
        idle = r["cam"][v["cam_slot"]]
        live = _sources(t, post[0], post[1], idle["tag"])
        if live:
            out.append(Violation("DRC111", ERROR, f"idle velocity slot {v['cam_slot']} of {name} listens to tag "
                                 f"{idle['tag']}, which {', '.join(map(hw, live))} sends into the core: it is never idle",
                                 where=t.label(post), hw=name, remedy="hold idle slots on a tag nothing emits"))
        senders = _sources(t, post[0], post[1], v["tag"])
        if senders != [tuple(v["pre"])] and (post[0], post[1], v["tag"]) not in aliased:
            out.append(Violation("DRC111", ERROR, f"velocity connection {hw_name(*v['pre'])} -> {name} "
                                 f"(direction {v['direction']:+d}, rank {v['rank']}) would deliver from "
                                 f"{[hw(s) for s in senders] or 'nobody'}", where=t.label(post), hw=name,
                                 remedy="route the pre neuron into the post's core with a unique tag"))
    return out


KERNEL_RMS_WARNING = 0.2   # relative RMS error of the realised kernel above which `check` warns


def rule_kernel(t: Tables) -> list[Violation]:
    """A ring needs its recurrent kernel on the chip: no recurrent synapse at all is an
    error (the bump cannot form, whatever else fits); a coarse realisation a warning."""
    ring_neurons = {k: r["ring"] for k, r in t.records.items() if r.get("role") == "ring"}
    recurrent = Counter(ring_neurons[post] for (pre, post, _), n in t.intended.items()
                        if n and not isinstance(pre, str) and pre in ring_neurons and post in ring_neurons)
    out = []
    for ring in t.placement["rings"]:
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
                                 "(a smaller velocity reserve), or kernel_split: sign"))
    return out


def rule_netparser(t: Tables) -> list[Violation]:
    from .caer import netparser_problem

    problem = netparser_problem(t.placement)
    return [Violation("DRC204", WARNING, f"network.txt is not written: {problem}")] if problem else []


def rule_column_crossing(t: Tables) -> list[Violation]:
    if not t.board.hazardous_column_crossing:
        return []
    pairs = Counter()
    for r in t.placement["neurons"]:
        for s in r["sram"]:
            if r["chip"] in t.board.chip_ids and s["target_chip"] in t.board.chip_ids and \
                    t.board.chip(r["chip"]).x != t.board.chip(s["target_chip"]).x:
                pairs[r["chip"], s["target_chip"]] += 1
    return [Violation("DRC201", WARNING, f"{n} neurons route from chip {a} to chip {b}, across the board's "
                      f"columns (netgen: connections between left chips [0,2] and right chips [1,3] "
                      f"\"will make chips die\")", hw=f"U{a}->U{b}", used=n,
                      remedy="keep each ring within one column (targets.dynapse1.chips)")
            for (a, b), n in sorted(pairs.items())]


def drc(placement: dict, board: Board) -> list[Violation]:
    """Every violation of every rule (errors and warnings), in rule order."""
    t = build_tables(placement, board)
    aliased = aliased_pairs(t)
    return [*rule_neuron_ids(t), *rule_cam_fan_in(t), *rule_sram_count(t), *rule_sram_one_per_chip(t),
            *rule_sram_geometry(t), *rule_cam_clash(t, aliased), *rule_neuron_zero(t), *rule_bias_sets(t),
            *rule_spike_generators(t), *rule_round_trip(t, aliased), *rule_velocity_slots(t, aliased),
            *rule_kernel(t), *rule_column_crossing(t), *rule_netparser(t)]
