"""The Target registry and named passes: targets are found, not named; each pass's IR is golden."""
from __future__ import annotations

import json
import os
import subprocess

import pytest
from helpers import DATA, PAPER_SPEC, RING40_SPEC, ROOT

from ringc.cli import main

GOLDEN = DATA / "ir"
PIPELINES = {("brian2", PAPER_SPEC): ("lower", "kernels", "boundary"),
             ("dynapse1", RING40_SPEC): ("lower", "coarsen", "kernels", "boundary", "quantize", "populations")}


@pytest.fixture
def irjson():
    from ringc import backends

    backends.register("irjson", "example_target:IrJsonTarget")     # the one registry line
    yield
    backends.TARGETS.pop("irjson")
    backends._loaded.pop("irjson", None)


def test_a_third_target_is_a_folder_and_one_registry_line(irjson, tmp_path, capsys):
    assert main(["check", str(PAPER_SPEC), "--target", "irjson"]) == 0
    assert "ok for irjson" in capsys.readouterr().out
    assert main(["compile", str(PAPER_SPEC), "--target", "irjson", "-o", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "paper_ring120.ir.json").read_text())
    assert {n["id"] for n in data["nodes"]} >= {"paper_ring120", "paper_ring120.readout"}
    assert main(["ir", str(PAPER_SPEC), "--target", "irjson", "--print-after", "kernels"]) == 0
    assert "=== IR after kernels ===" in capsys.readouterr().out


def test_an_unknown_target_lists_the_registered_ones(capsys):
    assert main(["check", str(PAPER_SPEC), "--target", "loihi"]) == 2
    assert "expected one of: brian2, dynapse1" in capsys.readouterr().err


def test_no_target_name_outside_the_backends():
    found = subprocess.run(["git", "grep", "-n", '"dynapse1"\\|"brian2"', "ringc"], capture_output=True, text=True,
                           cwd=ROOT).stdout.splitlines()
    assert [line for line in found if not line.startswith("ringc/backends/")] == []


@pytest.mark.parametrize("target, spec", list(PIPELINES))
def test_the_ir_after_each_pass_matches_its_golden_file(target, spec, capsys):
    """RINGC_UPDATE_GOLDEN=1 rewrites them (review the diff)."""
    assert main(["ir", str(spec), "--target", target, "--print-after", "all"]) == 0
    sections = capsys.readouterr().out.split("=== IR after ")[1:]
    names = [s.split(" ===", 1)[0] for s in sections]
    assert tuple(names) == PIPELINES[target, spec]
    for name, section in zip(names, sections):
        path = GOLDEN / f"{spec.stem}.{target}.{name}.txt"
        text = section.split(" ===\n", 1)[1]
        if os.environ.get("RINGC_UPDATE_GOLDEN"):
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        assert text == path.read_text(), f"IR after {name} differs from {path}"


def test_every_registered_target_with_options_has_its_spec_section():
    """spec.targets and the registry agree: a bundled target's section is a field of the spec,
    a registered one brings its options model."""
    from ringc import backends
    from ringc.spec.models import Targets

    for name in backends.target_names():
        target = backends.get_target(name)
        assert target.options_field is None or target.options_field in Targets.model_fields or target.options_model


def test_a_registered_target_s_options_are_checked_against_its_own_model(irjson, tmp_path, capsys):
    """The third target's section needs no edit of the spec layer: read, validated, defaulted."""
    from ringc.errors import SpecError
    from ringc.spec import parse_spec_text

    text = PAPER_SPEC.read_text().replace("targets:", "targets:\n  irjson:\n    indent: 3", 1)
    spec_file = tmp_path / "ring.yaml"
    spec_file.write_text(text)
    assert main(["compile", str(spec_file), "--target", "irjson", "-o", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "paper_ring120.ir.json").read_text().startswith('{\n   "graph"')   # indent 3
    from ringc.backends import get_target

    assert get_target("irjson").options(parse_spec_text(PAPER_SPEC.read_text())).indent == 1   # default when absent
    with pytest.raises(SpecError, match=r"expected less than or equal to 8 at targets\.irjson\.indent \(got 9\)"):
        parse_spec_text(text.replace("indent: 3", "indent: 9"))
    with pytest.raises(SpecError, match=r"\(got 'irjsn'\); did you mean 'irjson'"):
        parse_spec_text(text.replace("irjson:", "irjsn:"))
