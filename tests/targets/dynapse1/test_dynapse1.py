"""DYNAP-SE1 target: passes, placement, report, files, CLI."""
from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import DATA, RING40_SPEC, dynapse1_spec

from ringc.backends.dynapse1 import check_placement, compile_placement, load_board
from ringc.backends.dynapse1.drc import derived_connections
from ringc.backends.dynapse1.hardware.placement_file import parse_placement
from ringc.cli import main
from ringc.spec import load_spec


@pytest.fixture(scope="module")
def board():
    return load_board()


@pytest.fixture(scope="module")
def ring40(board):
    return compile_placement(load_spec(RING40_SPEC), board)


def test_ring40_fits_and_uses_the_papers_mapping(ring40):
    p = ring40.placement
    assert ring40.fits and not ring40.violations
    assert len(p.neurons) == 40 and {r["population"] for r in p.neurons} == set(range(10))
    assert {(r["chip"], r["core"]) for r in p.neurons} == {(0, 0)}
    assert all(r["neuron"] != 0 for r in p.neurons)   # neuron 0 of core 0 is never used
    assert max(len(r["cam"]) for r in p.neurons) <= 64


def test_ring40_kernel_is_cosine_shaped(ring40):
    q = ring40.placement.rings[0]["kernel_quantization"]
    assert q["correlation"] >= 0.9
    ideal, realised = np.array(q["ideal_profile"]), np.array(q["realised_profile"])
    # strongest inhibition opposite the post population, weakest at its neighbours
    assert np.argmin(realised) in (4, 5, 6) and np.argmin(ideal) == 5
    assert realised[0] >= realised[5]


def test_ring40_report_matches_golden_file(capsys):
    assert main(["check", str(RING40_SPEC), "--target", "dynapse1"]) == 0
    assert capsys.readouterr().out == (DATA / "dynapse1_ring40.report.txt").read_text()


def test_raw_tables_deliver_exactly_the_intended_connections(ring40, board):
    p = ring40.placement
    assert derived_connections(p, {}) == p.intended
    assert sum(p.intended.values()) == 40 * (64 - 8)   # 54 recurrent + 2 cue entries per neuron


def test_velocity_connections_are_ranked_and_direction_selective(ring40):
    p = ring40.placement
    by_neuron = {}
    for v in p.velocity_connections:
        by_neuron.setdefault((tuple(v["neuron"]), v["direction"]), []).append(v)
    angle = {(r["chip"], r["core"], r["neuron"]): r["angle_deg"] for r in p.neurons}
    assert len(by_neuron) == 80
    for (post, direction), conns in by_neuron.items():
        assert sorted(c["rank"] for c in conns) == list(range(1, 9))
        for c in conns:
            ahead = np.sin(np.radians(angle[post] - angle[tuple(c["pre"])]))
            assert np.sign(ahead) == direction     # + connections come from behind the post neuron
    idle = {r["cam"][v["cam_slot"]]["tag"] for v in p.velocity_connections
            for r in p.neurons if (r["chip"], r["core"], r["neuron"]) == tuple(v["neuron"])}
    assert idle == {1023}


def test_placement_file_round_trips_and_rechecks(ring40, board, tmp_path):
    text = ring40.placement.to_json()
    loaded = parse_placement(text)
    assert loaded.document == json.loads(json.dumps(ring40.placement.document))
    assert loaded.board == board
    assert check_placement(loaded) == []


def test_compile_writes_every_file_and_the_caer_formats(tmp_path, capsys):
    out = tmp_path / "d1"
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["biases.caer.txt", "network.txt", "placement.json", "report.json", "report.txt", "samna"]
    assert sorted(p.name for p in (out / "samna").iterdir()) == ["README.md", "biases.json", "biases.samna.txt",
                                                                   "load_on_board.py"]
    net = (out / "network.txt").read_text().splitlines()
    assert all(line.count("->") == 1 for line in net)
    assert "U04-" in " ".join(net)            # the cue enters from the FPGA as chip U04
    first = net[0]
    assert first.startswith("U00-C00-N") and first.split("->")[0].split("-")[3] == "0"   # GABA_B code 0
    biases = (out / "biases.caer.txt").read_text().splitlines()
    assert len(biases) == 25
    coarse, fine = json.loads((out / "placement.json").read_text())["cores"][0]["biases"]["IF_DC_P"]
    assert f"U0-C0-IF_DC_P-{7 - coarse}-{fine}-true" in biases   # samna coarse c -> cAER coarse 7 - c
    report = json.loads((out / "report.json").read_text())
    assert report["fits"] and report["cam"]["velocity_reserve"] == {"min": 8, "median": 8.0, "max": 8}
    assert main(["check", str(out / "placement.json")]) == 0


def test_check_json_format_and_exit_code_when_it_does_not_fit(tmp_path, capsys):
    spec = tmp_path / "big.yaml"
    spec.write_text("name: big\ntargets:\n  dynapse1:\n    populations: 300\n    chips: [0]\n")
    assert main(["check", str(spec), "--target", "dynapse1", "--format", "json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert not report["fits"]
    (err,) = report["errors"]
    assert err["code"] == "DRC100" and "lacks 180 neurons" in err["message"]
    assert "populations" in err["remedy"]


def test_bad_bias_override_is_located_input_error(tmp_path, capsys):
    spec = tmp_path / "bias.yaml"
    spec.write_text("name: b\ntargets:\n  dynapse1:\n    biases:\n      ring:\n        IF_DC_PP: [1, 2]\n")
    assert main(["check", str(spec), "--target", "dynapse1"]) == 2
    err = capsys.readouterr().err
    assert "targets.dynapse1.biases.ring.IF_DC_PP" in err and "did you mean 'IF_DC_P'" in err
    spec.write_text("name: b\ntargets:\n  dynapse1:\n    biases:\n      ring:\n        IF_DC_P: [9, 2]\n")
    assert main(["check", str(spec), "--target", "dynapse1"]) == 2
    assert f"{spec}:6:" in capsys.readouterr().err


def test_user_board_file_single_chip(tmp_path, capsys):
    text = (DATA.parent.parent / "targets" / "dynapse1.yaml").read_text()
    text = text.replace("  - {id: 1, x: 1, y: 0}\n  - {id: 2, x: 0, y: 1}\n  - {id: 3, x: 1, y: 1}\n", "")
    board_file = tmp_path / "one_chip.yaml"
    board_file.write_text(text)
    assert main(["check", str(RING40_SPEC), "--target", str(board_file)]) == 0
    assert "1 chips x 4 cores" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("cam_per_neuron: 64", "cam_per_neurons: 64"))
    assert main(["check", str(RING40_SPEC), "--target", str(bad)]) == 2
    assert "did you mean 'cam_per_neuron'" in capsys.readouterr().err


def test_bounded_ring_puts_the_unstable_region_in_its_own_core(board):
    limits = {"lower": "-50 deg", "upper": "50 deg"}
    compiled = compile_placement(dynapse1_spec("neck", joint_limits=limits, populations=20, chips=[0]), board)
    assert compiled.fits
    roles = {}
    for r in compiled.placement.neurons:
        roles.setdefault((r["chip"], r["core"]), set()).add(r["role"])
    assert sorted(roles.values(), key=sorted) == [{"ring"}, {"unstable"}]
    dc = {c["bias_group"].split("-")[0]: c["biases"]["IF_DC_P"] for c in compiled.placement.cores}
    assert dc["unstable"] != dc["ring"]


def test_ring_too_large_for_one_chip_spreads_over_chips(board):
    specs = [dynapse1_spec("a", populations=50, neurons_per_population=10, chips=[0]),
             dynapse1_spec("c", populations=50, neurons_per_population=10, chips=[2]),
             dynapse1_spec("b", populations=60, neurons_per_population=10, chips=[0, 2])]
    compiled = compile_placement(specs, board)
    assert compiled.fits, [v.line() for v in compiled.violations]
    b_neurons = [r for r in compiled.placement.neurons if r["ring"] == "b"]
    assert {r["chip"] for r in b_neurons} == {0, 2}
    tags = {(s["virtual_core"], r["neuron"]) for r in b_neurons for s in r["sram"]}
    assert len(tags) == 600     # distinct tags although two chips share core and neuron ids


def test_ring_refused_when_sram_cannot_reach_its_chips(board):
    # rings of 3 cores on every chip leave core 3 free on each: 900 neurons would need 4 chips
    specs = [dynapse1_spec(f"r{i}", populations=70, neurons_per_population=10, chips=[i]) for i in range(4)]
    specs += [dynapse1_spec("wide", populations=90, neurons_per_population=10)]
    compiled = compile_placement(specs, board)
    (err,) = compiled.errors
    assert err.code == "DRC100" and "SRAM" in err.message and (err.used, err.limit) == (4, 3)


def test_bad_placement_files_are_located_input_errors(ring40, tmp_path, capsys):
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "ringc.dynapse1.placement",\n "version": 1,\n "neurons": [}\n')
    assert main(["check", str(broken)]) == 2
    assert f"{broken}:3:" in capsys.readouterr().err
    data = json.loads(ring40.placement.to_json())
    data["neurons"][3]["cam"][0]["syn"] = "GABA_C"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "neurons[3].cam[0].syn" in err and "GABA_C" in err


def test_edited_placement_that_breaks_a_rule_loads_and_fails_the_check(ring40, tmp_path, capsys):
    data = json.loads(ring40.placement.to_json())
    data["neurons"][0]["cam"] += [{"tag": 1000, "syn": "NMDA"}] * 3
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(data))
    assert main(["check", str(edited), "--format", "json"]) == 1
    (err,) = json.loads(capsys.readouterr().out)["errors"]
    assert err["code"] == "DRC102" and (err["used"], err["limit"]) == (67, 64)


@pytest.mark.parametrize("g_inh, g_cos", [(-5e-324, 0.0), (-1e-200, 1e-200), (-1e10, 1e10), (0.0, 0.0)])
def test_any_gain_scale_quantizes_to_the_same_symmetric_counts(board, g_inh, g_cos):
    """The CAM counts depend on the kernel's shape, not its scale (a subnormal gain once hung the bisection)."""
    spec = dynapse1_spec("scaled").model_copy(update={"kernel": dynapse1_spec("k").kernel.model_copy(
        update={"g_inh": g_inh, "g_cos": g_cos})})
    q = compile_placement(spec, board).placement.rings[0]["kernel_quantization"]
    if g_cos:
        assert q["inh_counts"] == [0, 1, 4, 7, 9, 11, 9, 7, 4, 1]    # the paper's shape g_inh = -g_cos
    else:
        assert len(set(q["inh_counts"])) == 1                       # flat: pure global inhibition, or none


def test_a_ring_spread_over_chips_gets_no_network_txt_and_says_why(board, tmp_path):
    """cAER's netparser would program the physical core as the virtual core: other tags than placement.json."""
    from ringc.backends.dynapse1.emit import emit_placement

    specs = [dynapse1_spec("a", populations=50, neurons_per_population=10, chips=[0]),
             dynapse1_spec("c", populations=50, neurons_per_population=10, chips=[2]),
             dynapse1_spec("b", populations=60, neurons_per_population=10, chips=[0, 2])]
    compiled = compile_placement(specs, board)
    assert "DRC204" in {v.code for v in compiled.violations if v.severity == "warning"}
    (tmp_path / "network.txt").write_text("stale\n")
    names = {p.name for p in emit_placement(compiled, tmp_path)}
    assert "network.txt" not in names and not (tmp_path / "network.txt").exists()
    one_chip = compile_placement([dynapse1_spec("a", chips=[0])], board)
    assert "DRC204" not in {v.code for v in one_chip.violations}


def test_a_ring_with_no_cam_left_for_its_kernel_does_not_fit(board):
    """max_connections 62 + 2 cue slots leave 0 of 64 CAM entries: FITS would be a lie (DRC112)."""
    compiled = compile_placement(dynapse1_spec("starved", velocity={"max_connections": 62}), board)
    assert [v.code for v in compiled.errors] == ["DRC112"]


def test_one_placement_model_from_the_placer_to_the_emulator(ring40, monkeypatch):
    """The placer's Placement is what the DRC checks and the emulator runs; the routing
    rule is applied once per placement and its indexes are shared."""
    from ringc.backends.dynapse1 import Placement
    from ringc.backends.dynapse1.emulator import Chip
    from ringc.backends.dynapse1.hardware import placement as model

    calls = []
    real = model.sent_tags
    monkeypatch.setattr(model, "sent_tags", lambda *a: calls.append(1) or real(*a))
    fresh = Placement(ring40.placement.document, ring40.board)
    assert check_placement(fresh) == []
    router = Chip(fresh).router
    assert len(calls) == 1 and router.arriving is fresh.arriving and router.index is fresh.index
    loaded = parse_placement(fresh.to_json())
    assert isinstance(loaded, Placement) and loaded.to_json() == fresh.to_json()
    calibrated = fresh.with_velocity(deg_per_s_per_connection=12.5)
    assert calibrated.velocity["deg_per_s_per_connection"] == 12.5
    assert fresh.velocity["deg_per_s_per_connection"] is None          # a new placement, the old one unchanged


def test_a_bounded_ring_whose_kernel_reaches_only_out_of_range_neurons_is_not_kernel_less():
    """3 x 1 with +-30 deg limits: one population in range, two out of range (role `unstable`); its
    kernel's synapses run between them, so DRC112 must not call it kernel-less (found by hypothesis)."""
    from ringc.spec import Spec

    spec = Spec.model_validate({"name": "ring", "ring": {"neurons": 3}, "kernel": {"g_inh": 1.0, "g_cos": -1.0},
                                "joint_limits": {"lower": "-30 deg", "upper": "30 deg"},
                                "targets": {"dynapse1": {"populations": 3, "neurons_per_population": 1,
                                                         "inhibitory_synapse": "GABA_A", "chips": [0],
                                                         "velocity": {"max_connections": 0},
                                                         "cue": {"cam_slots": 0}}}})
    compiled = compile_placement(spec, load_board())
    assert compiled.fits, [v.line() for v in compiled.errors]
