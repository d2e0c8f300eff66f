"""Per-neuron offset trims with chip resources only: CAM entries from tonic sources.

A DYNAP-SE1 core has one DC bias for its 256 neurons, so the neurons a ring uses sit at different
distances from their own rheobase (mismatch). `ringc trim` corrects each neuron's offset by the
number of its CAM entries that listen to a tonic source:

- **Sources**: TONIC_SOURCES spare neurons of a core the placement does not use, its DC at the
  characterized level where its median neuron fires nearest TONIC_HZ, the neurons whose *measured*
  rate there is nearest it; and as many on a second spare core near TONIC_HZ / FINE_RATIO, whose
  entries are about a quarter step (a neuron's trim value v is v // r coarse and v % r fine entries,
  r the measured ratio of the two rates).
  A source's tag is never one the ring's cores already hear or listen to (an idle velocity slot's
  1023, the empty CAMs' 0). They are DC-driven, so they run in every protocol and on a board
  without the FPGA (whose preloaded trains end with the cue). The ring must sit on one chip.
- **Synapse**: the spec's `targets.dynapse1.trim` type (GABA_A by default, the DPI's shunting
  input: it subtracts from the soma's input, Chicca et al. 2014), a type nothing else on the ring
  uses, so its weight and time constant are the trim's alone. Inhibition only: the ring's cores
  are set at the DC_QUANTILE of their neurons' DC-for-the-rate, and every more excitable neuron is
  brought down to its own rate by entries.
- **Amount**: first from the characterization (each neuron's efficacy of one entry at
  INPUT_RATE_HZ, scaled by the sources' characterized rates), then measure -> correct ->
  re-measure: the ring neurons alone (only their trim entries, no ring, no cue) for REPEATS
  records, and per neuron a bisection over its trim value (an entry's effect grows with the
  count: the DPI synapse is not linear below its Igain, so a slope read at 1-4 entries overshoots
  at 12; `bisect`). Until the population sums' CV beyond the counts' trial noise is at most
  TARGET_POPULATION_CV or ROUNDS; then each neuron at its best value measured (alone they do not
  interact). Each round records the sources' rates as measured in it, and how many neurons are
  below the rate with no trim (an inhibitory trim cannot lift them) or above it at their last slot.

TARGET_POPULATION_CV 0.05, in rate units: a mismatch-free board measures 0.054 here (0.014
beyond the trial noise; 120 x 1 ring, mismatch seed 1, `ringc trim specs/dynapse1_ring120_trim.yaml`),
and its ring integrates linearly (R^2 0.97-0.997). Before the trim the CV-0.2 board's chosen
neurons give 0.33 (noise 0: 0.58), and the untrimmed ring is pinned. README lists what the
trims reach on chips 1-5 and the board variants.

What is not corrected: the gain (each neuron's charge per inhibitory pulse; issue 28 measured that
offset alone leaves a CV-0.2 ring pinned, README), and neurons less excitable than the quantile."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..biases import bias_current_A
from ..drc import RING_ROLES
from ..hardware.board import hops
from ..hardware.placement import Placement
from . import characterize as ch
from .host import ChipHost, record_each
from .trim import dc_for_rate, set_operating_point

TONIC_HZ = 100.0               # the sources' rate: the rate characterize measured each efficacy at
TONIC_SOURCES = 8
FINE_RATIO = 4                 # the fine sources' rate: a quarter of TONIC_HZ, a quarter of the step
DC_QUANTILE = 0.98             # the ring's DC: its neurons above it cannot be lifted by inhibition
TARGET_POPULATION_CV = 0.05
ROUNDS = 8
REPEATS = 10
NOISE_SEMS = 1.0               # a neuron within 1 SEM of the rate is settled
DECIDE_SEMS = 2.0              # beyond 2 SEM a reading moves the bisection's bracket
REOPEN = 4                     # steps a contradicted bracket opens by (one coarse entry)


@dataclass(frozen=True)
class Sources:
    chip: int
    core: int
    neurons: tuple[int, ...]
    rates_hz: tuple[float, ...]      # each measured at the core's level (the characterization)
    core_record: dict                # the core's biases with IF_DC_P at that level


@dataclass(frozen=True)
class OffsetTrim:
    placement: Placement             # the ring with its trim entries, the sources and their core
    point: object                    # trim.OperatingPoint at DC_QUANTILE: the ring cores' DC the trims start from
    rounds: list[dict]               # per measurement: entries, rate CVs (round 0: no trim, median DC)
    uncorrected: int                 # measured in the last round: below the rate at no trim, above it at the limit
    record: dict                     # what the placement's `trim.offsets` keeps


def ring_keys(placement: Placement) -> list[tuple[int, int, int]]:
    return [(r["chip"], r["core"], r["neuron"]) for r in placement.neurons if r.get("role") in RING_ROLES]


def tonic_sources(document: dict, placement: Placement, rate_hz: float = TONIC_HZ, exclude=()) -> Sources:
    """A spare core (not used, not in `exclude`) and its TONIC_SOURCES neurons measured nearest
    rate_hz at one of its characterized DC levels (module docstring); ValueError where the ring's
    chips have none within 20 % of the rate."""
    from ..route import _arriving_tags

    used = {(c["chip"], c["core"]) for c in placement.cores} | set(exclude)
    chips = {r["chip"] for r in placement.neurons if r.get("role") in RING_ROLES}
    ring_cores = {(r["chip"], r["core"]) for r in placement.neurons if r.get("role") in RING_ROLES}
    # a source's tag must be one nothing else sends into the ring's cores and no CAM entry there
    # listens to (an idle velocity slot's tag, tag 0 of every empty CAM): else it adds synapses
    arriving = _arriving_tags(placement.neurons, placement.spike_generators)
    forbidden = {0} | {t for core in ring_cores for t in arriving.get(core, ())} \
        | {e["tag"] for r in placement.neurons if (r["chip"], r["core"]) in ring_cores for e in r["cam"]}
    rates = {}
    for n in document["neurons"]:
        rates.setdefault((n["chip"], n["core"]), []).append((n["neuron"], np.asarray(n["rates_hz"])))
    best = None
    for c in document["cores"]:
        key = (c["chip"], c["core"])
        if key in used or c["chip"] not in chips or key not in rates:
            continue
        allowed = [(n, r) for n, r in rates[key] if c["core"] * 256 + n not in forbidden]
        if len(allowed) < TONIC_SOURCES:
            continue
        table = np.stack([r for _, r in allowed])
        level = int(np.argmin(np.abs(np.median(table, axis=0) - rate_hz)))
        at = table[:, level]
        order = np.argsort(np.abs(at - rate_hz))[:TONIC_SOURCES]
        spread = float(np.abs(at[order] - rate_hz).max()) if len(order) == TONIC_SOURCES else np.inf
        if spread > 0.2 * rate_hz:
            continue
        if best is None or spread < best[0]:
            best = (spread, c, level, order, at, allowed)
    if best is None:
        raise ValueError(f"no spare core on chip(s) {sorted(chips)} has {TONIC_SOURCES} neurons firing within 20 % "
                         f"of {rate_hz:g} Hz at a characterized DC level: no tonic source for trim entries")
    _, c, level, order, at, allowed = best
    neurons = tuple(int(allowed[i][0]) for i in order)
    source_core = next((x for x in placement.cores if (x["chip"], x["core"]) == tuple(c["biases_from"])),
                       placement.cores[0])
    core_record = {"chip": c["chip"], "core": c["core"], "bias_group": f"tonic-{rate_hz:g}hz",
                   "biases": {**source_core["biases"], "IF_DC_P": list(c["dc_levels"][level])}}
    return Sources(c["chip"], c["core"], neurons, tuple(float(at[i]) for i in order), core_record)


def with_trims(placement: Placement, groups: list[Sources], counts: dict[tuple[int, int, int], tuple[int, ...]],
               synapse: str) -> Placement:
    """The placement with each ring neuron's trim entries (counts[k][g] from source group g, dealt
    over the group's neurons in turn, after its other CAM entries), the sources as neurons of role
    `tonic` sending to the ring's cores on their chip, their cores, and the `connections` the
    tables now deliver."""
    doc = placement.document_copy()
    earlier = {(r["chip"], r["core"], r["neuron"]) for r in doc["neurons"] if r.get("role") == "tonic"}
    source_keys = earlier | {(g.chip, g.core, n) for g in groups for n in g.neurons}
    tags = {core * 256 + n for _, core, n in source_keys}       # every trim, earlier ones too, is replaced
    doc["neurons"] = [r for r in doc["neurons"] if r.get("role") != "tonic"]
    doc["connections"] = [c for c in doc["connections"] if tuple(c["pre"]) not in source_keys]
    for r in doc["neurons"]:
        if r.get("role") not in RING_ROLES:
            continue
        r["cam"] = [e for e in r["cam"] if not (e["syn"] == synapse and e["tag"] in tags)]
        for g, m in zip(groups, counts.get((r["chip"], r["core"], r["neuron"]), ())):
            r["cam"] += [{"tag": g.core * 256 + g.neurons[j % len(g.neurons)], "syn": synapse} for j in range(m)]
            dealt = np.bincount(np.arange(m) % len(g.neurons), minlength=len(g.neurons))
            doc["connections"] += [{"pre": [g.chip, g.core, g.neurons[j]], "post": [r["chip"], r["core"], r["neuron"]],
                                    "syn": synapse, "count": int(n)} for j, n in enumerate(dealt) if n]
    for g in groups:
        mask = 0
        for r in doc["neurons"]:
            if r.get("role") in RING_ROLES and r["chip"] == g.chip:
                mask |= 1 << r["core"]
        doc["neurons"] += [{"chip": g.chip, "core": g.core, "neuron": n, "role": "tonic", "ring": "",
                            "population": None, "angle_deg": None, "bias_group": g.core_record["bias_group"],
                            "cam": [], "sram": [{"target_chip": g.chip, "core_mask": mask, "virtual_core": g.core,
                                                 **hops(placement.board, g.chip, g.chip)}]} for n in g.neurons]
        doc["cores"] = [c for c in doc["cores"] if (c["chip"], c["core"]) != (g.chip, g.core)]
        doc["cores"].append(dict(g.core_record))
    return Placement(doc, placement.board)


def alone_configuration(trimmed: Placement, synapse: str) -> Placement:
    """The ring neurons with only their trim entries (no ring, pool, cue or velocity), the sources
    running: each neuron's rate here is its offset as trimmed."""
    doc = trimmed.document_copy()
    keep = [r for r in doc["neurons"] if r.get("role") in RING_ROLES + ("tonic",)]
    for r in keep:
        if r.get("role") in RING_ROLES:
            r["cam"], r["sram"] = [e for e in r["cam"] if e["syn"] == synapse], []
    tonic = {(r["chip"], r["core"], r["neuron"]) for r in keep if r.get("role") == "tonic"}
    used = {(r["chip"], r["core"]) for r in keep}
    doc.update({"spec": f"trim alone {trimmed.spec}", "rings": [], "neurons": keep, "spike_generators": [],
                "cores": [c for c in doc["cores"] if (c["chip"], c["core"]) in used],
                "velocity": {"connections": [], "deg_per_s_per_connection": None},
                "connections": [c for c in doc["connections"] if tuple(c["pre"]) in tonic]})
    return Placement(doc, trimmed.board)


def measure_alone(host: ChipHost, trimmed: Placement, synapse: str, progress=None):
    """Each ring neuron's rate alone, in ring_keys order: the mean over REPEATS records and its
    standard error (the trial noise of the count, which a trim must not chase); and the sources'
    mean rates, {(chip, core, neuron): Hz}, measured in the same records."""
    config = alone_configuration(trimmed, synapse)
    keys = ring_keys(trimmed)
    sources = [(r["chip"], r["core"], r["neuron"]) for r in config.neurons if r.get("role") == "tonic"]
    runs = np.stack([ch.rates_hz(events, keys + sources)
                     for events in record_each(host, [config] * REPEATS, ch.RUN_S, progress)])
    rings = runs[:, :len(keys)]
    return rings.mean(axis=0), rings.std(axis=0, ddof=1) / np.sqrt(REPEATS), \
        dict(zip(sources, runs[:, len(keys):].mean(axis=0).tolist()))


def spread(placement: Placement, rates: np.ndarray, sem: np.ndarray) -> dict:
    """The ring neurons' rate spread alone and that of their population sums: the CV measured, and
    the CV left after the counts' own trial noise is taken out (sqrt(var - mean SEM^2) / mean),
    the part a trim can correct."""
    pops = [r.get("population") for r in placement.neurons if r.get("role") in RING_ROLES]
    groups = [[j for j, p in enumerate(pops) if p == q] for q in sorted(set(pops), key=str)]
    sums = np.array([rates[g].sum() for g in groups])
    sums_var = np.array([(sem[g] ** 2).sum() for g in groups])

    def cv(x, noise_var=None):
        if len(x) < 2 or not x.mean() > 0:
            return None
        var = x.var(ddof=1) - (0.0 if noise_var is None else noise_var.mean())
        return float(np.sqrt(max(var, 0.0)) / x.mean())

    return {"rate_median_hz": float(np.median(rates)), "rate_cv": cv(rates), "population_cv": cv(sums),
            "population_cv_beyond_noise": cv(sums, sums_var), "trial_sem_median_hz": float(np.median(sem)),
            "silent": int((rates < ch.FIRING_HZ).sum())}


def largest_value(free: int, ratio: int) -> int:
    """The largest trim value v such that every value up to it fits in `free` CAM slots as
    v // ratio coarse + v % ratio fine entries (ratio 1: coarse entries only)."""
    if ratio <= 1 or free < ratio - 2:
        return free
    return ratio * (free - ratio + 2) + ratio - 2


def bisect(value: int, low: int, high: int, top: int, rate: float, sem: float, rate_hz: float):
    """One neuron's next trim value from its rate alone at `value` ((low, high) holds the value that
    brings it to rate_hz; more value, more inhibition, a lower rate): within NOISE_SEMS standard
    errors of the rate it is settled; beyond DECIDE_SEMS the bracket moves past `value`; in
    between, one step toward the rate without moving the bracket (a reading that close may be the
    count's noise). Where the bracket closes between `value` and its neighbour (the rate lies
    between two values) it settles at `value` (the caller keeps the better of the two measured);
    where a reading contradicts the bracket it opens again on that side by REOPEN steps.
    Returns (next value, low, high)."""
    error = rate - rate_hz
    if abs(error) <= NOISE_SEMS * sem:
        return value, value, value
    if abs(error) < DECIDE_SEMS * sem:
        return int(np.clip(value + (1 if error > 0 else -1), 0, top)), low, high
    if error > 0:                        # too excitable: more entries
        low = min(value + 1, top)
        if high < low:
            if high == value:            # the neighbour above read too low: the rate lies between
                return value, value, value
            high = min(top, value + REOPEN)
        return (low + high + 1) // 2, low, high
    high = max(value - 1, 0)
    if high < low:
        if low == value:                 # the neighbour below read too high: the rate lies between
            return value, value, value
        low = max(0, value - REOPEN)
    return (low + high) // 2, low, high


def offset_trim(host: ChipHost, placement: Placement, document: dict, rate_hz: float, progress=None,
                log=None) -> OffsetTrim:
    """measure -> trim -> re-measure (module docstring). `placement` is the chosen ring at its
    median operating point (trim.set_operating_point); returns it raised to DC_QUANTILE and trimmed."""
    ring = placement.rings[0]
    synapse, slots = ring["trim_synapse"], int(ring["trim_cam_slots"])
    keys = ring_keys(placement)
    _refuse_untrimmable(placement, ring, keys)
    records = {(r["chip"], r["core"], r["neuron"]): r for r in placement.neurons}
    free = {k: min(slots, placement.board.cam_per_neuron - len(records[k]["cam"])) for k in keys}
    groups, ratio, no_fine = _source_groups(document, placement, log)
    fine = len(groups) > 1

    def counts(value: int) -> tuple[int, ...]:
        """A trim value in steps of the finest source -> entries per source group."""
        return (value // ratio, value % ratio) if fine else (value,)

    top = {k: largest_value(free[k], ratio) for k in keys}
    rounds = []

    def note(label, trimmed, measured, values):
        rates, sem, source_rates = measured
        used = np.array([sum(counts(values.get(k, 0))) for k in keys])
        # measured, not predicted: at no trim and still below the rate (an inhibitory trim cannot
        # lift it), or at its last slot and still above it
        below = sum(1 for i, k in enumerate(keys) if values.get(k, 0) == 0 and rates[i] < rate_hz - DECIDE_SEMS * sem[i])
        above = sum(1 for i, k in enumerate(keys)
                    if values.get(k, 0) >= top[k] and rates[i] > rate_hz + DECIDE_SEMS * sem[i])
        rounds.append({"round": label, **spread(trimmed, rates, sem), "entries_total": int(used.sum()),
                       "entries_max": int(used.max(initial=0)), "below_uncorrectable": below,
                       "above_at_limit": above,
                       "source_rates_hz": {f"C{c}c{co}n{n}": round(r, 2) for (c, co, n), r in source_rates.items()}})
        if log is not None:
            r = rounds[-1]
            log(f"  {label}: rate alone median {r['rate_median_hz']:.1f} Hz, CV {_fmt(r['rate_cv'])}, population "
                f"sums CV {_fmt(r['population_cv'])} ({_fmt(r['population_cv_beyond_noise'])} beyond the counts' trial "
                f"noise); {r['entries_total']} trim entries (max {r['entries_max']} per neuron); {below} below the "
                f"rate with no trim, {above} above it at their last slot, {r['silent']} silent")

    def trimmed_at(values):
        return with_trims(raised, groups, {k: counts(v) for k, v in values.items()}, synapse)

    untrimmed = with_trims(placement, groups, {}, synapse)
    note("before (median DC, no trim)", untrimmed, measure_alone(host, untrimmed, synapse, progress), {})
    point = set_operating_point(placement, document, rate_hz, quantile=DC_QUANTILE)
    raised = point.placement
    values = _first_values(document, raised, keys, synapse, rate_hz, groups[0], ratio, top)
    low = {k: 0 for k in keys}
    high = dict(top)
    history: dict = {k: [] for k in keys}            # (value, |rate - rate_hz|) measured
    trimmed = trimmed_at(values)
    for j in range(1, ROUNDS + 1):
        measured = measure_alone(host, trimmed, synapse, progress)
        note(f"round {j}", trimmed, measured, values)
        rates, sem, _ = measured
        for i, k in enumerate(keys):
            history[k].append((values[k], abs(rates[i] - rate_hz)))
        if reached(rounds[-1]) or j == ROUNDS:
            break
        for i, k in enumerate(keys):
            values[k], low[k], high[k] = bisect(values[k], low[k], high[k], top[k], rates[i], sem[i], rate_hz)
        trimmed = trimmed_at(values)
    if not reached(rounds[-1]):     # each neuron at its best value measured (they do not interact alone)
        values = {k: min(history[k], key=lambda h: h[1])[0] for k in keys}
        trimmed = trimmed_at(values)
        note("best of each neuron", trimmed, measure_alone(host, trimmed, synapse, progress), values)
    record = _offset_record(synapse, slots, ratio, no_fine, groups, rounds)
    return OffsetTrim(trimmed, point, rounds, record["uncorrected"], record)


def _refuse_untrimmable(placement: Placement, ring: dict, keys) -> None:
    """A placement trimmed already, or a ring over several chips (its tonic sources route on one), is refused."""
    if any(r.get("role") == "tonic" for r in placement.neurons):
        raise ValueError("the placement already holds offset trims: trim the spec's fresh compile, not a trimmed "
                         "placement")
    if len({k[0] for k in keys}) > 1:
        raise ValueError(f"ring {ring['name']} spans chips {sorted({k[0] for k in keys})}: offset trims route their "
                         "tonic sources on one chip (give the ring one chip: targets.dynapse1.chips)")


def _source_groups(document: dict, placement: Placement, log) -> tuple[list, int, str | None]:
    """(source groups, steps of the fine group in one coarse step, why there is no fine group or None):
    the coarse tonic sources, and a second spare core at a quarter of the rate when there is one
    (entries of a quarter step)."""
    coarse = tonic_sources(document, placement)
    try:
        fine = tonic_sources(document, placement, TONIC_HZ / FINE_RATIO, exclude=[(coarse.chip, coarse.core)])
    except ValueError as exc:
        if log is not None:
            log(f"  no fine sources ({exc}): whole steps only")
        return [coarse], 1, str(exc)
    return [coarse, fine], max(1, round(np.mean(coarse.rates_hz) / np.mean(fine.rates_hz))), None


def _first_values(document: dict, raised: Placement, keys, synapse: str, rate_hz: float, coarse, ratio: int,
                  top: dict) -> dict:
    """Each ring neuron's first trim value (in fine steps): the DC its core gives above what the
    neuron needs for rate_hz alone, over the current one step of inhibition takes away (its own
    measured efficacy, else its core's median), within 0..top."""
    by_key = {(n["chip"], n["core"], n["neuron"]): n for n in document["neurons"]}
    dc_of = {(c["chip"], c["core"]): c for c in raised.cores}
    needed = dc_for_rate(document, rate_hz)
    core_dc = {k: bias_current_A(raised.board, dc_of[k[0], k[1]]["biases"], "IF_DC_P") for k in keys}
    source_scale = float(np.mean(coarse.rates_hz)) / ch.INPUT_RATE_HZ / ratio
    medians = {(c["chip"], c["core"]): c["efficacy_median_A"].get(synapse) for c in document["cores"]}
    per_step = {}
    for k in keys:
        eff = by_key[k]["efficacy_A"].get(synapse)
        eff = eff if eff is not None and eff < 0 else medians.get(k[:2])
        if eff is None or not eff < 0:
            raise ValueError(f"C{k[0]}c{k[1]}: the characterization measured no inhibition from {synapse} (its "
                             "weight bias set by targets.dynapse1.trim?): no trim step to count entries in")
        per_step[k] = -eff * source_scale
    return {k: int(np.clip(round((core_dc[k] - needed[k]) / per_step[k]), 0, top[k])) if needed[k] else 0
            for k in keys}


def _offset_record(synapse: str, slots: int, ratio: int, no_fine: str | None, groups: list, rounds: list) -> dict:
    """The trim's record in placement.json: its settings, sources, every round and the chip time."""
    last = rounds[-1]
    return {"synapse": synapse, "cam_slots": slots, "dc_quantile": DC_QUANTILE,
            "target_population_cv": TARGET_POPULATION_CV, "step_ratio": ratio, "no_fine_sources": no_fine,
            "sources": [{"chip": g.chip, "core": g.core, "neurons": list(g.neurons),
                         "characterized_rates_hz": list(g.rates_hz),
                         "dc": list(g.core_record["biases"]["IF_DC_P"])} for g in groups],
            "uncorrected": last["below_uncorrectable"] + last["above_at_limit"], "rounds": rounds,
            "reached": reached(last), "records": len(rounds) * REPEATS,
            "chip_time_s": round(len(rounds) * REPEATS * ch.RUN_S, 3)}


def reached(measured: dict) -> bool:
    cv = measured["population_cv_beyond_noise"]
    return cv is not None and cv <= TARGET_POPULATION_CV


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.3f}"

