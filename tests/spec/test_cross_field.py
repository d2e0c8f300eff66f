"""Fields valid alone, nonsense together: an error where the run cannot mean anything, a warning
where it is legal but probably not meant; both located at the field (issue 20)."""
from __future__ import annotations

import pytest

from ringc.cli import main

BASE = """format: ringc.spec
version: 1
name: x
ring:
  neurons: 120
  neuron: {{tau_m: 10 ms, tau_syn: 10 ms}}
cue: {{start: 0 s, duration: 100 ms}}
readout: {{step: 10 ms, pva_window: 50 ms}}
simulation: {{dt: 0.1 ms, duration: 2 s}}
{extra}"""


def _check(tmp_path, capsys, edits: dict[str, str], extra: str = "") -> tuple[int, str]:
    text = BASE.format(extra=extra)
    for old, new in edits.items():
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "x.yaml"
    path.write_text(text)
    code = main(["check", str(path)])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("edits, extra, where, words", [
    ({"dt: 0.1 ms, duration: 2 s": "dt: 1 ms, duration: 0.5 ms"}, "", "x.yaml:9:", "expected dt shorter than"),
    ({"tau_m: 10 ms": "tau_m: 0.05 ms"}, "", "x.yaml:6:", "expected tau_m longer than simulation.dt"),
    ({"start: 0 s": "start: 3 s"}, "", "x.yaml:7:", "expected the cue to start before the run ends"),
    ({}, "joint_limits: {lower: -190 deg, upper: 20 deg}\n", "x.yaml:10:", "expected joint limits within (-180, 180]"),
    ({}, "joints:\n  - name: a\n    cue: {start: 5 s}\n", "x.yaml:12:", "joints[0].cue.start: expected the cue"),
])
def test_a_run_that_cannot_mean_anything_is_a_located_error(tmp_path, capsys, edits, extra, where, words):
    code, err = _check(tmp_path, capsys, edits, extra)
    assert code == 2 and where in err and words in err and "Traceback" not in err, err


@pytest.mark.parametrize("edits, extra, where, words", [
    ({"tau_syn: 10 ms": "tau_syn: 0.5 ms"}, "", "x.yaml:6:", "tau_syn 0.5 ms is under 10 steps of dt 0.1 ms"),
    ({"step: 10 ms": "step: 0.05 ms"}, "", "x.yaml:8:", "readout.step 0.05 ms is shorter than dt"),
    ({"neurons: 120": "neurons: 3"}, "", "x.yaml:5:", "a ring of 3 neurons"),
    ({}, "velocity: {kind: constant, value: 10 deg/s, start: 5 s}\n", "x.yaml:10:", "after the run ends"),
    ({}, "kernel: {g_inh: 0, g_cos: 0, g_sin: 0}\n", "x.yaml:10:", "every kernel gain is 0"),
])
def test_a_legal_but_suspicious_spec_warns_at_the_field_and_still_checks(tmp_path, capsys, edits, extra, where, words):
    code, err = _check(tmp_path, capsys, edits, extra)
    assert code == 0 and where in err and "warning: " in err and words in err, err


def test_the_bundled_specs_neither_fail_nor_warn(capsys):
    from ringc.spec.bundled import bundled_names

    for name in bundled_names():
        assert main(["check", name]) == 0, name
    assert "warning" not in capsys.readouterr().err
