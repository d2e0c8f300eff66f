"""The board's unknowns and `ringc fit-board`: named, listed by `ringc check --target BOARD`, fitted from a
characterization of a chip whose board the fit is not given, and recovered."""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from helpers import RING40_SPEC, ROOT

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments import characterize as ch
from ringc.backends.dynapse1.experiments import fit_board as fb
from ringc.backends.dynapse1.experiments.host import EmulatorHost
from ringc.backends.dynapse1.hardware.unknowns import UNKNOWNS, field_value, with_values
from ringc.cli import main
from ringc.spec import load_spec

SHORT = {"settle_s": 0.1, "count_s": 0.3}      # 0.4 s records: the fit repeats whatever design it is given
HIDDEN = {"leak_factor": 7.0e-5, "dc_factor": 1.3, "excitatory_weight_factor": 3.0e-4,
          "inhibitory_weight_factor": 6.0e-4, **{u: 0.25 for u in fb.NEURON_FAMILIES}, "mismatch_dc_input": 0.25,
          **{u: 0.15 for u in ("mismatch_synapse_weight", "mismatch_synapse_gain", "mismatch_synapse_tau")},
          "membrane_noise_A": 0.6e-10}


def test_every_unknown_names_fields_of_the_board_and_moves_them_together():
    board = load_board()
    for u in UNKNOWNS:
        assert u.low <= field_value(board, u.fields[0]) <= u.high, u.name     # today's value inside its range
        assert u.reason and u.status in ("sourced", "assumed")
    moved = with_values(board, {"synapse_tau_factor": 3.34e-3, "mismatch_dc_input": 0.05})
    assert {moved.bias_factors[b] for b in ("NPDPIE_TAU_F_P", "NPDPII_THR_S_P")} == {3.34e-3}
    assert moved.mismatch.dc_input == 0.05 and moved.mismatch.membrane == board.mismatch.membrane
    assert moved.layout == board.layout                                     # nothing else moved


def test_check_lists_every_unknown_with_its_status_and_refuses_a_fitted_name_it_does_not_know(tmp_path, capsys):
    text = ((ROOT / "targets" / "dynapse1.yaml").read_text()
            + "fitted:\n  membrane_noise_A: {uncertainty: 1.0e-12, source: c.json (emulated chip)}\n")
    (tmp_path / "mine.yaml").write_text(text)
    assert main(["check", str(RING40_SPEC), "--target", str(tmp_path / "mine.yaml")]) == 0
    out = capsys.readouterr().out
    assert "18 numbers no source measures on silicon (1 fitted, 17 assumed, 0 sourced)" in out
    assert "membrane_noise_A = 1e-10 (range 0..5e-10); fitted +- 1e-12 from c.json (emulated chip)" in out
    assert "mismatch_dc_input = 0.2 (range 0..0.4); assumed:" in out
    (tmp_path / "bad.yaml").write_text(text.replace("  membrane_noise_A: {", "  noise: {"))
    assert main(["check", str(RING40_SPEC), "--target", str(tmp_path / "bad.yaml")]) == 2
    assert "fitted: 'noise' is not one of the board's unknowns" in capsys.readouterr().err


def test_a_board_without_fitted_values_compiles_to_the_same_placement_bytes():
    """The `fitted:` section is left out of a placement's target when empty: older placements keep their bytes."""
    placement = compile_placement(load_spec(RING40_SPEC), load_board()).placement
    assert "fitted" not in placement.document["target"]


@pytest.fixture(scope="module")
def hidden_chip(tmp_path_factory):
    """(characterization path, document, board file): a short characterization of chip 8 of a board the fit
    is not given, written where the CLI reads it; the board is the bundled one cut to one chip of one core
    (256 neurons: a quarter of the emulation, statistics of one core)."""
    folder = tmp_path_factory.mktemp("hidden")
    data = yaml.safe_load((ROOT / "targets" / "dynapse1.yaml").read_text())
    data.update(name="one_core", chips=[{"id": 0, "x": 0, "y": 0}], cores_per_chip=1)
    (folder / "one_core.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    base = load_board(folder / "one_core.yaml")
    placement = compile_placement(load_spec(RING40_SPEC), base).placement
    document = ch.characterize(EmulatorHost(with_values(base, HIDDEN, "hidden"), 8), placement, **SHORT)
    (folder / "characterization.json").write_text(json.dumps(document))
    return folder / "characterization.json", document, folder / "one_core.yaml"


@pytest.mark.long
def test_fit_board_recovers_a_hidden_board_and_writes_a_board_that_check_and_compile_take(hidden_chip, tmp_path,
                                                                                         capsys):
    path, _, board_file = hidden_chip
    assert main(["fit-board", str(path), str(RING40_SPEC), "--target", str(board_file), "--name", "my_chip",
                 "-o", str(tmp_path / "b")]) == 0
    out = capsys.readouterr().out
    assert "not identifiable from a characterization" in out and "gain_factor" in out
    fitted = load_board(tmp_path / "b" / "my_chip.yaml")
    assert fitted.name == "my_chip" and set(fitted.fitted) == {u for p in fb.PARAMETERS for u in p.unknowns}
    for name, truth in HIDDEN.items():
        got = field_value(fitted, fb.BY_NAME[name].fields[0])
        if name.endswith("factor"):
            assert abs(got / truth - 1) < 0.3, (name, got, truth)         # the goal for bias factors
        elif name == "membrane_noise_A":
            assert abs(got / truth - 1) < 0.2, (got, truth)               # and for the noise
        else:   # the CVs miss the 20 % goal on some chips (README); what must hold: the stated error covers them
            error = fitted.fitted[name].uncertainty
            assert error < 0.1 and abs(got - truth) < 3 * error, (name, got, truth, error)
    assert fitted.cores_per_chip == 1                                   # the starting board's facts kept
    assert main(["check", str(RING40_SPEC), "--target", str(tmp_path / "b" / "my_chip.yaml")]) == 0
    assert "(14 fitted, 4 assumed, 0 sourced)" in capsys.readouterr().out   # gain, pulse, synapse tau, refractory
    assert yaml.safe_load((tmp_path / "b" / "my_chip.yaml").read_text())["format"] == "ringc.target.dynapse1"


def _forged(document, tmp_path, change):
    data = json.loads(json.dumps(document))
    change(data)
    path = tmp_path / "forged.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("change, field", [
    (lambda d: d["design"].pop("count_s"), "design"),
    (lambda d: d["design"].update(repeats=5), "design"),
    (lambda d: d["neurons"][3].update(base_rates_hz=[1.0]), "neurons[3].base_rates_hz"),
    (lambda d: d["neurons"][5]["efficacy_A"].update(AMPA="x"), "neurons[5].efficacy_A"),
    (lambda d: d["cores"][0]["weighted"].pop("NMDA"), "cores[0].weighted"),
    (lambda d: d.update(format="something else"), "format"),
    (lambda d: d["neurons"][7]["efficacy_A"].pop("GABA_B"), "neurons[7].efficacy_A"),
    (lambda d: d["design"].update(count_s=1e6), "design"),
])
def test_a_forged_or_foreign_characterization_is_exit_2_naming_the_field_and_nothing_is_written(
        hidden_chip, tmp_path, capsys, change, field):
    path = _forged(hidden_chip[1], tmp_path, change)
    assert main(["fit-board", str(path), str(RING40_SPEC), "--target", str(hidden_chip[2]), "-o",
                 str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and field in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_the_statistics_move_with_their_own_unknown(hidden_chip):
    """What the fit stands on: each statistic of a characterization of the hidden chip against the bundled
    board's figure moves the way its unknown moved (leak down: tau up; more noise ... here less: spread down)."""
    base = load_board(hidden_chip[2])
    placement = compile_placement(load_spec(RING40_SPEC), base).placement
    nominal = fb.statistics(ch.characterize(EmulatorHost(base, 8), placement, **SHORT))
    hidden = fb.statistics(hidden_chip[1])
    i = {name: j for j, name in enumerate(fb.STATISTICS)}
    assert hidden[i["ln_tau"]] > nominal[i["ln_tau"]]                  # leak factor 1e-4 -> 7e-5: a slower membrane
    assert hidden[i["spread"]] < nominal[i["spread"]]                  # noise 1e-10 -> 6e-11
    assert hidden[i["cv_efficacy"]] < nominal[i["cv_efficacy"]]        # synapse CVs 0.2 -> 0.15
    assert hidden[i["ln_efficacy_inh"]] > nominal[i["ln_efficacy_inh"]]   # inhibitory weight 3.75e-4 -> 6e-4
    assert np.all(np.isfinite(hidden))


def test_fit_board_and_chip_board_refuse_what_they_cannot_use(hidden_chip, tmp_path, capsys):
    path, _, board_file = hidden_chip
    compiled = tmp_path / "chip"
    assert main(["compile", str(RING40_SPEC), "--target", str(board_file), "-o", str(compiled)]) == 0
    capsys.readouterr()
    assert main(["fit-board", str(path), "--placement", str(compiled / "placement.json"), "--target", "dynapse1",
                 "-o", str(tmp_path / "out")]) == 2
    assert "--target with --placement" in capsys.readouterr().err
    assert main(["fit-board", str(path), str(RING40_SPEC), "--name", "a b", "-o", str(tmp_path / "out")]) == 2
    assert "--name 'a b'" in capsys.readouterr().err and not (tmp_path / "out").exists()
    # the emulated chip's own board may change its physics, not its layout
    assert main(["characterize", str(RING40_SPEC), "--chip-board", str(board_file), "-o", str(tmp_path / "c")]) == 2
    assert "cores_per_chip differ" in capsys.readouterr().err and not (tmp_path / "c").exists()
