"""Issue 33, findings 14 (bias part), 15, 18 (profile part) and 11: every JSON reader of the chip
surfaces is bounded before it parses (20,000 nested brackets were a RecursionError, a 5,000-digit
integer a ValueError: exit 3 in `check`, `calibrate`, `run --placement` and `compile --profile`),
a placement is refused at load when no tool could use it (a coarse 9 or a missing IF_DC_P crashed
check, decode and probe; a ring named `../../ESCAPED` "fits" and then names a file outside -o), and
a forged probe profile is refused field by field instead of choosing neurons from nonsense. Each
case goes through the CLI and is judged by the corpus harness (exit 2, located, nothing written)."""
from __future__ import annotations

import copy
import io
import json
import time
import zipfile

import numpy as np
import pytest
from helpers import RING40_SPEC
from test_bad_input_corpus import Case, run_corpus

from ringc.errors import InputError

DEEP = "[" * 20_000 + "]" * 20_000
HUGE = "9" * 5_000


@pytest.fixture(scope="module")
def placement() -> dict:
    from ringc.backends.dynapse1 import compile_placement, load_board
    from ringc.spec import load_spec

    return compile_placement(load_spec(RING40_SPEC), load_board()).placement.document


def profile_document() -> dict:
    """What `ringc probe --cores all` writes for chip 0 (rates lognormal around 80 Hz)."""
    rng = np.random.default_rng(3)
    rates = 80.0 * rng.lognormal(0.0, 0.3, (4, 256))
    return {"format": "ringc.dynapse1.probe", "version": 1, "mismatch_seed": 1, "duration_s": 2.0,
            "cores": [{"chip": 0, "core": k, "dc": [2, 109]} for k in range(4)],
            "neurons": [{"chip": 0, "core": k, "neuron": n, "rate_hz": float(rates[k, n]),
                         "rate_low_hz": float(rates[k, n] / 2)} for k in range(4) for n in range(256)]}


def _with(document: dict, edit) -> str:
    document = copy.deepcopy(document)
    edit(document)
    return json.dumps(document)


def _raw(document: dict, key: str, literal: str) -> str:
    """The document's JSON with `"key": literal` added at the top level (a literal json.dumps refuses)."""
    return json.dumps(document)[:-1] + f', "{key}": {literal}}}'


def _chip_commands(name: str, text: str, where: str) -> list[Case]:
    """One hostile placement through every command that loads a placement file."""
    files = {"p.json": text, "e.csv": "chip_id,core_id,neuron_id,timestamp [us]\n0,0,1,10\n",
             "v.csv": "time [s],velocity [deg/s]\n0,0\n"}
    return [Case(f"{name}: check", ["check", "{tmp}/p.json"], files, where),
            Case(f"{name}: decode", ["decode", "--placement", "{tmp}/p.json", "--events", "{tmp}/e.csv", "-o", "{tmp}/out"],
                 files, where),
            Case(f"{name}: live", ["live", "--placement", "{tmp}/p.json", "--velocity-in", "{tmp}/v.csv"], files, where),
            Case(f"{name}: calibrate", ["calibrate", "--placement", "{tmp}/p.json", "--repetitions", "1"], files, where),
            Case(f"{name}: run", ["run", "--placement", "{tmp}/p.json", "--protocol", "translation", "-o", "{tmp}/out"],
                 files, where),
            Case(f"{name}: probe --unchecked", ["probe", "--placement", "{tmp}/p.json", "--unchecked", "-o", "{tmp}/out"],
                 files, where)]


def placement_cases(p: dict) -> list[Case]:
    def set_bias(name, value):
        return lambda d: d["cores"][0]["biases"].__setitem__(name, value)

    def set_ring_name(name):
        def edit(d):
            old = d["rings"][0]["name"]
            d["rings"][0]["name"] = name
            for record in d["neurons"] + d["spike_generators"]:
                if record.get("ring") == old:
                    record["ring"] = name
        return edit

    cases = []
    cases += _chip_commands("placement 20,000 nested brackets", _raw(p, "unplaced", DEEP), "p.json:1:")
    cases += _chip_commands("placement 5,000-digit integer", _with(p, lambda d: d["neurons"][0].__setitem__(
        "chip", 0)).replace('"chip": 0', f'"chip": {HUGE}', 1), "p.json:1:")
    cases += _chip_commands("placement speed-table key of 5,000 digits", _with(p, lambda d: d["velocity"].__setitem__(
        "speed_table_deg_s", {HUGE: 1.0})), "speed_table_deg_s")
    cases += _chip_commands("placement speed-table key beyond K", _with(p, lambda d: d["velocity"].__setitem__(
        "speed_table_deg_s", {"0": 0.0, "64": 1.0})), "speed_table_deg_s keys k in -8..8")
    cases += _chip_commands("placement coarse 9", _with(p, set_bias("IF_DC_P", [9, 10])), "core C0c0 bias IF_DC_P")
    cases += _chip_commands("placement fine 300", _with(p, set_bias("IF_THR_N", [3, 300])), "core C0c0 bias IF_THR_N")
    cases += _chip_commands("placement IF_DC_P missing", _with(p, lambda d: d["cores"][0]["biases"].pop("IF_DC_P")),
                            "core C0c0 (missing IF_DC_P)")
    cases += _chip_commands("placement unknown bias", _with(p, set_bias("IF_DC_Q", [1, 1])), "'IF_DC_Q'")
    cases += _chip_commands("placement neuron of no ring", _with(p, lambda d: d["neurons"][3].__setitem__("ring", "other")),
                            "neurons[3].ring to name a ring")
    for label, name in (("escaping", "../../ESCAPED"), ("absolute", "/tmp/ESCAPED"), ("empty", ""), ("dot", ".")):
        cases += _chip_commands(f"placement ring name {label}", _with(p, set_ring_name(name)), "rings[0].name")
    return cases


@pytest.mark.long
def test_hostile_placements_are_refused_at_load_by_every_chip_command(placement, tmp_path, capsys):
    failures = run_corpus("bounded placements", placement_cases(placement), tmp_path, capsys)
    assert not failures, "\n".join(failures)


def _compile_with_profile(name: str, text: str, where: str) -> Case:
    return Case(name, ["compile", str(RING40_SPEC), "--target", "dynapse1", "--profile", "{tmp}/probe.json",
                       "-o", "{tmp}/out"], {"probe.json": text}, where)


def _edit_neuron(i: int, **fields):
    return lambda d: d["neurons"][i].update(fields)


FORGERIES = {
    "NaN rate": (None, '"rate_hz": NaN', "probe.json:"),
    "infinite rate": (None, '"rate_hz": 1e999', "probe.json:"),
    "NaN low rate": (None, '"rate_hz": 80.0, "rate_low_hz": NaN, "x": 0', "probe.json:"),
    "negative low rate": (_edit_neuron(7, rate_low_hz=-5.0), None, "neurons[7]: rate_low_hz"),
    "negative rate": (_edit_neuron(7, rate_hz=-1.0), None, "neurons[7]: rate_hz"),
    "rate as text": (_edit_neuron(7, rate_hz="80"), None, "neurons[7]: rate_hz"),
    "rate above what a probe counts": (_edit_neuron(7, rate_hz=1e9), None, "neurons[7]: rate_hz"),
    "rate missing": (lambda d: d["neurons"][7].pop("rate_hz"), None, "neurons[7]: expected {chip, core, neuron, rate_hz}"),
    "duplicated neuron": (_edit_neuron(1, neuron=0), None, "neurons[1]: expected each neuron once"),
    "neuron 256 of a core of 256": (_edit_neuron(7, neuron=256), None, "neurons[7]: neuron"),
    "core 4 of a chip of 4 cores": (_edit_neuron(7, core=4), None, "neurons[7]: core"),
    "chip 9 on a board of 4 chips": (_edit_neuron(7, chip=9), None, "neurons[7]: "),
    "chip 16 beyond the address field": (_edit_neuron(7, chip=16), None, "neurons[7]: chip"),
    "a core the probe did not measure": (lambda d: d["cores"].pop(3), None, "neurons[768]: expected a neuron of a core"),
    "mismatch seed as text": (lambda d: d.__setitem__("mismatch_seed", "1"), None, "mismatch_seed"),
    "another version": (lambda d: d.__setitem__("version", 2), None, "version"),
    "chip as a boolean": (_edit_neuron(7, chip=True), None, "neurons[7]: chip"),
}


@pytest.mark.parametrize("label", sorted(FORGERIES))
def test_a_forged_profile_is_refused_naming_the_field(label, tmp_path, capsys):
    edit, literal, where = FORGERIES[label]
    document = profile_document()
    if edit is not None:
        text = _with(document, edit)
    else:
        text = json.dumps(document).replace(f'"rate_hz": {document["neurons"][5]["rate_hz"]!r}', literal, 1)
        assert literal in text
    failures = run_corpus(f"profile {label}", [_compile_with_profile(f"profile {label}", text, where)], tmp_path, capsys)
    assert not failures, "\n".join(failures)


def test_a_profile_nested_or_numbered_beyond_reason_is_refused(tmp_path, capsys):
    document = profile_document()
    cases = [_compile_with_profile("profile 20,000 nested brackets", _raw(document, "x", DEEP), "probe.json:1:"),
             _compile_with_profile("profile 5,000-digit integer", _raw(document, "x", HUGE), "probe.json:1:")]
    failures = run_corpus("bounded profiles", cases, tmp_path, capsys)
    assert not failures, "\n".join(failures)


def test_a_genuine_profile_still_compiles(tmp_path, capsys):
    """The refusals above are not of everything: what `ringc probe` writes is accepted."""
    from ringc.cli import main

    (tmp_path / "probe.json").write_text(json.dumps(profile_document()))
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "--profile", str(tmp_path / "probe.json"),
                 "-o", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "placement.json").exists()


def test_a_profile_of_another_board_is_refused(tmp_path):
    """A probe of chip 3 is not of a one-chip board (the compile's board, not the address widths)."""
    from ringc.backends.dynapse1 import load_board
    from ringc.backends.dynapse1.profile import load_profile

    board = load_board()
    one_chip = board.model_copy(update={"chips": board.chips[:1]})
    document = profile_document()
    for record in document["neurons"] + document["cores"]:
        record["chip"] = 3
    (tmp_path / "probe.json").write_text(json.dumps(document))
    assert len(load_profile(tmp_path / "probe.json", board)[0]) == 1024
    with pytest.raises(InputError, match=r"neurons\[0\]: chip: expected a chip of board"):
        load_profile(tmp_path / "probe.json", one_chip)


# --- the shared reader itself -----------------------------------------------------------------------

def test_brackets_and_digits_inside_strings_are_text_not_structure(tmp_path):
    """The pre-scan skips strings (escaped quotes included), so a name full of brackets or digits loads."""
    from ringc.readers import loads_json

    value = {"a": "[" * 500 + '\\"' + "{" * 500, "b": "9" * 500, "c": [[["\\\\"]]]}
    assert loads_json(json.dumps(value), "x.json", "a test file") == value


def test_a_twenty_megabyte_file_is_scanned_in_about_a_second(tmp_path):
    from ringc.readers import read_json

    document = {"neurons": [{"chip": 0, "core": 1, "neuron": i, "rate_hz": 1.5, "tag": 'a"b'} for i in range(250_000)]}
    path = tmp_path / "big.json"
    path.write_text(json.dumps(document))
    start = time.monotonic()
    assert read_json(path, "a big file") == document
    assert time.monotonic() - start < 3.0


def test_read_npz_refuses_a_decompression_bomb_and_a_forged_header(tmp_path):
    """np.load checks neither what an archive inflates to nor an .npy header's shape against its data."""
    from ringc.readers import read_npz

    np.savez_compressed(tmp_path / "bomb.npz", zeros=np.zeros(64 * 2**20, dtype=np.uint8))
    assert (tmp_path / "bomb.npz").stat().st_size < 2**20
    with pytest.raises(InputError, match="bomb.npz: expected events of at most 16 MiB uncompressed"):
        read_npz(tmp_path / "bomb.npz", "events", max_uncompressed_bytes=16 * 2**20)
    buffer = io.BytesIO()
    np.save(buffer, np.arange(4, dtype=np.int64))
    assert b"(4,), }  " in buffer.getvalue()
    forged = buffer.getvalue().replace(b"(4,), }  ", b"(4000,),}")     # the same header length: only the shape lies
    with zipfile.ZipFile(tmp_path / "forged.npz", "w") as archive:
        archive.writestr("t.npy", forged)
    with pytest.raises(InputError, match="forged.npz: expected events: array 't.npy' declares 32000 bytes"):
        read_npz(tmp_path / "forged.npz", "events")
    np.savez(tmp_path / "ok.npz", t=np.arange(4))
    assert read_npz(tmp_path / "ok.npz", "events")["t"].tolist() == [0, 1, 2, 3]
