"""iCub-like neck-yaw trajectories: ground-truth angle and the *target* velocity commands.

The iCub's position controller moves a joint with a minimum-jerk profile
theta(t) = theta_0 + D (10 s^3 - 15 s^4 + 6 s^5), s = t/T (ring-models 5.2).
The paper feeds the network only the target velocity commands, D/T over each
movement and 0 otherwise (no acceleration phases). Two regimes:
- `limited`: every target lies inside the joint range;
- `wide`: targets beyond the limits, so the joint stops at a limit while the
  command continues (where the bounded ring should help);
- `ring360`: a full-circle joint that keeps moving (steps of 30-90 deg at 60-180 deg/s).
Two generators give the same kind of trajectory: `numpy_neck` (the profile,
clipped at the limits) and, with the `mujoco` extra, `mujoco_neck` (a head on a
hinge with the iCub 2.x yaw limits, driven by a position actuator)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..spec.csvfile import read_columns, write_columns

STEP_S = 1e-3
PHASES = ("hold", "move", "limit")          # limit: commanded to move on, stopped by the joint limit
ICUB_NECK_YAW_DEG = (-50.0, 50.0)           # icub-models URDF, iCub 2.x heads (ring-models 5.1)


@dataclass(frozen=True)
class Movement:
    start_s: float
    duration_s: float
    target_rad: float


@dataclass(frozen=True)
class NeckTrajectory:
    time_s: np.ndarray
    angle_rad: np.ndarray       # ground truth (joint angle)
    command_rad_s: np.ndarray   # target velocity commands
    phase: np.ndarray           # index into PHASES
    regime: str
    source: str
    limits_rad: tuple[float, float]

    @property
    def duration_s(self) -> float:
        return float(len(self.time_s) * STEP_S)


def plan_movements(regime: str, duration_s: float, rng: np.random.Generator,
                   limits_deg=ICUB_NECK_YAW_DEG, start_hold_s: float = 0.5) -> list[Movement]:
    """Random targets and reference speeds (20-100 deg/s, the Gazebo neck limit), holds of 0.2-1 s."""
    lo, hi = limits_deg
    t, out, wide_side = start_hold_s, [], rng.choice([-1, 1])
    if regime == "ring360":     # keeps moving: 30-90 deg steps at 60-180 deg/s, short holds, the last one cut
        position = 0.0
        while t < duration_s:
            position += rng.choice([-1, 1]) * rng.uniform(30.0, 90.0)
            duration = abs(out[-1].target_rad - math.radians(position) if out else math.radians(position))
            duration = max(0.2, math.degrees(duration) / rng.uniform(60.0, 180.0))
            out.append(Movement(t, duration, math.radians(position)))
            t += duration + rng.uniform(0.05, 0.2)
        return out
    while t < duration_s - 0.2:
        if regime == "limited":
            target = rng.uniform(lo + 10.0, hi - 10.0)
        else:   # alternate sides, past the limit by 10-40 deg
            wide_side = -wide_side
            target = (hi + rng.uniform(10, 40)) if wide_side > 0 else (lo - rng.uniform(10, 40))
        speed = rng.uniform(20.0, 100.0)
        previous = out[-1].target_rad if out else 0.0
        distance = abs(math.radians(target) - float(np.clip(previous, math.radians(lo), math.radians(hi))))
        duration = max(0.3, math.degrees(distance) / speed)
        if t + duration > duration_s - 0.2 and not out and duration_s - 0.2 - t >= 0.3:
            # a short trajectory still moves once: as far as the speed goes in the time left
            duration = duration_s - 0.2 - t
            start = float(np.clip(previous, math.radians(lo), math.radians(hi)))
            target = math.degrees(start) + math.copysign(speed * duration, math.radians(target) - start)
        if t + duration > duration_s:
            break   # every movement ends inside the trajectory
        out.append(Movement(t, duration, math.radians(target)))
        t += duration + rng.uniform(0.2, 1.0)
    return out


def minimum_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5


def reference_and_command(movements: list[Movement], time_s: np.ndarray, limits_rad) -> tuple[np.ndarray, np.ndarray]:
    """The controller's reference (min-jerk from where the joint is, to the target) and the
    target velocity command D/T; the joint cannot pass a limit, so each movement starts from
    the clipped end of the last one."""
    lo, hi = limits_rad
    reference = np.zeros_like(time_s)
    command = np.zeros_like(time_s)
    position = 0.0
    for i, m in enumerate(movements):
        end = movements[i + 1].start_s if i + 1 < len(movements) else time_s[-1] + STEP_S
        span = (time_s >= m.start_s) & (time_s < end)
        delta = m.target_rad - position
        reference[span] = position + delta * minimum_jerk((time_s[span] - m.start_s) / m.duration_s)
        moving = span & (time_s < m.start_s + m.duration_s)
        command[moving] = delta / m.duration_s
        position = float(np.clip(m.target_rad, lo, hi))
    first = movements[0].start_s if movements else time_s[-1] + 1
    reference[time_s < first] = 0.0
    return reference, command


def phases(angle_rad: np.ndarray, command_rad_s: np.ndarray, limits_rad, tolerance_rad=math.radians(0.5)) -> np.ndarray:
    lo, hi = limits_rad
    at_limit = ((angle_rad >= hi - tolerance_rad) & (command_rad_s > 0)) | \
               ((angle_rad <= lo + tolerance_rad) & (command_rad_s < 0))
    return np.where(command_rad_s == 0, 0, np.where(at_limit, 2, 1)).astype(np.int64)


def numpy_neck(regime: str, duration_s: float, seed: int, limits_deg=ICUB_NECK_YAW_DEG,
               start_hold_s: float = 0.5) -> NeckTrajectory:
    rng = np.random.default_rng(seed)
    limits = (math.radians(limits_deg[0]), math.radians(limits_deg[1]))
    time_s = np.arange(int(round(duration_s / STEP_S))) * STEP_S
    movements = plan_movements(regime, duration_s, rng, limits_deg, start_hold_s)
    reference, command = reference_and_command(movements, time_s, limits)
    angle = np.clip(reference, *limits)
    return NeckTrajectory(time_s, angle, command, phases(angle, command, limits), regime, "numpy", limits)


NECK_MJCF = """<mujoco model="icub_neck_yaw">
  <compiler angle="radian"/>
  <option timestep="{dt}" integrator="implicitfast"/>
  <worldbody>
    <body name="neck">
      <joint name="neck_yaw" type="hinge" axis="0 0 1" limited="true" range="{lo} {hi}" damping="0.05"
             solreflimit="0.004 1"
             armature="0.001"/>
      <geom name="head" type="sphere" size="0.09" pos="0.02 0 0.05" mass="1.3"/>
    </body>
  </worldbody>
  <actuator>
    <position name="yaw_position" joint="neck_yaw" kp="{kp}" kv="{kv}"/>
  </actuator>
</mujoco>
"""
"""A head (1.3 kg sphere, 9 cm) on the yaw hinge with the iCub 2.x range, position-controlled.
kp/kv make the joint follow the min-jerk reference within a few ms, like the iCub's PID."""


def mujoco_neck(regime: str, duration_s: float, seed: int, limits_deg=ICUB_NECK_YAW_DEG,
                kp: float = 100.0, kv: float = 2.0) -> NeckTrajectory:
    """The same plan, simulated: MuJoCo's joint angle is the truth (lag, limit contact)."""
    try:
        import mujoco
    except ImportError:  # pragma: no cover - the extra is installed in CI
        from ..errors import InputError

        raise InputError("the MuJoCo neck needs the `mujoco` extra: pip install 'ringc[mujoco]' "
                         "(or use the NumPy generator)") from None
    rng = np.random.default_rng(seed)
    limits = (math.radians(limits_deg[0]), math.radians(limits_deg[1]))
    time_s = np.arange(int(round(duration_s / STEP_S))) * STEP_S
    reference, command = reference_and_command(plan_movements(regime, duration_s, rng, limits_deg), time_s, limits)
    angle = _mujoco_follow(mujoco, reference, limits, kp, kv)
    return NeckTrajectory(time_s, angle, command, phases(angle, command, limits), regime, "mujoco", limits)


def _mujoco_follow(mujoco, reference: np.ndarray, limits, kp: float = 100.0, kv: float = 2.0) -> np.ndarray:
    """The yaw joint's angle at each STEP_S while its position actuator follows `reference`: sample i
    is the angle after i steps, the control of step i being reference[i]. MuJoCo's rollout module
    runs the steps in C (the same mj_step calls as a Python loop, so the same angles; 1.3x as fast:
    benchmarks/trajectory_speed.py)."""
    from mujoco import rollout

    model = mujoco.MjModel.from_xml_string(NECK_MJCF.format(dt=STEP_S, lo=limits[0], hi=limits[1], kp=kp, kv=kv))
    data = mujoco.MjData(model)
    if len(reference) == 0:
        return np.zeros(0)
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS      # rollout's state (MuJoCo >= 3.1.2): the parts in bit order,
    initial = np.empty(mujoco.mj_stateSize(model, full))
    mujoco.mj_getState(model, data, initial, full)
    state, _ = rollout.rollout(model, data, initial[None], np.asarray(reference, float)[None, :, None])
    qpos = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_TIME)     # time first, then qpos (the one hinge)
    return np.concatenate([initial[qpos:qpos + 1], state[0, :-1, qpos]])


PAPER_SPEED_DEG_S = 60.0
PAPER_SWEEPS = {"limited": (26.0, 8.35), "wide": (None, 13.85)}
"""The paper's tracking protocol (the group's `training_targetVel.py`; notes in README): alternating
constant-speed sweeps at 60 deg/s, the network given only sign(velocity) x 60 deg/s. Per regime
(amplitude deg, seconds of sweeps after the 0.1 s cue): limited about +-26 deg (their 17.5-sample,
50 ms sweeps at 60 deg/s), 8.35 s; wide the joint's limits (theirs were +-44 deg, the sweeps touched
them), 13.85 s. None: the half-range of the joint."""


def triangle_sweeps(time_s: np.ndarray, start_s: float, amplitude_rad: float, speed_rad_s: float,
                    centre_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(reference, command): from the centre at start_s up to +amplitude, down to -amplitude, and on
    at constant speed; the command is the sign of the motion times the speed (0 before start_s)."""
    travel = speed_rad_s * np.clip(time_s - start_s, 0.0, None)
    cycle = np.mod(travel + 3 * amplitude_rad, 4 * amplitude_rad)        # 3A at the start: rising through 0
    reference = centre_rad + np.abs(cycle - 2 * amplitude_rad) - amplitude_rad
    command = np.where(time_s < start_s, 0.0, np.where(cycle >= 2 * amplitude_rad, speed_rad_s, -speed_rad_s))
    return reference, command


def paper_sweeps(regime: str, limits_deg=ICUB_NECK_YAW_DEG, amplitude_deg: float | None = None,
                 speed_deg_s: float = PAPER_SPEED_DEG_S, duration_s: float | None = None, start_s: float = 0.1,
                 source: str = "auto") -> NeckTrajectory:
    """The paper's trajectory form for one regime (PAPER_SWEEPS gives the defaults): the joint holds
    at its range's centre during the cue (start_s), then sweeps; duration_s counts from 0 (default:
    start_s + the paper's sweep time). `mujoco`: a position actuator follows the sweeps (the truth
    lags and turns smoothly); `numpy`: the sweeps themselves."""
    default_amplitude, default_sweep_s = PAPER_SWEEPS[regime]
    lo, hi = limits_deg
    amplitude = (hi - lo) / 2 if amplitude_deg is None and default_amplitude is None else \
        (default_amplitude if amplitude_deg is None else amplitude_deg)
    duration_s = start_s + default_sweep_s if duration_s is None else duration_s
    limits = (math.radians(lo), math.radians(hi))
    time_s = np.arange(int(round(duration_s / STEP_S))) * STEP_S
    reference, command = triangle_sweeps(time_s, start_s, math.radians(amplitude), math.radians(speed_deg_s),
                                         math.radians((lo + hi) / 2))
    reference = np.clip(reference, *limits)
    source = _resolved_source(source)
    if source == "mujoco":
        import mujoco

        angle = _mujoco_follow(mujoco, reference, limits)
    else:
        angle = reference
    return NeckTrajectory(time_s, angle, command, phases(angle, command, limits), f"paper {regime}", source, limits)


def _resolved_source(source: str) -> str:
    """`auto`: MuJoCo when installed, else NumPy."""
    if source == "auto":
        import importlib.util

        return "mujoco" if importlib.util.find_spec("mujoco") else "numpy"
    return source


def neck_trajectory(regime: str, duration_s: float, seed: int, source: str = "auto") -> NeckTrajectory:
    """`auto`: MuJoCo when installed, else NumPy."""
    source = _resolved_source(source)
    return (mujoco_neck if source == "mujoco" else numpy_neck)(regime, duration_s, seed)


def write_trajectory(path: str | Path, traj: NeckTrajectory) -> Path:
    return write_columns(path, {"time": ("s", traj.time_s), "angle": ("deg", np.degrees(traj.angle_rad)),
                                "velocity": ("deg/s", np.degrees(traj.command_rad_s)),
                                "phase": ("index", traj.phase)})


def read_trajectory(path: str | Path, regime: str = "file", limits_deg=ICUB_NECK_YAW_DEG) -> NeckTrajectory:
    """A trajectory CSV (time, angle, velocity command); phases are recomputed from them."""
    cols = read_columns(path, {"time": "time", "angle": "angle", "velocity": "angular velocity"})
    limits = (math.radians(limits_deg[0]), math.radians(limits_deg[1]))
    return NeckTrajectory(cols["time"], cols["angle"], cols["velocity"],
                          phases(cols["angle"], cols["velocity"], limits), regime, str(path), limits)


NECK3_MJCF = """<mujoco model="icub_neck3">
  <compiler angle="radian"/>
  <option timestep="{dt}" integrator="implicitfast" gravity="0 0 0"/>
  <worldbody>
    <body name="neck_1">
      <joint name="{j0}" type="hinge" axis="0 1 0" limited="true" range="{lo0} {hi0}" damping="0.05"
             solreflimit="0.004 1" armature="0.001"/>
      <geom type="capsule" size="0.02 0.02" mass="0.1" contype="0" conaffinity="0"/>
      <body name="neck_2">
        <joint name="{j1}" type="hinge" axis="1 0 0" limited="true" range="{lo1} {hi1}" damping="0.05"
               solreflimit="0.004 1" armature="0.001"/>
        <geom type="capsule" size="0.02 0.02" mass="0.1" contype="0" conaffinity="0"/>
        <body name="head">
          <joint name="{j2}" type="hinge" axis="0 0 1" limited="true" range="{lo2} {hi2}" damping="0.05"
                 solreflimit="0.004 1" armature="0.001"/>
          <geom name="head" type="sphere" size="0.09" pos="0.02 0 0.05" mass="1.3" contype="0" conaffinity="0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="{j0}" kp="{kp}" kv="{kv}"/>
    <position joint="{j1}" kp="{kp}" kv="{kv}"/>
    <position joint="{j2}" kp="{kp}" kv="{kv}"/>
  </actuator>
</mujoco>
"""
"""The iCub neck's chain: pitch (about y), then roll (about x), then yaw (about z) carrying the head
(1.3 kg sphere, 9 cm), each hinge with its URDF range and a position actuator. Gravity is off: the
iCub's controller compensates it, and the 1-DOF yaw model needs none (its axis is vertical). The
links do not collide (contype 0): the joint limits are the only stops."""


def neck3_trajectories(regime: str, duration_s: float, seed: int, limits_deg: dict[str, tuple[float, float]],
                       source: str = "auto", kp: float = 100.0, kv: float = 2.0) -> dict[str, NeckTrajectory]:
    """Per joint (pitch, roll, yaw order of `limits_deg`), a trajectory of the regime: each joint
    gets its own random plan (seed, joint index); `mujoco` simulates the three together in
    NECK3_MJCF (the joint angles are the truth), `numpy` clips each min-jerk profile."""
    names = list(limits_deg)
    if len(names) != 3:
        from ..errors import InputError

        raise InputError(f"the neck model has 3 joints (pitch, roll, yaw); the spec has {len(names)}: {names}")
    source = _resolved_source(source)
    limits = {n: (math.radians(lo), math.radians(hi)) for n, (lo, hi) in limits_deg.items()}
    time_s = np.arange(int(round(duration_s / STEP_S))) * STEP_S
    plans = {n: reference_and_command(plan_movements(regime, duration_s, np.random.default_rng([seed, i]),
                                                     limits_deg[n]), time_s, limits[n])
             for i, n in enumerate(names)}
    if source == "numpy":
        angles = {n: np.clip(plans[n][0], *limits[n]) for n in names}
    else:
        import mujoco

        fields = {"dt": STEP_S, "kp": kp, "kv": kv}
        for i, n in enumerate(names):
            fields.update({f"j{i}": n, f"lo{i}": limits[n][0], f"hi{i}": limits[n][1]})
        model = mujoco.MjModel.from_xml_string(NECK3_MJCF.format(**fields))
        data = mujoco.MjData(model)
        qpos = np.zeros((len(time_s), 3))
        reference = np.stack([plans[n][0] for n in names], axis=1)
        for k in range(len(time_s)):
            qpos[k] = data.qpos[:3]
            data.ctrl[:3] = reference[k]
            mujoco.mj_step(model, data)
        angles = {n: qpos[:, i].copy() for i, n in enumerate(names)}
    return {n: NeckTrajectory(time_s, angles[n], plans[n][1], phases(angles[n], plans[n][1], limits[n]), regime,
                              source, limits[n]) for n in names}
