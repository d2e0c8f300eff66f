"""The samna bundle (issues 21, 33): the emitted loader, run against a strict stand-in for samna's
documented DYNAP-SE1 classes (tests/samna_standin), writes exactly the tables placement.json holds,
keeps the placement's biases at every applied configuration, and a loader with one of the mistakes
the stand-in is strict about fails these checks; the bundle's README and the script's own command
line are what a board user can run."""
from __future__ import annotations

import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import RING40_SPEC, SPECS, STANDIN, FakeClock, dynapse1_spec

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.emit import emit_placement
from ringc.spec import load_spec


def import_loader(path: Path):
    spec = importlib.util.spec_from_file_location(f"load_on_board_{abs(hash(str(path)))}", path)
    loader = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loader)
    return loader


def bundle(specs, folder: Path):
    compiled = compile_placement(specs, load_board())
    emit_placement(compiled, folder)
    return import_loader(folder / "samna" / "load_on_board.py"), json.loads((folder / "placement.json").read_text())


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


def placed_biases(placement: dict) -> dict:
    return {(c["chip"], c["core"]): {n: tuple(v) for n, v in c["biases"].items()} for c in placement["cores"]}


def bias_problems(model, placement: dict, since: int = 0) -> list[str]:
    """Every record of the board's biases from the `since`-th on (after each apply and each parameter
    group sent): a placed core that holds anything but the placement's biases."""
    want, out = placed_biases(placement), []
    for i, (call, held) in enumerate(model.bias_log[since:], start=since):
        wrong = [f"C{chip}c{core}" for (chip, core), biases in want.items() if held[(chip, core)] != biases]
        if wrong:
            out.append(f"after call {i} ({call}): {', '.join(wrong)} not on the placement's biases")
    return out


def stimulus_problems(loader, model, placement: dict) -> list[str]:
    generator = model.get_fpga_spike_gen()
    out = []
    if not (generator.variable_isi and generator.get_repeat_mode() is False and generator.get_isi_multiplier() == 900):
        out.append(f"FPGA: variable ISI {generator.variable_isi}, repeat {generator.get_repeat_mode()}, "
                   f"multiplier {generator.get_isi_multiplier()}")
    stimulus, played = loader.stimulus(placement), generator.stimulus
    if not len(played) == len(stimulus) > 0 or [e.neuron_id for e in played] != [g["id"] for _, g in stimulus]:
        return out + ["FPGA: the preloaded events are not the placement's generators"]
    tick_s = placement["target"]["fpga"]["isi_base"] / placement["target"]["fpga"]["clock_hz"]
    played_s = np.cumsum([e.isi for e in played]) * tick_s          # when the FPGA sends each
    want_s = []                                                     # the schedules, from the placement
    for g in placement["spike_generators"]:
        s = g["schedule"]
        if s["kind"] == "regular" and s["isi_ticks"] > 0:
            n = int(np.ceil((s["stop_s"] - s["start_s"]) / (s["isi_ticks"] * tick_s) - 1e-9))
            want_s += [s["start_s"] + i * s["isi_ticks"] * tick_s for i in range(n)]
    if not np.allclose(played_s, np.sort(want_s), atol=tick_s / 2):
        out.append("FPGA: the events' times are not the schedules'")
    return out


def velocity_problems(loader, model, state, placement: dict, rest: dict) -> list[str]:
    """set_velocity at k = 3, -8, 0: only the velocity slots of that k change, to their relay's tag,
    and the placement's biases are held at every call."""
    out, since = [], len(model.bias_log)
    for k in (3, -8, 0):
        loader.set_velocity(model, state, k)
        now = model.applied[-1]
        present = [c for c in placement["velocity"]["connections"]
                   if k and c["direction"] == (1 if k > 0 else -1) and c["rank"] <= abs(k)]
        changed = {(where, slot): entry for where in now for slot, entry in now[where]["cam"].items()
                   if entry != rest[where]["cam"][slot]}
        want = {(tuple(c["neuron"]), c["cam_slot"]): (c["tag"] >> 8, c["tag"] & 255, c["syn"]) for c in present}
        if changed != want:
            out.append(f"k = {k}: {len(changed)} CAM entries changed, {len(want)} velocity slots expected")
    if model.applied[-1] != rest:
        out.append("k = 0 again: the tables are not the resting ones")
    return out + bias_problems(model, placement, since)


def bundle_problems(loader, placement: dict) -> list[str]:
    """What a board user's bundle must do, run against the stand-in: [] when all holds. A loader that
    raises (the stand-in refusing what samna refuses) is a problem too."""
    try:
        model = loader.open_board()
        state = loader.configure(model)
        written = model.applied[-1]
        out = differing_fields(written, expected_tables(placement))[:5]
        if routed_connections(written, placement) != intended_connections(placement):
            out.append("the written tables do not route the placement's connections")
        out += bias_problems(model, placement) + stimulus_problems(loader, model, placement)
        return out + velocity_problems(loader, model, state, placement, written)
    except (AttributeError, TypeError, ValueError, KeyError, IndexError, RuntimeError) as exc:
        return [f"{type(exc).__name__}: {exc}"]


def spread_board_specs():
    return [dynapse1_spec("a", populations=50, neurons_per_population=10, chips=[0]),
            dynapse1_spec("c", populations=50, neurons_per_population=10, chips=[2]),
            dynapse1_spec("b", populations=60, neurons_per_population=10, chips=[0, 2])]


BUNDLED_CHIP_SPECS = sorted(p.stem for p in SPECS.glob("dynapse1_*.yaml"))


@pytest.mark.long
@pytest.mark.parametrize("case", [*BUNDLED_CHIP_SPECS, "spread 3 rings"])
def test_the_loader_writes_exactly_the_placement_and_keeps_its_biases(case, samna, tmp_path):
    specs = spread_board_specs() if case == "spread 3 rings" else [load_spec(SPECS / f"{case}.yaml")]
    loader, placement = bundle(specs, tmp_path)
    assert bundle_problems(loader, placement) == []
    if case == "spread 3 rings":       # virtual cores other than the physical core: netparser cannot
        written = samna.device.LAST_MODEL.applied[0]
        assert any(s[2] != where[1] for where, t in written.items() for s in t["sram"].values())


def test_set_velocity_never_leaves_the_cores_on_default_biases(samna, tmp_path):
    """Finding 7: set_velocity applied the whole configuration with samna's default biases and sent the
    placement's only afterwards, so at every k change the cores ran on defaults in between."""
    loader, placement = bundle([load_spec(RING40_SPEC)], tmp_path)
    model = loader.open_board()
    state = loader.configure(model)
    start = len(model.bias_log)
    for k in (1, 4, -2, 0):
        loader.set_velocity(model, state, k)
    applies = [held for call, held in model.bias_log[start:] if call == "apply"]
    assert len(applies) == 4
    assert all(held[where] == biases for held in applies for where, biases in placed_biases(placement).items())


# --- a loader with a mistake the strict stand-in refuses, as samna does, fails the bundle check ------------------
MUTANTS = {
    # param_map hands out a copy: a new Dynapse1Parameter put into it is lost (INI's test: "not work")
    "param_map[name] = Dynapse1Parameter(...)": [
        ("            params[name].coarse_value = int(coarse)\n            params[name].fine_value = int(fine)\n",
         "            params[name] = __import__('samna.dynapse1').dynapse1.Dynapse1Parameter(name, int(coarse), int(fine))\n"),
        ("    wrong = written_differences(config, placement)\n", "    wrong = []\n")],      # and no read-back to catch it
    # Dynapse1SynType is not an int: a read-back against the placement's integer codes never matches
    "syn_type compared with an int code": [
        ("cam.syn_type != syn[entry[\"syn\"]]", "cam.syn_type != placement[\"target\"][\"synapse_types\"][entry[\"syn\"]]")],
    # a misspelt field (repeat_mode is a method pair, not a field): samna's objects refuse it
    "generator.repeat_mode = False": [
        ("    generator.set_repeat_mode(False)\n", "    generator.repeat_mode = False\n")],
}


@pytest.mark.parametrize("mistake", sorted(MUTANTS))
def test_a_loader_with_a_mistake_samna_refuses_fails_the_bundle_check(mistake, samna, tmp_path):
    loader, placement = bundle([load_spec(RING40_SPEC)], tmp_path)
    assert bundle_problems(loader, placement) == []
    text = (tmp_path / "samna" / "load_on_board.py").read_text()
    for old, new in MUTANTS[mistake]:
        assert text.count(old) == 1, f"the loader no longer has {old!r}: update the mutant"
        text = text.replace(old, new)
    (tmp_path / "samna" / "mutant.py").write_text(text)
    assert bundle_problems(import_loader(tmp_path / "samna" / "mutant.py"), placement) != []


def test_the_standin_is_as_strict_as_samna(samna):
    """The three ways the old stand-in accepted what samna does not."""
    se1 = samna.dynapse1
    group = se1.Dynapse1ParameterGroup()
    group.param_map["IF_DC_P"] = se1.Dynapse1Parameter("IF_DC_P", 5, 80)          # lost, as on samna
    assert (group.param_map["IF_DC_P"].coarse_value, group.param_map["IF_DC_P"].fine_value) == (0, 0)
    group.param_map["IF_DC_P"].coarse_value = 5                                     # in place: takes
    assert group.get_parameter_by_name("IF_DC_P").coarse_value == 5
    assert se1.Dynapse1SynType.AMPA != 3 and int(se1.Dynapse1SynType.AMPA) == 3
    for thing, name in [(se1.Dynapse1Configuration(), "chip"), (se1.Dynapse1ParameterGroup(), "parm_map"),
                        (samna.device.open_device(samna.device.get_unopened_devices()[0]), "applied"),
                        (samna.device.Dynapse1FpgaSpikeGen(), "repeat_mode")]:
        with pytest.raises(AttributeError):
            setattr(thing, name, 0)


# --- what a board user runs ------------------------------------------------------------------------------------
def run_script(folder: Path, *args, standin=False):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if standin:
        env["PYTHONPATH"] = str(STANDIN)
    return subprocess.run([sys.executable, str(folder / "samna" / "load_on_board.py"), *args], capture_output=True,
                          text=True, env=env, timeout=60, cwd=folder / "samna")


@pytest.fixture(scope="module")
def ring40_bundle(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ring40")
    compiled = compile_placement([load_spec(RING40_SPEC)], load_board())
    emit_placement(compiled, folder)
    return folder


@pytest.mark.parametrize("args", [(), ("--help",), ("--check",)])
def test_without_samna_the_script_says_so_in_one_line(args, ring40_bundle):
    before = sorted(p.name for p in (ring40_bundle / "samna").iterdir())
    done = run_script(ring40_bundle, *args)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "samna" in done.stderr and "0.17" in done.stderr
    assert sorted(p.name for p in (ring40_bundle / "samna").iterdir()) == before
    if args == ("--help",):
        assert "--check" in done.stdout                      # the help is printed all the same


def test_help_with_samna_prints_help_and_opens_no_board(samna, ring40_bundle, capsys):
    """Finding 19: with samna present, --help programmed the chip and ran the 12 s protocol."""
    loader = import_loader(ring40_bundle / "samna" / "load_on_board.py")
    assert loader.main(["--help"]) == 0
    assert "usage: load_on_board.py" in capsys.readouterr().out
    assert samna.device.LAST_MODEL is None                   # no board opened, nothing applied
    assert not (ring40_bundle / "samna" / "recording.csv").exists()


def test_check_names_every_weight_at_the_top_of_its_range(ring40_bundle):
    done = run_script(ring40_bundle, "--check", standin=True)
    placement = json.loads((ring40_bundle / "placement.json").read_text())
    top = [(c["chip"], c["core"], n) for c in placement["cores"] for n, v in c["biases"].items()
           if n.startswith("PS_WEIGHT_") and v == [7, 255]]
    assert done.returncode == 0 and top, done.stderr
    line = next(x for x in done.stdout.splitlines() if x.startswith("weight biases at the top"))
    assert all(name in line and f"C{chip}c{core}" in line for chip, core, name in top)
    assert not (ring40_bundle / "samna" / "recording.csv").exists()


@pytest.mark.parametrize("args, words", [
    (("--placement", "{dir}/report.txt"), "cannot read it as JSON"),
    (("--placement", "{dir}/report.json"), "expected a ringc DYNAP-SE1 placement"),
    (("--placement", "{dir}/missing.json"), "expected a ringc placement.json"),
    (("-o", "{dir}"), "it is a folder"),
    (("-o", "{dir}/no/such/recording.csv"), "not a writable folder"),
])
def test_a_bad_placement_or_output_is_one_line_exit_2(args, words, ring40_bundle):
    done = run_script(ring40_bundle, *[a.format(dir=ring40_bundle) for a in args], standin=True)
    assert done.returncode == 2 and words in done.stderr and "Traceback" not in done.stderr, done.stderr


def test_the_placement_nested_20000_deep_is_refused_by_name(ring40_bundle, tmp_path):
    (tmp_path / "deep.json").write_text("[" * 20000 + "]" * 20000)
    done = run_script(ring40_bundle, "--placement", str(tmp_path / "deep.json"), "--check", standin=True)
    assert done.returncode == 2 and "deep.json" in done.stderr and "Traceback" not in done.stderr, done.stderr


def test_the_version_check_says_what_it_compares_against(samna, ring40_bundle):
    loader = import_loader(ring40_bundle / "samna" / "load_on_board.py")
    assert loader.version_warning("0.17.4") is None and loader.require_samna() is None   # the stand-in says 0.17.0
    assert "written against samna 0.17" in loader.version_warning("0.36.1")
    assert "no __version__" in loader.version_warning(None)


def test_the_recording_carries_what_decode_needs(samna, tmp_path, monkeypatch):
    loader, placement = bundle([load_spec(RING40_SPEC)], tmp_path)
    monkeypatch.setattr(loader, "time", FakeClock())
    model = loader.open_board()
    first = placement["neurons"][0]
    model.script(after_cue=[samna.dynapse1.Spike(first["chip"], first["core"], first["neuron"], 1500)])
    out = tmp_path / "samna" / "recording.csv"
    path, count = loader.translation(model, placement, str(out), str(tmp_path / "placement.json"))
    lines = out.read_text().splitlines()
    assert count == 1 and lines[0].startswith("# ringc-recording: ")
    k = max(c["rank"] for c in placement["velocity"]["connections"])
    assert json.loads(lines[0][len("# ringc-recording: "):]) == {
        "protocol": "translation", "duration_s": 12.0, "k": k, "mismatch_seed": None, "source": "board",
        "placement": "../placement.json", "placement_rings": [r["name"] for r in placement["rings"]]}
    assert lines[1:] == ["chip_id [index],core_id [index],neuron_id [index],timestamp [us]",
                         f"{first['chip']},{first['core']},{first['neuron']},1500"]
    assert len(model.applied) == 3 and bias_problems(model, placement) == []     # configure, k = +K, k = 0


def test_record_returns_the_selected_neurons_spikes_as_events(samna, tmp_path):
    loader, placement = bundle([load_spec(RING40_SPEC)], tmp_path)
    model = loader.open_board()
    state = loader.configure(model)
    first = placement["neurons"][0]
    model.script(before_run=[samna.dynapse1.Spike(first["chip"], first["core"], first["neuron"], 99)],
                 after_cue=[samna.dynapse1.Spike(first["chip"], first["core"], first["neuron"], 1500),
                            samna.dynapse1.Spike(3, 3, 255, 1600)])          # not placed: filtered out
    events = loader.record(model, state, 0.05, poll_s=0.001)
    assert events == [(first["chip"], first["core"], first["neuron"], 1500)]
    assert state["generator"].is_running() is False and model.get_dynapse1_api().timestamp_resets == 1


def test_the_bundle_readme_names_its_files_the_command_the_version_and_what_was_checked(tmp_path):
    compiled = compile_placement([load_spec(SPECS / "dynapse1_paper_chip.yaml")], load_board())
    emit_placement(compiled, tmp_path)
    readme = (tmp_path / "samna" / "README.md").read_text()
    for name in [p.name for p in (tmp_path / "samna").iterdir() if p.name != "README.md"] + ["../biases.caer.txt"]:
        assert f"`{name}`" in readme, name
    assert "python load_on_board.py" in readme and "samna 0.17" in readme and "samna.__version__" in readme
    assert "Never checked on a board" in readme and "tests/samna_standin" in readme
    assert "apply_configuration" in readme and "never samna's defaults" in readme      # what a k change costs
    for c in compiled.placement.cores:
        for name, value in c["biases"].items():
            if name.startswith("PS_WEIGHT_") and list(value) == [7, 255]:
                assert f"| C{c['chip']}c{c['core']} | {name} |" in readme


def test_each_bias_file_name_says_its_coarse_convention(tmp_path):
    """Finding 7: biases.txt at the top (cAER: IF_DC_P 5,109) and samna/biases.txt (samna: 2,109)."""
    compiled = compile_placement([load_spec(SPECS / "dynapse1_paper_chip.yaml")], load_board())
    emit_placement(compiled, tmp_path)
    assert not (tmp_path / "biases.txt").exists() and not (tmp_path / "samna" / "biases.txt").exists()
    want = {(c["chip"], c["core"], n): tuple(v) for c in compiled.placement.cores for n, v in c["biases"].items()}
    rows = json.loads((tmp_path / "samna" / "biases.json").read_text())["parameters"]
    assert {(r["chip"], r["core"], r["parameter_name"]): (r["coarse_value"], r["fine_value"]) for r in rows} == want
    line = re.compile(r"^C(\d)c(\d):\(([A-Z0-9_]+),(\d),(\d+)\)$")       # dynapse1utils' split on C c : ( , )
    parsed = {}
    for text in (tmp_path / "samna" / "biases.samna.txt").read_text().splitlines():
        chip, core, name, coarse, fine = line.match(text).groups()
        parsed[(int(chip), int(core), name)] = (int(coarse), int(fine))
    assert parsed == want and len(rows) == 25 * len(compiled.placement.cores)
    caer = re.compile(r"^U(\d)-C(\d)-([A-Z0-9_]+)-(\d)-(\d+)-(true|false)$")
    flipped = {}
    for text in (tmp_path / "biases.caer.txt").read_text().splitlines():
        chip, core, name, coarse, fine, _ = caer.match(text).groups()
        flipped[(int(chip), int(core), name)] = (7 - int(coarse), int(fine))
    assert flipped == want
