"""`ringc decode` knows what was recorded (issue 33, findings 5, 11, 14 and 16): the protocol and
duration come from the recording's metadata (or --protocol), --compare emulates the same run after
the design-rule check, and no number printed is one the recording does not support (rates over
events outside the window, a unit misread, another placement's ids, a corrupt far timestamp, nan
speeds of a dead bump)."""
from __future__ import annotations

import io
import json
import math
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from helpers import RING40_SPEC, SPECS

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments import board_decode, recording_file
from ringc.backends.dynapse1.experiments.protocols import ChipSession
from ringc.cli import main
from ringc.spec import load_spec

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "cli"))
from test_bad_input_corpus import Case, run_corpus  # noqa: E402

RECORDED_S = 3.0
HEADER = "chip_id [index],core_id [index],neuron_id [index],timestamp [us]\n"


@pytest.fixture(scope="module")
def placement():
    return compile_placement(load_spec(RING40_SPEC), load_board()).placement


@pytest.fixture(scope="module")
def run(placement):
    """3 s of the emulated chip: a cue at population 0 for 1 s, then k = 2 from 1.5 s (a tracking-like
    run, short enough to emulate again in --compare)."""
    return ChipSession(placement, 1).run(RECORDED_S, 0, k_steps=[(1.5, 2)])[0]


def _decode(folder: Path, placement, events_name: str, *extra, placement_path: Path | None = None) -> list[str]:
    path = placement_path or placement.write(folder / "placement.json")
    return ["decode", "--placement", str(path), "--events", str(folder / events_name), "-o", str(folder / "out"),
            "--no-plot", *extra]


def _meta(placement, protocol: str, **fields) -> dict:
    base = {"duration_s": RECORDED_S, "k_steps": [(1.5, 2)], "mismatch_seed": 1}
    return recording_file.recording_metadata(protocol, placement=placement, **{**base, **fields})


def _decoded_json(folder: Path) -> dict:
    return json.loads((folder / "out" / "decoded.json").read_text())


# --- 1. the recording's metadata -------------------------------------------------------------------

def test_metadata_round_trips_through_csv_and_npz_and_a_csv_without_it_still_reads(placement, run, tmp_path):
    meta = _meta(placement, "tracking", trajectory_start_s=1.0)
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, meta)
    np.savez(tmp_path / "rec.npz", events=run.events, metadata=np.array(json.dumps(meta)))
    recording_file.write_events_csv(tmp_path / "old.csv", run.events)
    assert (tmp_path / "rec.csv").read_text().startswith("# ringc-recording: {")
    for name in ("rec.csv", "rec.npz"):
        recording = recording_file.read_recording(tmp_path / name)
        assert recording.metadata == json.loads(json.dumps(meta)) and np.array_equal(recording.events, run.events)
    old = recording_file.read_recording(tmp_path / "old.csv")
    assert old.metadata is None and np.array_equal(old.events, run.events)


# --- 2. the protocol decoded is the one recorded -----------------------------------------------------

def test_a_tracking_recording_reports_no_translation_phases(placement, run, tmp_path, capsys):
    """It reported a translation's "baseline -41.8 deg/s" for a tracking recording."""
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(placement, "tracking"))
    assert main(_decode(tmp_path, placement, "rec.csv")) == 0
    out = capsys.readouterr().out
    assert "protocol tracking (from the recording's metadata)" in out and "baseline" not in out, out
    assert _decoded_json(tmp_path)["rings"]["dynapse1_ring40"]["speed_deg_s"] == {}


def test_a_protocol_that_differs_from_the_recorded_one_is_refused_naming_both(placement, run, tmp_path, capsys):
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(placement, "tracking"))
    assert main(_decode(tmp_path, placement, "rec.csv", "--protocol", "translation")) == 2
    err = capsys.readouterr().err
    assert "rec.csv:1:" in err and "--protocol translation" in err and "a tracking run" in err, err
    assert not (tmp_path / "out").exists()


def test_without_metadata_or_protocol_decode_says_so_and_reports_no_speeds(placement, run, tmp_path, capsys):
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events)
    assert main(_decode(tmp_path, placement, "rec.csv")) == 0
    out = capsys.readouterr().out
    assert "protocol unknown" in out and "speeds" not in out.replace("no speeds", ""), out
    assert main(_decode(tmp_path, placement, "rec.csv", "--protocol", "translation")) == 0
    assert "protocol translation (--protocol)" in capsys.readouterr().out


def test_compare_emulates_the_recordings_protocol_k_and_duration(placement, run, tmp_path, capsys):
    """It emulated a 12 s translation beside a 6 s tracking recording without a word."""
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(placement, "tracking"))
    assert main(_decode(tmp_path, placement, "rec.csv", "--compare", "--mismatch-seed", "1")) == 0
    err = capsys.readouterr().err
    assert "tracking protocol for 3 s" in err and "2 at 1.5 s" in err, err
    emulated = _decoded_json(tmp_path)["emulator"]
    again = board_decode.emulated_recording(placement, 1, RECORDED_S, [(1.5, 2)])
    assert emulated["duration_s"] == RECORDED_S and emulated["events"] == len(again) == emulated["events_decoded"]


def test_compare_of_an_emulator_recording_replays_its_cue_k_and_chip_and_reproduces_it(placement, run, tmp_path,
                                                                                       capsys):
    """With the cue, k(t) and chip in the metadata, the emulator beside the recording is the same run."""
    cue_deg = float(placement.ring()["population_angle_deg"][0])
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(placement, "tracking", cue_s=1.0,
                                                                          cue_angle_deg=cue_deg))
    assert main(_decode(tmp_path, placement, "rec.csv", "--compare")) == 0
    captured = capsys.readouterr()
    assert "mismatch seed 1 (the emulated chip the recording was made on" in captured.out
    assert f"its 1 s cue at {cue_deg:g} deg" in captured.err, captured.err
    decoded = _decoded_json(tmp_path)
    assert decoded["emulator"]["rings"] == decoded["rings"] and decoded["emulator"]["events"] == len(run.events)


@pytest.mark.parametrize("edit, words", [
    (lambda m: m.pop("k_steps"), "without its k(t)"),
    (lambda m: m.update(reanchor_s=1.0), "re-anchored every 1 s"),
    (None, "give --protocol"),
])
def test_compare_refuses_a_run_it_cannot_replay(placement, run, tmp_path, capsys, edit, words):
    meta = None
    if edit is not None:
        meta = _meta(placement, "tracking")
        edit(meta)
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, meta)
    assert main(_decode(tmp_path, placement, "rec.csv", "--compare")) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()


# --- 3. --compare: the design-rule check and the placement's chip ------------------------------------

def test_compare_refuses_a_placement_that_fails_the_design_rule_check_unless_unchecked(placement, run, tmp_path,
                                                                                        capsys):
    document = json.loads(placement.to_json())
    cam = document["neurons"][3]["cam"][0]
    cam["tag"] = (cam["tag"] + 7) % 1024              # one synapse moved to another sender: DRC110
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(document))
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(placement, "tracking"))
    assert main(_decode(tmp_path, placement, "rec.csv", "--compare", placement_path=broken)) == 1
    err = capsys.readouterr().err
    assert "fails the design-rule check" in err and "--unchecked" in err, err
    assert not (tmp_path / "out").exists()
    assert main(_decode(tmp_path, placement, "rec.csv", "--compare", "--unchecked", placement_path=broken)) == 0
    assert "design-rule errors (--unchecked)" in capsys.readouterr().err


def test_compare_emulates_the_chip_the_placement_was_measured_on(placement, run, tmp_path, capsys):
    measured = placement.with_measurement("calibration", 3).write(tmp_path / "measured.json")
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(placement, "tracking", mismatch_seed=3))
    assert main(_decode(tmp_path, placement, "rec.csv", "--compare", placement_path=measured)) == 0
    assert "emulated chip: mismatch seed 3 (the chip this placement's calibration" in capsys.readouterr().out


# --- 4. wrong numbers ------------------------------------------------------------------------------

def test_duration_counts_only_the_events_before_it(placement, run, tmp_path, capsys):
    """--duration 0.001 of 12 s of events printed a mean rate of 194150 Hz per neuron."""
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events)
    assert main(_decode(tmp_path, placement, "rec.csv", "--duration", "0.5")) == 0
    ring = _decoded_json(tmp_path)["rings"]["dynapse1_ring40"]
    before = run.events[run.events["t_us"] < 500_000]
    ring_neurons = sum(1 for r in placement.neurons if r.get("ring") == "dynapse1_ring40" and r.get("population")
                       is not None)
    assert ring["spikes"] == len(before)
    assert np.mean(ring["rate_per_population_hz"]) == pytest.approx(len(before) / ring_neurons / 0.5, rel=1e-9)
    assert main(_decode(tmp_path, placement, "rec.csv", "--duration", "0.001")) == 2
    assert "--duration: expected seconds from 0.05 (one PVA window)" in capsys.readouterr().err
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(placement, "tracking"))
    assert main(_decode(tmp_path, placement, "rec.csv", "--duration", "10")) == 2
    assert "--duration 10: the recording holds 3 s" in capsys.readouterr().err


def test_timestamps_in_ms_or_s_decode_as_in_us_and_another_unit_is_refused(placement, run, tmp_path, capsys):
    """A `timestamp [ms]` header was read as microseconds."""
    ids = np.stack([run.events["chip"], run.events["core"], run.events["neuron"]], axis=1)
    for unit, scale, form in (("ms", 1e3, "{:.3f}"), ("s", 1e6, "{:.6f}")):
        rows = "".join(f"{a},{b},{c},{form.format(t / scale)}\n" for (a, b, c), t in zip(ids.tolist(),
                                                                                          run.events["t_us"].tolist()))
        (tmp_path / f"rec_{unit}.csv").write_text(f"chip_id,core_id,neuron_id,timestamp [{unit}]\n" + rows)
        assert np.array_equal(recording_file.read_events(tmp_path / f"rec_{unit}.csv"), run.events), unit
    (tmp_path / "rec_min.csv").write_text("chip_id,core_id,neuron_id,timestamp [min]\n0,0,1,5\n")
    assert main(_decode(tmp_path, placement, "rec_min.csv")) == 2
    assert "rec_min.csv:1: timestamp [min]: expected the unit us, ms or s" in capsys.readouterr().err


def test_a_recording_of_another_placement_is_refused(placement, run, tmp_path, capsys):
    """A ring40 recording decoded against the ei_pool placement: their neuron ids overlap."""
    other = compile_placement(load_spec(SPECS / "dynapse1_ei_pool.yaml"), load_board()).placement
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(placement, "tracking"))
    assert main(_decode(tmp_path, other, "rec.csv")) == 2
    err = capsys.readouterr().err
    assert "rec.csv:1: metadata placement_rings" in err and "dynapse1_ring40" in err and "dynapse1_ei_pool" in err
    assert not (tmp_path / "out").exists()


def test_without_metadata_a_role_of_the_placement_that_never_fired_is_warned(placement, run, tmp_path, capsys):
    """The same recording without its metadata: the ids overlap, but the ei_pool placement's
    inhibitory pool never fired, which is said."""
    other = compile_placement(load_spec(SPECS / "dynapse1_ei_pool.yaml"), load_board()).placement
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events)
    assert main(_decode(tmp_path, other, "rec.csv")) == 0
    err = capsys.readouterr().err
    assert "has no metadata line" in err and "none of the placement's 4 inhibitory neurons fired" in err, err
    assert main(_decode(tmp_path, placement, "rec.csv")) == 0
    assert "warning" not in capsys.readouterr().err


def test_an_event_far_beyond_the_others_is_refused_naming_its_line(placement, run, tmp_path, capsys):
    """One event at 1e11 us wrote 23 MB of NaN windows."""
    text = HEADER + "0,0,1,5\n0,0,2,900\n0,0,3,100000000000\n"
    (tmp_path / "far.csv").write_text(text)
    recording_file.write_events_csv(tmp_path / "late.csv", np.concatenate([run.events, run.events[-1:]]),
                                  _meta(placement, "tracking"))
    lines = (tmp_path / "late.csv").read_text().splitlines()
    lines[-1] = lines[-1].rsplit(",", 1)[0] + ",9000000"
    (tmp_path / "late.csv").write_text("\n".join(lines) + "\n")
    for name, words in (("far.csv", "far.csv:4: expected events within 3600 s"),
                        ("late.csv", f"late.csv:{len(lines)}: expected events within the 3 s its metadata records")):
        assert main(_decode(tmp_path, placement, name)) == 2
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()


def test_an_npz_that_inflates_beyond_the_limit_is_refused_before_it_is_loaded(placement, tmp_path, capsys):
    """A 3 MB archive of zeros took 1.6 GB: the size limit was on the compressed file."""
    n = (MAX_UNCOMPRESSED_MIB + 8) * 2**20 // 8
    with zipfile.ZipFile(tmp_path / "bomb.npz", "w", zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
        with archive.open("timestamp.npy", "w", force_zip64=True) as member:
            header = io.BytesIO()
            np.lib.format.write_array_header_1_0(header, {"descr": "<i8", "fortran_order": False, "shape": (n,)})
            member.write(header.getvalue())
            chunk = bytes(8 * 2**20)
            for _ in range(n * 8 // len(chunk)):
                member.write(chunk)
    assert (tmp_path / "bomb.npz").stat().st_size < 10 * 2**20
    assert main(_decode(tmp_path, placement, "bomb.npz")) == 2
    assert f"bomb.npz: expected an .npz archive of events of at most {MAX_UNCOMPRESSED_MIB} MiB uncompressed" in \
        capsys.readouterr().err


MAX_UNCOMPRESSED_MIB = recording_file.MAX_NPZ_UNCOMPRESSED_BYTES // 2**20


def _bad_recordings() -> dict[str, tuple[str, str]]:
    """name -> (recording text, where the message must point)."""
    head = "chip_id,core_id,neuron_id,timestamp\n"
    meta = "# ringc-recording: "
    return {
        "negative timestamp": (head + "0,0,1,5\n0,0,1,-3\n", "r.csv:3: expected chip 0-15"),
        "timestamp going back": (head + "0,0,1,500\n0,0,2,400\n", "r.csv:3: expected events in time order"),
        "fractional us": (head + "0,0,1,5\n0,0,1,7.5\n", "r.csv:3: expected four integers"),
        "nan seconds": ("chip_id,core_id,neuron_id,timestamp [s]\n0,0,1,0.1\n0,0,1,nan\n", "r.csv:3: expected a "
                        "timestamp"),
        "fractional neuron in ms": ("chip_id,core_id,neuron_id,timestamp [ms]\n0,0,1.5,3\n", "r.csv:2: expected "
                                    "integer chip"),
        "comment line in the data": (head + "0,0,1,5\n# note\n", "r.csv:3: expected four integers"),
        "metadata not JSON": (meta + "{protocol: translation}\n" + head + "0,0,1,5\n", "r.csv:1:"),
        "metadata a list": (meta + "[1, 2]\n" + head + "0,0,1,5\n", "r.csv:1: metadata : expected a JSON object"),
        "metadata unknown protocol": (meta + '{"protocol": "spin"}\n' + head + "0,0,1,5\n",
                                      "r.csv:1: metadata protocol: expected one of"),
        "metadata duration NaN": (meta + '{"duration_s": NaN}\n' + head + "0,0,1,5\n", "r.csv"),
        "metadata duration 1e9": (meta + '{"duration_s": 1e9}\n' + head + "0,0,1,5\n", "r.csv:1: metadata duration_s"),
        "metadata duration as text": (meta + '{"duration_s": "12"}\n' + head + "0,0,1,5\n",
                                      "r.csv:1: metadata duration_s"),
        "metadata k as bool": (meta + '{"k": true}\n' + head + "0,0,1,5\n", "r.csv:1: metadata k:"),
        "metadata k_steps backwards": (meta + '{"duration_s": 3, "k_steps": [[2, 1], [1, 0]]}\n' + head + "0,0,1,5\n",
                                       "r.csv:1: metadata k_steps[1]"),
        "metadata seed negative": (meta + '{"mismatch_seed": -1}\n' + head + "0,0,1,5\n",
                                   "r.csv:1: metadata mismatch_seed"),
        "metadata run seed as text": (meta + '{"seed": "0"}\n' + head + "0,0,1,5\n", "r.csv:1: metadata seed"),
        "metadata source": (meta + '{"source": "simulator"}\n' + head + "0,0,1,5\n", "r.csv:1: metadata source"),
        "metadata nested": (meta + "[" * 20000 + "]" * 20000 + "\n" + head + "0,0,1,5\n", "r.csv:1:"),
        "metadata 5000 digits": (meta + '{"k": ' + "9" * 5000 + "}\n" + head + "0,0,1,5\n", "r.csv:1:"),
        "metadata line of 100 kB": (meta + '{"x": "' + "a" * 100_000 + '"}\n' + head + "0,0,1,5\n", "r.csv:1:"),
        "metadata rings not names": (meta + '{"placement_rings": [1]}\n' + head + "0,0,1,5\n",
                                     "r.csv:1: metadata placement_rings"),
        "header of a truth CSV": ("time [s],angle [deg]\n0,1\n", "r.csv:1: expected the header"),
    }


def test_hostile_recordings_are_clear_located_errors_that_write_nothing(placement, tmp_path, capsys):
    document = placement.to_json()
    cases = [Case(f"decode {name}", ["decode", "--placement", "{tmp}/p.json", "--events", "{tmp}/r.csv", "-o",
                                     "{tmp}/out"], {"p.json": document, "r.csv": text}, where)
             for name, (text, where) in _bad_recordings().items()]
    cases.append(Case("decode truth of a translation", ["decode", "--placement", "{tmp}/p.json", "--events",
                                                        "{tmp}/r.csv", "--truth", "{tmp}/t.csv", "-o", "{tmp}/out"],
                      {"p.json": document, "t.csv": "time [s],angle [deg]\n0,0\n1,0\n",
                       "r.csv": '# ringc-recording: {"protocol": "translation"}\n' + HEADER + "0,0,1,5\n"}, "--truth"))
    failures = run_corpus("decode recordings", cases, tmp_path, capsys)
    assert not failures, "\n".join(failures)


# --- 5. output names from the placement never leave -o -------------------------------------------------

@pytest.mark.parametrize("name", ["../../ESCAPED", "/tmp/ringc-decode-ESCAPED"])
def test_a_ring_name_that_is_a_path_never_writes_outside_the_output_folder(placement, run, tmp_path, capsys, name):
    document = json.loads(placement.to_json())
    old = document["rings"][0]["name"]
    document["rings"][0]["name"] = name
    for record in document["neurons"]:
        if record.get("ring") == old:
            record["ring"] = name
    (tmp_path / "deep" / "er").mkdir(parents=True)
    hostile = tmp_path / "deep" / "er" / "p.json"
    hostile.write_text(json.dumps(document))
    recording_file.write_events_csv(tmp_path / "deep" / "er" / "rec.csv", run.events)
    before = set(tmp_path.rglob("*"))
    code = main(["decode", "--placement", str(hostile), "--events", str(tmp_path / "deep" / "er" / "rec.csv"), "-o",
                 str(tmp_path / "deep" / "er" / "out"), "--no-plot"])
    err = capsys.readouterr().err
    assert code == 2 and "rings[0].name" in err and "Traceback" not in err, err
    assert set(tmp_path.rglob("*")) == before and not Path("/tmp/ringc-decode-ESCAPED.decoded.csv").exists()


def test_output_paths_refuse_a_ring_name_that_is_a_path(placement, tmp_path):
    """The check itself, past the placement loader (which may refuse such names first)."""
    document = json.loads(placement.to_json())
    document["rings"][0]["name"] = "../ESCAPED"
    forged = type(placement)(document, placement.board)
    with pytest.raises(Exception, match=r"rings\[0\].name: expected a plain file name"):
        board_decode.output_paths(forged, tmp_path / "out", "p.json")


# --- 6. MAE with its baseline; a dead bump says so -------------------------------------------------------

def test_a_tracking_recording_scored_against_a_truth_reports_the_never_moving_baseline_and_warns(placement, run,
                                                                                                  tmp_path, capsys):
    """The truth holds the joint at the cue angle: a bump that never moves scores 0 deg, so the
    recording's bump, moved by k = 2 from 1.5 s, is no better than it and is warned about."""
    cue_deg = float(placement.ring()["population_angle_deg"][0])
    (tmp_path / "truth.csv").write_text(f"time [s],angle [deg]\n0,{cue_deg}\n{RECORDED_S},{cue_deg}\n")
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, _meta(
        placement, "tracking", trajectory_start_s=1.0, cue_angle_deg=cue_deg))
    assert main(_decode(tmp_path, placement, "rec.csv", "--truth", str(tmp_path / "truth.csv"))) == 0
    captured = capsys.readouterr()
    errors = _decoded_json(tmp_path)["rings"]["dynapse1_ring40"]["errors"]
    assert errors["still_mae_deg"] == pytest.approx(0.0, abs=1e-9) and errors["mae_deg"] > 1.0, errors
    assert "error vs truth (from 1 s): MAE" in captured.out
    assert "a bump that never moves from the cue: MAE 0.00 deg" in captured.out
    assert "is no better than a bump that never moves" in captured.err, captured.err


def test_a_ring_whose_bump_died_says_when_and_prints_no_nan(placement, run, tmp_path, capsys):
    """A translation recording whose ring falls silent at 1.5 s: the phases after it are "not
    measured (the bump was lost at ...)", never "nan"."""
    early = run.events[run.events["t_us"] < 1_500_000]
    recording_file.write_events_csv(tmp_path / "rec.csv", early, _meta(placement, "translation", duration_s=12.0,
                                                                      k_steps=[(2.0, 8), (9.0, 0)]))
    assert main(_decode(tmp_path, placement, "rec.csv")) == 0
    out = capsys.readouterr().out
    ring = _decoded_json(tmp_path)["rings"]["dynapse1_ring40"]
    lost = ring["bump_lost_s"]
    assert lost is not None and 1.0 < lost <= 1.5 and ring["decoded_windows"] == round(lost / 0.05)
    assert f"bump lost at {lost:g} s" in out and f"decoded {ring['decoded_windows']} of 240 windows" in out, out
    assert f"translation not measured over 2.5-9 s (the bump was lost at {lost:g} s)" in out, out
    assert "nan" not in out.lower() and ring["speed_deg_s"]["translation"] is None
    assert not math.isnan(ring["speed_deg_s"]["baseline"] or 0.0)


# --- the review's findings: metadata fields that crashed or misled, line numbers after blank lines ---

@pytest.mark.parametrize("field, value, expected", [
    ("ring", ["a"], "ring: expected the name of one of the placement's rings"),
    ("ring", "another_ring", "ring: expected the name of one of the placement's rings"),
    ("cue_s", 1e300, "cue_s: expected seconds within the recording"),
    ("trajectory_start_s", -1.0, "trajectory_start_s: expected seconds within the recording"),
    ("cue_angle_deg", 1e9, "cue_angle_deg: expected degrees")])
def test_metadata_fields_decode_would_act_on_are_checked(placement, run, tmp_path, capsys, field, value, expected):
    """A list as `ring` was a TypeError (exit 3) in --compare; cue_s 1e300 a ValueError in np.arange."""
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, {**_meta(placement, "tracking"), field: value})
    assert main(_decode(tmp_path, placement, "rec.csv", "--compare")) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'rec.csv'}:1:" in err and expected in err and "Traceback" not in err, err


def test_an_error_after_blank_lines_names_its_own_line(placement, tmp_path, capsys):
    """numpy skips blank lines: the line was counted as if they were not there (line 4 for line 6)."""
    (tmp_path / "rec.csv").write_text(HEADER + "0,0,1,100\n\n\n0,0,1,200\n0,0,1,150\n")
    assert main(_decode(tmp_path, placement, "rec.csv", "--protocol", "drift")) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'rec.csv'}:6:" in err and "time order" in err, err


def test_a_board_recording_names_its_rings_and_another_placement_is_refused(placement, run, tmp_path, capsys):
    """The bundle's recordings carried no placement_rings, so a board recording decoded against any
    placement with overlapping ids passed without a word."""
    from ringc.backends.dynapse1 import samna_loader

    meta = samna_loader.recording_metadata("drift", RECORDED_S, 0, str(tmp_path / "placement.json"),
                                           str(tmp_path / "rec.csv"), {"rings": [{"name": "another_ring"}]})
    recording_file.write_events_csv(tmp_path / "rec.csv", run.events, meta)
    assert main(_decode(tmp_path, placement, "rec.csv")) == 2
    err = capsys.readouterr().err
    assert "placement_rings" in err and "another_ring" in err, err
