"""`ringc run --target dynapse1 ...` and `ringc calibrate`: the emulator driven
from a placement, with results written as JSON and figures.

- protocols: see protocols.py;
- calibrate: the velocity sweep (k = -K..K) gives the measured speed(k) table
  and the weighted fit's degrees per second per connection, both written into
  the placement's `velocity` section with the mismatch seed they were measured on;
- tracking: a velocity trace v(t) becomes a schedule k(t) (encoding.py:
  sigma-delta dithering on the table, or rounding v / gain), updated every host
  period; the angle is decoded by PVA over populations and compared with the
  truth (a CSV) or the integrated velocity.

Length (over 500 lines): each protocol's run, its printed lines and its files are kept together,
so what a command prints and what it writes are read (and kept honest) side by side."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ....analysis.metrics import error_summary
from ....errors import InputError
from ....fileio import make_dir, write_json
from ....results import public
from ..hardware.placement import Placement
from .encoding import k_schedule_dither, k_schedule_round
from .protocols import (
    SWEEP_RUN_S,
    ChipSession,
    acceleration,
    cued_populations,
    drift,
    sweep_measure,
    sweep_summary,
    translation,
    velocity_sweep,
)


@dataclass
class Loaded:
    placement: Placement
    spec: object | None
    origin: str

    @property
    def board(self):
        return self.placement.board


def load_chip(spec_path: str | Path | None, target: str, placement_path: str | Path | None = None,
              unchecked: bool = False, warn=print) -> Loaded:
    """A placement from a file (what the chip would be programmed with), else compiled from the spec.
    A file that fails the design-rule check is refused with the DRC's words, unless
    `unchecked`: then it runs as the chip would (neurons the board lacks cannot be
    programmed and are left out, with a warning)."""
    from ....errors import DesignRuleError
    from .. import check_placement
    from ..hardware.placement_file import load_placement

    if placement_path is not None:
        placement = load_placement(placement_path)
        errors = [v for v in check_placement(placement) if v.severity == "error"]
        if errors and not unchecked:
            lines = [v.line() for v in errors[:5]] + ([f"... and {len(errors) - 5} more"] if len(errors) > 5 else [])
            raise DesignRuleError(f"{placement_path} fails the design-rule check ({len(errors)} errors):\n  "
                                  + "\n  ".join(lines) + f"\n`ringc check {placement_path}` prints the whole report; "
                                  "--unchecked runs it anyway, as the chip would")
        trim = placement.document.get("trim") or {}
        if trim and not trim.get("accepted", True):
            failed = [c.get("check") for c in trim.get("checks", []) if not c.get("ok")]
            warn(f"warning: {placement_path} was written by `ringc trim --keep-failed`: its chip failed the acceptance "
                 f"checks ({', '.join(map(str, failed)) or 'see trim.checks'}); it may not integrate velocity")
        if errors:
            placement, dropped = on_board_only(placement)
            warn(f"warning: running a placement with {len(errors)} design-rule errors (--unchecked)"
                 + (f"; {dropped} neurons the board lacks are left out" if dropped else ""))
        return Loaded(placement, None, str(placement_path))
    from .... import compile_loaded
    from ....spec import load_spec

    spec = load_spec(spec_path)
    compiled = compile_loaded(spec, spec_path, target)
    if not compiled.fits:
        raise DesignRuleError(f"{spec_path}: does not fit board {compiled.board.name!r}: {compiled.errors[0].line()} "
                         f"(`ringc check {spec_path} --target {target}` prints the whole report)")
    return Loaded(compiled.placement, spec, str(spec_path))


def on_board_only(placement: Placement) -> tuple[Placement, int]:
    """The placement without neuron records the board cannot hold (the chip has no such address)."""
    board = placement.board

    def on_board(r) -> bool:
        return r["chip"] in board.chip_ids and 0 <= r["core"] < board.cores_per_chip and \
            0 <= r["neuron"] < board.neurons_per_core

    kept = [r for r in placement.neurons if on_board(r)]
    return placement.with_neurons(kept), len(placement.neurons) - len(kept)


def _emulator_cost(session: ChipSession, runs: int, seconds: float):
    from .... import cost

    return cost.check(cost.emulator_runs(len(session.placement.neurons), seconds, runs))


def _drift_lines(result: dict) -> list[str]:
    """In degrees (one population = 360/P deg), with the populations beside them."""
    per = 360.0 / result["populations"] if result.get("populations") else None

    def deg(x) -> str:
        return "lost" if x is None or not math.isfinite(x) else (f"{x * per:.0f} deg" if per else f"{x:g} populations")

    med = ", ".join(deg(m) for m in result["median_error_populations"])
    per_cue = ", ".join(f"{q}: {deg(e)}" for q, e in zip(result["cue_population"],
                                                        result["last_window_error_per_cue_populations"]))
    pooled = result["pooled_median_error_populations"]
    unit = f" (one population = {per:.0f} deg)" if per else ""
    lines = [f"drift: median error of the peak population per 0.5 s window after the cue: {med} (pooled {deg(pooled)}; "
             f"bump lost in {100 * result['bump_lost_fraction']:.0f}% of windows){unit}",
             f"  last window, error per cued population: {per_cue}"]
    lost = _lost_text(result.get("lost") or [], result.get("runs", 0))
    if lost:
        lines.append(f"  {lost}: the errors above are of the windows before")
    return lines


def _phase_lines(name: str, phases, lost_at_s=None) -> list[str]:
    def speed(p) -> str:
        return f"{p['speed_deg_s']:.1f} deg/s" if math.isfinite(p["speed_deg_s"]) else "no speed (no bump)"

    lost = f" (bump lost at {lost_at_s:.1f} s)" if lost_at_s is not None else ""
    return [f"{name}: " + "; ".join(f"{label} {speed(p)}" for label, p in phases) + lost]


def _lost_text(lost: list[dict], runs: int) -> str:
    """'bump lost on 3 of 10 runs (populations 0, 4, 7; at 1.0-1.1 s, after the 1 s cue)'."""
    if not lost:
        return ""
    times = [x["lost_at_s"] for x in lost]
    low, high = f"{min(times):.1f}", f"{max(times):.1f}"
    when = f"{low} s" if low == high else f"{low}-{high} s"
    after_cue = " just after the cue" if max(times) <= 1.5 else ""
    populations = ks_text(sorted({x["population"] for x in lost}))
    return f"bump lost on {len(lost)} of {runs} runs (cued populations {populations}; at {when}{after_cue})"


def sweep_lines(result: dict) -> list[str]:
    """The table per k with how many runs gave a speed and which lost the bump; the fits only over
    k's that gave one, with the k's they used and their intercept; where the table is not a line."""
    lines = ["velocity-sweep: k: mean deg/s +- 95% CI (runs that gave a speed of all runs)"]
    for x in result["per_k"]:
        runs = x.get("runs", x["n"])
        lost = _lost_text(x.get("lost") or [], runs)
        if x["n"] == 0:
            lines.append(f"  {x['k']}: no speed (0 of {runs} runs){': ' + lost if lost else ''}")
        else:
            lines.append(f"  {x['k']}: {x['mean_deg_s']:.1f} +- {x['ci95_half_width_deg_s']:.1f} ({x['n']} of {runs})"
                         + (f"; {lost}" if lost else ""))
    fit, moving = result.get("weighted_fit"), result.get("weighted_fit_moving")
    if fit is None:
        lines.append("  no fit: fewer than two k's gave a speed")
    else:
        lines.append(f"  weighted fit over k {ks_text(fit['ks'])}: {fit['slope_deg_s_per_connection']:.1f} deg/s per "
                     f"connection, intercept {fit['intercept_deg_s']:+.1f} deg/s, R^2 {fit['r_squared']:.3f}")
    if moving:
        lines.append(f"  weighted fit where the bump moves (k {ks_text(moving['ks'])}): "
                     f"{moving['slope_deg_s_per_connection']:.1f} deg/s per connection, intercept "
                     f"{moving['intercept_deg_s']:+.1f} deg/s, R^2 {moving['r_squared']:.3f}")
    lines += transfer_lines(result)
    return lines


def transfer_lines(result: dict) -> list[str]:
    """Whether speed(k) is a line (transfer.py), for k > 0 and (calibrate) k < 0."""
    lines = []
    for label, shape in (("k > 0", result.get("transfer")), ("k < 0, read as |k| and -speed", result.get("transfer_negative"))):
        if not shape:
            continue
        verdict = "a line" if shape["linear"] else "NOT a line"
        lines.append(f"  speed(k), {label}: {verdict}" + ("; " if shape["notes"] else "") + "; ".join(shape["notes"]))
        lines += [f"    - {problem}" for problem in shape["problems"]]
    return lines


def ks_text(ks: list[int]) -> str:
    from .transfer import _ks

    return _ks(list(ks))


def nothing_measured(name: str, result: dict) -> str | None:
    """Why a protocol's result holds no measurement (the bump died on every run), or None."""
    if name == "velocity-sweep" and not result.get("runs_measured"):
        lost = [x for r in result["per_k"] for x in r.get("lost") or []]
        return (f"velocity-sweep measured no speed at any k: {_lost_text(lost, result.get('runs', 0)) or 'no run had a bump'}"
                "; nothing was written. The ring does not hold a bump on this chip after the cue: raise the "
                "constant drive (IF_DC_P) or the excitatory weight, or choose typical neurons (`ringc probe`, "
                "`ringc compile --profile`)")
    if name == "drift":
        first_window_end = result["cue_s"] + result["window_s"]
        lost = result.get("lost") or []
        if result.get("bump_lost_fraction", 0.0) >= 1.0 or (
                len(lost) == result.get("runs") and all(x["lost_at_s"] <= first_window_end for x in lost)):
            return (f"drift measured no drift: {_lost_text(lost, result.get('runs', 0)) or 'every window was silent'}, "
                    f"within the first {result['window_s']:g} s window after the cue (what it shows there is the cue's "
                    "last spikes); nothing was written")
    if name in ("translation", "acceleration"):
        phases = result["phases"].values() if isinstance(result["phases"], dict) else result["phases"]
        if not any(math.isfinite(p["speed_deg_s"]) for p in phases):
            return f"{name} measured no speed in any phase (the bump was lost after the cue); nothing was written"
    return None


def _raster(name: str, steps_of):
    def plot(path: Path, result: dict, session: ChipSession) -> Path:
        from ....analysis import chip_plots

        return chip_plots.plot_raster(path, result["_run"], session, name, steps_of(result))
    return plot


def _plot_drift(path, result, session):
    from ....analysis import chip_plots

    return chip_plots.plot_drift(path, result)


def _plot_sweep(path, result, session):
    from ....analysis import chip_plots

    return chip_plots.plot_velocity_sweep(path, result)


@dataclass(frozen=True)
class Protocol:
    """A hardware protocol of the paper (Fig. 3): how it runs, what it costs, how it reads and plots.
    `runs(session, repetitions)` is (emulator runs, seconds each), for the cost check before it starts."""

    name: str
    default_repetitions: int
    run: Callable[[ChipSession, int, object], dict]
    runs: Callable[[ChipSession, int], tuple[int, float]]
    lines: Callable[[dict], list[str]]
    plot: Callable[[Path, dict, ChipSession], Path]


PROTOCOLS: dict[str, Protocol] = {p.name: p for p in (
    Protocol("drift", 1, lambda s, reps, progress: drift(s, repetitions=reps),
             lambda s, reps: (len(cued_populations(s)) * reps, 6.0), _drift_lines, _plot_drift),
    Protocol("translation", 1, lambda s, reps, progress: translation(s), lambda s, reps: (1, 12.0),
             lambda r: _phase_lines("translation", r["phases"].items(), r.get("bump_lost_at_s")),
             _raster("translation", lambda r: [(2.0, r["k"]), (9.0, 0)])),
    Protocol("velocity-sweep", 10, lambda s, reps, progress: velocity_sweep(s, repetitions=reps, progress=progress),
             lambda s, reps: ((s.max_k + 1) * len(cued_populations(s)) * reps, SWEEP_RUN_S), sweep_lines, _plot_sweep),
    Protocol("acceleration", 1, lambda s, reps, progress: acceleration(s), lambda s, reps: (1, 2.0 * s.max_k + 3.0),
             lambda r: _phase_lines("acceleration", ((f"k={p['k']} at {p['t_s'][0]:g} s", p) for p in r["phases"]),
                                    r.get("bump_lost_at_s")),
             _raster("acceleration", lambda r: [(p["t_s"][0], p["k"]) for p in r["phases"]])),
)}


def protocol(name: str) -> Protocol:
    if name not in PROTOCOLS:
        raise InputError(f"--protocol: expected one of {', '.join(PROTOCOLS)} (got {name!r})")
    return PROTOCOLS[name]


def protocol_runs(name: str, session: ChipSession, repetitions: int | None = None) -> int | None:
    """How many emulator runs a protocol makes (the progress line's total); None for a single run."""
    chosen = protocol(name)
    runs, _ = chosen.runs(session, repetitions or chosen.default_repetitions)
    return runs if name == "velocity-sweep" else None


def run_protocol(name: str, session: ChipSession, repetitions: int | None = None, progress=None) -> dict:
    chosen = protocol(name)
    repetitions = repetitions or chosen.default_repetitions
    _emulator_cost(session, *chosen.runs(session, repetitions))
    return chosen.run(session, repetitions, progress)


def write_protocol(name: str, result: dict, session: ChipSession, out_dir: Path, plot: bool) -> list[Path]:
    make_dir(out_dir)
    paths = [write_json(out_dir / f"{name}.json", {**public(result), "mismatch_seed": session.mismatch_seed})]
    if "_run" in result:            # the board's recording format: `ringc decode` reads it back
        from .recording_file import recording_metadata, write_events_csv

        steps = ([(2.0, result["k"]), (9.0, 0)] if name == "translation" else [(p["t_s"][0], p["k"]) for p in result["phases"]])
        cue_population = result.get("cue_population", 0)
        metadata = recording_metadata(name, result["_run"].duration_s, session.placement, k_steps=steps,
                                      mismatch_seed=session.mismatch_seed, ring=session.ring, cue_s=1.0,
                                      cue_angle_deg=float(session.record["population_angle_deg"][cue_population]),
                                      seed=result.get("seed", 0))
        paths.append(write_events_csv(out_dir / f"{name}.events.csv", result["_run"].events, metadata))
    if plot:
        paths.append(protocol(name).plot(out_dir / f"{name}.png", result, session))
    return paths


def protocol_lines(name: str, result: dict) -> list[str]:
    return protocol(name).lines(result)


def calibration_runs(session: ChipSession, repetitions: int) -> int:
    """Emulator runs of `calibrate`: every k = -K..K, cued population and repetition."""
    return (2 * session.max_k + 1) * len(cued_populations(session)) * repetitions


def velocity_connections_of(session: ChipSession) -> int:
    """How many velocity CAM connections the placement has for this ring's neurons."""
    ring_neurons = {tuple(key) for key in (((r["chip"], r["core"], r["neuron"]) for r in session.placement.neurons
                                            if r.get("ring") == session.ring))}
    return sum(1 for c in session.placement.velocity_connections if tuple(c["neuron"]) in ring_neurons)


def calibrate(session: ChipSession, repetitions: int = 3, progress=None, populations=None, measure=None,
              board: bool = False) -> tuple[Placement, dict]:
    """(calibrated placement, sweep result): the speed(k) table for k = -K..K and the
    deg/s per connection of the weighted fit where the bump moves (all k if it never
    stops), written into `velocity` with the mismatch seed of this chip, and whether
    that table is a line (`calibration.linear`, `calibration.problems`: transfer.py).
    Refused before any run when the ring has no velocity connections (nothing to measure);
    NothingMeasured when no run gave a speed. measure(ks, repetitions, progress, populations)
    -> (speeds, lost): the runs (default: the session's batched emulator runs, sweep_measure;
    trim: host_sweep.sweep_through_host); board: measured on a board (no mismatch seed recorded)."""
    from ....errors import NothingMeasured

    if session.max_k < 1 or velocity_connections_of(session) == 0:
        raise InputError(f"ring {session.ring}: the placement has no velocity connections (velocity.connections "
                         f"lists none for its neurons; velocity_max_connections {session.max_k}): there is no k to "
                         "calibrate; compile the spec again (`ringc compile ... --target dynapse1`)")
    populations = cued_populations(session) if populations is None else populations
    if not board:
        _emulator_cost(session, (2 * session.max_k + 1) * len(populations) * repetitions, SWEEP_RUN_S)
    ks = range(-session.max_k, session.max_k + 1)
    # every k's runs in one batch of batches, so the threads stay busy to the end
    speeds, lost = (sweep_measure(session, ks, repetitions, progress, populations) if measure is None
                    else measure(ks, repetitions, progress, populations))
    sweep = sweep_summary(session, list(range(0, session.max_k + 1)), repetitions, populations, speeds, lost)
    every_k = sweep_summary(session, list(range(-session.max_k, session.max_k + 1)), repetitions, populations, speeds,
                            lost)
    sweep = {**sweep, "per_k": every_k["per_k"], "speeds_deg_s": every_k["speeds_deg_s"],   # the fit: k >= 0
             "transfer_negative": every_k["transfer_negative"], "runs": every_k["runs"],
             "runs_measured": every_k["runs_measured"]}
    table = {x["k"]: x["mean_deg_s"] for x in sweep["per_k"] if x["n"] > 0}
    fit = sweep["weighted_fit_moving"] or sweep["weighted_fit"]
    if fit is None or not table or not all(math.isfinite(x) for x in [fit["slope_deg_s_per_connection"],
                                                                       *table.values()]):
        lost_runs = [x for r in sweep["per_k"] for x in r["lost"]]
        raise NothingMeasured(f"the calibration measured no bump speed ({len(lost_runs)} of {sweep['runs']} runs lost "
                              "the bump after the cue, the others gave no speed at two k's or more); the placement "
                              "is left as it was\n" + "\n".join(sweep_lines(sweep)))
    problems = [f"{label}: {p}" for label, shape in (("k > 0", sweep["transfer"]),
                                                    ("k < 0", sweep["transfer_negative"])) if shape
                for p in shape["problems"]]
    placement = session.placement.with_ring_calibration(
        session.ring, deg_per_s_per_connection=fit["slope_deg_s_per_connection"],
        speed_table_deg_s={str(k): round(table[k], 4) for k in sorted(table)},
        calibration={
            "method": "velocity-sweep k = -K..K: mean speed per k (speed_table_deg_s) and the inverse-variance "
                      "weighted line fit where the bump moves", "ks": fit["ks"],
            "intercept_deg_s": fit["intercept_deg_s"], "r_squared": fit["r_squared"],
            "repetitions_per_population": repetitions, "cued_populations": sweep["cued_populations"],
            "mismatch_seed": None if board else session.mismatch_seed, "onset_k": fit["ks"][0],
            "linear": not problems, "problems": problems,
            "unmeasured_ks": sorted(set(range(-session.max_k, session.max_k + 1)) - set(table)),
        })
    return (placement if board else placement.with_measurement("calibration", session.mismatch_seed)), sweep


def calibration_hint(origin: str) -> str:
    """What to type to calibrate what was run (commands that work as printed)."""
    import shlex

    if origin.endswith(".json"):
        return f"run `ringc calibrate --placement {shlex.quote(origin)}` first"
    return (f"run `ringc calibrate {shlex.quote(origin)} --target dynapse1 -o cal` first, then give "
            f"`--placement cal/placement.json` instead of the spec")


def k_schedule(session: ChipSession, velocity, start_s: float, encoding: str = "dither",
               origin: str = "PLACEMENT") -> tuple[list[tuple[float, int]], str]:
    """(the host's k(t) for a velocity Signal, the encoding used: dithering needs a table,
    without one the placement's gain is rounded; encoding.py)."""
    record = session.placement.ring_calibration(session.ring)
    table = record.get("speed_table_deg_s")
    if encoding == "dither" and table:
        return k_schedule_dither(velocity.values, velocity.step_s, {int(k): v for k, v in table.items()},
                                 start_s), "dither"
    gain = record.get("deg_per_s_per_connection")
    if not gain or not math.isfinite(gain):
        raise InputError(f"the placement has no velocity calibration: {calibration_hint(origin)}")
    return k_schedule_round(velocity.values, velocity.step_s, gain, session.max_k, start_s), "round"


REANCHOR_RESET_S = 0.3   # the ring silenced first (the group's reset: IF_TAU1_N (7, 255), 0.5 s between runs)
REANCHOR_CUE_S = 0.2     # then a cue from the true angle (long enough to ignite a silent ring: README)


@dataclass(frozen=True)
class Delayed:
    """A signal (anything with .at(t)) that starts delay_s later, holding its first value before."""

    signal: object
    delay_s: float

    def at(self, time_s):
        return self.signal.at(np.maximum(np.asarray(time_s) - self.delay_s, 0.0))


def track(session: ChipSession, velocity, duration_s: float, cue_angle_rad: float, truth=None,
          cue_s: float | None = None, encoding: str = "dither", origin: str = "PLACEMENT", seed: int = 0,
          reanchor_s: float | None = None) -> dict:
    """Run the calibrated chip on a velocity Signal; decode; errors vs truth after the cue.

    The joint holds still at the cue angle while the cue runs (0..cue_s), then follows its
    trajectory: velocity and truth start at cue_s (the run lasts cue_s + duration_s). Why: a cue
    clamps the bump where it points, whatever the velocity connections do, so a joint that moved
    during the chip's 1 s cue left every estimate 13-17 deg behind from the start (issue 18).
    reanchor_s: every reanchor_s seconds the host silences the ring (REANCHOR_RESET_S, as the
    group reset theirs) and cues it from the true angle (REANCHOR_CUE_S): an absolute sensor, off
    by default; its errors are those of a re-anchored estimate, not of the ring. A cue alone cannot
    move a held bump (README)."""
    from ....trajectories.signals import Signal, integrate_angle

    cue_s = session.record["cue_duration_s"] if cue_s is None else cue_s
    cue_population = int(np.argmin(np.abs(np.angle(np.exp(1j * (session.angles - cue_angle_rad))))))
    still = int(round(cue_s / velocity.step_s))
    delayed_velocity = Signal(velocity.step_s, np.concatenate([np.zeros(still), velocity.values]))
    total_s = cue_s + duration_s
    steps, used = k_schedule(session, delayed_velocity, cue_s, encoding, origin)
    start_angle = float(session.angles[cue_population])
    true_at = (Delayed(truth, cue_s).at if truth is not None
               else lambda t: integrate_angle(start_angle, delayed_velocity, t))
    anchors = [] if not reanchor_s else [
        (float(true_at(np.array([t]))[0]), float(t), REANCHOR_CUE_S)
        for t in np.arange(cue_s + reanchor_s, total_s - REANCHOR_CUE_S, reanchor_s)]
    resets = [(start - REANCHOR_RESET_S, start) for _, start, _ in anchors]
    run, trace = session.run(total_s, cue_population, k_steps=steps, cue_s=cue_s, seed=seed, later_cues=anchors,
                             resets=resets)
    keep = trace.time_s >= cue_s
    t = trace.time_s[keep]
    true = true_at(t)
    errors = error_summary(trace.angle_rad[keep], true, cue_angle_rad).as_degrees()
    return {"duration_s": duration_s, "trajectory_start_s": cue_s, "spikes": int(len(run.events)),
            "k_changes": len(steps), "encoding": used, "reanchor_s": reanchor_s,
            "cue_angle_deg": math.degrees(float(session.angles[cue_population])),
            "mismatch_seed": session.mismatch_seed, "errors": errors,
            "_run": run, "_trace": trace, "_truth": (t, true), "_steps": steps, "_anchors": anchors}


def track_files(loaded: Loaded, session: ChipSession, spec_path, velocity_path, truth_path, duration_s,
                encoding: str = "dither", cue_angle_rad: float | None = None, warn=print,
                reanchor_s: float | None = None) -> dict:
    """track() with the velocity from a CSV (or the spec), the truth from a CSV (or integrated);
    cue_angle_rad overrides the spec's (or the placement's) cue angle."""
    from ....analysis.truth import cue_truth_warning, read_truth
    from ....trajectories.signals import hold_on_grid, read_velocity_csv, velocity_signal

    spec = loaded.spec
    if velocity_path is None and spec is None:
        raise InputError("a placement has no velocity of its own: give --velocity FILE (`ringc trajectory limited "
                         "-o traj` writes traj/velocity.csv) or a --protocol (drift, translation, "
                         "velocity-sweep, acceleration)")
    duration_s = duration_s or (spec.simulation.duration if spec else None)
    if duration_s is None:
        raise InputError("give --duration with --placement")
    velocity = (hold_on_grid(*read_velocity_csv(velocity_path), duration_s) if velocity_path
                else velocity_signal(spec, spec_path, duration_s))
    cue_angle = spec.cue.angle if spec else math.radians(session.record["cue_angle_deg"])
    cue_angle = cue_angle if cue_angle_rad is None else cue_angle_rad
    truth = read_truth(truth_path) if truth_path else None
    warning = cue_truth_warning(cue_angle, 0.0, truth)
    if warning:
        warn(warning)
    return track(session, velocity, duration_s, cue_angle, truth, encoding=encoding, origin=loaded.origin,
                 reanchor_s=reanchor_s)


def tracking_lines(session: ChipSession, result: dict) -> list[str]:
    e = result["errors"]
    anchored = (f", re-anchored every {result['reanchor_s']:g} s (a {REANCHOR_RESET_S:g} s reset, then a "
                f"{REANCHOR_CUE_S:g} s cue)" if result.get("reanchor_s") else "")
    lines = [f"{session.ring} on the emulated chip (mismatch seed {session.mismatch_seed}): {result['duration_s']:g} s "
             f"from the end of the {result['trajectory_start_s']:g} s cue (the joint held still during it){anchored}, "
             f"{result['spikes']} spikes, {result['k_changes']} k changes",
             f"  error vs truth: MAE {e['mae_deg']:.2f} deg, RMSE {e['rmse_deg']:.2f} deg, max {e['max_deg']:.2f} deg"]
    if "still_mae_deg" in e:       # absent when no sample was decoded (the bump died)
        lines.append(f"  a bump that never moves from the cue: MAE {e['still_mae_deg']:.2f} deg")
    return lines


def write_tracking(result: dict, session: ChipSession, out_dir: Path, plot: bool = False) -> list[Path]:
    """tracking.json (summary), spikes.npz (samna-like events), decoded.csv (PVA trace and truth),
    and with plot, tracking.png (raster, decoded vs truth)."""
    from ....fileio import write_npz
    from ....spec.csvfile import write_columns
    from .recording_file import recording_metadata, write_events_csv

    make_dir(out_dir)
    run, trace = result["_run"], result["_trace"]
    t_true, true = result["_truth"]
    paths = [write_json(out_dir / "tracking.json", public(result)),
             write_npz(out_dir / "spikes.npz", events=run.events, time_s=run.time_s,
                       population=session.population[run.neuron_index],
                       k_steps=np.array(result["_steps"], dtype=float).reshape(-1, 2)),
             write_columns(out_dir / "decoded.csv", {
                 "time": ("s", trace.time_s), "decoded": ("deg", np.degrees(trace.angle_rad)),
                 "truth": ("deg", np.degrees(np.interp(trace.time_s, t_true, true)))}),
             write_events_csv(out_dir / "events.csv", run.events, recording_metadata(
                 "tracking", run.duration_s, session.placement, k_steps=result["_steps"],
                 mismatch_seed=session.mismatch_seed, ring=session.ring, cue_s=result["trajectory_start_s"],
                 trajectory_start_s=result["trajectory_start_s"], cue_angle_deg=result["cue_angle_deg"],
                 reanchor_s=result["reanchor_s"]))]
    if plot:
        from ....analysis import chip_plots

        paths.append(chip_plots.plot_tracking(out_dir / "tracking.png", result, session))
    return paths
