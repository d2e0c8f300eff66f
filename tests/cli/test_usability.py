"""One test per usability fix of the hardening issue (each failed on the main before it)."""
from __future__ import annotations

import importlib.util
import json
import math

import numpy as np
import pytest
from helpers import PAPER_SPEC

from ringc.cli import build_parser, main


def test_specs_lists_every_bundled_spec_with_its_description(capsys):
    assert main(["specs"]) == 0
    out = capsys.readouterr().out
    assert "paper_ring120" in out and "N = 120" in out and "dynapse1_ring40" in out


def test_a_bundled_spec_is_accepted_by_name_anywhere(capsys, tmp_path):
    assert main(["check", "paper_ring120"]) == 0
    assert main(["ir", "icub_neck_yaw"]) == 0
    assert main(["check", "dynapse1_ring40.yaml", "--target", "dynapse1"]) == 0
    assert main(["check", "no_such_spec"]) == 2
    assert "bundled specs, usable by name: " in capsys.readouterr().err


def test_init_writes_a_commented_valid_starter_and_never_overwrites(tmp_path, capsys):
    out = tmp_path / "mine.yaml"
    assert main(["init", "mine", "-o", str(out)]) == 0
    text = out.read_text()
    assert text.startswith("# mine:") and "name: mine" in text and "# paper: N = 120" in text
    assert main(["check", str(out)]) == 0
    assert main(["init", "mine", "-o", str(out)]) == 2 and "--force" in capsys.readouterr().err
    assert main(["init", "3x", "-o", str(tmp_path / "x.yaml")]) == 2


@pytest.mark.long
def test_the_tour_runs_as_printed_trajectory_then_run(tmp_path, capsys):
    traj = tmp_path / "traj"
    assert main(["trajectory", "limited", "--duration", "2", "--source", "numpy", "-o", str(traj)]) == 0
    out = capsys.readouterr().out
    command = next(line for line in out.splitlines() if line.startswith("next: ringc run"))[len("next: ringc "):]
    argv = command.replace("-o run/", f"-o {tmp_path / 'run'}").split()
    assert main(argv) == 0
    printed = capsys.readouterr()
    assert "MAE" in printed.out and "warning" not in printed.err
    assert (tmp_path / "run" / "run.png").exists()


def test_truth_that_disagrees_with_the_cue_is_warned_about(tmp_path, capsys):
    truth = tmp_path / "truth.csv"
    truth.write_text("time [s],angle [deg]\n0,0\n1,0\n")
    assert main(["run", str(PAPER_SPEC), "--truth", str(truth), "--duration", "0.3"]) == 0
    err = capsys.readouterr().err
    assert "the truth is at 0.0 deg when the cue starts, but the spec cues the ring at 90.0 deg" in err
    assert "--cue-angle 0" in err
    assert main(["run", str(PAPER_SPEC), "--truth", str(truth), "--duration", "0.3", "--cue-angle", "0"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_seed_has_one_meaning_the_chip_takes_mismatch_seed(capsys, tmp_path):
    assert main(["run", "dynapse1_ring40", "--target", "dynapse1", "--seed", "2"]) == 2
    assert "--mismatch-seed" in capsys.readouterr().err
    assert main(["run", str(PAPER_SPEC), "--duration", "0.2", "--seed", "7", "-o", str(tmp_path)]) == 0
    assert json.loads((tmp_path / "summary.json").read_text())["seed"] == 7


def test_every_sub_command_has_a_description():
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    assert len(commands) >= 13
    for name, sub in commands.items():
        assert sub.description and len(sub.description) > 20, name


def test_check_format_json_prints_json_for_a_brian2_spec(capsys):
    assert main(["check", str(PAPER_SPEC), "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["valid"] is True and data["neurons"] == 120


def test_plot_without_an_output_folder_says_nothing_is_drawn(capsys):
    assert main(["run", str(PAPER_SPEC), "--duration", "0.2", "--plot"]) == 0
    assert "nothing will be drawn" in capsys.readouterr().err


def test_check_warns_when_coarsening_changes_n_and_when_the_kernel_is_coarse(capsys):
    assert main(["check", str(PAPER_SPEC), "--target", "dynapse1"]) == 0
    out = capsys.readouterr().out
    assert "DRC203 warning" in out and "120 neurons become 10 populations x 4 = 40" in out
    assert "FITS (0 errors, 1 warnings)" in out


def test_a_coarse_kernel_gets_a_drc202_warning(tmp_path, capsys):
    spec = tmp_path / "coarse.yaml"
    spec.write_text(PAPER_SPEC.read_text().replace("name: paper_ring120", "name: coarse")
                    + "  dynapse1:\n    velocity:\n      max_connections: 60\n")
    main(["check", str(spec), "--target", "dynapse1"])
    assert "DRC202 warning" in capsys.readouterr().out


def test_csv_outputs_write_indices_as_integers_and_times_without_float_noise(tmp_path):
    assert main(["run", str(PAPER_SPEC), "--duration", "0.3", "-o", str(tmp_path)]) == 0
    first = (tmp_path / "spikes.csv").read_text().splitlines()[1].split(",")
    assert "." not in first[1]
    decoded = (tmp_path / "decoded.csv").read_text().splitlines()[1:]
    assert all(len(line.split(",")[0]) <= 14 for line in decoded), decoded[:3]
    assert decoded[2].split(",")[0] == "0.03"


def test_ir_summary_prints_rad_fields_in_radians(capsys):
    assert main(["ir", "icub_neck_yaw"]) == 0
    out = capsys.readouterr().out
    assert "joint_limits_rad: [-0.872665, 0.872665] (-50, 50 deg)" in out


def test_messages_use_the_right_article(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text("name: s\ncue:\n  angle: 10 ms\n")
    assert main(["check", str(spec)]) == 2
    assert "expected an angle with a unit" in capsys.readouterr().err


def test_the_generated_module_has_its_own_decoder_and_the_spec_s_codegen(tmp_path):
    import brian2 as b2

    import ringc

    spec = tmp_path / "cy.yaml"
    spec.write_text(PAPER_SPEC.read_text().replace("name: paper_ring120", "name: cy"))
    assert main(["compile", str(spec), "-o", str(tmp_path / "build")]) == 0
    source = (tmp_path / "build" / "cy.py").read_text()
    assert "DEVICE = 'runtime'" in source and "CODEGEN = 'numpy'" in source and "def decode(" in source
    loader = importlib.util.spec_from_file_location("cy", tmp_path / "build" / "cy.py")
    module = importlib.util.module_from_spec(loader)
    loader.loader.exec_module(module)
    handles = module.build(velocity_rad_per_s=np.zeros(500))
    handles.network.run(0.5 * b2.second, namespace={})
    time_s, angle_rad, _, _ = module.decode_handles(handles)
    ours = ringc.decode(ringc.compile(spec).run(0.5, velocity=0.0))
    assert np.allclose(time_s, ours.time_s) and np.allclose(angle_rad, ours.angle_rad, equal_nan=True)
    assert math.degrees(angle_rad[-1]) == pytest.approx(90.0, abs=3.0)


def test_a_spec_of_defaults_says_it_is_the_paper_s_ring(tmp_path, capsys):
    spec = tmp_path / "mine.yaml"
    spec.write_text("name: mine\n")
    assert main(["check", str(spec)]) == 0
    assert "sections take their defaults, the paper's ring" in capsys.readouterr().err
    assert main(["check", str(PAPER_SPEC)]) == 0
    assert "defaults" not in capsys.readouterr().err
