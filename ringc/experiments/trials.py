"""Trials of the Brian2 study: one (spec, trajectory) each, batched as rings of a few networks
that run on every core (`run_trials`), and the errors of each (`trial_result`). The study's
experiments (study.py) and the calibrations (calibration.py, boundary_fit.py,
calibration_check.py) all run their networks through here, so none of them imports another
for it."""
from __future__ import annotations

import functools
import math
import os
from contextlib import nullcontext
from contextvars import ContextVar
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.pva import decode_result
from ..parallel.pool import pool_map
from ..spec import Spec, load_spec
from ..trajectories.neck import PAPER_SPEED_DEG_S, PHASES, NeckTrajectory

CODEGENS = ("auto", "numpy", "cython")


# Brian2's runtime code generation for the study's networks. `ringc experiment` sets it (default
# auto: cython where it compiles here, about 5x faster on the study's batches with the same
# results, tests/experiments/test_codegen.py); library calls keep numpy unless they set it.
STUDY_CODEGEN: ContextVar[str] = ContextVar("ringc_study_codegen", default="numpy")


def study_codegen(codegen: str):
    """Run the study's networks with this Brian2 runtime codegen (numpy or cython) in this block."""
    from ..parallel.distributed import bound

    return bound(STUDY_CODEGEN, codegen)


def resolved_codegen(requested: str) -> str:
    """auto: cython where Brian2 can build Cython extensions here (Cython and a C compiler), else numpy."""
    if requested != "auto":
        return requested
    return "cython" if _cython_available() else "numpy"


@functools.cache
def _cython_available() -> bool:
    try:
        from brian2.codegen.runtime.cython_rt import CythonCodeObject

        return bool(CythonCodeObject.is_available())
    except Exception:      # no Cython, no compiler, or a broken toolchain: numpy it is
        return False


def bundled_spec(name: str) -> Spec:
    from importlib import resources

    return load_spec(Path(str(resources.files("ringc.data.specs").joinpath(name))))


@dataclass(frozen=True)
class Trial:
    """Everything a worker needs (picklable)."""

    spec: Spec
    trajectory: NeckTrajectory
    use_instantaneous_velocity: bool = False
    paper_samples: bool = False       # also the paper's 50 ms samples (paper_sample_errors)


def trial_spec(trial: Trial) -> Spec:
    """The trial's spec: cued at the trajectory's first angle."""
    cue_angle = float(trial.trajectory.angle_rad[0])
    return trial.spec.model_copy(update={"cue": trial.spec.cue.model_copy(update={"angle": cue_angle})})


def trial_velocity(trial: Trial):
    from ..trajectories.signals import hold_on_grid

    traj = trial.trajectory
    velocity = np.gradient(traj.angle_rad, traj.time_s) if trial.use_instantaneous_velocity else traj.command_rad_s
    return hold_on_grid(traj.time_s, velocity, traj.duration_s)


def run_trial(trial: Trial) -> dict:
    """One Brian2 run on one trajectory (one network per trial; run_batch is the fast form)."""
    from .. import compile as ringc_compile

    spec = trial_spec(trial)
    result = ringc_compile(spec).run(trial.trajectory.duration_s, velocity=trial_velocity(trial).values)
    return trial_result(trial, spec, result)


def run_batch(trials: list[Trial], codegen: str = "numpy") -> list[dict]:
    """Trials as rings of one Brian2 network (same time step and duration): per trial, the
    same result as run_trial (noise off: the same spikes; see tests/experiments), with either
    runtime codegen."""
    from ..backends.brian2.model import batch_model

    specs = [trial_spec(t) for t in trials]
    names = [f"trial{i}" for i in range(len(trials))]
    model = batch_model(specs, names, {name: trial_velocity(t) for name, t in zip(names, trials)}, codegen=codegen)
    results = model.run_all(max(t.trajectory.duration_s for t in trials))
    return [trial_result(t, spec, results[name]) for t, spec, name in zip(trials, specs, names)]


def trial_result(trial: Trial, spec: Spec, result) -> dict:
    """Errors of one trial's run: overall, per 1 s window and per motion phase."""
    from ..analysis.metrics import angular_error, bump_health, bump_profile_hz
    from ..analysis.pva import decode_result

    traj = trial.trajectory
    trace = decode_result(result)
    settle = spec.cue.start + spec.cue.duration
    keep = (trace.time_s >= settle) & np.isfinite(trace.angle_rad)
    truth = np.interp(trace.time_s, traj.time_s, traj.angle_rad)
    err = np.degrees(np.abs(angular_error(trace.angle_rad, truth)))
    phase = traj.phase[np.clip(np.searchsorted(traj.time_s, trace.time_s), 0, len(traj.phase) - 1)]
    windows = {}
    for w in range(int(math.ceil(traj.duration_s))):
        sel = keep & (trace.time_s >= w) & (trace.time_s < w + 1)
        windows[w] = float(err[sel].mean()) if sel.any() else float("nan")
    rates = bump_profile_hz(result.spike_times_s, result.spike_indices, result.preferred_angle_rad, trace.time_s,
                            trace.angle_rad, settle, result.duration_s, result.pva_window_s)
    samples = {"_samples": paper_sample_errors(result, settle, traj)} if trial.paper_samples else {}
    return {
        **samples,
        "mae_deg": float(err[keep].mean()) if keep.any() else float("nan"),
        "decoded_fraction": float(keep.sum() / max(1, (trace.time_s >= settle).sum())),
        "window_mae_deg": [windows[w] for w in sorted(windows)],
        "phase_mae_deg": {name: float(err[keep & (phase == i)].mean()) if (keep & (phase == i)).any() else None
                          for i, name in enumerate(PHASES)},
        "peak_rate_hz": bump_health(rates).peak_rate_hz,
        "_trace": (trace.time_s, trace.angle_rad), "_truth": (traj.time_s, traj.angle_rad),
    }


PAPER_SAMPLE_S = 0.05


def paper_sample_errors(result, settle_s: float, traj: NeckTrajectory) -> tuple[np.ndarray, np.ndarray]:
    """(time_s, |error| deg) on the paper's samples: the PVA of non-overlapping 50 ms windows that
    start after the cue, each against the truth at the window's middle (the group compared it with
    the angle at the window's start, half a window behind the bump: 1.5 deg at 60 deg/s). A
    window without spikes is an error of NaN (left out of the statistics, which count their n)."""
    from ..analysis.metrics import angular_error
    from ..analysis.pva import pva

    trace = pva(result.spike_times_s, result.spike_indices, result.preferred_angle_rad, result.duration_s,
                PAPER_SAMPLE_S, PAPER_SAMPLE_S, result.joint_centre_rad)
    keep = trace.time_s - PAPER_SAMPLE_S >= settle_s - 1e-9
    t = trace.time_s[keep]
    truth = np.interp(t - PAPER_SAMPLE_S / 2, traj.time_s, traj.angle_rad)
    return t, np.degrees(np.abs(angular_error(trace.angle_rad[keep], truth)))


MAX_BATCH_SYNAPSES = 4_000_000
"""Rings per network are capped so one batch stays near 1 GB (every synapse holds three weights)."""


def batches(trials: list[Trial], workers: int) -> list[list[int]]:
    """Trial indices grouped into networks: same time step and duration in one network, the
    groups split so each worker gets a share, none above MAX_BATCH_SYNAPSES."""
    groups: dict[tuple, list[int]] = {}
    for i, t in enumerate(trials):
        groups.setdefault((t.spec.simulation.dt, t.trajectory.duration_s), []).append(i)
    out = []
    for members in groups.values():
        synapses = sum(trials[i].spec.ring.neurons ** 2 for i in members)
        parts = max(min(workers, len(members)), math.ceil(synapses / MAX_BATCH_SYNAPSES))
        out += [list(chunk) for chunk in np.array_split(members, parts) if len(chunk)]
    return out


def trials_cost(trials: list[Trial], workers: int | None = None, label: str = ""):
    from .. import cost

    per = [cost.brian2_run(t.spec.ring.neurons, t.trajectory.duration_s, t.spec.simulation.dt) for t in trials]
    return cost.in_parallel(f"{len(trials)} {label} trials".replace("  ", " "), per, workers or os.cpu_count() or 1)


def run_trials(trials: list[Trial], workers: int | None = None, label: str = "", progress: bool = True) -> list[dict]:
    """Trials batched into a few Brian2 networks (batches()), the networks in parallel; results
    in trial order; progress on stderr."""
    from .. import cost

    cost.check(trials_cost(trials, workers, label))
    from ..progress import Progress

    groups = batches(trials, workers or os.cpu_count() or 1)
    out: list[dict | None] = [None] * len(trials)
    run = functools.partial(run_batch, codegen=resolved_codegen(STUDY_CODEGEN.get()))
    results = pool_map(run, [[trials[i] for i in g] for g in groups], workers)
    shown = Progress(f"{label} trials".strip(), total=len(trials)) if progress else None
    detail = f" ({len(groups)} network(s) of up to {max(map(len, groups))} rings, run whole)"
    try:
        with shown.heartbeat(detail) if shown else nullcontext(lambda steps: None) as done:
            for group, batch in zip(groups, results):
                for i, result in zip(group, batch):
                    out[i] = result
                done(len(group))
    finally:
        results.close()
        if shown:
            shown.close()
    return out


def moving(trajectories: list[NeckTrajectory], duration_s: float) -> list[NeckTrajectory]:
    """The trajectories, unless none moves (too short for a movement after the first hold): their
    MAE would be 0.00 +- 0.00 and say nothing. (A short run may leave some trials still; the
    report marks such a run as a short form.)"""
    if not any(np.any(tr.command_rad_s) for tr in trajectories):
        from ..errors import InputError

        raise InputError(f"--duration {duration_s:g} s: none of the {len(trajectories)} trajectories moves (each "
                         "starts with a 0.5 s hold and plans a first movement of at least 0.3 s ending 0.2 s before "
                         "the end); give --duration 1 or more")
    return trajectories


def paper_trajectory(spec: Spec, regime: str, source: str = "auto", amplitude_deg: float | None = None,
                     speed_deg_s: float = PAPER_SPEED_DEG_S, duration_s: float | None = None) -> NeckTrajectory:
    """The paper's sweeps within the spec's joint limits, starting when its cue ends."""
    from ..errors import InputError
    from ..trajectories.neck import paper_sweeps

    if spec.joint_limits is None:
        raise InputError(f"the paper protocol sweeps between joint limits: {spec.name} needs joint_limits")
    start_s = spec.cue.start + spec.cue.duration
    if duration_s is not None and duration_s < start_s + 1.0:
        raise InputError(f"--duration {duration_s:g} s: the paper protocol sweeps after the {start_s:g} s cue; give "
                         f"at least {start_s + 1.0:g} s (the paper's: 8.45 s limited, 13.95 s wide)")
    limits_deg = (math.degrees(spec.joint_limits.lower), math.degrees(spec.joint_limits.upper))
    return paper_sweeps(regime, limits_deg, amplitude_deg, speed_deg_s, duration_s, spec.cue.start + spec.cue.duration,
                        source)


def constant_velocity_runs(runs: list[tuple[object, float]], duration_s: float) -> list[tuple[object, object, float]]:
    """(result, PVA trace, settle) of each (spec, constant velocity) run: the cue, then duration_s
    at the velocity. All runs are rings of one Brian2 network (the specs share cue timing and
    time step), so a calibration costs a few network runs, not one per point."""
    from ..backends.brian2.model import batch_model

    settle = runs[0][0].cue.start + runs[0][0].cue.duration
    names = [f"run{i}" for i in range(len(runs))]
    model = batch_model([spec for spec, _ in runs], names, codegen=resolved_codegen(STUDY_CODEGEN.get()))
    model.run_all(settle)
    results = model.run_all(duration_s, velocity={name: float(v) for name, (_, v) in zip(names, runs)})
    return [(results[name], decode_result(results[name]), settle) for name in names]
