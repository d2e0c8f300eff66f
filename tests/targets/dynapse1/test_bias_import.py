"""`ringc import-biases` (issues 21, 33): bias files users have, and every bias file ringc writes,
-> the spec's biases section, range checked against the board; the section pasted into a spec gives
back the same core biases; a bad file is a located exit 2 and writes nothing."""
from __future__ import annotations

import json

import pytest
import yaml
from helpers import SPECS

from ringc.backends.dynapse1.bias_import import read_bias_file
from ringc.cli import main
from ringc.spec import load_spec

RINGC_BIAS_FILES = ("samna/biases.json", "samna/biases.samna.txt", "biases.caer.txt")


@pytest.fixture(scope="module")
def paper_chip(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_chip")
    assert main(["compile", str(SPECS / "dynapse1_paper_chip.yaml"), "--target", "dynapse1", "-o", str(out)]) == 0
    return out, json.loads((out / "placement.json").read_text())


@pytest.mark.parametrize("source", RINGC_BIAS_FILES)
def test_every_bias_file_ringc_writes_reads_back_as_the_placement_cores(source, paper_chip):
    """Finding 7: import-biases refused ringc's own top-level biases.txt (cAER's netparser format)."""
    out, placement = paper_chip
    want = {(c["chip"], c["core"]): c["biases"] for c in placement["cores"]}
    assert read_bias_file(out / source) == want


@pytest.mark.parametrize("source", RINGC_BIAS_FILES)
def test_imported_biases_compile_back_to_the_same_cores(source, paper_chip, tmp_path, capsys):
    out, placement = paper_chip
    cores = {c["bias_group"].split("-")[0]: (c["chip"], c["core"]) for c in placement["cores"]}
    roles = [f"--role={role}=C{chip}c{core}" for role, (chip, core) in cores.items()]
    capsys.readouterr()
    assert main(["import-biases", str(out / source), *roles]) == 0
    section = yaml.safe_load(capsys.readouterr().out)["targets"]["dynapse1"]["biases"]
    spec = yaml.safe_load((SPECS / "dynapse1_paper_chip.yaml").read_text())
    spec["targets"]["dynapse1"]["biases"] = section
    (tmp_path / "again.yaml").write_text(yaml.safe_dump(spec))
    load_spec(tmp_path / "again.yaml")
    assert main(["compile", str(tmp_path / "again.yaml"), "--target", "dynapse1", "-o", str(tmp_path / "b")]) == 0
    again = json.loads((tmp_path / "b" / "placement.json").read_text())
    assert [c["biases"] for c in again["cores"]] == [c["biases"] for c in placement["cores"]]


def test_output_file_can_be_written_again(tmp_path, capsys):
    """Finding 18: a second `-o FILE` said "expected an output folder (it is a file)"."""
    (tmp_path / "b.txt").write_text("C0c1:(IF_DC_P,2,109)\n")
    for fine in (109, 110):
        (tmp_path / "b.txt").write_text(f"C0c1:(IF_DC_P,2,{fine})\n")
        assert main(["import-biases", str(tmp_path / "b.txt"), "-o", str(tmp_path / "out.yaml")]) == 0
    section = yaml.safe_load((tmp_path / "out.yaml").read_text())
    assert section["targets"]["dynapse1"]["biases"]["ring"] == {"IF_DC_P": [2, 110]}
    (tmp_path / "folder").mkdir()
    assert main(["import-biases", str(tmp_path / "b.txt"), "-o", str(tmp_path / "folder")]) == 2
    assert "expected a file to write" in capsys.readouterr().err


def test_a_cortexcontrol_file_is_read_fine_before_coarse_with_global_cores(tmp_path, capsys):
    path = tmp_path / "biases.py"
    path.write_text('import CtxDynapse\nsave_file_model_ = CtxDynapse.model\n'
                    'save_file_model_.get_bias_groups()[5].set_bias("IF_DC_P", 109, 2)\n'
                    'save_file_model_.get_bias_groups()[5].set_bias("IF_THR_N", 80, 5)\n')
    assert main(["import-biases", str(path)]) == 0
    out = capsys.readouterr().out
    assert "ring from C1c1" in out
    assert yaml.safe_load(out)["targets"]["dynapse1"]["biases"]["ring"] == {"IF_DC_P": [2, 109], "IF_THR_N": [5, 80]}


CTX_HEAD = 'import CtxDynapse\nm = CtxDynapse.model\n'


@pytest.mark.parametrize("name, text, where, words", [
    ("b.txt", "C0c0:(IF_DC_Q,2,10)\n", "b.txt:1:", "unknown bias 'IF_DC_Q'; did you mean 'IF_DC_P'?"),
    ("b.txt", "C0c0:(IF_DC_P,2,10)\nC0c0:(IF_THR_N,9,10)\n", "b.txt:2:", "IF_THR_N: expected coarse 0-7 and fine 0-255"),
    ("b.txt", "C0c0:(IF_DC_P,2,300)\n", "b.txt:1:", "expected coarse 0-7 and fine 0-255 (got coarse 2, fine 300)"),
    ("b.txt", "C0c0:(IF_DC_P,2,10)\nC0c0:(IF_DC_P,3,10)\n", "b.txt:2:", "IF_DC_P of C0c0 is set twice"),
    ("b.txt", "C0c0 IF_DC_P 2 10\n", "b.txt:1:", "expected `C{chip}c{core}:(NAME,coarse,fine)`"),
    # finding 18: chips 4-15 were accepted on a 4-chip board
    ("b.txt", "C4c0:(IF_DC_P,2,10)\n", "b.txt:1:", "expected chip 0-3 and core 0-3 of the dynapse1 board (got chip 4"),
    ("b.txt", "C15c3:(IF_DC_P,2,10)\n", "b.txt:1:", "(got chip 15, core 3)"),
    # finding 18: CortexControl's global core 16 became C4c0
    ("b.py", CTX_HEAD + 'm.get_bias_groups()[16].set_bias("IF_DC_P", 109, 2)\n', "b.py:3:", "expected a global core 0-15"),
    # finding 18: junk lines were skipped silently
    ("b.py", CTX_HEAD + 'm.get_bias_groups()[1].set_bias("IF_DC_P", 109, 2)\nprint("model")\n', "b.py:4:",
     "expected `...get_bias_groups()[CORE].set_bias"),
    ("b.py", CTX_HEAD + 'import os; m.get_bias_groups()[1].set_bias("IF_DC_P", 109, 2)\n', "b.py:3:", "expected `..."),
    ("b.txt", "U0-C0-IF_DC_P-5-109-true\nU0-C0-IF_THR_N-9-10-true\n", "b.txt:2:", "got coarse 9 (caer's convention)"),
    ("b.txt", "U0-C0-IF_DC_P-5-109-true\nC0c0:(IF_THR_N,2,10)\n", "b.txt:2:", "expected `U{chip}-C{core}-NAME"),
    # finding 15: a 5,000-digit number or 20,000 nested brackets were exit 3
    ("b.txt", f"C0c0:(IF_DC_P,2,{'9' * 5000})\n", "b.txt:1:", "expected numbers of at most 3 digits (got one of 5000"),
    ("b.txt", f"C{'1' * 5000}c0:(IF_DC_P,2,10)\n", "b.txt:1:", "at most 3 digits"),
    ("b.py", CTX_HEAD + f'm.get_bias_groups()[{"1" * 5000}].set_bias("IF_DC_P", 1, 2)\n', "b.py:3:", "at most 3 digits"),
    ("b.json", "[" * 20000 + "]" * 20000, "b.json", "nest"),
    ("b.json", '{"parameters": [{"chip": ' + "9" * 5000 + ', "core": 0, "parameter_name": "IF_DC_P", '
               '"coarse_value": 2, "fine_value": 10}]}', "b.json", "digits"),
    ("b.json", '{"parameters": [{"chip": 7, "core": 0, "parameter_name": "IF_DC_P", "coarse_value": 2, '
               '"fine_value": 10}]}', "b.json", "parameters[0]: expected chip 0-3"),
])
def test_a_bad_bias_file_is_a_located_error_and_writes_nothing(tmp_path, capsys, name, text, where, words):
    (tmp_path / name).write_text(text)
    assert main(["import-biases", str(tmp_path / name), "-o", str(tmp_path / "out.yaml")]) == 2
    err = capsys.readouterr().err
    assert where in err and words in err and "Traceback" not in err, err
    assert not (tmp_path / "out.yaml").exists()
