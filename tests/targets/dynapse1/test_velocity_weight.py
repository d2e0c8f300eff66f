"""`targets.dynapse1.velocity.weight` works on the chip or is refused there (issue 28, finding 4):
on `dynapse1_neck_tuned` the velocity entries share the recurrent NMDA weight bias, and weight 1 and 4
gave identical spikes without a word."""
from __future__ import annotations

import yaml
from helpers import RING40_SPEC, SPECS

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.biases import bias_current_A
from ringc.cli import main
from ringc.spec import load_spec


def _with_weight(source, weight: float, path):
    document = yaml.safe_load(source.read_text())
    document["targets"]["dynapse1"]["velocity"]["weight"] = weight
    path.write_text(yaml.safe_dump(document))
    return path


def test_a_velocity_weight_on_a_shared_synapse_type_is_refused_by_name(tmp_path, capsys):
    spec = _with_weight(SPECS / "dynapse1_neck_tuned.yaml", 4.0, tmp_path / "w4.yaml")
    assert main(["check", str(spec), "--target", "dynapse1"]) == 2
    err = capsys.readouterr().err
    assert "velocity.weight 4: the velocity synapse NMDA shares its weight bias" in err, err
    assert "Traceback" not in err


def test_a_velocity_weight_on_its_own_synapse_type_sets_that_types_weight(tmp_path):
    """ring40's velocity synapse (NMDA) is its own: weight 0.5 halves what one velocity entry adds."""
    board = load_board()

    def velocity_weight_A(weight):
        spec = load_spec(_with_weight(RING40_SPEC, weight, tmp_path / f"w{weight}.yaml"))
        placement = compile_placement(spec, board).placement
        core = next(c for c in placement.cores if c["bias_group"].startswith("ring"))
        b = core["biases"]
        # one pulse's charge: weight x gain / tau (biases.derive_biases puts the weight in Iw and Igain)
        return (bias_current_A(board, b, "PS_WEIGHT_EXC_S_N") * bias_current_A(board, b, "NPDPIE_THR_S_P")
                / bias_current_A(board, b, "NPDPIE_TAU_S_P"))

    one, half = velocity_weight_A(1.0), velocity_weight_A(0.5)
    assert 0.4 < half / one < 0.6, (one, half)


def test_a_velocity_weight_that_weights_or_a_weight_bias_would_override_is_refused(tmp_path, capsys):
    """Two more shapes in which velocity.weight was lost: `weights.NMDA` on the kernel path (it
    overrides the scaled unit), and the velocity type's weight bias set under biases.ring."""
    document = yaml.safe_load(RING40_SPEC.read_text())
    document["targets"]["dynapse1"]["velocity"]["weight"] = 4.0
    document["targets"]["dynapse1"]["weights"] = {"NMDA": 0.5}
    (tmp_path / "a.yaml").write_text(yaml.safe_dump(document))
    assert main(["check", str(tmp_path / "a.yaml"), "--target", "dynapse1"]) == 2
    assert "weights.NMDA already sets the velocity synapse's weight" in capsys.readouterr().err
    document["targets"]["dynapse1"]["weights"] = {}
    document["targets"]["dynapse1"]["biases"] = {"ring": {"PS_WEIGHT_EXC_S_N": [5, 100]}}
    (tmp_path / "b.yaml").write_text(yaml.safe_dump(document))
    assert main(["check", str(tmp_path / "b.yaml"), "--target", "dynapse1"]) == 2
    assert "biases.ring sets the velocity synapse NMDA's weight bias directly" in capsys.readouterr().err
