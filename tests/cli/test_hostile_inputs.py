"""The newer paths under hostile or careless input (issue 22): exit 2 with a located message, no
partial output, no nonsense accepted; modules from hostile paths still import."""
from __future__ import annotations

import importlib.util
import json
import time

import pytest
from helpers import PAPER_SPEC, SPECS

from ringc.cli import main

NECK3 = SPECS / "icub_neck3.yaml"


@pytest.mark.parametrize("stem", ["back\\N", "a\\x", "u\\u12", 'tri"""ple', "new\nline"])
def test_a_module_compiled_from_a_hostile_path_imports(tmp_path, stem):
    spec = tmp_path / f"{stem}.yaml"
    spec.write_text(PAPER_SPEC.read_text())
    out = tmp_path / "out"
    assert main(["compile", str(spec), "-o", str(out)]) == 0
    source = importlib.util.spec_from_file_location("generated", out / "paper_ring120.py")
    module = importlib.util.module_from_spec(source)
    source.loader.exec_module(module)                        # was a SyntaxError
    assert str(spec) in module.__doc__


@pytest.mark.parametrize("name", ["numpy", "brian2", "os", "json", "__main__", "requirements"])
def test_a_spec_name_that_shadows_a_module_is_refused(tmp_path, capsys, name):
    spec = tmp_path / "s.yaml"
    spec.write_text(PAPER_SPEC.read_text().replace("name: paper_ring120", f"name: {name}"))
    assert main(["compile", str(spec), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "name: expected a name that is not a Python module's" in err and not (tmp_path / "out").exists()


def test_the_cost_check_counts_every_joint_of_a_robot(tmp_path, capsys):
    spec = tmp_path / "big.yaml"
    spec.write_text(NECK3.read_text().replace("neurons: 120            # paper: N = 120 per ring", "neurons: 4000"))
    start = time.monotonic()
    assert main(["--max-memory-gb", "2", "compile", str(spec), "-o", str(tmp_path / "out")]) == 2
    assert time.monotonic() - start < 10 and "weight matrices of 3 rings (4000+4000+4000 neurons)" in \
        capsys.readouterr().err


@pytest.mark.parametrize("variable, value", [("RINGC_MAX_HOURS", "nan"), ("RINGC_MAX_HOURS", "-1"),
                                             ("RINGC_MAX_MEMORY_GB", "abc"), ("RINGC_MAX_MEMORY_GB", "inf")])
def test_environment_limits_are_checked_like_their_options(capsys, monkeypatch, variable, value):
    monkeypatch.setenv(variable, value)
    assert main(["check", str(PAPER_SPEC)]) == 2
    assert f"{variable}: expected" in capsys.readouterr().err


def test_a_long_trajectory_is_refused_by_the_cost_check(tmp_path, capsys):
    start = time.monotonic()
    assert main(["--max-hours", "0.0001", "trajectory", "limited", "--duration", "2000", "-o", str(tmp_path / "t")]) == 2
    assert time.monotonic() - start < 5 and "2000 s trajectory" in capsys.readouterr().err


def test_yaml_merge_keys_share_joint_settings_with_located_errors(tmp_path, capsys):
    text = ("format: ringc.spec\nversion: 1\nname: merged\nx-limits: &limits\n"
            "  attenuation: {ramp_width: 5 deg, zero_inside: 0 deg}\n"
            "joints:\n  - name: a\n    joint_limits:\n      <<: *limits\n      lower: -40 deg\n      upper: 22 deg\n"
            "  - name: b\n    joint_limits:\n      <<: *limits\n      lower: -20 deg\n      upper: 2000 deg\n")
    (tmp_path / "m.yaml").write_text(text)
    assert main(["check", str(tmp_path / "m.yaml")]) == 2
    assert "m.yaml:16:14: joints[1].joint_limits.upper: expected at most 360 deg" in capsys.readouterr().err
    (tmp_path / "m.yaml").write_text(text.replace("2000 deg", "20 deg"))
    assert main(["check", str(tmp_path / "m.yaml")]) == 0
    from ringc.spec import load_spec

    a, b = load_spec(tmp_path / "m.yaml").joint_specs()
    assert a.joint_limits.attenuation == b.joint_limits.attenuation and round(a.joint_limits.upper, 4) == 0.384


@pytest.mark.parametrize("argv, words", [
    (["experiment", "neck", "--spec", str(NECK3)], "`experiment neck` studies one ring"),
    (["experiment", "size", "--spec", str(NECK3)], "`experiment size` studies one ring"),
    (["calibrate", str(NECK3)], "a Brian2 calibration fits one ring: give --joint NAME"),
    (["tune", str(NECK3)], "`ringc tune` searches one ring's mapping"),
    (["experiment", "neck3", "--spec", str(PAPER_SPEC)], "`experiment neck3` studies a spec with joints"),
])
def test_a_multi_joint_spec_where_one_ring_is_meant_is_refused_with_the_joints(capsys, argv, words):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err, err


def test_a_command_that_cannot_write_every_file_writes_none(tmp_path, capsys):
    out = tmp_path / "t"
    (out / "truth.csv").mkdir(parents=True)
    assert main(["trajectory", "limited", "--duration", "2", "--source", "numpy", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{out / 'truth.csv'}: cannot write this file: a folder has that name" in err and ".tmp" not in err
    assert sorted(p.name for p in out.iterdir()) == ["truth.csv"]
    build = tmp_path / "build"
    assert main(["compile", str(PAPER_SPEC), "-o", str(build)]) == 0
    weights = (build / "paper_ring120_weights.npz").read_bytes()
    (build / "paper_ring120.py").unlink()
    (build / "paper_ring120.py").mkdir()
    assert main(["compile", str(PAPER_SPEC), "-o", str(build)]) == 2
    assert (build / "paper_ring120_weights.npz").read_bytes() == weights


@pytest.mark.parametrize("text, words", [
    ('{"experiment": "ring360", "mae_deg": {"mean": NaN, "sd": 1, "n": 2}}', "NaN is not a number JSON allows"),
    ('{"experiment": "ring360", "mae_deg": {"mean": 1.0, "sd": 1, "n": -5}}', "expected a finite mean and sd"),
    ('{"experiment": "ring360", "mae_deg": {"mean": "x", "sd": 1, "n": 2}}', "expected a finite mean and sd"),
    ('{"experiment": "ring360"}', "a field is missing or of the wrong type"),
    ('{"experiment": "neck", "trials": 2}', 'an object with "experiment": "ring360"'),
    ('{"experiment": "ring360", "mae_deg": {"mean": 1.0, "sd": 1, "n"', "invalid JSON"),
    ("[" * 100000 + "]" * 100000, "invalid JSON"),
    (b"\xff\xfe{}", "expected UTF-8"),
])
def test_report_refuses_forged_or_broken_results_with_the_file(tmp_path, capsys, text, words):
    study = tmp_path / "study"
    study.mkdir()
    (study / "ring360.json").write_bytes(text if isinstance(text, bytes) else text.encode())
    assert main(["report", str(study)]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err, err
    assert sorted(p.name for p in study.iterdir()) == ["ring360.json"]


def test_report_writes_nothing_when_one_of_its_files_cannot_be_written(tmp_path, capsys):
    study = tmp_path / "study"
    study.mkdir()
    (study / "ring360.json").write_text(json.dumps({"experiment": "ring360", "spec": "s", "trials": 2, "seeds": [0, 1],
                                                     "duration_s": 1.0, "mae_deg": {"mean": 1.0, "sd": 0.5, "n": 2}}))
    (study / "report.html").mkdir()
    assert main(["report", str(study)]) == 2
    assert "report.html: cannot write this file: a folder has that name" in capsys.readouterr().err
    assert not (study / "report.md").exists()


def test_calibrating_a_ring_without_velocity_coupling_is_refused(tmp_path, capsys):
    spec = tmp_path / "still.yaml"
    spec.write_text(PAPER_SPEC.read_text().replace("g_sin: 0.13", "g_sin: 0"))
    assert main(["calibrate", str(spec), "-o", str(tmp_path / "cal")]) == 2
    assert "kernel.g_sin is 0: no velocity coupling" in capsys.readouterr().err and not (tmp_path / "cal").exists()


@pytest.mark.long
def test_calibrating_a_ring_whose_bump_dies_says_so_and_what_to_change(tmp_path, capsys):
    spec = tmp_path / "dies.yaml"
    spec.write_text(PAPER_SPEC.read_text().replace("drive: 2.5", "drive: 0.5"))
    assert main(["calibrate", str(spec), "--no-grid", "-o", str(tmp_path / "cal")]) == 1
    err = capsys.readouterr().err
    assert "the bump died" in err and "raise ring.neuron.drive" in err and "bug" not in err
    assert not (tmp_path / "cal").exists()


@pytest.mark.parametrize("argv, words", [
    (["init", "mine", "-o", "{tmp}/mine.json"], "expected a .yaml file"),
    (["compile", str(PAPER_SPEC), "-o", "{tmp}/out\n"], "expected a path without control characters"),
    (["calibrate", "--placement", "{tmp}/p.json", "--velocity-map"], "--velocity-map: options of the Brian2"),
    (["calibrate", "--placement", "{tmp}/p.json", "--no-boundary", "--force"], "--no-boundary, --force: options of the Brian2"),
    (["calibrate", "--placement", "{tmp}/p.json", "--check-trials", "2"], "--check-trials: options of the Brian2"),
    (["calibrate", str(PAPER_SPEC), "--repetitions", "2"], "--repetitions: options of the DYNAP-SE1"),
    (["calibrate", str(PAPER_SPEC), "--placement", "{tmp}/p.json"], "not both"),
])
def test_an_option_of_another_form_or_a_typed_accident_is_refused(tmp_path, capsys, argv, words):
    (tmp_path / "p.json").write_text("{}")
    code = main([a.replace("{tmp}", str(tmp_path)) for a in argv])
    assert code == 2 and words in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json"]


def test_check_reads_every_joints_velocity_file(tmp_path, capsys):
    (tmp_path / "bad.csv").write_text("time [s],velocity [deg/s]\n0,1\n0.5,nan\n")
    (tmp_path / "j.yaml").write_text("format: ringc.spec\nversion: 1\nname: jj\njoints:\n  - name: a\n"
                                     "    velocity: {kind: csv, file: missing.csv}\n  - name: b\n")
    assert main(["check", str(tmp_path / "j.yaml")]) == 2
    assert "j.yaml:6:33: joints[0].velocity.file: expected an existing CSV file" in capsys.readouterr().err
    (tmp_path / "j.yaml").write_text((tmp_path / "j.yaml").read_text().replace("missing.csv", "bad.csv"))
    assert main(["check", str(tmp_path / "j.yaml")]) == 2
    assert "bad.csv:3: column 'velocity': expected a finite number" in capsys.readouterr().err


def test_init_from_a_flow_style_spec_takes_the_new_name(tmp_path, capsys):
    (tmp_path / "flow.yaml").write_text("{format: ringc.spec, version: 1, name: flow, ring: {neurons: 60}}\n")
    assert main(["init", "mine", "--from", str(tmp_path / "flow.yaml"), "-o", str(tmp_path / "mine.yaml")]) == 0
    from ringc.spec import load_spec

    spec = load_spec(tmp_path / "mine.yaml")
    assert spec.name == "mine" and spec.ring.neurons == 60


def test_merge_keys_follow_yaml_1_1_precedence(tmp_path):
    """Explicit keys win over merged ones, an earlier merge source over a later one (PyYAML agrees)."""
    import yaml as pyyaml

    from ringc.spec import load_spec

    text = ("format: ringc.spec\nversion: 1\nname: m\nx-a: &a {neurons: 60}\nx-b: &b {neurons: 90}\n"
            "ring:\n  <<: [*a, *b]\n")
    (tmp_path / "m.yaml").write_text(text)
    assert load_spec(tmp_path / "m.yaml").ring.neurons == 60 == pyyaml.safe_load(text)["ring"]["neurons"]
    (tmp_path / "m.yaml").write_text(text + "  neurons: 30\n")
    assert load_spec(tmp_path / "m.yaml").ring.neurons == 30


def test_a_spec_warning_shows_once_per_command_on_every_command(tmp_path, capsys):
    spec = tmp_path / "small.yaml"
    spec.write_text(PAPER_SPEC.read_text().replace("neurons: 120", "neurons: 10"))
    for _ in range(2):
        assert main(["check", str(spec)]) == 0
        assert capsys.readouterr().err.count("a ring of 10 neurons") == 1


def test_report_shows_a_statistic_of_nothing_decoded_as_such(tmp_path, capsys):
    from ringc.fileio import write_json

    study = tmp_path / "study"
    study.mkdir()
    write_json(study / "ring360.json", {"experiment": "ring360", "spec": "s", "trials": 2, "seeds": [0, 1],
                                        "duration_s": 1.0, "mae_deg": {"mean": float("nan"), "sd": 0.0, "n": 0}})
    assert main(["report", str(study)]) == 0
    assert "n/a (nothing decoded)" in (study / "report.md").read_text()


def test_calibrating_a_joint_whose_own_g_sin_is_0_is_refused(tmp_path, capsys):
    text = NECK3.read_text().replace("  - name: neck_roll\n", "  - name: neck_roll\n    kernel: {g_inh: -16.46, "
                                     "g_cos: 15.86, g_sin: 0}\n")
    (tmp_path / "n.yaml").write_text(text)
    assert main(["calibrate", str(tmp_path / "n.yaml"), "--joint", "neck_roll", "-o", str(tmp_path / "c")]) == 2
    assert "kernel.g_sin is 0 for neck_roll" in capsys.readouterr().err
    assert main(["calibrate", str(PAPER_SPEC), "--joint", "x", "-o", str(tmp_path / "c")]) == 2
    assert "it has one ring and no joints" in capsys.readouterr().err
