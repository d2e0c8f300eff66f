"""`ringc run --target dynapse1 ...` and `ringc calibrate`: the emulator driven
from a placement, with results written as JSON and figures.

- protocols: see chip_protocols.py;
- calibrate: the velocity sweep's weighted fit gives degrees per second per
  connection, written into the placement's `velocity` section;
- tracking: a velocity trace v(t) becomes a schedule k(t) = round(v / (deg/s
  per connection)), clipped to +-K and updated every host period; the angle is
  decoded by PVA over populations and compared with the integrated truth."""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.metrics import error_summary
from ..errors import InputError
from ..fileio import write_json
from .chip_protocols import ChipSession, acceleration, drift, translation, velocity_sweep

HOST_PERIOD_S = 0.05   # how often the host rewrites velocity CAM slots


@dataclass
class Loaded:
    placement: dict
    board: object
    spec: object | None
    origin: str


def load_chip(spec_path: str | Path | None, target: str = "dynapse1", placement_path: str | Path | None = None) -> Loaded:
    """A placement from a file (what the chip would be programmed with), else compiled from the spec."""
    from ..backends.dynapse1.placement_file import load_placement

    if placement_path is not None:
        placement, board = load_placement(placement_path)
        return Loaded(placement, board, None, str(placement_path))
    from .. import compile_loaded
    from ..spec import load_spec

    spec = load_spec(spec_path)
    compiled = compile_loaded(spec, spec_path, target)
    if not compiled.fits:
        raise InputError(f"{spec_path}: does not fit board {compiled.board.name!r}: {compiled.errors[0].line()} "
                         f"(`ringc check {spec_path} --target {target}` prints the whole report)")
    return Loaded(compiled.placement, compiled.board, spec, str(spec_path))


def public(result: dict) -> dict:
    return {k: v for k, v in result.items() if not k.startswith("_")}


def run_protocol(name: str, session: ChipSession, repetitions: int | None = None, progress=None) -> dict:
    if name == "drift":
        return drift(session, repetitions=repetitions or 1)
    if name == "translation":
        return translation(session)
    if name == "velocity-sweep":
        return velocity_sweep(session, repetitions=repetitions or 10, progress=progress)
    if name == "acceleration":
        return acceleration(session)
    raise InputError(f"unknown protocol {name!r}")


def write_protocol(name: str, result: dict, session: ChipSession, out_dir: Path, plot: bool) -> list[Path]:
    from ..analysis import chip_plots

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [write_json(out_dir / f"{name}.json", public(result))]
    if plot:
        if name == "drift":
            paths.append(chip_plots.plot_drift(out_dir / "drift.png", result))
        elif name == "velocity-sweep":
            paths.append(chip_plots.plot_velocity_sweep(out_dir / "velocity-sweep.png", result))
        else:
            steps = [(2.0, result["k"]), (9.0, 0)] if name == "translation" else \
                [(p["t_s"][0], p["k"]) for p in result["phases"]]
            paths.append(chip_plots.plot_raster(out_dir / f"{name}.png", result["_run"], session, name, steps))
    return paths


def protocol_lines(name: str, result: dict) -> list[str]:
    if name == "drift":
        med = ", ".join(f"{m:g}" for m in result["median_error_populations"])
        return [f"drift: median peak-population error per 0.5 s window: {med} (pooled "
                f"{result['pooled_median_error_populations']:g} populations; bump lost in "
                f"{100 * result['bump_lost_fraction']:.0f}% of windows)"]
    if name in ("translation", "acceleration"):
        phases = result["phases"].items() if name == "translation" else \
            ((f"k={p['k']} at {p['t_s'][0]:g} s", p) for p in result["phases"])
        return [f"{name}: " + "; ".join(f"{label} {p['speed_deg_s']:.1f} deg/s" for label, p in phases)]
    fit, moving = result["weighted_fit"], result["weighted_fit_moving"]
    lines = ["velocity-sweep: k: mean deg/s +- 95% CI (n)"]
    lines += [f"  {x['k']}: {x['mean_deg_s']:.1f} +- {x['ci95_half_width_deg_s']:.1f} ({x['n']})" for x in result["per_k"]]
    lines.append(f"  weighted fit over all k: {fit['slope_deg_s_per_connection']:.1f} deg/s per connection, "
                 f"R^2 {fit['r_squared']:.3f}")
    if moving:
        lines.append(f"  weighted fit where the bump moves (k {moving['ks'][0]}..{moving['ks'][-1]}): "
                     f"{moving['slope_deg_s_per_connection']:.1f} deg/s per connection, R^2 {moving['r_squared']:.3f}")
    return lines


def calibrate(session: ChipSession, repetitions: int = 3, progress=None) -> tuple[dict, dict]:
    """(calibrated placement, sweep result): deg/s per connection from the weighted fit
    where the bump moves (all k if it never stops), written into `velocity`."""
    sweep = velocity_sweep(session, repetitions=repetitions, progress=progress)
    fit = sweep["weighted_fit_moving"] or dict(sweep["weighted_fit"], ks=[x["k"] for x in sweep["per_k"]])
    placement = copy.deepcopy(session.placement)
    placement["velocity"]["deg_per_s_per_connection"] = fit["slope_deg_s_per_connection"]
    placement["velocity"]["calibration"] = {
        "method": "velocity-sweep, inverse-variance weighted line fit", "ks": fit["ks"],
        "intercept_deg_s": fit["intercept_deg_s"], "r_squared": fit["r_squared"],
        "repetitions_per_population": repetitions, "mismatch_seed": session.mismatch_seed,
        "onset_k": fit["ks"][0],
    }
    return placement, sweep


def k_schedule(velocity_rad_s: np.ndarray, step_s: float, deg_per_s_per_connection: float, max_k: int,
               start_s: float, host_period_s: float = HOST_PERIOD_S) -> list[tuple[float, int]]:
    """The host's k(t): v averaged over each host period, divided by the calibrated gain."""
    if not deg_per_s_per_connection or not math.isfinite(deg_per_s_per_connection):
        raise InputError("the placement has no velocity calibration: run `ringc calibrate SPEC --target dynapse1` first")
    per = max(1, int(round(host_period_s / step_s)))
    steps, last = [], 0
    for i in range(0, len(velocity_rad_s), per):
        t = i * step_s
        if t < start_s:
            continue
        v_deg = math.degrees(float(np.mean(velocity_rad_s[i:i + per])))
        k = int(np.clip(round(v_deg / deg_per_s_per_connection), -max_k, max_k))
        if k != last:
            steps.append((t, k))
            last = k
    return steps


def track(session: ChipSession, velocity, duration_s: float, cue_angle_rad: float, truth=None,
          cue_s: float | None = None) -> dict:
    """Run the calibrated chip on a velocity Signal; decode; errors vs truth (after the cue)."""
    from ..trajectories.signals import integrate_angle

    cue_s = session.record["cue_duration_s"] if cue_s is None else cue_s
    cue_population = int(np.argmin(np.abs(np.angle(np.exp(1j * (session.angles - cue_angle_rad))))))
    steps = k_schedule(velocity.values, velocity.step_s, session.placement["velocity"]["deg_per_s_per_connection"],
                       session.max_k, cue_s)
    run, trace = session.run(duration_s, cue_population, k_steps=steps, cue_s=cue_s)
    keep = trace.time_s >= cue_s
    t = trace.time_s[keep]
    true = truth.at(t) if truth is not None else integrate_angle(float(session.angles[cue_population]), velocity, t)
    errors = error_summary(trace.angle_rad[keep], true).as_degrees()
    return {"duration_s": duration_s, "spikes": int(len(run.events)), "k_changes": len(steps),
            "errors": errors, "_run": run, "_trace": trace, "_truth": (t, true), "_steps": steps}


def track_files(loaded: Loaded, session: ChipSession, spec_path, velocity_path, truth_path, duration_s) -> dict:
    """track() with the velocity from a CSV (or the spec), the truth from a CSV (or integrated)."""
    from ..trajectories.signals import hold_on_grid, read_velocity_csv, velocity_signal
    from .tracking import read_truth

    spec = loaded.spec
    if velocity_path is None and spec is None:
        raise InputError("give --velocity FILE (or a spec whose velocity section names one)")
    duration_s = duration_s or (spec.simulation.duration if spec else None)
    if duration_s is None:
        raise InputError("give --duration with --placement")
    velocity = (hold_on_grid(*read_velocity_csv(velocity_path), duration_s) if velocity_path
                else velocity_signal(spec, spec_path, duration_s))
    cue_angle = spec.cue.angle if spec else math.radians(session.record["cue_angle_deg"])
    return track(session, velocity, duration_s, cue_angle, read_truth(truth_path) if truth_path else None)


def tracking_lines(session: ChipSession, result: dict) -> list[str]:
    e = result["errors"]
    return [f"{session.ring} on the emulated chip (mismatch seed {session.mismatch_seed}): {result['duration_s']:g} s, "
            f"{result['spikes']} spikes, {result['k_changes']} k changes",
            f"  error vs truth: MAE {e['mae_deg']:.2f} deg, RMSE {e['rmse_deg']:.2f} deg, max {e['max_deg']:.2f} deg"]


def write_tracking(result: dict, out_dir: Path) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    return write_json(out_dir / "tracking.json", public(result))
