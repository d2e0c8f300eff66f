"""`ringc run SPEC --compare`: the same spec and velocity input on Brian2 and on
the emulated DYNAP-SE1 chip, metrics side by side.

The chip needs its deg/s per connection: a calibrated --placement is used as
is; otherwise ringc calibrates first (one repetition per population and k)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.truth import Truth, read_truth
from ..backends import DEFAULT_TARGET, EMULATED_TARGET
from ..backends.dynapse1.experiments.protocols import ChipSession
from ..backends.dynapse1.experiments.runs import calibrate, load_chip, track
from ..fileio import make_dir, write_json
from ..results import public
from ..trajectories.signals import integrate_angle
from .tracking import run_tracking


def compare(spec_path, target: str, placement_path, velocity_path, truth_path, duration_s, seed, out_dir,
            say=None) -> dict:
    """say(line): progress lines (the CLI prints them on stderr)."""
    from ..spec import load_spec
    from ..trajectories.signals import hold_on_grid, read_velocity_csv, velocity_signal

    spec = load_spec(spec_path)
    duration_s = duration_s or spec.simulation.duration
    velocity = (hold_on_grid(*read_velocity_csv(velocity_path), duration_s) if velocity_path
                else velocity_signal(spec, spec_path, duration_s))
    if truth_path:
        truth = read_truth(truth_path)
    else:   # the angle the velocity integrates to from the cue
        t = np.arange(len(velocity.values)) * velocity.step_s
        truth = Truth(t, integrate_angle(spec.cue.angle, velocity, t))
    say = say or (lambda line: None)
    say(f"Brian2: simulating {duration_s:g} s")
    brian = run_tracking(spec_path, velocity=velocity, truth=truth, duration_s=duration_s, progress=True)
    loaded = load_chip(spec_path, target, placement_path)
    recorded = loaded.placement.measured_on.get("mismatch_seed") if placement_path else None
    seed = seed if seed is not None else recorded if recorded is not None else spec.simulation.seed
    session = ChipSession(loaded.placement, mismatch_seed=seed)
    calibrated_here = not loaded.placement.ring_calibration(session.ring).get("deg_per_s_per_connection")
    if calibrated_here:
        from ..backends.dynapse1.experiments.runs import calibration_runs
        from ..progress import Progress

        say("DYNAP-SE1 emulator: the placement has no velocity calibration; calibrating first (one repetition "
            "per population and k; `ringc calibrate --placement` stores one)")
        progress = Progress("calibrating on the emulator", total=calibration_runs(session, 1))
        placement, _ = calibrate(session, repetitions=1, progress=progress)
        session = ChipSession(placement, mismatch_seed=session.mismatch_seed)
    say(f"DYNAP-SE1 emulator: tracking {duration_s:g} s")
    chip = track(session, velocity, duration_s, spec.cue.angle, truth)
    calibration = session.placement.ring_calibration(session.ring).get("calibration") or {}
    result = {
        "spec": spec.name, "duration_s": duration_s, "mismatch_seed": session.mismatch_seed,
        "calibrated_here": calibrated_here, "calibration_problems": calibration.get("problems", []),
        "calibration_mismatch_seed": calibration.get("mismatch_seed"),
        "deg_per_s_per_connection": session.placement.ring_calibration(session.ring)["deg_per_s_per_connection"],
        # keyed by target name (the registry's): the simulated ring and the emulated chip
        DEFAULT_TARGET: {"neurons": spec.ring.neurons, "spikes": brian.summary["spikes"], **brian.summary.get("errors", {})},
        EMULATED_TARGET: {"neurons": len(loaded.placement.neurons), "spikes": chip["spikes"], **chip["errors"]},
    }
    if out_dir:
        make_dir(Path(out_dir))
        write_json(Path(out_dir) / "compare.json", public(result))
    return result


def compare_lines(result: dict) -> list[str]:
    b, c = result[DEFAULT_TARGET], result[EMULATED_TARGET]
    rows = [("neurons", "neurons", "{:d}"), ("spikes", "spikes", "{:d}"), ("MAE (deg)", "mae_deg", "{:.2f}"),
            ("RMSE (deg)", "rmse_deg", "{:.2f}"), ("max error (deg)", "max_deg", "{:.2f}"),
            ("MAE, never moving", "still_mae_deg", "{:.2f}")]
    lines = [f"{result['spec']}: {result['duration_s']:g} s, same velocity input "
             f"(chip: mismatch seed {result['mismatch_seed']}, {result['deg_per_s_per_connection']:.1f} deg/s per "
             f"connection{', calibrated now' if result['calibrated_here'] else ''})",
             f"  {'':<18}{'Brian2':>12}{'DYNAP-SE1 emu':>16}"]
    for label, key, fmt in rows:
        if key in b and key in c:
            lines.append(f"  {label:<18}{fmt.format(b[key]):>12}{fmt.format(c[key]):>16}")
    return lines


def compare_warnings(result: dict) -> list[str]:
    """What makes the chip's figures above say less than they seem to: a side no better than a bump
    that never moves (metrics.still_warning), a calibration that is not a line or is another chip's."""
    from ..analysis.metrics import still_warning

    out = []
    for label, key in (("Brian2", DEFAULT_TARGET), ("DYNAP-SE1 emulator", EMULATED_TARGET)):
        warning = still_warning(result[key]) if "mae_deg" in result[key] else (
            f"warning: {label}: no angle was decoded after the cue (the bump died): no error to compare")
        if warning:
            out.append(warning.replace("warning: ", f"warning: {label}: ", 1))
    problems = result.get("calibration_problems") or []
    if problems:
        out.append(f"warning: the chip's speed(k) is not a line, so its {result['deg_per_s_per_connection']:.1f} deg/s "
                   "per connection misdescribes it: " + "; ".join(problems))
    measured = result.get("calibration_mismatch_seed")
    if measured is not None and measured != result["mismatch_seed"]:
        out.append(f"warning: the calibration was measured on mismatch seed {measured}, this run is chip "
                   f"{result['mismatch_seed']}: it does not apply")
    return out
