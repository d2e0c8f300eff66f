"""`ringc trim` (issue 28): a chip compiled for itself from its own measurements. The neurons are chosen
by the characterization, the operating point set from their measured onsets (not the nominal one),
speed(k) calibrated on the same chip, and a chip that does not pass the acceptance checks is exit 1
naming them, with no placement written unless asked; a characterization of another chip, a
truncated or a forged one is refused by name."""
from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import RING40_SPEC, ROOT

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments import characterize as ch
from ringc.backends.dynapse1.experiments import trim
from ringc.backends.dynapse1.experiments.host import EmulatorHost
from ringc.backends.dynapse1.hardware.placement_file import load_placement
from ringc.cli import main
from ringc.cli.options import TRIM_RATE_HZ
from ringc.spec import load_spec


@pytest.fixture(scope="module")
def placement():
    return compile_placement(load_spec(RING40_SPEC), load_board()).placement


@pytest.fixture(scope="module")
def characterization(placement, tmp_path_factory):
    document = ch.characterize(EmulatorHost(load_board(), 1), placement)
    path = tmp_path_factory.mktemp("char") / "characterization.json"
    path.write_text(json.dumps(document))
    return document, path


def _sweep(table: dict[int, float]) -> dict:
    from ringc.analysis.populations import weighted_fit

    ks = sorted(k for k in table if k >= 0)
    fit = weighted_fit(ks, [table[k] for k in ks], [1.0] * len(ks))
    return {"per_k": [{"k": k, "mean_deg_s": v, "n": 3} for k, v in table.items()],
            "weighted_fit": {"r_squared": fit.r_squared}}


def test_a_gentle_line_passes_and_the_issues_table_fails_by_name():
    line = {k: 19.0 * k for k in range(-8, 9)}
    assert trim.failed(trim.acceptance(_sweep(line))) == []
    issue = {0: 0.3, 1: 250.0, 2: 0.5, 3: 0.2, 4: 0.4, 5: 0.1, 6: 1036.0, 7: 1397.0, 8: 1809.0}
    issue.update({-k: -v for k, v in issue.items()})
    names = {c["check"] for c in trim.failed(trim.acceptance(_sweep(issue)))}
    assert names == {"monotone, k > 0", "monotone, k < 0", "no step above 20 deg/s, k > 0",
                     "no step above 20 deg/s, k < 0", "weighted line R^2, k = 0..K"}, names
    drifting = {**line, 0: 3.0}
    assert [c["check"] for c in trim.failed(trim.acceptance(_sweep(drifting)))][0] == "still at k = 0"


def test_the_dc_for_a_rate_is_read_off_the_measured_points():
    """Log-linear between the two levels around the crossing: 10 Hz at 100 pA, 30 Hz at 200 pA ->
    20 Hz at sqrt(100 * 200) pA; above the rate at the lowest level: that level, ranked the most
    excitable (it was ranked the least); never reaching it: None."""
    document = {"cores": [{"chip": 0, "core": 0, "dc_levels_A": [50e-12, 100e-12, 200e-12]}],
                "neurons": [{"chip": 0, "core": 0, "neuron": 0, "rates_hz": [0.0, 10.0, 30.0]},
                            {"chip": 0, "core": 0, "neuron": 1, "rates_hz": [25.0, 40.0, 60.0]},
                            {"chip": 0, "core": 0, "neuron": 2, "rates_hz": [0.0, 0.0, 5.0]}]}
    found = trim.dc_for_rate(document, 20.0)
    assert found[0, 0, 0] == pytest.approx(np.sqrt(100e-12 * 200e-12))
    assert found[0, 0, 1] == pytest.approx(50e-12)   # already above the rate at the lowest level: at most that DC
    assert found[0, 0, 2] is None            # never reaches it
    profile = trim.excitability_profile({**document, "cores": [{**document["cores"][0], "nominal_rheobase_A": 1e-10}]})
    assert profile[0, 0, 1] > profile[0, 0, 0] > profile[0, 0, 2] == 0.0


def test_the_operating_point_is_where_the_chosen_neurons_fire_the_rate_alone(placement, characterization):
    document, _ = characterization
    chosen = compile_placement(load_spec(RING40_SPEC), load_board(),
                               profile=trim.excitability_profile(document, 20.0)).placement
    point = trim.set_operating_point(chosen, document, 20.0)
    needed = trim.dc_for_rate(document, 20.0)
    ring = [needed[r["chip"], r["core"], r["neuron"]] for r in chosen.neurons if r["role"] == "ring"]
    [core] = point.cores
    assert core["ring_neurons"] == 40 and core["median_dc_for_rate_A"] == pytest.approx(float(np.median(ring)))
    assert abs(core["dc_A"] / core["median_dc_for_rate_A"] - 1) < 0.03     # one fine step of IF_DC_P
    # the chosen neurons are the core's typical ones: they spread far less than the core's neurons
    every = np.array([v for (c, k, _), v in needed.items() if (c, k) == (core["chip"], core["core"]) and v])
    assert point.chosen_dc_cv < 0.25 * float(np.std(every) / np.mean(every))
    # at this chip's low noise the rate sits just above the chosen neurons' own fitted onset
    onset = np.median([n["rheobase_A"] for n in document["neurons"] if n["rheobase_A"]
                       and needed[n["chip"], n["core"], n["neuron"]] in ring])
    assert 1.0 < core["median_dc_for_rate_A"] / onset < 1.3


def _trim(tmp_path, *extra, seed="1"):
    return main(["trim", str(RING40_SPEC), "--mismatch-seed", seed, "--repetitions", "1", "-o", str(tmp_path / "t"),
                 *extra])


def test_a_characterization_of_another_chip_a_truncated_or_a_forged_one_is_refused(characterization, tmp_path, capsys):
    document, path = characterization
    assert _trim(tmp_path, "--characterization", str(path), seed="2") == 2
    assert "expected a characterization of this chip" in capsys.readouterr().err
    (tmp_path / "cut.json").write_text(path.read_text()[: len(path.read_text()) // 2])
    forged = json.loads(path.read_text())
    forged["neurons"][7]["rheobase_A"] = -1.0
    (tmp_path / "forged.json").write_text(json.dumps(forged))
    swapped = json.loads(path.read_text())
    swapped["neurons"][3], swapped["neurons"][4] = swapped["neurons"][4], swapped["neurons"][3]
    (tmp_path / "swapped.json").write_text(json.dumps(swapped))
    levels = json.loads(path.read_text())
    levels["cores"][0]["dc_levels"][0] = [0, 1]
    (tmp_path / "levels.json").write_text(json.dumps(levels))
    for name, words in [("cut.json", "cut.json"), ("forged.json", "neurons[7].rheobase_A"),
                        ("swapped.json", "neurons[3]"), ("levels.json", "cores")]:
        assert _trim(tmp_path, "--characterization", str(tmp_path / name)) == 2, name
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err, (name, err)
        assert not (tmp_path / "t").exists()


def test_the_cli_default_rate_is_the_trims():
    assert TRIM_RATE_HZ == trim.TRIM_RATE_HZ


@pytest.mark.long
def test_a_chip_that_fails_acceptance_is_exit_1_naming_the_checks_and_writes_no_placement(characterization, tmp_path,
                                                                                        capsys):
    _, path = characterization
    code = _trim(tmp_path, "--characterization", str(path))
    captured = capsys.readouterr()
    report = json.loads((tmp_path / "t" / "trim_report.json").read_text())
    failures = [c["check"] for c in report["trim"]["checks"] if not c["ok"]]
    if code == 0:       # the day a trimmed ring40 integrates, the placement is written and says so
        assert not failures and report["trim"]["accepted"] and (tmp_path / "t" / "placement.json").exists()
        return
    assert code == 1 and failures and not (tmp_path / "t" / "placement.json").exists()
    assert "this chip was not brought to a ring that integrates" in captured.err
    assert all(name in captured.err for name in failures)
    assert _trim(tmp_path, "--characterization", str(path), "--keep-failed") == 1
    kept = load_placement(tmp_path / "t" / "placement.json")
    assert kept.document["trim"]["accepted"] is False
    assert kept.measured_on["measurements"] == {"characterization": 1, "trim": 1, "calibration": 1}


@pytest.mark.long
@pytest.mark.parametrize("noise_A, mismatch", [(0.0, 0.0), (0.0, None), (3e-10, None)])
def test_a_trimmed_ring_holds_its_bump_without_the_analog_noise_and_with_three_times_it(noise_A, mismatch, tmp_path):
    """dynapse1_neck_tuned's DC is 0.9 of the nominal onset: without noise and mismatch its bump dies
    when the cue ends (1.05-1.1 s). Trimmed (the DC where the chosen neurons fire 20 Hz alone, from
    the chip's own f-I points) it holds at noise 0 (without and with the board's mismatch) and at
    3 x the default 1e-10 A."""
    import yaml

    from ringc.backends.dynapse1.experiments.protocols import ChipSession, bump_lost_at, cued_populations
    from ringc.backends.dynapse1.hardware.board import load_board as load_board_file

    document = yaml.safe_load((ROOT / "targets" / "dynapse1.yaml").read_text())
    document["layout"]["membrane_noise_A"] = noise_A
    (tmp_path / "board.yaml").write_text(yaml.safe_dump(document))
    board = load_board_file(tmp_path / "board.yaml")
    spec = load_spec(ROOT / "specs" / "dynapse1_neck_tuned.yaml")
    plain = compile_placement(spec, board).placement
    if mismatch == 0.0:
        untrimmed = ChipSession(plain, 3, mismatch=mismatch)
        assert all(bump_lost_at(untrimmed.run(6.0, q, seed=q)[1], 6.0) is not None
                   for q in cued_populations(untrimmed, 3))
    measured = ch.characterize(EmulatorHost(board, 3, mismatch), plain)
    chosen = compile_placement(spec, board, profile=trim.excitability_profile(measured)).placement
    session = ChipSession(trim.set_operating_point(chosen, measured).placement, 3, mismatch=mismatch)
    for q in cued_populations(session, 3):
        _, trace = session.run(6.0, q, seed=q)
        assert bump_lost_at(trace, 6.0) is None, (noise_A, q)


def test_every_field_trim_reads_is_checked(characterization, tmp_path, capsys):
    """A rate that was text, a level list cut short or a missing field was a TypeError or KeyError
    (exit 3); a rates list of 2 instead of 16 was taken and gave a wrong operating point."""
    _, path = characterization
    for name, change, field in [
            ("text_rate", lambda d: d["neurons"][5]["rates_hz"].__setitem__(0, "x"), "neurons[5].rates_hz"),
            ("short_rates", lambda d: d["neurons"][9].__setitem__("rates_hz", [0.0, 1.0]), "neurons[9].rates_hz"),
            ("levels_text", lambda d: d["cores"][1].__setitem__("dc_levels_A", "abc"), "cores[1].dc_levels_A"),
            ("no_rates", lambda d: d["neurons"][2].pop("rates_hz"), "neurons[2].rates_hz")]:
        document = json.loads(path.read_text())
        change(document)
        (tmp_path / f"{name}.json").write_text(json.dumps(document))
        assert _trim(tmp_path, "--characterization", str(tmp_path / f"{name}.json")) == 2, name
        err = capsys.readouterr().err
        assert field in err and "Traceback" not in err, (name, err)


def test_a_placement_that_failed_its_trim_is_named_whenever_it_is_run(placement, tmp_path, capsys):
    from ringc.backends.dynapse1.experiments.runs import load_chip

    document = placement.document_copy()
    document["trim"] = {"rate_alone_hz": 20.0, "chosen_dc_cv": 0.03, "accepted": False,
                        "cores": [{"chip": 0, "core": 0, "ring_neurons": 40, "median_dc_for_rate_A": 1.5e-10,
                                   "dc": [2, 48], "dc_A": 1.5e-10}],
                        "checks": [{"check": "still at k = 0", "ok": False}]}
    (tmp_path / "p.json").write_text(json.dumps(document))
    lines = []
    load_chip(None, "dynapse1", tmp_path / "p.json", warn=lines.append)
    assert any("failed the acceptance checks (still at k = 0)" in line for line in lines), lines


def test_the_calibration_through_the_host_is_the_same_one_record_at_a_time_or_on_every_core(placement):
    """trim's speed(k) runs through the host interface (as on a board: apply, record with k(t)); the
    emulator host spreads the records over every core with the same trials."""
    from ringc.backends.dynapse1.experiments.host_sweep import sweep_through_host

    class OneAtATime:
        def __init__(self, inner):
            self._inner, self.board, self.label, self.chip = inner, inner.board, inner.label, inner.chip

        def apply(self, configuration):
            self._inner.apply(configuration)

        def record(self, duration_s, k_steps=()):
            return self._inner.record(duration_s, k_steps)

    ring = placement.rings[0]["name"]
    args = (placement, ring, [0, 4, -8], [0, 5], 1)
    sequential = sweep_through_host(OneAtATime(EmulatorHost(load_board(), 2)), *args)
    batched = sweep_through_host(EmulatorHost(load_board(), 2), *args)
    assert sequential == batched
    speeds, _ = batched
    assert abs(np.mean(speeds[-8])) > 50 > abs(np.mean(speeds[0])), speeds     # k moves the bump, both ways


def test_a_board_host_passes_k_of_t_to_the_loaders_record():
    from ringc.backends.dynapse1.experiments.host import SamnaHost

    calls = []

    class Loader:
        def configure(self, model, document):
            return {"placement": document}

        def record(self, model, state, seconds, k_steps=()):
            calls.append((seconds, list(k_steps)))
            return [(0, 0, 5, 1200), (0, 0, 4, 800)]

    host = SamnaHost(Loader(), object(), load_board())
    host.apply(compile_placement(load_spec(RING40_SPEC), load_board()).placement)
    events = host.record(9.05, [(2.0, 3), (9.0, 0)])
    assert calls == [(9.05, [(2.0, 3), (9.0, 0)])]
    assert events["t_us"].tolist() == [800, 1200] and host.chip["mismatch_seed"] is None


def test_trim_refuses_what_it_cannot_trim_by_name(tmp_path, capsys):
    """--board samna without samna was an AttributeError (exit 3); a spec of three joints was trimmed
    on its first ring without a word."""
    assert main(["trim", str(RING40_SPEC), "--board", "samna", "-o", str(tmp_path / "a")]) == 2
    assert "samna is not importable here" in capsys.readouterr().err
    assert main(["trim", str(ROOT / "specs" / "icub_neck3.yaml"), "-o", str(tmp_path / "b")]) == 2
    assert "has 3 rings (neck_pitch, neck_roll, neck_yaw)" in capsys.readouterr().err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
