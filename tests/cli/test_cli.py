"""The `ringc` commands end to end (real simulations, files on disk)."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from helpers import NECK_SPEC, PAPER_SPEC

from ringc.cli import main
from ringc.spec.csvfile import read_columns, write_columns


def test_help_does_not_import_brian2():
    code = "import sys, ringc.cli; ringc.cli.build_parser(); print('brian2' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_schema_is_json_schema(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["title"] == "Spec" and "ring" in schema["properties"]
    assert schema["additionalProperties"] is False


def test_ir_summary_and_json(capsys):
    assert main(["ir", str(NECK_SPEC)]) == 0
    out = capsys.readouterr().out
    assert "icub_neck_yaw -> icub_neck_yaw [recurrent]" in out
    assert "W_sym: [120 post x 120 pre] min -32.3200 max -0.6000" in out
    assert main(["ir", str(PAPER_SPEC), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {n["id"] for n in data["nodes"]} >= {"paper_ring120", "paper_ring120.readout"}


def test_compile_writes_importable_module(tmp_path, capsys):
    assert main(["compile", str(PAPER_SPEC), "--target", "brian2", "-o", str(tmp_path)]) == 0
    module = (tmp_path / "paper_ring120.py").read_text()
    assert "import ringc" not in module and "from ringc" not in module
    assert (tmp_path / "paper_ring120_weights.npz").is_file()
    compile(module, "paper_ring120.py", "exec")
    assert "numpy>=1.26,<2.4" in (tmp_path / "requirements.txt").read_text()


def test_the_generated_module_says_what_to_install_where_brian2_cannot_import(tmp_path, capsys):
    """With numpy 2.4 brian2 2.9 fails inside its own import (ndarray.ptp); the module checks the
    pair first. numpy 2.4 is not installable beside brian2 here, so its version is what the
    module reads from the package metadata, patched in a fresh interpreter."""
    import subprocess
    import sys

    assert main(["compile", str(PAPER_SPEC), "--target", "brian2", "-o", str(tmp_path)]) == 0
    probe = ("import importlib.metadata as m, sys\n"
             "real = m.version\n"
             "m.version = lambda p: '2.4.1' if p == 'numpy' else real(p)\n"
             f"sys.path.insert(0, {str(tmp_path)!r})\n"
             "import paper_ring120\n")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: brian2 2.9") and "pip install 'numpy<2.4'" in last, done.stderr
    fine = subprocess.run([sys.executable, "-c", f"import sys; sys.path.insert(0, {str(tmp_path)!r}); "
                           "import paper_ring120"], capture_output=True, text=True, timeout=120)
    assert fine.returncode == 0, fine.stderr


def test_unknown_target_exits_2(tmp_path, capsys):
    assert main(["compile", str(PAPER_SPEC), "--target", "loihi", "-o", str(tmp_path)]) == 2
    assert "unknown target 'loihi'; expected one of: brian2" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_run_with_velocity_and_truth_files(tmp_path, capsys):
    t = np.arange(0, 1.2, 0.1)
    v_deg = np.where(t < 0.15, 0.0, 60.0)
    write_columns(tmp_path / "v.csv", {"time": ("s", t), "velocity": ("deg/s", v_deg)})
    tt = np.arange(0, 1.21, 0.01)
    truth = 90.0 + np.degrees(np.cumsum(np.where(tt < 0.2, 0, np.radians(60))) * 0.01)
    write_columns(tmp_path / "truth.csv", {"time": ("s", tt), "angle": ("deg", truth)})
    out = tmp_path / "out"
    code = main(["run", str(PAPER_SPEC), "--velocity", str(tmp_path / "v.csv"), "--truth", str(tmp_path / "truth.csv"),
                 "--duration", "1.2", "-o", str(out), "--plot"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "paper_ring120: 1.2 s simulated" in printed and "MAE" in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["errors"]["mae_deg"] < 10
    # beside the MAE, what a bump held at the cue (90 deg) scores on the same samples: the truth runs
    # 90 -> 150 deg, so about 30 deg; the ring beats it, so no warning
    assert 20 < summary["errors"]["still_mae_deg"] < 40 and "never moves from the cue: MAE" in printed
    assert "no better than a bump that never moves" not in capsys.readouterr().err
    decoded = read_columns(out / "decoded.csv", {"time": "time", "angle": "angle"})
    assert len(decoded["time"]) == 120
    assert (out / "run.png").stat().st_size > 10_000
    with np.load(out / "spikes.npz") as spikes:
        assert len(spikes["time_s"]) == summary["spikes"]


def test_run_with_bad_velocity_file_exits_2_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "v.csv").write_text("time [s],velocity [m/s]\n0,1\n")
    out = tmp_path / "out"
    assert main(["run", str(PAPER_SPEC), "--velocity", str(tmp_path / "v.csv"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'v.csv'}:1: column 'velocity': expected an angular velocity unit" in err
    assert not out.exists()


def test_demo_runs_and_tracks(tmp_path, capsys):
    assert main(["demo", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["errors"]["decoded_fraction"] == 1.0
    assert summary["errors"]["mae_deg"] < 15
    assert "MAE" in out and (tmp_path / "run.png").is_file()


@pytest.mark.long
def test_example_script_compiles_imports_and_decodes(tmp_path):
    from helpers import ROOT

    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "generated_module.py"), str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "bump speed" in proc.stdout
    assert (tmp_path / "paper_ring120.py").is_file()


def test_probe_writes_every_neurons_rate_and_the_cv_per_core(tmp_path, capsys):
    from helpers import DATA, RING40_SPEC

    out = tmp_path / "probe"
    assert main(["probe", str(RING40_SPEC), "--target", "dynapse1", "--mismatch-seed", "2", "--duration", "1",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    data = json.loads((out / "probe.json").read_text())
    assert data["mismatch_seed"] == 2 and len(data["neurons"]) == 256 and (out / "probe.png").stat().st_size > 1000
    rates = np.array([n["rate_hz"] for n in data["neurons"]])
    low = np.array([n["rate_low_hz"] for n in data["neurons"]])
    assert np.median(rates) > 20 and np.median(low) < np.median(rates)        # 0.6 x DC fires less
    core = data["cores"][0]
    assert 0.15 < core["rate_cv"] < 0.5                                      # CV 0.2 on ~12 currents compounds
    assert abs(core["rate_cv"] - core["noise_free_rate_cv"]) < 0.05           # the estimate check prints
    assert f"rate CV {core['rate_cv']:.3f}" in text
    # a layout without DC: every neuron silent, and the message says how to probe it
    assert main(["probe", "--placement", str(DATA / "paper_chip" / "placement.json"), "--duration", "0.5",
                 "-o", str(tmp_path / "nodc")]) == 0
    assert "--dc COARSE,FINE" in capsys.readouterr().out


def test_probe_bad_inputs_exit_2_and_write_nothing(tmp_path, capsys):
    from helpers import RING40_SPEC

    assert main(["probe", "-o", str(tmp_path / "a")]) == 2
    assert "give a spec or --placement FILE" in capsys.readouterr().err
    assert main(["probe", str(RING40_SPEC), "--target", "brian2", "-o", str(tmp_path / "b")]) == 2
    assert "probe measures an emulated chip" in capsys.readouterr().err
    try:
        main(["probe", str(RING40_SPEC), "--dc", "8,10", "-o", str(tmp_path / "c")])
    except SystemExit as exit_:
        assert exit_.code == 2
    assert "expected coarse 0-7 and fine 0-255 (got '8,10')" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_check_prints_the_rate_cv_the_mismatch_compounds_to(capsys):
    from helpers import RING40_SPEC

    assert main(["check", str(RING40_SPEC), "--target", "dynapse1", "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)
    (core,) = report["mismatch"]["cores"]
    assert report["mismatch"]["cv"]["synapse_weight"] == 0.2
    assert 0.2 < core["rate_cv"] < 0.5 and core["neurons"] == 1024
