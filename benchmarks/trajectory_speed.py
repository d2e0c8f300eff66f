"""The MuJoCo neck trajectories of one neck study, in one run: as ringc makes them (MuJoCo's rollout,
the steps in C) against the baseline of one `mj_step` per 1 ms from Python, the same controls.

    python benchmarks/trajectory_speed.py [--trials 20] [--duration 12] [--repeats 3]

Prints the wall time of each (the best of --repeats), their ratio and whether every angle is
identical (it must be: the same mj_step calls)."""
from __future__ import annotations

import argparse
import math
import time

import numpy as np
from _say import say  # run as a script: benchmarks/ is on sys.path


def stepped(mujoco, reference: np.ndarray, limits) -> np.ndarray:
    """The baseline: the position actuator's target set, then one mj_step, per sample."""
    from ringc.trajectories.neck import NECK_MJCF, STEP_S

    model = mujoco.MjModel.from_xml_string(NECK_MJCF.format(dt=STEP_S, lo=limits[0], hi=limits[1], kp=100.0, kv=2.0))
    data = mujoco.MjData(model)
    angle = np.zeros_like(reference)
    for i, target in enumerate(reference):
        angle[i] = data.qpos[0]
        data.ctrl[0] = target
        mujoco.mj_step(model, data)
    return angle


def references(trials: int, duration_s: float):
    from ringc.trajectories.neck import ICUB_NECK_YAW_DEG, STEP_S, plan_movements, reference_and_command

    limits = tuple(math.radians(x) for x in ICUB_NECK_YAW_DEG)
    time_s = np.arange(int(round(duration_s / STEP_S))) * STEP_S
    out = []
    for regime in ("limited", "wide"):
        for seed in range(trials):
            plan = plan_movements(regime, duration_s, np.random.default_rng(seed), ICUB_NECK_YAW_DEG)
            out.append(reference_and_command(plan, time_s, limits)[0])
    return out, limits


def best_of(repeats: int, func):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = func()
        times.append(time.perf_counter() - start)
    return min(times), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="trajectories per regime (the study's default 20)")
    parser.add_argument("--duration", type=float, default=12.0, help="seconds each (the study's default 12)")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    import mujoco

    from ringc.trajectories.neck import _mujoco_follow

    refs, limits = references(args.trials, args.duration)
    say(f"{len(refs)} trajectories of {args.duration:g} s, Python mj_step loop")
    loop_s, loop = best_of(args.repeats, lambda: [stepped(mujoco, r, limits) for r in refs])
    say("the same, MuJoCo rollout (ringc)")
    ringc_s, ours = best_of(args.repeats, lambda: [_mujoco_follow(mujoco, r, limits) for r in refs])
    same = all(np.array_equal(a, b) for a, b in zip(loop, ours))
    print(f"{len(refs)} MuJoCo neck trajectories of {args.duration:g} s (best of {args.repeats}): "
          f"step loop {loop_s:.2f} s, rollout {ringc_s:.2f} s, ratio {loop_s / ringc_s:.2f}x, identical angles: {same}")


if __name__ == "__main__":
    main()
