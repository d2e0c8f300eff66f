"""The samna bundle (issue 21): the emitted loader, run against a stand-in for samna's documented
DYNAP-SE1 classes (tests/samna_standin), writes exactly the tables placement.json holds; the
biases round-trip through dynapse1utils' two formats."""
from __future__ import annotations

import importlib.util
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import RING40_SPEC, SPECS, dynapse1_spec

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.emit import emit_placement
from ringc.spec import load_spec

STANDIN = Path(__file__).parents[2] / "samna_standin"


@pytest.fixture
def samna(monkeypatch):
    monkeypatch.syspath_prepend(str(STANDIN))
    for name in [m for m in sys.modules if m == "samna" or m.startswith("samna.")]:
        monkeypatch.delitem(sys.modules, name)
    import samna as standin

    yield standin
    for name in [m for m in sys.modules if m == "samna" or m.startswith("samna.")]:
        sys.modules.pop(name, None)


def bundle(specs, folder: Path):
    compiled = compile_placement(specs, load_board())
    emit_placement(compiled, folder)
    spec = importlib.util.spec_from_file_location(f"load_on_board_{folder.name}", folder / "samna" / "load_on_board.py")
    loader = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loader)
    return loader, json.loads((folder / "placement.json").read_text())


def expected_tables(placement: dict) -> dict:
    """The tables re-derived from placement.json alone (DESIGN.md): CAM slot i listens to tag
    // 256, tag % 256 with its type; SRAM entries fill the slots the board does not reserve."""
    target = placement["target"]
    free = [s for s in range(target["sram_per_neuron"]) if s not in target["reserved_sram"]]
    out = {}
    for r in placement["neurons"]:
        out[(r["chip"], r["core"], r["neuron"])] = {
            "cam": {i: (e["tag"] >> 8, e["tag"] & 255, e["syn"]) for i, e in enumerate(r["cam"])},
            "sram": {slot: (s["target_chip"], True, s["virtual_core"], s["core_mask"], s["sx"], s["sy"], s["dx"],
                            s["dy"]) for slot, s in zip(free, r["sram"])}}
    return out


def differing_fields(got: dict, want: dict) -> list[str]:
    out = [f"{where}: missing" for where in want if where not in got]
    out += [f"{where}: not placed" for where in got if where not in want]
    for where in set(got) & set(want):
        for table in ("cam", "sram"):
            for slot in set(got[where][table]) | set(want[where][table]):
                a, b = got[where][table].get(slot), want[where][table].get(slot)
                if a != b:
                    out.append(f"{where} {table}[{slot}]: wrote {a}, placement {b}")
    return out


def routed_connections(tables: dict, placement: dict) -> dict:
    """Connectivity the written tables give by DYNAP-SE1 routing (DESIGN.md): a spike of neuron n
    of core c reaches, per SRAM entry in use, the masked cores of target_chip with tag virtual_core
    * 256 + n; each CAM entry there with that tag is one synapse; FPGA generators likewise."""
    listeners = {}
    for (chip, core, neuron), t in tables.items():
        for core_id, neuron_id, syn in t["cam"].values():
            key = (chip, core, core_id * 256 + neuron_id, syn)
            listeners.setdefault(key, []).append((chip, core, neuron))
    counts = {}
    for (chip, core, neuron), t in tables.items():
        for target_chip, in_use, virtual_core, mask, *_ in t["sram"].values():
            for post_core in (k for k in range(4) if in_use and mask >> k & 1):
                for syn in ("AMPA", "NMDA", "GABA_A", "GABA_B"):
                    for post in listeners.get((target_chip, post_core, virtual_core * 256 + neuron, syn), []):
                        key = ((chip, core, neuron), post, syn)
                        counts[key] = counts.get(key, 0) + 1
    for g in placement["spike_generators"]:
        for post_core in (k for k in range(4) if g["core_mask"] >> k & 1):
            for syn in ("AMPA", "NMDA", "GABA_A", "GABA_B"):
                for post in listeners.get((g["target_chip"], post_core, g["tag"], syn), []):
                    key = (f"gen:{g['id']}", post, syn)
                    counts[key] = counts.get(key, 0) + 1
    return counts


def intended_connections(placement: dict) -> dict:
    out = {}
    for c in placement["connections"]:
        pre = c["pre"] if isinstance(c["pre"], str) else tuple(c["pre"])
        out[(pre, tuple(c["post"]), c["syn"])] = out.get((pre, tuple(c["post"]), c["syn"]), 0) + c["count"]
    return out


def spread_board_specs():
    return [dynapse1_spec("a", populations=50, neurons_per_population=10, chips=[0]),
            dynapse1_spec("c", populations=50, neurons_per_population=10, chips=[2]),
            dynapse1_spec("b", populations=60, neurons_per_population=10, chips=[0, 2])]


BUNDLED_CHIP_SPECS = sorted(p.stem for p in SPECS.glob("dynapse1_*.yaml"))


@pytest.mark.parametrize("case", [*BUNDLED_CHIP_SPECS, "spread 3 rings"])
def test_the_loader_writes_exactly_the_placement_and_routes_its_connections(case, samna, tmp_path):
    specs = spread_board_specs() if case == "spread 3 rings" else [load_spec(SPECS / f"{case}.yaml")]
    loader, placement = bundle(specs, tmp_path)
    model = loader.open_board()
    state = loader.configure(model)
    written = model.applied[-1]
    assert differing_fields(written, expected_tables(placement)) == []
    assert routed_connections(written, placement) == intended_connections(placement)
    if case == "spread 3 rings":       # virtual cores other than the physical core: netparser cannot
        assert any(s[2] != where[1] for where, t in written.items() for s in t["sram"].values())
    sent = {(c["chip"], c["core"]): {n: tuple(v) for n, v in c["biases"].items()} for c in placement["cores"]}
    assert model.groups == sent                       # after the apply (which resets them)
    generator = state["generator"]
    assert generator.variable_isi and generator.repeat_mode is False and generator.isi_multiplier == 900
    stimulus = loader.stimulus(placement)
    assert len(generator.stimulus) == len(stimulus) > 0
    assert [e.neuron_id for e in generator.stimulus] == [g["id"] for _, g in stimulus]
    tick_s = placement["target"]["fpga"]["isi_base"] / placement["target"]["fpga"]["clock_hz"]
    played_s = np.cumsum([e.isi for e in generator.stimulus]) * tick_s          # when the FPGA sends each
    want_s = []                                                                 # the schedules, from the placement
    for g in placement["spike_generators"]:
        s = g["schedule"]
        if s["kind"] == "regular" and s["isi_ticks"] > 0:
            n = int(np.ceil((s["stop_s"] - s["start_s"]) / (s["isi_ticks"] * tick_s) - 1e-9))
            want_s += [s["start_s"] + i * s["isi_ticks"] * tick_s for i in range(n)]
    assert np.allclose(played_s, np.sort(want_s), atol=tick_s / 2)
    assert all(e.target_chip == next(g["target_chip"] for g in placement["spike_generators"] if g["id"] == e.neuron_id)
               for e in generator.stimulus)


def test_set_velocity_rewrites_only_the_velocity_slots_and_sends_the_biases_again(samna, tmp_path):
    loader, placement = bundle([load_spec(RING40_SPEC)], tmp_path)
    model = loader.open_board()
    state = loader.configure(model)
    rest = model.applied[-1]
    for k in (3, -8, 0):
        loader.set_velocity(model, state, k)
        now = model.applied[-1]
        changed = {(where, slot) for where in now for slot, entry in now[where]["cam"].items()
                   if entry != rest[where]["cam"][slot]}
        want = {((*c["neuron"],), c["cam_slot"]) for c in placement["velocity"]["connections"]
                if k and c["direction"] == (1 if k > 0 else -1) and c["rank"] <= abs(k)}
        assert changed == want, k
        for where, slot in want:
            c = next(c for c in placement["velocity"]["connections"] if (tuple(c["neuron"]), c["cam_slot"]) ==
                     (where, slot) and c["direction"] == (1 if k > 0 else -1) and c["rank"] <= abs(k))
            assert now[where]["cam"][slot] == (c["tag"] >> 8, c["tag"] & 255, c["syn"])
        assert len(model.groups) == len(placement["cores"])
    assert model.applied[-1] == rest


def test_record_returns_the_selected_neurons_spikes_as_events(samna, tmp_path):
    loader, placement = bundle([load_spec(RING40_SPEC)], tmp_path)
    model = loader.open_board()
    state = loader.configure(model)
    first = placement["neurons"][0]
    model.buffer = [samna.dynapse1.Spike(first["chip"], first["core"], first["neuron"], 99)]   # before the run
    model.scripted = [samna.dynapse1.Spike(first["chip"], first["core"], first["neuron"], 1500),
                      samna.dynapse1.Spike(3, 3, 255, 1600)]                     # not placed: filtered out
    events = loader.record(model, state, 0.05, poll_s=0.001)
    assert events == [(first["chip"], first["core"], first["neuron"], 1500)]
    assert state["generator"].running is False and model.get_dynapse1_api().timestamp_resets == 1
    path = loader.write_events(tmp_path / "rec.csv", events)
    assert path.read_text().splitlines() == ["chip_id [index],core_id [index],neuron_id [index],timestamp [us]",
                                             f"{first['chip']},{first['core']},{first['neuron']},1500"]


def test_biases_round_trip_through_both_dynapse1utils_formats(tmp_path):
    compiled = compile_placement([load_spec(SPECS / "dynapse1_paper_chip.yaml")], load_board())
    emit_placement(compiled, tmp_path)
    want = {(c["chip"], c["core"], n): tuple(v) for c in compiled.placement.cores for n, v in c["biases"].items()}
    rows = json.loads((tmp_path / "samna" / "biases.json").read_text())["parameters"]
    assert {(r["chip"], r["core"], r["parameter_name"]): (r["coarse_value"], r["fine_value"]) for r in rows} == want
    line = re.compile(r"^C(\d)c(\d):\(([A-Z0-9_]+),(\d),(\d+)\)$")       # dynapse1utils' split on C c : ( , )
    parsed = {}
    for text in (tmp_path / "samna" / "biases.txt").read_text().splitlines():
        chip, core, name, coarse, fine = line.match(text).groups()
        parsed[(int(chip), int(core), name)] = (int(coarse), int(fine))
    assert parsed == want and len(rows) == 25 * len(compiled.placement.cores)
