"""`ringc calibrate SPEC` (Brian2): the paper's tuning, measured, not assumed.

1. Grid search over (g_inh, g_cos) around the spec's values: a bump cued at
   90 deg must survive 1.5 s within 10 deg of the cue; among those, the pair
   whose bump peak rate is nearest 100 Hz (the paper's best rate) wins, the
   narrower bump breaking ties.
2. Gradient-based refinement of g_sin (secant steps on f(g) = gain(g) - 1, the first two
   points measured in one network):
   the gain is the least-squares factor from joint velocity to bump angular
   velocity (through the origin, so gain 1 minimises sum((speed - v)^2)),
   measured at velocities spanning the range the trajectories use; the bump
   speed comes from a line fit to the unwrapped PVA trace.
3. (`--velocity-map`) The transfer curve, not only its slope: bump speed measured at network inputs
   from 0.05 to 2.5 rad/s (constant-velocity runs, so no evaluation trajectory is
   used; two cues half a neuron apart), made monotone, mirrored for v < 0 (the kernel is antisymmetric), and
   inverted into `kernel.velocity_map`: the network is fed input(v), so the dead
   zone near v = 0 and the residual gain error are precompensated.
4. (a spec with joint limits, unless `--no-boundary`) The out-of-range region's margin, so the
   bump stops at each limit (boundary_fit.py: constant-velocity approaches, both sides).
(The bump-quality runs are 1.5 s at v = 0 after the cue.) The intercept is not applied: the gain
is a fit through the origin, and the header gives the drift measured at v = 0 beside the
intercept of a line through the same speeds. `ringc calibrate` then compares the spec before
and after on held-out trajectories (calibration_check.py) and writes nothing that is worse.
The calibrated spec is written with a header saying what was fitted, on what
and with which residual."""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..analysis.metrics import bump_health, bump_profile_hz, bump_velocity, line_fit
from .trials import constant_velocity_runs

CUE_DEG = 90.0


def _with(spec, **kernel):
    return spec.model_copy(update={"kernel": spec.kernel.model_copy(update=kernel),
                                   "cue": spec.cue.model_copy(update={"angle": math.radians(CUE_DEG)})})


@dataclass(frozen=True)
class GridPoint:
    g_inh: float
    g_cos: float
    stable: bool
    peak_rate_hz: float
    width_neurons: int
    drift_deg: float


def bump_quality(spec, run) -> GridPoint:
    """Is the bump of `run` (cued at CUE_DEG, then held at v = 0) stable, and how does it look."""
    result, trace, settle = run
    after = trace.time_s > settle + 0.2
    keep = np.isfinite(trace.angle_rad) & after
    final = trace.angle_rad[keep]
    drift = float(np.degrees(np.abs(np.angle(np.exp(1j * (final - math.radians(CUE_DEG)))))).max()) if keep.any() else 180.0
    rates = bump_profile_hz(result.spike_times_s, result.spike_indices, result.preferred_angle_rad, trace.time_s,
                            trace.angle_rad, settle + 0.2, result.duration_s, result.pva_window_s)
    health = bump_health(rates)
    stable = keep.sum() > 0.95 * after.sum() if after.any() else False
    return GridPoint(spec.kernel.g_inh, spec.kernel.g_cos, bool(stable and drift < 10.0), health.peak_rate_hz,
                     health.width_neurons, drift)


def grid_search(spec, factors=(0.8, 1.0, 1.2), progress=None) -> tuple[GridPoint, list[GridPoint]]:
    specs = [_with(spec, g_inh=spec.kernel.g_inh * fi, g_cos=spec.kernel.g_cos * fc)
             for fi, fc in itertools.product(factors, factors)]
    points = [bump_quality(s, run) for s, run in zip(specs, constant_velocity_runs([(s, 0.0) for s in specs], 1.5))]
    if progress:
        progress(len(points))
    stable = [p for p in points if p.stable] or points
    # peak rates within the same 10 Hz of 100 Hz tie; then the point nearest the spec's gains wins
    best = min(stable, key=lambda p: (round(abs(p.peak_rate_hz - 100.0) / 10.0),
                                      abs(p.g_inh / spec.kernel.g_inh - 1) + abs(p.g_cos / spec.kernel.g_cos - 1)))
    return best, points


def velocity_gains(specs, velocities_rad_s, duration_s: float = 3.0) -> list[tuple[float, float, list[float]]]:
    """Per spec, (gain, intercept rad/s of a line fit, bump speeds): every spec at every velocity
    in one network. The gain is the least-squares factor through the origin, sum(speed v) /
    sum(v^2): gain 1 minimises sum((speed - v)^2), i.e. the bump moves at the joint velocity
    over the sampled range, dead zone near 0 included."""
    v = np.asarray(velocities_rad_s, float)
    runs = constant_velocity_runs([(spec, x) for spec in specs for x in v], duration_s)
    speeds = np.reshape([bump_velocity(trace.time_s, trace.angle_rad, settle + 0.3, settle + duration_s).slope
                         for _, trace, settle in runs], (len(specs), len(v)))
    return [(float((s * v).sum() / (v * v).sum()), line_fit(v, s).intercept, list(s)) for s in speeds]


def velocity_gain(spec, velocities_rad_s, duration_s: float = 3.0) -> tuple[float, float, list[float]]:
    return velocity_gains([spec], velocities_rad_s, duration_s)[0]


PROBE_FACTOR = 0.85
"""The first secant step's second point, g_sin x 0.85, is measured beside the spec's own g_sin
(one network): uncalibrated rings run 5-15% fast (ring-models 4.1), so it usually brackets 1."""


def refine_g_sin(spec, velocities_rad_s, tolerance: float = 0.02, max_steps: int = 4, progress=None) -> dict:
    """Secant iterations on gain(g_sin) = 1: the spec's g_sin and g_sin x PROBE_FACTOR measured
    together, then one secant step per network run. The gain measured on a 120-neuron lattice
    scatters by a few percent, hence the 2% tolerance; the best point wins."""
    g0 = spec.kernel.g_sin
    g1 = g0 * PROBE_FACTOR
    (gain0, b0, _), (gain1, b1, _) = velocity_gains([_with(spec, g_sin=g0), _with(spec, g_sin=g1)], velocities_rad_s)
    history = [{"g_sin": g0, "gain": gain0, "intercept_rad_s": b0}, {"g_sin": g1, "gain": gain1, "intercept_rad_s": b1}]
    if progress:
        progress(2)
    for _ in range(max_steps - 1):
        if min(abs(h["gain"] - 1.0) for h in history) <= tolerance or gain1 == gain0:
            break
        g0, gain0, g1 = g1, gain1, g1 - (gain1 - 1.0) * (g1 - g0) / (gain1 - gain0)
        gain1, b1, _ = velocity_gain(_with(spec, g_sin=g1), velocities_rad_s)
        history.append({"g_sin": g1, "gain": gain1, "intercept_rad_s": b1})
        if progress:
            progress()
    best = min(history, key=lambda h: abs(h["gain"] - 1.0))
    return {"start": history[0], "best": best, "steps": history}


MAP_INPUTS_RAD_S = (0.05, 0.1, 0.175, 0.25, 0.35, 0.5, 0.7, 1.0, 1.4, 1.75, 2.5)
"""Network inputs at which the transfer curve is measured (dense near 0, where the dead zone is)."""


def transfer_curve(spec, inputs_rad_s=MAP_INPUTS_RAD_S, duration_s: float = 4.0,
                   cue_offsets=(0.0, 0.5), progress=None) -> list[float]:
    """Bump speed (rad/s) at each constant network input, no precompensation: the mean over
    cues at CUE_DEG + offset x (one neuron's spacing), so the lattice phase averages out."""
    plain = spec.model_copy(update={"kernel": spec.kernel.model_copy(update={"velocity_map": None})})
    spacing_deg = 360.0 / spec.ring.neurons
    runs = [(plain.model_copy(update={"cue": plain.cue.model_copy(
                update={"angle": math.radians(CUE_DEG + offset * spacing_deg)})}), v)
            for offset in cue_offsets for v in inputs_rad_s]
    speeds = [bump_velocity(trace.time_s, trace.angle_rad, settle + 0.5, settle + duration_s).slope
              for _, trace, settle in constant_velocity_runs(runs, duration_s)]
    if progress:
        progress(len(runs))
    per_cue = np.reshape(speeds, (len(cue_offsets), len(inputs_rad_s)))
    return [float(x) for x in np.mean(per_cue, axis=0)]


def velocity_map(inputs_rad_s, speeds_rad_s) -> dict | None:
    """The inverse of the measured curve as a spec velocity map: joint (= wanted bump) velocity ->
    input. Speeds are made increasing (a running maximum; points that add nothing are dropped)
    and mirrored for negative velocities. None if the bump never moved (nothing to invert)."""
    joint, given, top = [], [], 0.0
    for v, speed in sorted(zip(inputs_rad_s, speeds_rad_s)):
        if speed > top + 1e-4:
            joint.append(float(speed))
            given.append(float(v))
            top = speed
    if not joint:
        return None
    return {"joint_rad_s": [-x for x in joint[::-1]] + [0.0] + joint,
            "input_rad_s": [-x for x in given[::-1]] + [0.0] + given}


NECK_VELOCITIES_RAD_S = (0.35, 0.7, 1.05, 1.4, 1.75, -1.05)
"""The neck trajectories' command range: 20-100 deg/s, both directions."""


def calibration_steps(grid: bool = True, transfer: bool = False, max_steps: int = 4, spec=None,
                      boundary: bool = False) -> int:
    """At most how many progress steps calibrate_spec reports (the secant may stop earlier): the
    progress line's total, so it shows a fraction and a time left."""
    from .boundary_fit import boundary_steps

    fits_boundary = boundary and spec is not None and spec.joint_limits is not None
    return (9 if grid else 0) + 2 + (max_steps - 1) + (2 * len(MAP_INPUTS_RAD_S) if transfer else 0) + 1 + \
        (boundary_steps(spec) if fits_boundary else 0)


REST_S = 3.0


def drift_at_rest(spec) -> float:
    """The bump's speed (rad/s) at v = 0, REST_S after the cue: what an intercept would add."""
    (_, trace, settle), = constant_velocity_runs([(_with(spec), 0.0)], REST_S)
    return bump_velocity(trace.time_s, trace.angle_rad, settle + 0.3, settle + REST_S).slope


def calibrate_spec(spec, velocities_rad_s=NECK_VELOCITIES_RAD_S, grid=True, progress=None,
                   transfer: bool = False, boundary: bool = True) -> tuple[object, dict]:
    """(calibrated Spec, report). The kernel's measurements run on the ring without joint limits
    (the kernel is the same; limits only attenuate near them, and a 3 s sweep would reach them);
    the fitted gains go back into the spec as given. Then, with joint limits and `boundary`,
    the out-of-range margin is fitted on the calibrated bounded ring."""
    original, spec = spec, spec.model_copy(update={"joint_limits": None})
    report = {"velocities_rad_s": list(velocities_rad_s), "measured_without_joint_limits": True}
    if grid:
        best, points = grid_search(spec, progress=progress)
        report["grid"] = {"points": [p.__dict__ for p in points], "best": best.__dict__}
        spec = spec.model_copy(update={"kernel": spec.kernel.model_copy(update={"g_inh": best.g_inh,
                                                                                 "g_cos": best.g_cos})})
    spec = spec.model_copy(update={"kernel": spec.kernel.model_copy(update={"velocity_map": None})})
    refined = refine_g_sin(spec, velocities_rad_s, progress=progress)
    report["g_sin"] = refined
    kernel = spec.kernel.model_copy(update={"g_sin": refined["best"]["g_sin"]})
    if transfer:
        speeds = transfer_curve(spec.model_copy(update={"kernel": kernel}), progress=progress)
        report["transfer"] = {"inputs_rad_s": list(MAP_INPUTS_RAD_S), "speeds_rad_s": speeds}
        from ..spec.models import VelocityMap

        table = velocity_map(MAP_INPUTS_RAD_S, speeds)
        kernel = kernel.model_copy(update={"velocity_map": VelocityMap(**table) if table else None})
    report["drift_at_rest_rad_s"] = drift_at_rest(spec.model_copy(update={"kernel": kernel}))
    if progress:
        progress()
    calibrated = original.model_copy(update={"kernel": kernel})
    if boundary and calibrated.joint_limits is not None:
        from .boundary_fit import fit_margin

        calibrated, report["boundary"] = fit_margin(calibrated, progress=progress)
    return calibrated, report


def calibrated_suffix(report: dict) -> str:
    """The derived spec's name suffix (and file name part): a velocity map is another spec."""
    return "calibrated_map" if "transfer" in report else "calibrated"


def calibrated_yaml(spec, report: dict, origin: str, command_options: str = "") -> str:
    """command_options: the calibrate command's options as typed (the header repeats the command)."""
    from ..spec.derived import derived_spec_yaml

    start, best = report["g_sin"]["start"], report["g_sin"]["best"]
    v = ", ".join(f"{x:g}" for x in report["velocities_rad_s"])
    lines = [f"# Calibrated by `ringc calibrate {origin}{command_options}`.",
             "# Fitted: g_sin by secant steps so that bump angular velocity = joint velocity, on cued bumps",
             f"#   at v = {v} rad/s (3 s each, line fit to the unwrapped PVA trace; ring without joint limits).",
             f"#   gain {start['gain']:.4f} -> {best['gain']:.4f} (g_sin {start['g_sin']:.5g} -> {best['g_sin']:.5g}), "
             "a fit through the origin: no intercept is applied (a line through the same speeds would have",
             f"#   {best['intercept_rad_s']:+.4f} rad/s" + (
                 f"; measured at v = 0: {report['drift_at_rest_rad_s']:+.4f} rad/s over {REST_S:g} s)."
                 if "drift_at_rest_rad_s" in report else ").")]
    if "grid" in report:
        b = report["grid"]["best"]
        lines.append(f"#   (g_inh, g_cos) = ({b['g_inh']:.4g}, {b['g_cos']:.4g}) from a 3x3 grid: stable bump, peak "
                     f"{b['peak_rate_hz']:.0f} Hz nearest 100 Hz, {b['width_neurons']} neurons above half-peak.")
    if "transfer" in report:
        t = report["transfer"]
        pairs = ", ".join(f"{v:g}->{sp:.3f}" for v, sp in zip(t["inputs_rad_s"], t["speeds_rad_s"]))
        lines.append("#   kernel.velocity_map: the inverse of the bump speed measured at constant inputs (rad/s,")
        lines.append(f"#   input->speed, 4 s each, mean of 2 cues half a neuron apart, mirrored for v < 0): {pairs}.")
    if "boundary" in report:
        from .boundary_fit import header_lines

        lines += header_lines(report["boundary"])
    if "check" in report:
        c = report["check"]
        from .calibration_check import seeds_text

        lines.append(f"# Held-out check (ringc protocol {seeds_text(c['seeds'])}, {c['paper']}; "
                     f"mean MAE of {len(c['cells'])} cells): {c['before_deg']:.2f} -> "
                     f"{c['after_deg']:.2f} deg" + (": WORSE, written with --force." if c["worse"] else ", not worse."))
    return derived_spec_yaml(spec, calibrated_suffix(report), lines)
