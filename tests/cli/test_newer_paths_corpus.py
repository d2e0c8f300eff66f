"""The corpus of issue 22: hostile or careless input on the paths added after the hardening issue
(multi-joint specs, multi-ring chips, the cost of a robot, generated modules, YAML merge keys,
schedulers, report, init, calibrate's options, decode, import-biases), each through the CLI and
judged like tests/cli/test_bad_input_corpus.py: exit 2 (or 1), located, no traceback, nothing
written, within 20 s. `python -m pytest -s tests/cli/test_newer_paths_corpus.py` prints the counts."""
from __future__ import annotations

import json

import pytest
from helpers import PAPER_SPEC, RING40_SPEC, SPECS
from test_bad_input_corpus import Case, run_corpus

NECK3 = str(SPECS / "icub_neck3.yaml")
PAPER = PAPER_SPEC.read_text()


@pytest.fixture(scope="module")
def neck3_placement():
    from ringc.backends.dynapse1 import compile_placement, load_board
    from ringc.spec import load_spec

    return json.dumps(compile_placement(load_spec(SPECS / "icub_neck3.yaml"), load_board()).placement.document)


@pytest.fixture(scope="module")
def ring40_placement():
    from ringc.backends.dynapse1 import compile_placement, load_board
    from ringc.spec import load_spec

    return json.dumps(compile_placement(load_spec(RING40_SPEC), load_board()).placement.document)


def cases(neck3_placement: str, ring40_placement: str) -> list[Case]:
    out = []
    for name in ("neck", "size", "rate", "ring360"):
        out.append(Case(f"experiment {name} of a robot", ["experiment", name, "--spec", NECK3, "-o", "{tmp}/s"],
                        where="joints (neck_pitch, neck_roll, neck_yaw)"))
    out += [Case("calibrate a robot", ["calibrate", NECK3, "-o", "{tmp}/c"], where="give --joint NAME"),
            Case("tune a robot", ["tune", NECK3, "-o", "{tmp}/t"], where="neck_pitch, neck_roll, neck_yaw"),
            Case("neck3 of one ring", ["experiment", "neck3", "--spec", str(PAPER_SPEC), "-o", "{tmp}/s"],
                 where="studies a spec with joints")]
    for argv in (["calibrate", "--repetitions", "1"], ["run", "--protocol", "drift"], ["live"],
                 ["run", "--velocity", "{tmp}/v.csv"]):
        out.append(Case(f"chip {' '.join(argv)} of three rings", [argv[0], "--placement", "{tmp}/p.json", *argv[1:]],
                        {"p.json": neck3_placement, "v.csv": "time [s],velocity [deg/s]\n0,0\n"},
                        where="this placement has 3 rings"))
    big = open(NECK3).read().replace("neurons: 120            # paper: N = 120 per ring", "neurons: 4000")
    out += [Case("robot over the memory limit", ["--max-memory-gb", "2", "compile", "{tmp}/big.yaml", "-o", "{tmp}/o"],
                 {"big.yaml": big}, where="weight matrices of 3 rings"),
            Case("trajectory over the time limit", ["--max-hours", "0.0001", "trajectory", "limited", "--duration",
                                                    "2000", "-o", "{tmp}/t"], where="2000 s trajectory"),
            Case("trajectory over the memory limit", ["trajectory", "wide", "--duration", "1e5", "-o", "{tmp}/t"],
                 where="GiB of memory")]
    for name in ("numpy", "brian2", "os", "json", "__main__", "requirements"):
        out.append(Case(f"module named {name}", ["compile", "{tmp}/s.yaml", "-o", "{tmp}/o"],
                        {"s.yaml": PAPER.replace("name: paper_ring120", f"name: {name}")}, where="s.yaml: name:"))
    merge = ("format: ringc.spec\nversion: 1\nname: m\nx-l: &l\n  attenuation: {ramp_width: 5 deg, zero_inside: 0 deg}\n"
             "joints:\n  - name: a\n    joint_limits:\n      <<: *l\n      lower: -40 deg\n      upper: 2000 deg\n")
    out += [Case("merge key, a bad value", ["check", "{tmp}/m.yaml"], {"m.yaml": merge}, where="m.yaml:11:"),
            Case("merge key of a scalar", ["check", "{tmp}/m.yaml"],
                 {"m.yaml": "name: m\nx-a: &a 5\nring:\n  <<: *a\n"}, where="m.yaml:2:")]
    for address in ("tcp://127.0.0.1:\u00b2", "tcp://127.0.0.1:1/x:2", "tcp://127.0.0.1:" + "9" * 40,
                    "tcp://127.0.0.1:0", "tcp://127.0.0.1:99999", "http://x:80"):
        out.append(Case(f"scheduler {address[:24]}", ["experiment", "neck", "--scheduler", address, "-o", "{tmp}/s"],
                        where="tcp://HOST:PORT"))
    good = {"experiment": "ring360", "spec": "s", "trials": 2, "seeds": [0, 1], "duration_s": 1.0,
            "mae_deg": {"mean": 1.0, "sd": 0.5, "n": 2}}
    forged = {"NaN": json.dumps(good).replace("1.0,", "NaN,", 1), "n -5": json.dumps(good).replace('"n": 2', '"n": -5'),
              "mean text": json.dumps(good).replace('"mean": 1.0', '"mean": "x"'),
              "missing keys": '{"experiment": "ring360"}', "truncated": json.dumps(good)[:40],
              "another experiment": json.dumps({**good, "experiment": "neck"}), "deep": "[" * 100000 + "]" * 100000}
    out += [Case(f"report {label}", ["report", "{tmp}"], {"ring360.json": text}, where="ring360.json")
            for label, text in forged.items()]
    out += [Case("report not utf-8", ["report", "{tmp}"], {"ring360.json": b"\xff\xfe{}"}, where="ring360.json"),
            Case("init into json", ["init", "mine", "-o", "{tmp}/mine.json"], where="mine.json"),
            Case("output with a newline", ["compile", str(PAPER_SPEC), "-o", "{tmp}/out\n"], where="control characters"),
            Case("calibrate a placement with --velocity-map", ["calibrate", "--placement", "{tmp}/p.json",
                                                              "--velocity-map"], {"p.json": ring40_placement},
                 where="--velocity-map"),
            Case("calibrate brian2 with --repetitions", ["calibrate", str(PAPER_SPEC), "--repetitions", "2", "-o",
                                                        "{tmp}/c"], where="--repetitions"),
            Case("calibrate without velocity coupling", ["calibrate", "{tmp}/s.yaml", "-o", "{tmp}/c"],
                 {"s.yaml": PAPER.replace("g_sin: 0.13", "g_sin: 0")}, where="g_sin is 0"),
            Case("decode another placement", ["decode", "--placement", "{tmp}/p.json", "--events", "{tmp}/r.csv", "-o",
                                              "{tmp}/d"], {"p.json": ring40_placement,
                                                           "r.csv": "chip_id,core_id,neuron_id,timestamp\n3,3,200,5\n"},
                 where="r.csv:2:"),
            Case("decode out of order", ["decode", "--placement", "{tmp}/p.json", "--events", "{tmp}/r.csv", "-o",
                                         "{tmp}/d"], {"p.json": ring40_placement,
                                                      "r.csv": "chip_id,core_id,neuron_id,timestamp\n0,0,1,9\n0,0,1,5\n"},
                 where="r.csv:3:"),
            Case("decode a broken npz", ["decode", "--placement", "{tmp}/p.json", "--events", "{tmp}/r.npz", "-o",
                                         "{tmp}/d"], {"p.json": ring40_placement, "r.npz": b"PK\x03\x04 no"},
                 where="r.npz"),
            Case("biases unknown name", ["import-biases", "{tmp}/b.txt", "-o", "{tmp}/o.yaml"],
                 {"b.txt": "C0c0:(IF_DC_Q,2,10)\n"}, where="b.txt:1:"),
            Case("biases out of range", ["import-biases", "{tmp}/b.txt", "-o", "{tmp}/o.yaml"],
                 {"b.txt": "C0c0:(IF_DC_P,9,10)\n"}, where="b.txt:1:"),
            Case("biases twice", ["import-biases", "{tmp}/b.txt", "-o", "{tmp}/o.yaml"],
                 {"b.txt": "C0c0:(IF_DC_P,2,10)\nC0c0:(IF_DC_P,3,10)\n"}, where="b.txt:2:"),
            Case("biases json wrong types", ["import-biases", "{tmp}/b.json", "-o", "{tmp}/o.yaml"],
                 {"b.json": '{"parameters": [{"chip": 0, "core": "0", "parameter_name": "IF_DC_P", '
                            '"coarse_value": 1, "fine_value": 2}]}'}, where="b.json")]
    return out


def test_every_newer_path_refuses_hostile_input_clearly(neck3_placement, ring40_placement, tmp_path, capsys):
    failures = run_corpus("newer-path corpus", cases(neck3_placement, ring40_placement), tmp_path, capsys)
    assert not failures, "\n".join(failures)
