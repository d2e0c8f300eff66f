"""Specs ringc writes (calibrated, tuned): a name of their own and the units an author writes;
the bundled derived specs are named after their files (issue 20: outputs collided, SI floats)."""
from __future__ import annotations

import math

import pytest
import yaml
from helpers import SPECS

from ringc.cli import main
from ringc.spec import load_spec
from ringc.spec.derived import derived_spec_yaml
from ringc.spec.loader import parse_spec_text


def test_a_derived_spec_has_its_own_name_readable_units_and_the_same_values():
    spec = load_spec(SPECS / "icub_neck_yaw.yaml")
    text = derived_spec_yaml(spec, "calibrated", ["# made by a test"])
    document = yaml.safe_load(text)
    assert text.startswith("# made by a test\n") and document["name"] == "icub_neck_yaw_calibrated"
    assert document["ring"]["neuron"]["tau_m"] == "10 ms" and document["joint_limits"]["upper"] == "50 deg"
    assert document["simulation"]["duration"] == "3 s" and " rad" not in text
    again = parse_spec_text(text)
    for (a, b) in ((again.joint_limits.upper, spec.joint_limits.upper), (again.cue.width, spec.cue.width),
                   (again.ring.neuron.tau_m, spec.ring.neuron.tau_m), (again.velocity.value, spec.velocity.value)):
        assert math.isclose(a, b, rel_tol=1e-11)
    assert derived_spec_yaml(again.model_copy(update={"name": "x_calibrated"}), "calibrated", []).count(
        "x_calibrated_calibrated") == 0


def test_every_bundled_spec_is_named_after_its_file():
    for path in sorted(SPECS.glob("*.yaml")):
        assert load_spec(path).name == path.stem, path.name


@pytest.mark.long
def test_calibrating_twice_keeps_both_specs_and_says_how_each_was_made(tmp_path, capsys, monkeypatch):
    """The names and headers are the point here: the fit is a stand-in (the fits have tests of their
    own: test_study, test_boundary_fit), the held-out check runs short."""
    from ringc.experiments import calibration, calibration_check
    from ringc.spec.models import VelocityMap

    def stand_in(given, transfer=False, **_):
        g = given.kernel.g_sin
        report = {"velocities_rad_s": [1.0], "drift_at_rest_rad_s": 0.0,
                  "g_sin": {"start": {"g_sin": g, "gain": 0.935, "intercept_rad_s": 0.0},
                            "best": {"g_sin": g * 1.048, "gain": 1.0, "intercept_rad_s": 0.0}}}
        kernel = {"g_sin": g * 1.048}            # what the real fit gives this 60-neuron ring
        if transfer:                             # an identity map: the spec is the plain one, as the check sees it
            report["transfer"] = {"inputs_rad_s": [1.0, 2.5], "speeds_rad_s": [1.0, 2.5]}
            kernel["velocity_map"] = VelocityMap(joint_rad_s=[-2.5, 0.0, 2.5], input_rad_s=[-2.5, 0.0, 2.5])
        return given.model_copy(update={"kernel": given.kernel.model_copy(update=kernel)}), report

    monkeypatch.setattr(calibration, "calibrate_spec", stand_in)
    monkeypatch.setattr(calibration_check, "HELDOUT_DURATION_S", 4.0)
    monkeypatch.setattr(calibration_check, "HELDOUT_PAPER_DURATION_S", 4.0)
    spec = tmp_path / "small.yaml"
    text = (SPECS / "icub_neck_yaw.yaml").read_text().replace("name: icub_neck_yaw", "name: small")
    spec.write_text(text.replace("neurons: 120", "neurons: 60"))
    out = tmp_path / "cal"
    plain, mapped = out / "small.calibrated.yaml", out / "small.calibrated_map.yaml"
    fast = ["--no-boundary", "--check-trials", "1"]
    assert main(["calibrate", str(spec), "--no-grid", *fast, "-o", str(out)]) == 0
    assert "replaced" not in capsys.readouterr().out
    mapped.write_text("# an earlier calibration\n")
    assert main(["calibrate", str(spec), "--no-grid", "--velocity-map", *fast, "-o", str(out)]) == 0
    assert "(replaced the earlier one)" in capsys.readouterr().out
    assert load_spec(plain).name == "small_calibrated" and load_spec(mapped).name == "small_calibrated_map"
    assert load_spec(mapped).kernel.velocity_map is not None and load_spec(plain).kernel.velocity_map is None
    assert "--no-grid --velocity-map --no-boundary --check-trials 1`" in mapped.read_text().splitlines()[0]
    assert "--velocity-map" not in plain.read_text().splitlines()[0]
