"""Broken specs: each gives its precise FILE:LINE:COL message, exit code 2, no traceback."""
from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from ringc.cli import main

GOOD = "name: ok\n"


def run_check(tmp_path, capsys, text, csv=None):
    spec = tmp_path / "spec.yaml"
    spec.write_text(textwrap.dedent(text))
    if csv is not None:
        (tmp_path / "vel.csv").write_text(textwrap.dedent(csv))
    code = main(["check", str(spec)])
    captured = capsys.readouterr()
    return code, captured.err.replace(str(spec), "SPEC").replace(str(tmp_path / "vel.csv"), "CSV")


CASES = {
    "yaml_syntax": ("name: a\nring: {neurons: 120\n", None,
                    ["SPEC:3:1: invalid YAML"]),
    "unknown_key": ("name: a\nring:\n  nuerons: 120\n", None,
                    ["SPEC:3:3: ring.nuerons: unknown key 'nuerons'; did you mean 'neurons'?"]),
    "unknown_top_key": ("name: a\nkernal: {}\n", None,
                        ["SPEC:2:1: kernal: unknown key 'kernal'; did you mean 'kernel'?"]),
    "wrong_dimension": ("name: a\nring:\n  neuron:\n    tau_m: 10 deg\n", None,
                        ["SPEC:4:12: ring.neuron.tau_m: expected a time with a unit, such as '10 ms'",
                         "got '10 deg', which is an angle"]),
    "missing_unit": ("name: a\ncue:\n  duration: 100\n", None,
                     ["SPEC:3:13: cue.duration: expected a time", "bare number 100; add a unit"]),
    "negative_size": ("name: a\nring:\n  neurons: -4\n", None,
                      ["SPEC:3:12: ring.neurons: expected greater than 2 (got -4)"]),
    "limits_reversed": ("name: a\njoint_limits:\n  lower: 50 deg\n  upper: -50 deg\n", None,
                        ["SPEC:3:3: joint_limits: expected lower < upper (got lower 50 deg, upper -50 deg); swap them"]),
    "missing_name": ("ring:\n  neurons: 120\n", None,
                     ["SPEC:1:1: name: expected a value (missing required key)"]),
    "bad_velocity_kind": ("name: a\nvelocity:\n  kind: sinus\n", None,
                          ["SPEC:3:9: velocity.kind: expected one of 'none', 'constant', 'list', 'csv' (got 'sinus')"]),
    "missing_csv": ("name: a\nvelocity:\n  kind: csv\n  file: nope.csv\n", None,
                    ["SPEC:4:9: velocity.file: expected an existing CSV file (got 'nope.csv'"]),
    "csv_bad_header": ("name: a\nvelocity: {kind: csv, file: vel.csv}\n", "t,v\n0,1\n",
                       ["CSV:1: expected header cells 'name [unit]' such as 'time [s]' (got 't')"]),
    "csv_wrong_unit": ("name: a\nvelocity: {kind: csv, file: vel.csv}\n", "time [s],velocity [deg]\n0,1\n",
                       ["CSV:1: column 'velocity': expected an angular velocity unit", "(got 'deg', an angle unit)"]),
    "csv_not_number": ("name: a\nvelocity: {kind: csv, file: vel.csv}\n", "time [s],velocity [deg/s]\n0,1\n0.1,x\n",
                       ["CSV:3: column 'velocity': expected a number (got 'x')"]),
    "csv_time_backwards": ("name: a\nvelocity: {kind: csv, file: vel.csv}\n",
                           "time [s],velocity [deg/s]\n0,1\n0.2,1\n0.1,2\n",
                           ["CSV:4: expected strictly increasing time (got 0.1 s after 0.2 s)"]),
    "threshold_below_reset": ("name: a\nring:\n  neuron: {threshold: 0.0, reset: 0.5}\n", None,
                              ["SPEC:3:11: ring.neuron: expected threshold > reset (got threshold 0.0, reset 0.5)"]),
    "bad_device": ("name: a\ntargets:\n  brian2: {device: gpu}\n", None,
                   ["SPEC:3:20: targets.brian2.device: expected 'runtime' or 'cpp_standalone' (got 'gpu')"]),
    "empty_file": ("", None, ["SPEC:1:1: expected a YAML mapping"]),
    "duplicate_key": ("name: a\nname: b\n", None, ["SPEC:2:1: name: duplicate key 'name' (first at line 1)"]),
    "bad_name": ("name: 3rings\n", None, ["SPEC:1:7: name: expected string should match pattern"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_broken_spec_message(case, tmp_path, capsys):
    text, csv, fragments = CASES[case]
    code, err = run_check(tmp_path, capsys, text, csv)
    assert code == 2, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, f"{fragment!r} not in {err!r}"


def test_every_error_is_reported_at_once(tmp_path, capsys):
    code, err = run_check(tmp_path, capsys, """\
        name: a
        ring:
          neurons: 0
          nuerons: 3
        cue:
          angle: 3 ms
        simulation: {dt: 1 s}
        """)
    assert code == 2
    lines = [line for line in err.splitlines() if line.startswith("error:")]
    assert [line.split(": ")[2] for line in lines] == ["ring.neurons", "ring.nuerons", "cue.angle", "simulation.dt"]


def test_good_spec_passes(tmp_path, capsys):
    code, err = run_check(tmp_path, capsys, GOOD)
    assert code == 0, err


def test_console_script_prints_no_traceback(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text("name: a\nring: {neurons: x}\n")
    proc = subprocess.run([sys.executable, "-m", "ringc.cli", "run", str(spec)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert f"{spec}:2:17: ring.neurons: expected a valid integer" in proc.stderr
