"""Tracking protocol behind `ringc run` and `ringc demo`: simulate a spec with a
velocity input, decode by PVA, compare with a ground truth, write the results."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _as_spec, compile_loaded
from ..analysis.metrics import bump_health, bump_profile_hz, error_summary, still_warning
from ..analysis.pva import AngleTrace, decode_result
from ..analysis.truth import Truth, cue_truth_warning, read_truth
from ..fileio import make_dir, write_json, write_npz
from ..spec.csvfile import write_columns
from ..trajectories.signals import Signal, hold_on_grid, read_velocity_csv


@dataclass(frozen=True)
class Tracking:
    name: str
    result: object  # backend RunResult
    trace: AngleTrace
    truth: Truth | None
    summary: dict
    warnings: tuple[str, ...] = ()


def summarise(result, trace: AngleTrace, truth: Truth | None, settle_s: float, cue_angle_rad: float | None = None) -> dict:
    """Duration, bump rates after the cue (bump-centred), and errors against the truth (after settle_s),
    with the MAE of a bump held at cue_angle_rad beside them."""
    n = len(result.preferred_angle_rad)
    rates = bump_profile_hz(result.spike_times_s, result.spike_indices, result.preferred_angle_rad,
                            trace.time_s, trace.angle_rad, settle_s, result.duration_s,
                            result.pva_window_s) \
        if result.duration_s > settle_s else np.zeros(n)
    health = bump_health(rates)
    summary = {
        "duration_s": result.duration_s, "spikes": int(len(result.spike_times_s)),
        "peak_rate_hz": health.peak_rate_hz, "mean_rate_in_bump_hz": health.mean_rate_in_bump_hz,
        "bump_width_neurons": health.width_neurons,
    }
    if truth is not None:
        keep = trace.time_s >= settle_s
        summary["errors"] = error_summary(trace.angle_rad[keep], truth.at(trace.time_s[keep]),
                                          cue_angle_rad).as_degrees()
    return summary


def one_joint(spec, joint: str | None, origin: str):
    """The spec of one ring: a single-ring spec as it is, a joint of a multi-joint spec by name."""
    from ..errors import InputError, Problem

    names = [j.name for j in spec.joints or ()]
    if joint is None and names:
        raise InputError([Problem(origin, None, None, "joints", f"expected --joint NAME: this spec has "
                                  f"{len(names)} joints ({', '.join(names)}) and a run decodes one "
                                  "(`ringc compile` builds them all as one network)")])
    if joint is not None and joint not in names:
        found = f"its joints are {', '.join(names)}" if names else "it has one ring and no joints"
        raise InputError([Problem(origin, None, None, "joints", f"expected a joint of the spec (got {joint!r}; "
                                  f"{found})")])
    return spec if joint is None else spec.joint(joint)


def _with_overrides(spec, seed: int | None, cue_angle_rad: float | None):
    if seed is not None:
        spec = spec.model_copy(update={"simulation": spec.simulation.model_copy(update={"seed": seed})})
    if cue_angle_rad is not None:
        spec = spec.model_copy(update={"cue": spec.cue.model_copy(update={"angle": cue_angle_rad})})
    return spec


def _refuse_late_start(path, time_s: np.ndarray, duration_s: float) -> None:
    if time_s[0] >= duration_s:
        from ..errors import DataFileError, Problem

        raise DataFileError([Problem(str(path), 2, None, "", f"expected the first sample before the run's end "
                                     f"(got time {time_s[0]:g} s, the run lasts {duration_s:g} s)")])


def _velocity_from_csv(path, duration_s: float) -> Signal:
    time_s, values = read_velocity_csv(path)
    _refuse_late_start(path, time_s, duration_s)
    return hold_on_grid(time_s, values, duration_s)


def commanded_truth(result, cue_angle_rad: float, time_s: np.ndarray) -> Truth:
    """With no --truth: the velocity the ring was given, integrated from the cue angle and held at
    the joint limits (what the joint would do if it followed its command)."""
    from ..trajectories.signals import commanded_angle

    return Truth(time_s, commanded_angle(cue_angle_rad, result.velocity, time_s, result.joint_limits_rad))


def _tracking(spec, result, truth: Truth | None, warning: str | None) -> Tracking:
    """Decode one ring's result and score it against the truth (or, without one, the commanded angle)."""
    trace = decode_result(result)
    settle = spec.cue.start + spec.cue.duration
    reference = truth if truth is not None else commanded_truth(result, spec.cue.angle, trace.time_s)
    moving = truth is not None or bool(np.any(result.velocity.values != 0))
    summary = {**summarise(result, trace, reference, settle, spec.cue.angle if moving else None),
               "spec": spec.name, "seed": spec.simulation.seed, "cue_angle_deg": float(np.degrees(spec.cue.angle)),
               "reference": "truth" if truth is not None else "commanded"}
    warnings = tuple(w for w in (warning, still_warning(summary["errors"]) if "errors" in summary else None) if w)
    return Tracking(spec.name, result, trace, truth, summary, warnings)


def _refuse_cue_after_the_run(spec, duration_s: float) -> None:
    """A --duration that ends before the cue starts (the spec alone is checked when it is read)."""
    if duration_s <= spec.cue.start:
        from ..errors import InputError

        raise InputError(f"--duration {duration_s:g} s ends before the cue starts ({spec.cue.start:g} s): no bump "
                         "would form")


def run_tracking(spec_or_path, velocity: Signal | str | Path | None = None, truth: Truth | str | Path | None = None,
                 duration_s: float | None = None, progress: bool = False, seed: int | None = None,
                 cue_angle_rad: float | None = None, joint: str | None = None) -> Tracking:
    """seed overrides simulation.seed; cue_angle_rad the spec's cue angle; joint picks one ring
    of a multi-joint spec (its inputs are the joint's). Without a truth the errors are against the
    commanded angle (`commanded_truth`)."""
    spec, spec_path = _as_spec(spec_or_path)
    spec = _with_overrides(one_joint(spec, joint, str(spec_path)), seed, cue_angle_rad)
    duration_s = spec.simulation.duration if duration_s is None else duration_s
    _refuse_cue_after_the_run(spec, duration_s)
    from .. import cost

    cost.check(cost.brian2_run(spec.ring.neurons, duration_s, spec.simulation.dt))
    if isinstance(velocity, (str, Path)):
        velocity = _velocity_from_csv(velocity, duration_s)
    if isinstance(truth, (str, Path)):
        truth = read_truth(truth)
    warning = cue_truth_warning(spec.cue.angle, spec.cue.start, truth)
    model = compile_loaded(spec, spec_path)
    result = model.run(duration_s, velocity=None if velocity is None else velocity.values, progress=progress)
    return _tracking(spec, result, truth, warning)


def _joint_columns(path, names: list[str], dimension: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A CSV with a 'time' column and one column per joint (named as the joint)."""
    from ..errors import InputError
    from ..spec.csvfile import check_time, read_columns

    clash = [name for name in names if name in ("time", "_line")]
    if clash:
        raise InputError(f"{path}: a joint named {clash[0]!r} cannot have a column of its own beside 'time'; rename "
                         "the joint")
    columns = read_columns(path, {"time": "time", **{name: dimension for name in names}})
    check_time(str(path), columns["time"], columns["_line"])
    return columns["time"], {name: columns[name] for name in names}


def run_joints(spec_or_path, velocity: str | Path | None = None, truth: str | Path | None = None,
               duration_s: float | None = None, progress: bool = False, seed: int | None = None) -> list[Tracking]:
    """Every joint of a multi-joint spec in one network (a ring each), decoded and scored per joint.
    velocity / truth: a CSV with a 'time' column and one column per joint (deg/s / deg) replacing
    the joints' own velocity inputs / scoring against them (default: each joint's commanded angle)."""
    spec, spec_path = _as_spec(spec_or_path)
    spec = _with_overrides(spec, seed, None)
    joints = spec.joint_specs()
    names = [j.name for j in joints]
    duration_s = spec.simulation.duration if duration_s is None else duration_s
    for joint in joints:
        _refuse_cue_after_the_run(joint, duration_s)
    from .. import cost

    cost.check(cost.brian2_run(sum(j.ring.neurons for j in joints), duration_s, spec.simulation.dt,
                               synapses=sum(float(j.ring.neurons) ** 2 for j in joints)))
    velocities = None
    if velocity is not None:
        time_s, columns = _joint_columns(velocity, names, "angular velocity")
        _refuse_late_start(velocity, time_s, duration_s)
        velocities = {name: hold_on_grid(time_s, columns[name], duration_s).values for name in names}
    truths = {name: None for name in names}
    if truth is not None:
        time_s, columns = _joint_columns(truth, names, "angle")
        truths = {name: Truth(time_s, columns[name]) for name in names}
    model = compile_loaded(spec, spec_path)
    results = model.run_all(duration_s, velocity=velocities, progress=progress)
    return [_tracking(j, results[j.name], truths[j.name], cue_truth_warning(j.cue.angle, j.cue.start, truths[j.name]))
            for j in joints]


def reference_angle(tracking: Tracking) -> tuple[str, np.ndarray]:
    """(column name, angle in rad on the trace's times) the run was scored against."""
    tr = tracking.trace
    if tracking.truth is not None:
        return "true_angle", tracking.truth.at(tr.time_s)
    return "commanded_angle", commanded_truth(tracking.result, np.radians(tracking.summary["cue_angle_deg"]),
                                              tr.time_s).angle_rad


def write_outputs(tracking: Tracking, out_dir: str | Path, plot: bool = False) -> list[Path]:
    out = Path(out_dir)
    make_dir(out)
    r, tr = tracking.result, tracking.trace
    reference, reference_rad = reference_angle(tracking)
    paths = [
        write_npz(out / "spikes.npz", time_s=r.spike_times_s, neuron=r.spike_indices,
                  preferred_angle_rad=r.preferred_angle_rad),
        write_npz(out / "decoded.npz", time_s=tr.time_s, angle_rad=tr.angle_rad, strength=tr.strength),
        write_columns(out / "spikes.csv", {"time": ("s", r.spike_times_s), "neuron": ("index", r.spike_indices)}),
        write_columns(out / "decoded.csv", {"time": ("s", tr.time_s), "angle": ("deg", np.degrees(tr.angle_rad)),
                                            reference: ("deg", np.degrees(reference_rad))}),
        write_json(out / "summary.json", tracking.summary),
    ]
    if plot:
        from ..analysis.plot import plot_run

        paths.append(plot_run(out / "run.png", r, tr, tr.time_s, reference_rad, title=tracking.name,
                              reference_label="true angle" if tracking.truth is not None else "commanded angle"))
    return paths


def write_joint_outputs(trackings: list[Tracking], out_dir: str | Path, plot: bool = False) -> list[Path]:
    """A folder per joint (as a one-ring run writes), summary.json with every joint, and one
    figure with a panel per joint."""
    out = Path(out_dir)
    paths = []
    for tracking in trackings:
        paths += write_outputs(tracking, out / tracking.name)
    paths.append(write_json(out / "summary.json", {t.name: t.summary for t in trackings}))
    if plot:
        from ..analysis.plot import plot_joints

        paths.append(plot_joints(out / "run.png", [(t.name, t.result, t.trace, reference_angle(t)[1],
                                                    "true angle" if t.truth is not None else "commanded angle")
                                                   for t in trackings]))
    return paths


def summary_lines(tracking: Tracking) -> list[str]:
    s = tracking.summary
    lines = [f"{tracking.name}: {s['duration_s']:g} s simulated, {s['spikes']} spikes",
             f"  bump after the cue: peak {s['peak_rate_hz']:.1f} Hz, mean {s['mean_rate_in_bump_hz']:.1f} Hz "
             f"over {s['bump_width_neurons']} neurons above half-peak"]
    if "errors" in s:
        e = s["errors"]
        against = "truth" if s.get("reference", "truth") == "truth" else \
            "the commanded angle (no --truth: its velocity from the cue, held at the limits)"
        lines.append(f"  error vs {against}: MAE {e['mae_deg']:.2f} deg, RMSE {e['rmse_deg']:.2f} deg, "
                     f"max {e['max_deg']:.2f} deg, decoded {100 * e['decoded_fraction']:.0f}% of samples")
        if "still_mae_deg" in e:
            lines.append(f"  a bump that never moves from the cue: MAE {e['still_mae_deg']:.2f} deg")
    return lines
