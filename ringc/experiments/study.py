"""The paper's simulation study (Brian2), one function per experiment:

- ring360: unbounded ring driven by the instantaneous joint velocity, 900 ms after the cue;
- neck: limited and wide iCub neck-yaw motion, bounded vs unbounded ring, driven only by the
  target velocity commands; paired comparison over the same trajectories;
- size: MAE against the number of neurons N;
- rate: MAE against the bump's peak rate, swept through the constant drive.
Trials are independent (one random trajectory each, seed = base seed + trial) and run in
parallel on the machine's cores. Every number in a result carries its trial count and seeds."""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
from scipy import stats

from ..parallel.pool import pool_map
from ..results import public
from ..spec import Spec
from ..spec.models import VelocityMap
from ..trajectories.neck import PAPER_SPEED_DEG_S, PHASES, neck_trajectory, numpy_neck
from .trials import (  # noqa: F401  (in study.py before 0.2.0: old imports keep working)
    CODEGENS,
    MAX_BATCH_SYNAPSES,
    STUDY_CODEGEN,
    Trial,
    batches,
    bundled_spec,
    moving,
    paper_trajectory,
    resolved_codegen,
    run_batch,
    run_trial,
    run_trials,
    study_codegen,
    trial_result,
    trial_spec,
    trial_velocity,
)

NECK_SPEC = "icub_neck_yaw.yaml"
PAPER = {  # SUMMARY.md
    "ring360": {"mae_deg": "< 5"},
    "neck": {"limited": {"bounded": "4.6 +- 3.2", "unbounded": "5.2 +- 3.8", "p": 0.14},
             "wide": {"bounded": "10.7 +- 5.4", "unbounded": "12.4 +- 8.6", "p": 0.007}},
    "size": "MAE saturates at ~10 deg from 60 neurons",
    "rate": "lower rates worsen accuracy; ~100 Hz minimises the error",
}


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


def sized_specs(base: Spec, sizes, calibrate_each: bool, workers: int | None = None) -> tuple[dict, dict]:
    """({N: the spec at N}, {N: its calibration}): with calibrate_each, each N's g_sin, velocity
    map and out-of-range margin fitted (_calibration_for, in parallel), else the spec's own."""
    specs = {n: base.model_copy(update={"ring": base.ring.model_copy(update={"neurons": n})}) for n in sizes}
    if not calibrate_each:
        return specs, {}
    from .boundary_fit import with_margin

    calibration = dict(zip(sizes, pool_map(_calibration_for, [specs[n] for n in sizes], workers)))
    specs = {n: s.model_copy(update={"kernel": s.kernel.model_copy(update={
        "g_sin": calibration[n]["g_sin"],
        "velocity_map": VelocityMap(**calibration[n]["velocity_map"]) if calibration[n]["velocity_map"] else None})})
        for n, s in specs.items()}
    specs = {n: s if calibration[n]["margin_rad"] is None else with_margin(s, calibration[n]["margin_rad"])
             for n, s in specs.items()}
    return specs, calibration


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
    specs, calibration = sized_specs(base, sizes, calibrate_each, workers)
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
