"""`ringc import-biases` (issue 21): bias files users have -> the spec's biases section, range
checked; the section pasted into a spec gives back the same core biases."""
from __future__ import annotations

import json

import pytest
import yaml
from helpers import SPECS

from ringc.cli import main
from ringc.spec import load_spec


def test_imported_biases_compile_back_to_the_same_cores(tmp_path, capsys):
    assert main(["compile", str(SPECS / "dynapse1_paper_chip.yaml"), "--target", "dynapse1", "-o",
                 str(tmp_path / "a")]) == 0
    placement = json.loads((tmp_path / "a" / "placement.json").read_text())
    cores = {c["bias_group"].split("-")[0]: (c["chip"], c["core"]) for c in placement["cores"]}
    roles = [f"--role={role}=C{chip}c{core}" for role, (chip, core) in cores.items()]
    for source in ("biases.json", "biases.txt"):
        capsys.readouterr()
        assert main(["import-biases", str(tmp_path / "a" / "samna" / source), *roles]) == 0
        section = yaml.safe_load(capsys.readouterr().out)["targets"]["dynapse1"]["biases"]
        spec = yaml.safe_load((SPECS / "dynapse1_paper_chip.yaml").read_text())
        spec["targets"]["dynapse1"]["biases"] = section
        (tmp_path / "again.yaml").write_text(yaml.safe_dump(spec))
        load_spec(tmp_path / "again.yaml")
        assert main(["compile", str(tmp_path / "again.yaml"), "--target", "dynapse1", "-o", str(tmp_path / "b")]) == 0
        again = json.loads((tmp_path / "b" / "placement.json").read_text())
        assert [c["biases"] for c in again["cores"]] == [c["biases"] for c in placement["cores"]], source


def test_a_cortexcontrol_file_is_read_fine_before_coarse_with_global_cores(tmp_path, capsys):
    path = tmp_path / "biases.py"
    path.write_text('import CtxDynapse\nsave_file_model_ = CtxDynapse.model\n'
                    'save_file_model_.get_bias_groups()[5].set_bias("IF_DC_P", 109, 2)\n'
                    'save_file_model_.get_bias_groups()[5].set_bias("IF_THR_N", 80, 5)\n')
    assert main(["import-biases", str(path)]) == 0
    out = capsys.readouterr().out
    assert "ring from C1c1" in out
    assert yaml.safe_load(out)["targets"]["dynapse1"]["biases"]["ring"] == {"IF_DC_P": [2, 109], "IF_THR_N": [5, 80]}


@pytest.mark.parametrize("text, where, words", [
    ("C0c0:(IF_DC_Q,2,10)\n", "b.txt:1:", "unknown bias 'IF_DC_Q'; did you mean 'IF_DC_P'?"),
    ("C0c0:(IF_DC_P,2,10)\nC0c0:(IF_THR_N,9,10)\n", "b.txt:2:", "IF_THR_N: expected coarse 0-7 and fine 0-255"),
    ("C0c0:(IF_DC_P,2,300)\n", "b.txt:1:", "expected coarse 0-7 and fine 0-255 (got coarse 2, fine 300)"),
    ("C0c0:(IF_DC_P,2,10)\nC0c0:(IF_DC_P,3,10)\n", "b.txt:2:", "IF_DC_P of C0c0 is set twice"),
    ("C0c0 IF_DC_P 2 10\n", "b.txt:1:", "expected `C{chip}c{core}:(NAME,coarse,fine)`"),
])
def test_a_bad_bias_file_is_a_located_error_and_writes_nothing(tmp_path, capsys, text, where, words):
    (tmp_path / "b.txt").write_text(text)
    assert main(["import-biases", str(tmp_path / "b.txt"), "-o", str(tmp_path / "out.yaml")]) == 2
    err = capsys.readouterr().err
    assert where in err and words in err and "Traceback" not in err, err
    assert not (tmp_path / "out.yaml").exists()
