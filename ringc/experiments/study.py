"""The paper's simulation study (Brian2), one function per experiment:

- ring360: unbounded ring driven by the instantaneous joint velocity, 900 ms after the cue;
- neck: limited and wide iCub neck-yaw motion, bounded vs unbounded ring, driven only by the
  target velocity commands; paired comparison over the same trajectories;
- size: MAE against the number of neurons N;
- rate: MAE against the bump's peak rate, swept through the constant drive.
Trials are independent (one random trajectory each, seed = base seed + trial) and run in
parallel on the machine's cores. Every number in a result carries its trial count and seeds."""
from __future__ import annotations

import functools
import math
import os
import signal
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures.process import BrokenProcessPool
from contextlib import nullcontext
from contextvars import ContextVar
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

import numpy as np
from scipy import stats

from ..guard import end_pool, raise_if_signalled, worker_init
from ..spec import Spec, load_spec
from ..spec.models import VelocityMap
from ..trajectories.neck import PAPER_SPEED_DEG_S, PHASES, NeckTrajectory, neck_trajectory, numpy_neck
from .results import public

NECK_SPEC = "icub_neck_yaw.yaml"
CODEGENS = ("auto", "numpy", "cython")
# Brian2's runtime code generation for the study's networks. `ringc experiment` sets it (default
# auto: cython where it compiles here, about 5x faster on the study's batches with the same
# results, tests/experiments/test_codegen.py); library calls keep numpy unless they set it.
STUDY_CODEGEN: ContextVar[str] = ContextVar("ringc_study_codegen", default="numpy")


def study_codegen(codegen: str):
    """Run the study's networks with this Brian2 runtime codegen (numpy or cython) in this block."""
    from .distributed import bound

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
PAPER = {  # SUMMARY.md
    "ring360": {"mae_deg": "< 5"},
    "neck": {"limited": {"bounded": "4.6 +- 3.2", "unbounded": "5.2 +- 3.8", "p": 0.14},
             "wide": {"bounded": "10.7 +- 5.4", "unbounded": "12.4 +- 8.6", "p": 0.007}},
    "size": "MAE saturates at ~10 deg from 60 neurons",
    "rate": "lower rates worsen accuracy; ~100 Hz minimises the error",
}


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


def pool_map(func, items: list, workers: int | None = None):
    """`map(func, items)` over forked worker processes (each builds its own Brian2
    network), or Dask tasks inside distributed.scheduler(address), in order. If the
    caller stops early (Ctrl-C, SIGTERM, an error) the workers are ended at once (the
    Dask tasks cancelled), none is left running."""
    from .distributed import SCHEDULER, dask_map

    workers = workers or os.cpu_count() or 1
    if SCHEDULER.get() is not None:
        yield from dask_map(func, items, SCHEDULER.get(), workers)
        return
    if workers == 1 or len(items) <= 1:
        yield from map(func, items)
        return
    pool = ProcessPoolExecutor(max_workers=min(workers, len(items)), mp_context=get_context("fork"),
                               initializer=worker_init)
    processes, futures, done = [], [], 0
    try:
        for item in items:
            futures.append(pool.submit(func, item))
            processes = processes or list(getattr(pool, "_processes", {}).values())   # all forked at the first
        for future in futures:
            yield _result_unless_signalled(future)
            done += 1
    except BrokenProcessPool as exc:
        pool.shutdown(wait=True)             # every worker reaped: their exit codes are final
        raise _lost_worker(processes, len(items), done) from exc
    except BaseException:
        end_pool(pool)
        raise
    finally:
        pool.shutdown()


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:                      # a real-time signal has no name in the enum
        return f"signal {number}"


def _lost_worker(processes, total: int, done: int):
    """What a dead worker means for the user: which one, how it died, what to do. When one worker
    dies the pool sends SIGTERM to the others, so the one that died is the one that did not get
    SIGTERM (SIGKILL: the out-of-memory killer or a user; another signal: a crash in native code)."""
    from ..errors import WorkerLost

    ended = [(process.pid, process.exitcode) for process in processes if process.exitcode not in (None, 0)]
    first = [(pid, code) for pid, code in ended if code != -signal.SIGTERM] or ended
    where = f"after {done} of {total} batches of trials had finished; nothing was written"
    if not first:
        return WorkerLost(f"a worker process ended abruptly {where}")
    pid, code = first[0]
    if code == -signal.SIGKILL:
        return WorkerLost(f"worker process {pid} died (SIGKILL: killed from outside ringc, often by the system's "
                          f"out-of-memory killer) {where}. Run the same command again (every trial is seeded, so the "
                          "results are the same); if memory ran out, give `ringc experiment` fewer --workers or a "
                          "shorter --duration")
    how = _signal_name(-code) if code < 0 else f"exit code {code}"
    return WorkerLost(f"worker process {pid} died ({how}) {where}. A crash like this in a worker (Brian2's compiled "
                      "code, NumPy) will likely repeat: run again with --debug and report it with the command")


def _result_unless_signalled(future, poll_s: float = 0.5):
    """future.result(), looking every poll_s for a signal whose exception a finalizer dropped:
    a wait on a worker is where a run of minutes would otherwise carry on after Ctrl-C."""
    while True:
        try:
            return future.result(timeout=poll_s)
        except FutureTimeout:
            if future.done():               # the job's own TimeoutError, not the poll's
                raise
            raise_if_signalled()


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


def unbounded(spec: Spec) -> Spec:
    return spec.model_copy(update={"joint_limits": None})


def mean_sd(values) -> dict:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    return {"mean": float(v.mean()) if len(v) else float("nan"),
            "sd": float(v.std(ddof=1)) if len(v) > 1 else 0.0, "n": int(len(v))}


def paired(a, b) -> dict:
    """Paired t-test and Wilcoxon signed-rank test of a vs b (same trajectories)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 2 or np.allclose(a, b):
        return {"t_test_p": 1.0, "wilcoxon_p": 1.0, "n": int(len(a))}
    return {"t_test_p": float(stats.ttest_rel(a, b).pvalue), "wilcoxon_p": float(stats.wilcoxon(a, b).pvalue),
            "mean_difference_deg": float((a - b).mean()), "n": int(len(a))}


def ring360(trials: int = 20, seed: int = 0, duration_s: float = 1.0, spec: Spec | None = None,
            workers: int | None = None) -> dict:
    """Unbounded ring over the full circle, driven by the instantaneous velocity; 100 ms cue + 900 ms."""
    spec = unbounded(spec or bundled_spec("paper_ring120.yaml"))
    trajs = [numpy_neck("ring360", duration_s, seed + t, limits_deg=(-1e6, 1e6), start_hold_s=spec.cue.duration)
             for t in range(trials)]
    results = run_trials([Trial(spec, tr, use_instantaneous_velocity=True) for tr in trajs], workers, "ring360")
    return {"experiment": "ring360", "spec": spec.name, "trials": trials, "seeds": [seed + t for t in range(trials)],
            "duration_s": duration_s, "mae_deg": mean_sd([r["mae_deg"] for r in results]),
            "paper": PAPER["ring360"], "per_trial": public(results), "_results": results}


def neck(trials: int = 20, seed: int = 0, duration_s: float = 12.0, spec: Spec | None = None,
         source: str = "auto", workers: int | None = None) -> dict:
    bounded = spec or bundled_spec(NECK_SPEC)
    out = {"experiment": "neck", "spec": bounded.name, "trials": trials, "duration_s": duration_s,
           "seeds": [seed + t for t in range(trials)], "paper": PAPER["neck"], "regimes": {}, "_results": {}}
    for regime in ("limited", "wide"):
        trajs = moving([neck_trajectory(regime, duration_s, seed + t, source) for t in range(trials)], duration_s)
        jobs = [Trial(m, tr) for tr in trajs for m in (bounded, unbounded(bounded))]
        results = run_trials(jobs, workers, f"neck {regime}")
        b, u = results[0::2], results[1::2]
        out["_results"][regime] = {"bounded": b, "unbounded": u, "trajectories": trajs}
        out["regimes"][regime] = {
            "source": trajs[0].source,
            "bounded": mean_sd([r["mae_deg"] for r in b]), "unbounded": mean_sd([r["mae_deg"] for r in u]),
            "paired": paired([r["mae_deg"] for r in b], [r["mae_deg"] for r in u]),
            "window_mae_deg": {m: [mean_sd(w)["mean"] for w in zip(*[r["window_mae_deg"] for r in rs])]
                               for m, rs in (("bounded", b), ("unbounded", u))},
            "phase_mae_deg": {m: {p: mean_sd([r["phase_mae_deg"][p] for r in rs]) for p in PHASES}
                              for m, rs in (("bounded", b), ("unbounded", u))},
            "per_trial": {"bounded": public(b), "unbounded": public(u)},
        }
    return out


def sample_statistics(bounded: np.ndarray, unbounded: np.ndarray) -> dict:
    """The paper's statistic on one trajectory: per model the mean |error| +- its SD over samples
    (ddof 0, as the group's np.std), and paired tests over the samples both decoded."""
    both = np.isfinite(bounded) & np.isfinite(unbounded)
    return {"bounded": sample_mean_sd(bounded), "unbounded": sample_mean_sd(unbounded),
            "paired": paired(bounded[both], unbounded[both])}


def sample_mean_sd(errors_deg: np.ndarray) -> dict:
    """Mean +- SD (ddof 0) over the decoded samples of one run."""
    e = errors_deg[np.isfinite(errors_deg)]
    return {"mean": float(e.mean()) if len(e) else float("nan"), "sd": float(e.std()) if len(e) else 0.0,
            "n": int(len(e))}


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


def neck_paper(seed: int = 0, spec: Spec | None = None, source: str = "auto", workers: int | None = None,
               amplitude_deg: dict | None = None, speed_deg_s: float = PAPER_SPEED_DEG_S,
               duration_s: float | None = None, trials: int = 1) -> dict:
    """The neck experiment on the paper's protocol: per regime ONE trajectory of alternating
    constant-speed sweeps (`paper_sweeps`), the ring given sign(velocity) x speed, bounded and
    unbounded rings on it, MAE +- SD over 50 ms samples and paired tests over samples. With a
    deterministic spec (noise_sigma 0) seeds change nothing; trials > 1 repeat the run on seeds
    seed..seed+trials-1 (each its own statistic; the first is the headline)."""
    bounded = spec or bundled_spec(NECK_SPEC)
    seeds = [seed + t for t in range(trials)]
    out = {"experiment": "neck_paper", "protocol": "paper", "spec": bounded.name, "trials": trials, "seeds": seeds,
           "speed_deg_s": speed_deg_s, "paper": PAPER["neck"], "regimes": {}, "_results": {}}
    for regime in ("limited", "wide"):
        traj = paper_trajectory(bounded, regime, source, (amplitude_deg or {}).get(regime), speed_deg_s, duration_s)
        models = [m.model_copy(update={"simulation": m.simulation.model_copy(update={"seed": s})})
                  for s in seeds for m in (bounded, unbounded(bounded))]
        results = run_trials([Trial(m, traj, paper_samples=True) for m in models], workers, f"neck (paper) {regime}")
        runs = [sample_statistics(b["_samples"][1], u["_samples"][1]) for b, u in zip(results[0::2], results[1::2])]
        out["_results"][regime] = {"bounded": results[0::2], "unbounded": results[1::2], "trajectories": [traj]}
        out["regimes"][regime] = {
            "source": traj.source, "duration_s": traj.duration_s,
            "reached_deg": [float(np.degrees(traj.angle_rad.min())), float(np.degrees(traj.angle_rad.max()))],
            **runs[0], "per_seed": runs}
    out["duration_s"] = max(r["duration_s"] for r in out["regimes"].values())
    return out


NECK3_SPEC = "icub_neck3.yaml"


def neck3(trials: int = 20, seed: int = 0, duration_s: float = 12.0, spec: Spec | None = None,
          source: str = "auto", workers: int | None = None) -> dict:
    """The neck experiment on every joint of a 3-joint spec (pitch, roll, yaw): per trial one
    3-DOF trajectory (MuJoCo: the joints move together), each joint's bounded and unbounded
    ring tracking its own joint; all rings of a regime batched into a few networks."""
    from ..trajectories.neck import neck3_trajectories

    spec = spec or bundled_spec(NECK3_SPEC)
    joints = spec.joint_specs()
    if any(j.joint_limits is None for j in joints):
        from ..errors import InputError

        raise InputError(f"neck3 compares bounded and unbounded rings: every joint of {spec.name} needs joint_limits")
    limits = {j.name: (math.degrees(j.joint_limits.lower), math.degrees(j.joint_limits.upper)) for j in joints}
    out = {"experiment": "neck3", "spec": spec.name, "trials": trials, "duration_s": duration_s,
           "seeds": [seed + t for t in range(trials)], "joints": list(limits),
           "limits_deg": {n: list(v) for n, v in limits.items()}, "paper": PAPER["neck"], "regimes": {},
           "_results": {}}
    for regime in ("limited", "wide"):
        trajs = [neck3_trajectories(regime, duration_s, seed + t, limits, source) for t in range(trials)]
        for name in limits:
            moving([tr[name] for tr in trajs], duration_s)
        jobs = [Trial(m, tr[j.name]) for tr in trajs for j in joints for m in (j, unbounded(j))]
        results = run_trials(jobs, workers, f"neck3 {regime}")
        per_joint, raw = {}, {}
        for k, j in enumerate(joints):
            b = results[2 * k::2 * len(joints)]
            u = results[2 * k + 1::2 * len(joints)]
            raw[j.name] = {"bounded": b, "unbounded": u, "trajectories": [tr[j.name] for tr in trajs]}
            per_joint[j.name] = {
                "bounded": mean_sd([r["mae_deg"] for r in b]), "unbounded": mean_sd([r["mae_deg"] for r in u]),
                "paired": paired([r["mae_deg"] for r in b], [r["mae_deg"] for r in u]),
                "per_trial": {"bounded": public(b), "unbounded": public(u)}}
        out["_results"][regime] = raw
        out["regimes"][regime] = {"source": trajs[0][joints[0].name].source, "joints": per_joint}
    return out


def _calibration_for(spec: Spec) -> dict:
    """g_sin refined for this spec, its velocity map and (with joint limits) its out-of-range
    margin (worker entry point for size(calibrate_each=True)): calibrate_spec without the
    (g_inh, g_cos) grid."""
    from .calibration import calibrate_spec

    calibrated, report = calibrate_spec(spec, grid=False, transfer=True)
    vmap = calibrated.kernel.velocity_map
    margin = None if calibrated.joint_limits is None else calibrated.joint_limits.out_of_range.margin
    return {**report["g_sin"]["best"], "velocity_map": vmap.model_dump() if vmap else None, "margin_rad": margin}


def size(sizes=(20, 40, 60, 90, 120, 180, 240), trials: int = 5, seed: int = 0, duration_s: float = 12.0,
         regime: str = "wide", spec: Spec | None = None, source: str = "auto", workers: int | None = None,
         calibrate_each: bool = False, protocol: str = "study") -> dict:
    """calibrate_each: refine g_sin and measure the velocity map for every N first (otherwise
    every N uses the spec's g_sin and map). protocol "paper": every N on the paper's one
    trajectory of the regime (`paper_trajectory`), MAE +- SD over its 50 ms samples."""
    base = spec or bundled_spec(NECK_SPEC)
    if protocol == "paper":
        trials, trajs = 1, [paper_trajectory(base, regime, source)]
        duration_s = trajs[0].duration_s
    else:
        trajs = moving([neck_trajectory(regime, duration_s, seed + t, source) for t in range(trials)], duration_s)
    specs = {n: base.model_copy(update={"ring": base.ring.model_copy(update={"neurons": n})}) for n in sizes}
    calibration = {}
    if calibrate_each:
        calibration = dict(zip(sizes, pool_map(_calibration_for, [specs[n] for n in sizes], workers)))
        specs = {n: s.model_copy(update={"kernel": s.kernel.model_copy(update={
            "g_sin": calibration[n]["g_sin"],
            "velocity_map": VelocityMap(**calibration[n]["velocity_map"]) if calibration[n]["velocity_map"] else None})})
            for n, s in specs.items()}
        from .boundary_fit import with_margin

        specs = {n: s if calibration[n]["margin_rad"] is None else with_margin(s, calibration[n]["margin_rad"])
                 for n, s in specs.items()}
    jobs = [Trial(specs[n], tr, paper_samples=protocol == "paper") for n in sizes for tr in trajs]
    results = run_trials(jobs, workers, "size")
    per = {n: results[i * trials:(i + 1) * trials] for i, n in enumerate(sizes)}
    mae = {n: sample_mean_sd(per[n][0]["_samples"][1]) if protocol == "paper" else
           mean_sd([r["mae_deg"] for r in per[n]]) for n in sizes}
    return {"experiment": "size" if protocol == "study" else "size_paper", "protocol": protocol, "spec": base.name,
            "regime": regime, "trials": trials, "duration_s": duration_s, "source": trajs[0].source,
            "seeds": [seed + t for t in range(trials)], "paper": PAPER["size"],
            "calibrate_each": calibrate_each,
            "per_size": [{"neurons": n, "g_sin": specs[n].kernel.g_sin, "gain": calibration.get(n, {}).get("gain"),
                          "margin_deg": None if specs[n].joint_limits is None else
                          math.degrees(specs[n].joint_limits.out_of_range.margin),
                          "mae_deg": mae[n],
                          "peak_rate_hz": mean_sd([r["peak_rate_hz"] for r in per[n]])} for n in sizes]}


def rate(drives=(1.1, 1.3, 1.6, 2.0, 2.5, 3.2, 4.0, 5.0), trials: int = 5, seed: int = 0, duration_s: float = 12.0,
         regime: str = "wide", spec: Spec | None = None, source: str = "auto", workers: int | None = None) -> dict:
    base = spec or bundled_spec(NECK_SPEC)
    trajs = moving([neck_trajectory(regime, duration_s, seed + t, source) for t in range(trials)], duration_s)
    neuron = base.ring.neuron
    jobs = [Trial(base.model_copy(update={"ring": base.ring.model_copy(update={
        "neuron": neuron.model_copy(update={"drive": d})})}), tr) for d in drives for tr in trajs]
    results = run_trials(jobs, workers, "rate")
    per = {d: results[i * trials:(i + 1) * trials] for i, d in enumerate(drives)}
    return {"experiment": "rate", "spec": base.name, "regime": regime, "trials": trials, "duration_s": duration_s,
            "seeds": [seed + t for t in range(trials)], "paper": PAPER["rate"],
            "per_drive": [{"drive": d, "peak_rate_hz": mean_sd([r["peak_rate_hz"] for r in per[d]]),
                           "mae_deg": mean_sd([r["mae_deg"] for r in per[d]])} for d in drives]}


@dataclass(frozen=True)
class Experiment:
    """One experiment of the study: its function, defaults, the per-trial network sizes
    (for the cost check before it starts) and which options it takes."""

    name: str
    run: object
    default_trials: int
    default_duration_s: float
    neurons_per_condition: tuple[int | None, ...]     # None: the spec's N
    takes_source: bool = True
    takes_calibrate_each: bool = False
    paper_protocol: object = None       # the function of `--protocol paper`, where the paper had one

    def function(self, protocol: str):
        """The study's function, or the paper protocol's."""
        from ..errors import InputError

        if protocol == "paper":
            if self.paper_protocol is None:
                raise InputError(f"--protocol paper: expected experiment neck or size (the paper's tracking "
                                 f"protocol has no {self.name} form)")
            return self.paper_protocol
        return self.run

    def kwargs(self, trials, seed, workers, duration_s, spec, source, calibrate_each, protocol: str = "study",
               paper_options: dict | None = None) -> dict:
        """The function's arguments from the command line's (an option it does not take is refused)."""
        from ..errors import InputError

        if protocol != "paper" and paper_options:
            raise InputError(f"{', '.join(paper_options)}: options of --protocol paper")
        if protocol == "paper" and self.name == "size" and (trials or duration_s):
            raise InputError("size --protocol paper runs each N once on the paper's trajectory: drop --trials and "
                             "--duration")
        out = {"seed": seed, "workers": workers, **({"protocol": "paper"} if protocol == "paper" and
                                                    self.name == "size" else {})}
        if protocol == "paper" and paper_options:
            if self.name != "neck":
                raise InputError(f"{', '.join(paper_options)}: options of `experiment neck --protocol paper`")
            out.update(paper_options)
        if trials:
            out["trials"] = trials
        if duration_s:
            out["duration_s"] = duration_s
        if spec is not None:
            out["spec"] = spec
        if source and self.takes_source:
            out["source"] = source
        if calibrate_each:
            if not self.takes_calibrate_each:
                raise InputError(f"--calibrate-each does not apply to `ringc experiment {self.name}`")
            out["calibrate_each"] = True
        return out

    def precheck(self, trials: int | None, duration_s: float | None, spec: Spec | None, workers: int | None) -> None:
        """Refuse the experiment over the cost limits before any trajectory is generated."""
        from .. import cost

        trials = trials or self.default_trials
        duration_s = duration_s or self.default_duration_s
        base = spec.ring.neurons if spec else 120
        per = [cost.brian2_run(n or base, duration_s) for n in self.neurons_per_condition for _ in range(trials)]
        cost.check(cost.in_parallel(f"experiment {self.name}: {len(per)} trials of {duration_s:g} s", per,
                                    workers or os.cpu_count() or 1))


EXPERIMENTS: dict[str, Experiment] = {e.name: e for e in (
    Experiment("ring360", ring360, 20, 1.0, (None,), takes_source=False),
    Experiment("neck", neck, 20, 12.0, (None, None), paper_protocol=neck_paper),
    Experiment("neck3", neck3, 20, 12.0, (None,) * 6),
    Experiment("size", size, 5, 12.0, tuple(size.__defaults__[0]), takes_calibrate_each=True, paper_protocol=size),
    Experiment("rate", rate, 5, 12.0, (None,) * len(rate.__defaults__[0])),
)}
