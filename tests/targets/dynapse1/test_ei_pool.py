"""Layout ei_pool: the ring the way the paper's group wired it on silicon, from a spec.

The reference is tests/paper_chip.py: their network written out by hand, neuron by neuron, from
their notebook (no ringc pattern code). ringc's compile of specs/dynapse1_paper_chip.yaml must
wire the same synapses between the same logical neurons (population, index; pool index)."""
from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
import yaml
from helpers import SPECS
from paper_chip import paper_chip_document

from ringc.backends.dynapse1 import check_placement, compile_placement, load_board
from ringc.backends.dynapse1.pattern import pool_counts
from ringc.cli import main
from ringc.spec import load_spec

BOARD = load_board()
PAPER_CHIP_SPEC = SPECS / "dynapse1_paper_chip.yaml"


@pytest.fixture(scope="module")
def compiled():
    return compile_placement(load_spec(PAPER_CHIP_SPEC), BOARD)


def logical(document: dict) -> dict:
    """(chip, core, neuron) -> ('ring', population, index in population) or ('pool', index)."""
    out, seen = {}, Counter()
    for r in document["neurons"]:
        key = (r["chip"], r["core"], r["neuron"])
        if r["population"] is None:
            out[key] = ("pool", seen["pool"])
            seen["pool"] += 1
        else:
            out[key] = ("ring", r["population"], seen[r["population"]])
            seen[r["population"]] += 1
    return out


def synapses(document: dict) -> Counter:
    """(pre, post, syn) -> CAM entries among neurons (the cue generators aside), logically named."""
    name = logical(document)
    out = Counter()
    for c in document["connections"]:
        if not isinstance(c["pre"], str):
            out[name[tuple(c["pre"])], name[tuple(c["post"])], c["syn"]] += c["count"]
    return out


def velocity_table(document: dict) -> set:
    name = logical(document)
    return {(name[tuple(v["neuron"])], v["direction"], v["rank"], name[tuple(v["pre"])], v["syn"])
            for v in document["velocity"]["connections"]}


def test_the_spec_wires_the_groups_network_synapse_for_synapse(compiled):
    ours = compiled.placement.document
    theirs = paper_chip_document(BOARD)
    assert synapses(ours) == synapses(theirs)
    assert velocity_table(ours) == velocity_table(theirs)


def test_the_groups_network_fits_with_their_cam_counts_and_the_pool_on_a_core_of_its_own(compiled):
    p = compiled.placement
    assert compiled.violations == [] and check_placement(p) == []
    ring = [r for r in p.neurons if r["role"] == "ring"]
    pool = [r for r in p.neurons if r["role"] == "inhibitory"]
    assert len(ring) == 40 and len(pool) == 4
    assert {len(r["cam"]) for r in ring} == {64}          # 55 recurrent + 1 cue + 8 velocity: the chip's limit
    assert {len(r["cam"]) for r in pool} == {40}
    pool_cores = {(r["chip"], r["core"]) for r in pool}
    assert len(pool_cores) == 1 and pool_cores.isdisjoint({(r["chip"], r["core"]) for r in ring})
    # the pool's core runs the group's inhibitory-core biases, the ring's their ring-core biases
    spec_biases = yaml.safe_load(PAPER_CHIP_SPEC.read_text())["targets"]["dynapse1"]["biases"]
    cores = {(c["chip"], c["core"]): c["biases"] for c in p.cores}
    for role, members in (("inhibitory", pool), ("ring", ring)):
        biases = cores[members[0]["chip"], members[0]["core"]]
        assert {k: biases[k] for k in spec_biases[role]} == spec_biases[role]


def test_a_pool_listens_to_an_even_share_when_its_cam_cannot_hold_the_whole_ring():
    into_pool, onto_ring = pool_counts(120, 4, {"NMDA": 1}, {"GABA_B": 2}, pool_cam=64)
    listens = into_pool["NMDA"]
    assert listens.sum(axis=1).max() <= 64
    assert np.all(listens.sum(axis=0) >= 1)                 # every ring neuron reaches the pool
    assert np.all(onto_ring["GABA_B"] == 2) and onto_ring["GABA_B"].shape == (120, 4)


def test_synapse_time_constants_per_type_reach_their_tau_biases(tmp_path):
    data = yaml.safe_load(PAPER_CHIP_SPEC.read_text())
    options = data["targets"]["dynapse1"]
    options.pop("biases")
    options["weights"] = {"AMPA": 0.3, "NMDA": 0.05, "GABA_B": 0.05}
    options["synapse_tau"] = {"AMPA": "10 ms", "NMDA": "100 ms", "GABA_B": "50 ms"}
    spec_file = tmp_path / "taus.yaml"
    spec_file.write_text(yaml.safe_dump(data))
    p = compile_placement(load_spec(spec_file), BOARD).placement
    ring_core = next(c for c in p.cores if c["bias_group"].startswith("ring"))["biases"]
    lay = BOARD.layout

    def tau_s(syn, name):
        # tau = C Ut / (kappa Itau): the DPI synapse's time constant (Bartolozzi & Indiveri 2007)
        itau = BOARD.coarse_fine_to_current_A(*ring_core[name]) * BOARD.bias_factor(name)
        return lay.synapse_capacitance_F[syn] * lay.thermal_voltage_V / (lay.kappa * itau)

    assert tau_s("AMPA", "NPDPIE_TAU_F_P") == pytest.approx(0.010, rel=0.03)
    assert tau_s("NMDA", "NPDPIE_TAU_S_P") == pytest.approx(0.100, rel=0.03)
    assert tau_s("GABA_B", "NPDPII_TAU_S_P") == pytest.approx(0.050, rel=0.03)


@pytest.mark.parametrize("change, expected", [
    ({"pool": None}, "layout ei_pool expects `pool`"),
    ({"weights": {"AMPA": 0.3}}, "expected weights for GABA_B, NMDA"),
    ({"kernel_split": "sign"}, "kernel_split is now layout"),
    ({"layout": "sign"}, "expected layout: ei_pool with a pool"),
    ({"recurrent": {0: {"AMPA": 1}, 6: {"GABA_B": 1}}, "weights": {"AMPA": 0.3, "NMDA": 0.04, "GABA_B": 0.04}},
     "expected population offsets up to 5"),
])
def test_an_inconsistent_layout_is_a_located_input_error(tmp_path, capsys, change, expected):
    data = yaml.safe_load(PAPER_CHIP_SPEC.read_text())
    options = data["targets"]["dynapse1"]
    options.pop("biases")
    options.update(change)
    options.pop("pool") if change.get("pool", 1) is None else None
    spec_file = tmp_path / "bad.yaml"
    spec_file.write_text(yaml.safe_dump(data))
    assert main(["check", str(spec_file), "--target", "dynapse1"]) == 2
    err = capsys.readouterr().err
    assert expected in err and "targets.dynapse1" in err and "Traceback" not in err
