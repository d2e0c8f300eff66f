"""Design-rule check: inject one violation of each rule into a valid placement;
each is caught with its own code and nothing else is reported."""
from __future__ import annotations

import copy

import pytest
from helpers import RING40_SPEC, dynapse1_spec

from ringc.backends.dynapse1 import Placement, check_placement, compile_placement, load_board
from ringc.backends.dynapse1.hardware.board import hops
from ringc.spec import load_spec

BOARD = load_board()
SILENT_TAG = 1000      # nothing sends it into any core of these placements


@pytest.fixture(scope="module")
def clean():
    compiled = compile_placement(load_spec(RING40_SPEC), BOARD)
    assert compiled.violations == []
    return compiled.placement.document     # the raw tables, to edit (deep-copied by each test)


@pytest.fixture(scope="module")
def two_chips():
    """Two rings with the same neuron ids on chips 0 and 2 (legal: they never meet)."""
    compiled = compile_placement([dynapse1_spec("left", chips=[0]), dynapse1_spec("low", chips=[2])], BOARD)
    assert compiled.violations == []
    return compiled.placement.document     # the raw tables, to edit (deep-copied by each test)


def codes(placement):
    found = check_placement(Placement(placement, BOARD))
    return {v.code for v in found if v.severity == "error"}, {v.code for v in found if v.severity == "warning"}


def neuron(p, chip, core, n):
    return next(r for r in p["neurons"] if (r["chip"], r["core"], r["neuron"]) == (chip, core, n))


def renumber(p, old, new):
    """Move a neuron to another id consistently: its record, every CAM listening to
    its tag, `connections` and `velocity` (as a re-run of the router would)."""
    old_tag, new_tag = old[1] * 256 + old[2], new[1] * 256 + new[2]
    rec = neuron(p, *old)
    rec["chip"], rec["core"], rec["neuron"] = new
    for s in rec["sram"]:
        s["virtual_core"] = new[1]
    for r in p["neurons"]:
        if r["chip"] == old[0]:
            for c in r["cam"]:
                if c["tag"] == old_tag:
                    c["tag"] = new_tag
    for c in p["connections"]:
        for end in ("pre", "post"):
            if c[end] == list(old):
                c[end] = list(new)
    for v in p["velocity"]["connections"]:
        for end in ("pre", "neuron"):
            if v[end] == list(old):
                v[end] = list(new)
        if v["pre"] == list(new):
            v["tag"] = new_tag


def extra_cam_entry(p):
    r = neuron(p, 0, 0, 1)
    assert len(r["cam"]) == 64
    r["cam"].append({"tag": SILENT_TAG, "syn": "NMDA"})


def fifth_target_chip(p):
    r = neuron(p, 0, 0, 1)
    r["sram"] += [{"target_chip": c, "core_mask": 8, "virtual_core": 0, **hops(BOARD, 0, c)} for c in (1, 2, 3)]


def second_entry_same_chip(p):
    neuron(p, 0, 0, 1)["sram"].append({"target_chip": 0, "core_mask": 2, "virtual_core": 0, **hops(BOARD, 0, 0)})


def wrong_hop_fields(p):
    neuron(p, 0, 0, 1)["sram"][0]["dx"] = 1


def duplicate_neuron(p):
    r = copy.deepcopy(neuron(p, 0, 0, 1))
    r["cam"], r["sram"] = [], []
    p["neurons"].append(r)


def neuron_off_the_core(p):
    r = copy.deepcopy(neuron(p, 0, 0, 1))
    r.update(neuron=256, cam=[], sram=[])
    p["neurons"].append(r)


def source_at_neuron_zero(p):
    renumber(p, (0, 0, 1), (0, 0, 0))


def second_bias_set(p):
    p["cores"].append(copy.deepcopy(p["cores"][0]))


def bias_out_of_range(p):
    p["cores"][0]["biases"]["IF_DC_P"] = [9, 10]


def generator_isi_too_long(p):
    g = next(g for g in p["spike_generators"] if g["schedule"]["rate_hz"] > 0)
    g["schedule"]["isi_ticks"] = 70_000


def dropped_synapse(p):
    r = neuron(p, 0, 0, 1)
    r["cam"][0] = {"tag": SILENT_TAG, "syn": r["cam"][0]["syn"]}


def live_idle_slot(p):
    v = p["velocity"]["connections"][0]
    r = neuron(p, *v["neuron"])
    r["cam"][v["cam_slot"]]["tag"] = 2     # C0c0n2 sends tag 2 into core 0


def column_crossing(p):
    neuron(p, 0, 0, 1)["sram"].append({"target_chip": 1, "core_mask": 8, "virtual_core": 0, **hops(BOARD, 0, 1)})


@pytest.mark.parametrize("mutate, errors, warnings", [
    (duplicate_neuron, {"DRC101"}, set()),
    (neuron_off_the_core, {"DRC101"}, set()),
    (extra_cam_entry, {"DRC102"}, set()),
    (fifth_target_chip, {"DRC103"}, {"DRC201"}),    # reaching 4 chips from chip 0 crosses columns
    (second_entry_same_chip, {"DRC104"}, set()),
    (wrong_hop_fields, {"DRC105"}, set()),
    (source_at_neuron_zero, {"DRC107"}, set()),
    (second_bias_set, {"DRC108"}, set()),
    (bias_out_of_range, {"DRC108"}, set()),
    (generator_isi_too_long, {"DRC109"}, set()),
    (dropped_synapse, {"DRC110"}, set()),
    (live_idle_slot, {"DRC111"}, set()),
    (column_crossing, set(), {"DRC201"}),
])
def test_each_injected_violation_is_caught_alone(clean, mutate, errors, warnings):
    p = copy.deepcopy(clean)
    mutate(p)
    assert codes(p) == (errors, warnings)


def test_aliasing_across_chips_is_caught_whatever_the_synapse_type(two_chips):
    """A source on chip 2 routed into chip 0's ring core sends the tag of chip 0's
    neuron with the same id: netgen misses this when the synapse types differ."""
    p = copy.deepcopy(two_chips)
    low = next(r for r in p["neurons"] if r["ring"] == "low" and r["neuron"] == 5)
    low["sram"].append({"target_chip": 0, "core_mask": 1, "virtual_core": 0, **hops(BOARD, 2, 0)})
    assert codes(p) == ({"DRC106"}, set())
    (clash,) = [v for v in check_placement(Placement(p, BOARD)) if v.code == "DRC106"]
    assert "C0c0n5" in clash.message and "C2c0n5" in clash.message and clash.hw == "C0c0"


def test_every_violation_is_collected(clean):
    p = copy.deepcopy(clean)
    for mutate in (extra_cam_entry, wrong_hop_fields, generator_isi_too_long):
        mutate(p)
    found = [v.code for v in check_placement(Placement(p, BOARD))]
    assert sorted(found) == ["DRC102", "DRC105", "DRC109"]


def test_violation_names_user_and_hardware_terms(clean):
    p = copy.deepcopy(clean)
    extra_cam_entry(p)
    (v,) = check_placement(Placement(p, BOARD))
    assert v.hw == "C0c0n1" and v.where == "ring dynapse1_ring40 population 0 (0 deg)"
    assert (v.used, v.limit) == (65, 64) and "velocity" in v.remedy
    assert "55 recurrent, 2 input, 8 velocity reserve" in v.message   # the injected entry counts as recurrent
