"""A corpus of hostile inputs, one per category of the hardening issue, each through the CLI.

For every case: the exit code is 2 (bad input) or 1 (a design that does not fit),
stderr names where the problem is, no traceback and no "internal error" (the guard's
exit 3), and nothing was written into the output folder. `python -m pytest -s
tests/cli/test_bad_input_corpus.py -k every` prints the counts (tried / clear / traceback / hang / accepted)."""
from __future__ import annotations

import copy
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from helpers import PAPER_SPEC, RING40_SPEC, ROOT

SPEC = yaml.safe_load(PAPER_SPEC.read_text())
BOARD_TEXT = (ROOT / "targets" / "dynapse1.yaml").read_text()


@dataclass
class Case:
    name: str
    argv: list[str]                              # {tmp} is replaced by the case's folder
    files: dict[str, str | bytes] = field(default_factory=dict)
    where: str | tuple[str, ...] = ""            # a fragment the message must contain (any of a tuple)
    codes: tuple[int, ...] = (2,)


# --- spec fields x {nan, inf, huge, negative, zero, bool, wrong unit} ----------------------------
# field path -> (kind, negative is invalid, zero is invalid); kind: a quantity's unit or "number"/"int"
FIELDS = {
    "ring.neurons": ("int", True, True),
    "ring.neuron.tau_m": ("s", True, True), "ring.neuron.tau_syn": ("s", True, True),
    "ring.neuron.refractory": ("s", True, False), "ring.neuron.threshold": ("number", False, False),
    "ring.neuron.drive": ("number", False, False), "ring.neuron.noise_sigma": ("number", True, False),
    "kernel.g_inh": ("number", False, False), "kernel.g_cos": ("number", False, False),
    "kernel.g_sin": ("number", False, False), "kernel.charge_per_spike": ("s", True, True),
    "cue.angle": ("deg", False, False), "cue.start": ("s", True, False), "cue.duration": ("s", True, True),
    "cue.amplitude": ("number", True, True), "cue.width": ("deg", True, True),
    "readout.pva_window": ("s", True, True), "readout.step": ("s", True, True),
    "simulation.dt": ("s", True, True), "simulation.duration": ("s", True, True),
    "simulation.seed": ("int", True, False),
    "targets.dynapse1.velocity.weight": ("number", True, True),
    "targets.dynapse1.cue.peak_rate": ("Hz", True, True),
    "ring.neuron.reset": ("number", False, False),
    "targets.dynapse1.populations": ("int", True, True),
    "targets.dynapse1.neurons_per_population": ("int", True, True),
    "targets.dynapse1.velocity.max_connections": ("int", True, False),
    "targets.dynapse1.cue.cam_slots": ("int", True, False),
    "targets.dynapse1.cue.duration": ("s", True, True),
}
WRONG_UNIT = {"s": "10 deg", "deg": "10 ms", "Hz": "10 s", "number": "10 ms", "int": "10 ms"}


def _values(kind: str, negative_bad: bool, zero_bad: bool) -> dict[str, object]:
    unit = "" if kind in ("number", "int") else f" {kind}"
    out = {"nan": ".nan" if not unit else f"nan{unit}", "inf": ".inf" if not unit else f"1e400{unit}",
           "huge": f"1e300{unit}" if unit else 1e300, "bool": True, "wrong unit": WRONG_UNIT[kind]}
    if kind == "int":
        out["huge"] = 10**30
    if negative_bad:
        out["negative"] = f"-1{unit}" if unit else -1
    if zero_bad:
        out["zero"] = f"0{unit}" if unit else 0
    return out


def _set(data: dict, dotted: str, value) -> dict:
    data = copy.deepcopy(data)
    node = data
    *parents, last = dotted.split(".")
    for part in parents:
        node = node.setdefault(part, {})
    node[last] = value
    return data


def spec_cases() -> list[Case]:
    cases = []
    for dotted, flags in FIELDS.items():
        for label, value in _values(*flags).items():
            text = yaml.safe_dump(_set(SPEC, dotted, value), sort_keys=False)
            if isinstance(value, str) and value.startswith("."):      # YAML's own nan/inf, unquoted
                text = text.replace(f"'{value}'", value)
            cases.append(Case(f"spec {dotted} {label}", ["check", "{tmp}/spec.yaml"], {"spec.yaml": text},
                              where="spec.yaml:"))
    return cases


# --- YAML and file-kind attacks -------------------------------------------------------------------
def yaml_cases() -> list[Case]:
    laughs = ["name: b", "a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    laughs += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    return [
        Case("yaml billion laughs", ["check", "{tmp}/s.yaml"], {"s.yaml": "\n".join(laughs) + "\n"}, "s.yaml"),
        Case("yaml recursive alias", ["check", "{tmp}/s.yaml"], {"s.yaml": "name: r\nring: &r\n  x: *r\n"}, "s.yaml"),
        Case("yaml deep nesting", ["check", "{tmp}/s.yaml"], {"s.yaml": "name: d\nx: " + "[" * 5000 + "]" * 5000}, "s.yaml"),
        Case("yaml 40 levels", ["check", "{tmp}/s.yaml"], {"s.yaml": "name: d\nx: " + "[" * 40 + "]" * 40}, "s.yaml"),
        Case("yaml too large", ["check", "{tmp}/s.yaml"], {"s.yaml": "name: big\n" + "#" * (5 * 2**20)}, "s.yaml"),
        Case("yaml not utf-8", ["check", "{tmp}/s.yaml"], {"s.yaml": b"name: \xff\xfe\n"}, "s.yaml"),
        Case("yaml empty", ["check", "{tmp}/s.yaml"], {"s.yaml": ""}, "s.yaml"),
        Case("yaml a list", ["check", "{tmp}/s.yaml"], {"s.yaml": "- 1\n- 2\n"}, "s.yaml"),
        Case("yaml broken", ["check", "{tmp}/s.yaml"], {"s.yaml": "name: [\n"}, "s.yaml"),
        Case("spec a folder", ["check", "{tmp}"], {}, "folder"),
        Case("spec /dev/zero", ["check", "/dev/zero"], {}, "/dev/zero"),
        Case("spec missing", ["check", "{tmp}/nope.yaml"], {}, "nope.yaml"),
        Case("spec unknown unit", ["check", "{tmp}/s.yaml"], {"s.yaml": "name: u\ncue:\n  duration: 10 mV\n"}, "voltage"),
        Case("spec unknown key", ["check", "{tmp}/s.yaml"], {"s.yaml": "name: u\nrnig: {}\n"}, "did you mean"),
        Case("spec bad name", ["check", "{tmp}/s.yaml"], {"s.yaml": "name: 3rings\n"}, "s.yaml:1"),
        Case("spec velocity nan", ["check", "{tmp}/s.yaml"],
             {"s.yaml": "name: v\nvelocity:\n  kind: constant\n  value: nan rad/s\n"}, "s.yaml:4"),
        Case("spec velocity huge", ["check", "{tmp}/s.yaml"],
             {"s.yaml": "name: v\nvelocity:\n  kind: constant\n  value: 1e300 rad/s\n"}, "s.yaml:4"),
        Case("spec velocity bool", ["check", "{tmp}/s.yaml"],
             {"s.yaml": "name: v\nvelocity:\n  kind: constant\n  value: true\n"}, "s.yaml:4"),
        Case("spec velocity list inf", ["check", "{tmp}/s.yaml"],
             {"s.yaml": "name: v\nvelocity:\n  kind: list\n  step: 1 s\n  values: [1 rad/s, 1e400 rad/s]\n"}, "s.yaml:5"),
        Case("spec velocity csv missing", ["check", "{tmp}/s.yaml"],
             {"s.yaml": "name: v\nvelocity:\n  kind: csv\n  file: nope.csv\n"}, "s.yaml:4"),
        Case("spec limits swapped", ["check", "{tmp}/s.yaml"],
             {"s.yaml": "name: v\njoint_limits:\n  lower: 50 deg\n  upper: -50 deg\n"}, "swap"),
        Case("spec is a placement (run)", ["run", "{tmp}/p.json", "-o", "{tmp}/out"], {}, "p.json:1:12: format: "
             "expected a spec (format ringc.spec), got a DYNAP-SE1 placement"),
        Case("spec is a placement (calibrate)", ["calibrate", "{tmp}/p.json", "-o", "{tmp}/out"], {}, "--placement FILE"),
        Case("run a spec and a placement", ["run", str(RING40_SPEC), "--placement", "{tmp}/p.json", "--duration", "1",
                                             "-o", "{tmp}/out"], {}, "not both"),
        Case("probe a spec and a placement", ["probe", str(RING40_SPEC), "--placement", "{tmp}/p.json", "-o",
                                              "{tmp}/out"], {}, "not both"),
        Case("run a placement without a velocity", ["run", "--placement", "{tmp}/p.json", "--duration", "1", "-o",
                                                    "{tmp}/out"], {}, "--velocity FILE (`ringc trajectory"),
        Case("check a placement on another target", ["check", "{tmp}/p.json", "--target", "brian2"], {},
             "drop --target"),
        Case("spec is a board file", ["compile", "{tmp}/board.yaml", "-o", "{tmp}/out"], {"board.yaml": BOARD_TEXT},
             "give it as `--target FILE`"),
    ]


# --- CSVs -----------------------------------------------------------------------------------------
CSV_BAD = {
    "nan value": "time [s],velocity [deg/s]\n0,nan\n", "inf value": "time [s],velocity [deg/s]\n0,inf\n",
    "huge value": "time [s],velocity [deg/s]\n0,1e300\n", "nan time": "time [s],velocity [deg/s]\nnan,1\n",
    "huge time": "time [s],velocity [deg/s]\n1e300,1\n", "extra cell": "time [s],velocity [deg/s]\n0,1,2\n",
    "duplicate column": "time [s],velocity [deg/s],velocity [deg/s]\n0,1,2\n",
    "time back": "time [s],velocity [deg/s]\n0,1\n0.5,1\n0.2,1\n", "negative time": "time [s],velocity [deg/s]\n-1,1\n",
    "missing cell": "time [s],velocity [deg/s]\n0\n", "text cell": "time [s],velocity [deg/s]\n0,fast\n",
    "wrong unit": "time [s],velocity [m/s]\n0,1\n", "no header units": "time,velocity\n0,1\n",
    "only header": "time [s],velocity [deg/s]\n", "empty": "", "after the run": "time [s],velocity [deg/s]\n5,1\n",
}


def csv_cases() -> list[Case]:
    return [Case(f"csv {label}", ["run", str(PAPER_SPEC), "--velocity", "{tmp}/v.csv", "--duration", "0.2",
                                  "-o", "{tmp}/out"], {"v.csv": text}, "v.csv")
            for label, text in CSV_BAD.items()]


# --- placement.json -------------------------------------------------------------------------------
def _placement_mutations(base: dict) -> dict[str, dict | str]:
    def mutate(fn):
        data = copy.deepcopy(base)
        fn(data)
        return data

    def shared_slot(d):
        d["velocity"]["connections"][1]["cam_slot"] = d["velocity"]["connections"][0]["cam_slot"]
        d["velocity"]["connections"][1]["neuron"] = d["velocity"]["connections"][0]["neuron"]
        d["velocity"]["connections"][1]["direction"] = d["velocity"]["connections"][0]["direction"]

    return {
        "chip as text": mutate(lambda d: d["neurons"][0].__setitem__("chip", "0")),
        "ring without name": mutate(lambda d: d["rings"][0].pop("name")),
        "cam removed": mutate(lambda d: d["neurons"][3].pop("cam")),
        "velocity slot 999": mutate(lambda d: d["velocity"]["connections"][0].__setitem__("cam_slot", 999)),
        "neuron out of range": mutate(lambda d: d["neurons"][0].__setitem__("neuron", 9999)),
        "post out of range": mutate(lambda d: d["connections"][0].__setitem__("post", [0, 0, 9999])),
        "shared velocity slot": mutate(shared_slot),
        "nan angle": json.dumps(base).replace('"cue_angle_deg": 90.0', '"cue_angle_deg": NaN'),
        "infinity": json.dumps(base).replace('"unit_weight": ', '"unit_weight": Infinity, "x": '),
        "truncated": json.dumps(base)[:5000],
        "not an object": "[1, 2]",
    }


def placement_cases(placement: dict) -> list[Case]:
    cases = []
    for label, data in _placement_mutations(placement).items():
        text = data if isinstance(data, str) else json.dumps(data)
        cases.append(Case(f"placement {label} check", ["check", "{tmp}/p.json"], {"p.json": text},
                          ("p.json", " error: "), (1, 2)))     # a located parse error, or the DRC report's rule
        cases.append(Case(f"placement {label} run", ["run", "--target", "dynapse1", "--placement", "{tmp}/p.json",
                                                      "--protocol", "translation", "-o", "{tmp}/out"],
                          {"p.json": text}, ("p.json", "fails the design-rule check"), (1, 2)))
    return cases


# --- board files ----------------------------------------------------------------------------------
BOARD_EDITS = {
    "duplicate synapse code": ("GABA_A: 1", "GABA_A: 0"), "synapse code 7": ("GABA_A: 1", "GABA_A: 7"),
    "reserved sram 9": ("reserved_sram: [0]", "reserved_sram: [9]"),
    "reserved sram -1": ("reserved_sram: [0]", "reserved_sram: [-1]"),
    "isi 65535": ("isi_max_ticks: 65534", "isi_max_ticks: 65535"),
    "events 32767": ("max_stimulus_events: 32766", "max_stimulus_events: 32767"),
    "inf layout": ("kappa: 0.705", "kappa: .inf"),
    "mismatch cv 1.5": ("  synapse_weight: 0.2 ", "  synapse_weight: 1.5 "),
    "mismatch unknown family": ("  nmda_gate: 0.2 ", "  nmda_gates: 0.2 "),
    "bias factor 0": ("  IF_RFR_N: 1.0e-2", "  IF_RFR_N: 0"),
    "bias factor unknown bias": ("  IF_RFR_N: 1.0e-2", "  IF_RFR: 1.0e-2"),
    "old mismatch_cv key": ("mismatch:\n", "mismatch_cv: 0.2\nmismatch:\n"),
    "synapse model unknown": ("pulse_width_s: 1.0e-3", "synapse_model: exact\n  pulse_width_s: 1.0e-3"),
}


def board_cases() -> list[Case]:
    cases = []
    for label, (old, new) in BOARD_EDITS.items():
        assert old in BOARD_TEXT, old
        cases.append(Case(f"board {label}", ["check", str(RING40_SPEC), "--target", "{tmp}/board.yaml"],
                          {"board.yaml": BOARD_TEXT.replace(old, new, 1)}, "board.yaml"))
    coarse = next(line for line in BOARD_TEXT.splitlines() if line.startswith("coarse_max_current_A"))
    for label, values in {"negative coarse": "[-1.5e-11, 1.05e-10, 8.2e-10, 6.5e-9, 5e-8, 4e-7, 3.2e-6, 2.4e-5]",
                          "decreasing coarse": "[1.5e-11, 1.05e-12, 8.2e-10, 6.5e-9, 5e-8, 4e-7, 3.2e-6, 2.4e-5]",
                          "inf coarse": "[1.5e-11, 1.05e-10, 8.2e-10, 6.5e-9, 5e-8, 4e-7, 3.2e-6, .inf]"}.items():
        cases.append(Case(f"board {label}", ["check", str(RING40_SPEC), "--target", "{tmp}/board.yaml"],
                          {"board.yaml": BOARD_TEXT.replace(coarse, f"coarse_max_current_A: {values}")}, "board.yaml"))
    return cases


# --- command-line arguments and output paths ------------------------------------------------------
def cli_cases() -> list[Case]:
    run = ["run", str(PAPER_SPEC)]
    cases = [Case(f"cli run --duration {v}", run + ["--duration", v], where="--duration") for v in ("-1", "nan", "inf", "0")]
    cases += [Case("cli chip --mismatch-seed -1", ["run", str(RING40_SPEC), "--target", "dynapse1",
                                                    "--mismatch-seed", "-1"], where="--mismatch-seed"),
              Case("cli chip --seed", ["run", str(RING40_SPEC), "--target", "dynapse1", "--seed", "3"],
                   where="--mismatch-seed")]
    cases += [Case(f"cli experiment --trials {v}", ["experiment", "neck", "--trials", v, "-o", "{tmp}/out"],
                   where="--trials") for v in ("0", "-2", "1e6")]
    cases += [Case(f"cli experiment --workers {v}", ["experiment", "neck", "--workers", v, "-o", "{tmp}/out"],
                   where="--workers") for v in ("-1", "0")]
    cases += [Case("cli experiment --duration -1", ["experiment", "neck", "--duration", "-1", "-o", "{tmp}/out"],
                   where="--duration")]
    cases += [Case(f"cli calibrate --repetitions {v}", ["calibrate", "--placement", "{tmp}/p.json", "--repetitions", v],
                   where="--repetitions") for v in ("0", "-3", "1e6")]
    cases += [Case("cli tune --budget 0", ["tune", str(RING40_SPEC), "--budget", "0"], where="--budget")]
    cases += [Case(f"cli probe --dc {v}", ["probe", str(RING40_SPEC), "--dc", v, "-o", "{tmp}/out"], where="--dc")
              for v in ("8,10", "1,256", "a,b", "3")]
    cases += [Case(f"cli probe --duration {v}", ["probe", str(RING40_SPEC), "--duration", v, "-o", "{tmp}/out"],
                   where="--duration") for v in ("0.1", "nan")]
    cases += [Case("cli probe no spec", ["probe", "-o", "{tmp}/out"], where="--placement")]
    cases += [Case("cost neurons 100000", ["check", "{tmp}/s.yaml", "--target", "dynapse1"],
                   {"s.yaml": "name: big\nring:\n  neurons: 100000\n"}, "GiB"),
              Case("cost 1024 x 256 mapping", ["check", "{tmp}/s.yaml", "--target", "dynapse1"],
                   {"s.yaml": "name: big\ntargets:\n  dynapse1:\n    populations: 1024\n    neurons_per_population: 256\n"},
                   "GiB"),
              Case("cost duration 1e6 s", ["run", "{tmp}/s.yaml", "-o", "{tmp}/out"],
                   {"s.yaml": "name: long\nsimulation:\n  duration: 1000000 s\n"}, "--max-hours"),
              Case("cost trials", ["experiment", "neck", "--trials", "100000", "-o", "{tmp}/out"], {}, "--max-hours")]
    cases += [Case("output is a file", ["compile", str(PAPER_SPEC), "-o", "{tmp}/f"], {"f": "x"}, "it is a file"),
              Case("output under a file", ["compile", str(PAPER_SPEC), "-o", "{tmp}/f/sub"], {"f": "x"}, "is a file")]
    return cases


@pytest.fixture(scope="module")
def placement(tmp_path_factory):
    from ringc import compile_loaded
    from ringc.spec import load_spec

    return compile_loaded(load_spec(RING40_SPEC), RING40_SPEC, "dynapse1").placement.document


def _files_under(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def run_case(case: Case, folder: Path, capsys) -> dict:
    from ringc.cli import main

    folder.mkdir(parents=True, exist_ok=True)
    for name, content in case.files.items():
        (folder / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    before = _files_under(folder)
    argv = [a.replace("{tmp}", str(folder)) for a in case.argv]
    start = time.monotonic()
    try:
        code = main(argv)
    except SystemExit as exc:            # argparse
        code = exc.code
    elapsed = time.monotonic() - start
    captured = capsys.readouterr()
    err = captured.err + captured.out       # a design that does not fit is reported on stdout (exit 1)
    return {"code": code, "err": err, "elapsed_s": elapsed, "new_files": _files_under(folder) - before}


def verdict(case: Case, outcome: dict) -> str:
    if "Traceback" in outcome["err"] or "internal error" in outcome["err"] or outcome["code"] == 3:
        return "traceback"
    if outcome["elapsed_s"] > 20:
        return "hang"
    if outcome["code"] not in case.codes or outcome["new_files"]:
        return "accepted"
    where = case.where if isinstance(case.where, tuple) else (case.where or "error",)
    return "clear" if any(w in outcome["err"] for w in where) else "unlocated"


def all_cases(placement) -> list[Case]:
    return spec_cases() + yaml_cases() + csv_cases() + placement_cases(placement) + board_cases() + cli_cases()


def run_corpus(label: str, cases: list[Case], tmp_path: Path, capsys) -> list[str]:
    """Every case in its own folder; prints the counts per verdict; returns the failures."""
    counts, failures = {}, []
    for i, case in enumerate(cases):
        outcome = run_case(case, tmp_path / f"case{i}", capsys)
        result = verdict(case, outcome)
        counts[result] = counts.get(result, 0) + 1
        if result != "clear":
            failures.append(f"{case.name}: {result}: exit {outcome['code']}, new {sorted(outcome['new_files'])}, "
                            f"{outcome['err'].strip()[-300:]}")
    print(f"\n{label}: tried {len(cases)}, " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return failures


@pytest.mark.long
def test_every_bad_input_is_a_clear_located_error_and_writes_nothing(placement, tmp_path, capsys):
    cases = all_cases(placement)
    (tmp_path / "p.json").write_text(json.dumps(placement))
    for case in cases:
        if "{tmp}/p.json" in case.argv and "p.json" not in case.files:
            case.files["p.json"] = json.dumps(placement)
    failures = run_corpus("corpus", cases, tmp_path, capsys)
    assert not failures, "\n".join(failures)
    assert len(cases) >= 250


def test_a_yaml_bomb_is_refused_in_under_a_second(tmp_path, capsys):
    case = yaml_cases()[0]
    outcome = run_case(case, tmp_path, capsys)
    assert outcome["code"] == 2 and outcome["elapsed_s"] < 1.0, outcome


def test_a_fifo_as_spec_is_refused_without_blocking(tmp_path, capsys):
    fifo = tmp_path / "spec.yaml"
    os.mkfifo(fifo)
    outcome = run_case(Case("fifo", ["check", str(fifo)]), tmp_path / "x", capsys)
    assert outcome["code"] == 2 and "not a regular file" in outcome["err"]


def test_a_read_only_output_folder_is_refused_before_any_work(tmp_path, capsys, monkeypatch):
    """Root ignores permissions, so the read-only folder is simulated: os.access says no."""
    import ringc.fileio

    real = os.access
    monkeypatch.setattr(ringc.fileio.os, "access", lambda p, mode: False if str(p).startswith(str(tmp_path))
                        else real(p, mode))
    outcome = run_case(Case("ro", ["compile", str(PAPER_SPEC), "-o", str(tmp_path / "out")]), tmp_path, capsys)
    assert outcome["code"] == 2 and "not writable" in outcome["err"] and not outcome["new_files"]



def test_a_million_element_list_and_a_ten_million_row_csv_are_refused_in_seconds(tmp_path, capsys):
    """Counted before parsing: composing a 10^6-value YAML list took 42 s, parsing a 10^7-row CSV
    63 s, before either was refused (issue 20)."""
    spec = tmp_path / "long.yaml"
    spec.write_text("format: ringc.spec\nversion: 1\nname: long\nvelocity:\n  kind: list\n  step: 1 ms\n  values: ["
                    + ", ".join(["0"] * 10**6) + "]\n")
    outcome = run_case(Case("long list", ["check", str(spec)]), tmp_path / "a", capsys)
    assert outcome["code"] == 2 and "long.yaml:7: expected at most 200000 values" in outcome["err"], outcome
    assert outcome["elapsed_s"] < 5.0, outcome
    rows = tmp_path / "rows.csv"
    rows.write_text("time [s],velocity [deg/s]\n" + "".join(f"{k},0\n" for k in range(10**7 // 8)) * 8)
    outcome = run_case(Case("long csv", ["run", str(PAPER_SPEC), "--velocity", str(rows)]), tmp_path / "b", capsys)
    assert outcome["code"] == 2 and "rows.csv:1000002: expected at most 1000000 data rows" in outcome["err"], outcome
    assert outcome["elapsed_s"] < 5.0, outcome
