"""The resource report: utilisation of every table, kernel quantisation error,
and every design-rule finding. Printed (text or JSON) whether or not the
placement fits, so users see how close to a limit they are."""
from __future__ import annotations

import json
from collections import Counter

import numpy as np

from .hardware.placement import Placement, key_of
from .violations import ERROR, WARNING, Violation, hw_name

MAX_LINES_PER_CODE = 12


def _stats(values: list[int]) -> dict:
    if not values:
        return {"min": 0, "median": 0, "max": 0}
    return {"min": int(min(values)), "median": float(np.median(values)), "max": int(max(values))}


def build_report(placement: Placement, violations: list[Violation]) -> dict:
    board = placement.board
    neurons = placement.neurons
    rings = {x["name"]: x for x in placement.rings}
    gen_tags = {g["tag"] for g in placement.spike_generators}
    cam_used, cam_reserve, cam_input, cam_recurrent, sram_used = [], [], [], [], []
    for r in neurons:
        held = placement.velocity_slots_of(key_of(r))
        ring = rings.get(r.get("ring"))
        k_reserve = ring["velocity_max_connections"] if ring else len(held)
        n_input = sum(1 for i, c in enumerate(r["cam"]) if c["tag"] in gen_tags and i not in held)
        cam_used.append(len(r["cam"]))
        cam_reserve.append(k_reserve)
        cam_input.append(n_input)
        cam_recurrent.append(len(r["cam"]) - k_reserve - n_input)
        sram_used.append(len(r["sram"]))
    per_core = Counter((r["chip"], r["core"]) for r in neurons)
    core_groups = {(c["chip"], c["core"]): c.get("bias_group", "") for c in placement.cores}
    errors = [v for v in violations if v.severity == ERROR]
    warnings = [v for v in violations if v.severity == WARNING]
    source_tags = {(r["chip"], s["virtual_core"] * 256 + r["neuron"]) for r in neurons for s in r["sram"]}
    return {
        "format": "ringc.dynapse1.report", "version": 1,
        "spec": placement.spec, "board": board.name,
        "board_size": {"chips": len(board.chips), "cores_per_chip": board.cores_per_chip,
                       "neurons_per_core": board.neurons_per_core},
        "fits": not errors,
        "rings": [{
            "name": x["name"], "populations": x["populations"], "neurons_per_population": x["neurons_per_population"],
            "neurons": x["populations"] * x["neurons_per_population"],
            "synapses": {"excitatory": x["excitatory_synapse"], "inhibitory": x["inhibitory_synapse"],
                         "velocity": x["velocity_synapse"], "cue": x["cue_synapse"]},
            "velocity_max_connections": x["velocity_max_connections"], "cue_cam_slots": x["cue_cam_slots"],
            "velocity_rad_s_per_connection": x.get("velocity_rad_s_per_connection"),
            "layout": x.get("layout", x.get("kernel_split")), "unit_weight": x["unit_weight"],
            "recurrent_pattern": x.get("recurrent_pattern"), "pool_neurons": x.get("pool_neurons", 0),
            "velocity_pattern": x.get("velocity_pattern", "ranked"),
            "kernel": {k: x["kernel_quantization"][k] for k in
                       ("correlation", "relative_rms_error", "max_abs_error", "exc_counts", "inh_counts")}
            if x.get("kernel_quantization") else None,
        } for x in placement.rings],
        "cores": [{"core": f"U{chip}-C{core}", "hw": hw_name(chip, core), "neurons": n,
                   "limit": board.neurons_per_core, "bias_group": core_groups.get((chip, core), "")}
                  for (chip, core), n in sorted(per_core.items())],
        "cam": {"limit": board.cam_per_neuron, "used": _stats(cam_used), "recurrent": _stats(cam_recurrent),
                "input": _stats(cam_input), "velocity_reserve": _stats(cam_reserve)},
        "sram": {"limit": board.usable_sram_per_neuron, "used": _stats(sram_used)},
        "tags": {"neuron_tags": len(source_tags), "spike_generators": len(placement.spike_generators),
                 "spike_generator_limit": board.fpga.spike_generators,
                 "idle_velocity_tags": sorted({r["cam"][i]["tag"] for r in neurons
                                               for i in placement.velocity_slots_of(key_of(r)) if i < len(r["cam"])})},
        "unplaced": [u["where"] for u in placement.unplaced],
        "mismatch": _mismatch(placement),
        "errors": [v.as_dict() for v in errors],
        "warnings": [v.as_dict() for v in warnings],
    }


def _mismatch(placement: Placement) -> dict:
    """The board's mismatch CVs and the rate CV they compound to, per configured core (a neuron
    alone at its core's DC, noise-free: emulator/probe.py)."""
    from .emulator.probe import core_rate_cv

    board = placement.board
    cores = []
    for c in placement.cores:
        no_dc = board.coarse_fine_to_current_A(*c["biases"]["IF_DC_P"]) <= 0
        estimate = {"neurons": 0, "rate_cv": None, "median_rate_hz": 0.0, "silent_fraction": 1.0} if no_dc \
            else core_rate_cv(board, c["biases"])
        cores.append({"core": f"U{c['chip']}-C{c['core']}", "no_dc": no_dc, **estimate})
    return {"cv": board.mismatch.model_dump(), "chip": board.chips[0].id, "cores": cores}


def _fmt_stats(s: dict) -> str:
    median = s["median"]
    median = int(median) if float(median).is_integer() else median
    return f"{s['min']}/{median}/{s['max']}"


def report_text(report: dict) -> str:
    size = report["board_size"]
    lines = [f"ringc DYNAP-SE1 report: spec {report['spec']} on board {report['board']} "
             f"({size['chips']} chips x {size['cores_per_chip']} cores x {size['neurons_per_core']} neurons)",
             f"result: {'FITS' if report['fits'] else 'DOES NOT FIT'} "
             f"({len(report['errors'])} errors, {len(report['warnings'])} warnings)", "", "rings"]
    for ring in report["rings"]:
        k = ring["kernel"]
        syn = ring["synapses"]
        lines += [
            f"  {ring['name']}: {ring['populations']} populations x {ring['neurons_per_population']} neurons = "
            f"{ring['neurons']}; excitatory {syn['excitatory']}, inhibitory {syn['inhibitory']}, "
            f"velocity {syn['velocity']} x {ring['velocity_max_connections']} ranks, cue {syn['cue']} x "
            f"{ring['cue_cam_slots']}",
        ]
        if k:
            lines += [
                f"    kernel ({ring['layout']} layout): unit weight {ring['unit_weight']:.4g} per CAM entry; "
                f"realised vs ideal: correlation {k['correlation']:.4f}, relative RMS error "
                f"{100 * k['relative_rms_error']:.1f}%, max |error| {k['max_abs_error']:.3g}",
                f"    CAM entries per pre population (post in population 0): exc {k['exc_counts']}, "
                f"inh {k['inh_counts']}"]
        if ring.get("recurrent_pattern"):
            pattern = ", ".join(f"+-{d}: " + " ".join(f"{syn} x{n}" for syn, n in counts.items())
                                for d, counts in ring["recurrent_pattern"].items())
            lines.append(f"    {ring['layout']} layout, CAM pattern per pre neuron by population offset: {pattern}")
        if ring.get("pool_neurons"):
            lines.append(f"    inhibitory pool: {ring['pool_neurons']} neurons on a core of their own")
        if ring.get("velocity_pattern") == "neighbour":
            lines.append("    velocity: neighbour table (rank r from neuron q - r + 1 of the population behind)")
        if ring.get("velocity_rad_s_per_connection"):
            lines.append(f"    one velocity connection weighs as much as the spec's coupling at v = "
                         f"{ring['velocity_rad_s_per_connection']:.3g} rad/s")
    lines += ["", f"cores (neurons used / {report['cores'][0]['limit'] if report['cores'] else '-'})"]
    for c in report["cores"]:
        lines.append(f"  {c['core']} ({c['hw']}): {c['neurons']}/{c['limit']}  bias set {c['bias_group']}")
    cam, sram, tags = report["cam"], report["sram"], report["tags"]
    lines += [
        "",
        f"CAM per neuron, min/median/max (limit {cam['limit']}): used {_fmt_stats(cam['used'])}; recurrent "
        f"{_fmt_stats(cam['recurrent'])}, input {_fmt_stats(cam['input'])}, velocity reserve "
        f"{_fmt_stats(cam['velocity_reserve'])}",
        f"SRAM per neuron, min/median/max (usable {sram['limit']}): {_fmt_stats(sram['used'])}",
        f"tags: {tags['neuron_tags']} (chip, tag) pairs sent by neurons; spike generators "
        f"{tags['spike_generators']}/{tags['spike_generator_limit']}; idle velocity tags {tags['idle_velocity_tags']}",
        "",
    ]
    mismatch = report["mismatch"]
    cvs = set(mismatch["cv"].values())
    families = f"CV {cvs.pop():g} in every current family" if len(cvs) == 1 else \
        ", ".join(f"{name} {cv:g}" for name, cv in mismatch["cv"].items())
    lines.append(f"mismatch ({families}): the rate of a neuron alone at its core's DC, noise-free, over chip "
                 f"{mismatch['chip']}'s neurons at mismatch seed 0:")
    for c in mismatch["cores"]:
        if c["no_dc"]:
            lines.append(f"  {c['core']}: no DC input (IF_DC_P 0): `ringc probe --dc` measures the spread at a DC level")
        elif c["rate_cv"] is None:
            lines.append(f"  {c['core']}: every neuron silent at its DC")
        else:
            lines.append(f"  {c['core']}: rate CV {c['rate_cv']:.2f}, median {c['median_rate_hz']:.1f} Hz, "
                         f"{100 * c['silent_fraction']:.1f}% silent")
    lines.append("")
    for title, items in (("errors", report["errors"]), ("warnings", report["warnings"])):
        if not items:
            lines.append(f"{title}: none")
            continue
        lines.append(f"{title}:")
        shown = Counter()
        for item in items:
            shown[item["code"]] += 1
            if shown[item["code"]] <= MAX_LINES_PER_CODE:
                lines.append("  " + Violation(**item).line())
        for code, n in shown.items():
            if n > MAX_LINES_PER_CODE:
                lines.append(f"  ... and {n - MAX_LINES_PER_CODE} more {code} (see the JSON report)")
    return "\n".join(lines) + "\n"


def report_json(report: dict) -> str:
    return json.dumps(report, indent=1) + "\n"
