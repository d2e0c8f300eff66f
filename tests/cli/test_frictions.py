"""What a new user tripped over (issue 20), each fixed and held here."""
from __future__ import annotations

import json

from helpers import PAPER_SPEC, RING40_SPEC

from ringc.cli import main


def test_a_mismatch_seed_on_brian2_is_refused_and_says_what_it_is_for(capsys):
    assert main(["run", str(PAPER_SPEC), "--mismatch-seed", "3", "--duration", "0.2"]) == 2
    err = capsys.readouterr().err
    assert "--mismatch-seed: an option of the emulated chip (--target dynapse1)" in err and "its noise seed is --seed" in err
    for flag in (["--encoding", "round"], ["--repetitions", "2"], ["--unchecked"], ["--reanchor", "2"]):
        assert main(["run", str(PAPER_SPEC), *flag, "--duration", "0.2"]) == 2
        err = capsys.readouterr().err
        assert f"{flag[0]}: an option of the emulated chip (--target dynapse1), not of a Brian2 run" in err, flag
        assert "mismatch" not in err, flag          # only --mismatch-seed is about the chip's mismatch


def test_a_paper_protocol_option_elsewhere_names_the_flag_and_where_it_goes(capsys):
    for argv in (["experiment", "neck", "--amplitude-limited", "10"], ["experiment", "ring360", "--speed", "30"],
                 ["experiment", "size", "--protocol", "paper", "--speed", "30", "--amplitude-wide", "40"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        flags = [a for a in argv if a.startswith("--") and a != "--protocol"]
        assert f"{', '.join(flags)}: " in err and "of `ringc experiment neck --protocol paper`" in err, err
        assert "_deg" not in err                     # the flag, not the function's argument name


def test_a_chip_command_says_which_chip_and_why(tmp_path, capsys):
    assert main(["probe", str(RING40_SPEC), "--duration", "0.5", "-o", str(tmp_path / "a")]) == 0
    assert "emulated chip: mismatch seed 1 (the spec's simulation.seed;" in capsys.readouterr().out
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(tmp_path / "chip")]) == 0
    capsys.readouterr()
    assert main(["probe", "--placement", str(tmp_path / "chip" / "placement.json"), "--duration",
                 "0.5", "-o", str(tmp_path / "b")]) == 0
    assert "emulated chip: mismatch seed 0 (the default for a placement file;" in capsys.readouterr().out


def test_a_study_too_short_to_move_is_refused_not_scored_zero(tmp_path, capsys):
    """`--duration 1` printed `MAE 0.00 +- 0.00`: no movement fitted after the 0.5 s hold. Now a
    short trajectory moves once as far as its speed goes, and one with no time to move is refused."""
    from ringc.trajectories.neck import numpy_neck

    assert all(numpy_neck(regime, 1.0, seed).command_rad_s.any() for regime in ("limited", "wide")
               for seed in range(5))
    assert main(["experiment", "neck", "--trials", "2", "--duration", "0.9", "--source", "numpy", "-o",
                 str(tmp_path / "s")]) == 2
    assert "none of the 2 trajectories moves" in capsys.readouterr().err and not (tmp_path / "s").exists()


def test_commands_that_only_read_take_no_cost_options(capsys):
    for command in ("schema", "specs", "init", "report"):
        try:
            main([command, "--help"])
        except SystemExit:
            pass
        assert "--max-hours" not in capsys.readouterr().out, command
    try:
        main(["run", "--help"])
    except SystemExit:
        pass
    assert "--max-hours" in capsys.readouterr().out


def test_the_ir_says_the_unit_of_its_currents(capsys):
    assert main(["ir", str(RING40_SPEC), "--target", "dynapse1"]) == 0
    out = capsys.readouterr().out
    cue = out[out.index("dynapse1_ring40.cue -> dynapse1_ring40 [current]"):].splitlines()[1]
    assert cue.strip().startswith("current: array[40]") and cue.endswith("(threshold units)")


def test_the_report_says_how_each_result_was_made_and_flags_a_short_form(tmp_path, capsys):
    study = tmp_path / "study"
    study.mkdir()
    regime = {"source": "numpy", "bounded": {"mean": 5.0, "sd": 1.0, "n": 2}, "unbounded": {"mean": 6.0, "sd": 1.0,
              "n": 2}, "paired": {"t_test_p": 0.5, "wilcoxon_p": 0.5}}
    (study / "neck.json").write_text(json.dumps({
        "experiment": "neck", "spec": "s", "trials": 2, "duration_s": 4.0, "seeds": [0, 1],
        "paper": {"limited": {"bounded": "4.6", "unbounded": "5.2", "p": 0.14}},
        "regimes": {"limited": regime}}))
    assert main(["report", str(study)]) == 0
    page = (study / "report.html").read_text()
    md = (study / "report.md").read_text()
    for text in (page, md):
        assert "2 trial(s)" in text and "seeds [0, 1]" in text and "4 s per trial" in text
        assert "NumPy" in text and "Short form" in text and "not comparable to the paper" in text


def test_a_wait_on_workers_keeps_printing_progress(monkeypatch):
    """`experiment` printed only at 50 %: two worker networks, nothing in between. (A log gets a
    line every LINE_EVERY_S, 5 s; shortened here.)"""
    import io
    import time

    from ringc import progress as progress_module
    from ringc.progress import Progress

    monkeypatch.setattr(progress_module, "LINE_EVERY_S", 0.04)
    stream = io.StringIO()
    progress = Progress("neck limited trials", total=4, stream=stream)
    with progress.heartbeat(" (2 networks)", every_s=0.05) as done:
        time.sleep(0.3)
        done(4)
    lines = stream.getvalue().splitlines()
    assert len(lines) >= 3 and lines[0].strip().startswith("neck limited trials   0.0% (0/4)")
    assert "s elapsed (2 networks)" in lines[0] and lines[-1].strip().startswith("neck limited trials 100.0%")


def test_the_readme_names_only_files_the_repository_has():
    import re

    from helpers import ROOT

    readme = (ROOT / "README.md").read_text()
    assert "../shared" not in readme and "shared/reference" not in readme
    for name in set(re.findall(r"`(docs/[A-Za-z0-9_.-]+)`", readme)):
        assert (ROOT / name).is_file(), name
