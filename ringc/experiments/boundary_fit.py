"""`ringc calibrate` on a bounded spec: where the bump stops against each joint limit, measured,
and the out-of-range region placed so that it stops at the limit.

What stops a bounded bump (measured, `icub_neck_yaw_calibrated_map`, 2026-12-24): the attenuation
alone lets it overshoot (it scales the presynaptic angle, and a bump ~100 deg wide keeps moving
while its trailing half still pushes; models.Attenuation); the out-of-range region's lowered drive
stops it when the bump's leading flank reaches it. So the stop is set by `out_of_range.margin`,
in steps of one neuron (the region's edge moves only when it passes a neuron): the bundled 32 deg
stopped the bump 1.9-3.5 deg short of the limit at 30-120 deg/s, 34-36 deg stops it 0.4 short to
0.7 past, 37 deg 1.8-3.7 past. Moving the attenuation's zero past the limit instead did not move
the stop (by 0.2 deg at most, 2-4 deg past), so the fit places the margin and leaves the ramp.

The fit: constant-velocity approaches from the joint's centre (APPROACH_SPEEDS_DEG_S, both
directions; constant inputs, so no evaluation trajectory is used), pushed against the limit for
HOLD_S; the stop is the median decoded angle over the last STOP_WINDOW_S. Every margin that puts
the region's edge between two neurons (near the spec's own) is measured in batched networks;
the one with the smallest worst-case |stop - limit| wins. Tolerance STOP_TOLERANCE_DEG: a third
of the lattice spacing at N = 120 (3 deg), and a fifth of the paper's best tracking error (4.6
deg); with the edge moving in steps of one neuron a worst case near half a spacing is the most a
margin alone can promise, which the command says when it is not met."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import trials

APPROACH_SPEEDS_DEG_S = (30.0, 60.0, 90.0, 120.0)
HOLD_S = 1.0
STOP_WINDOW_S = 0.5
STOP_TOLERANCE_DEG = 1.0
MAX_BATCH_SYNAPSES = 3_000_000
"""Rings of one network at most this many synapses in all (N^2 a ring): a 120-neuron fit (96 runs)
is one network, a 240-neuron fit four."""


@dataclass(frozen=True)
class Stop:
    """One approach: where the bump came to rest against a limit."""
    limit: str                    # "upper" (v > 0) or "lower"
    speed_deg_s: float
    past_limit_deg: float         # + past the limit, - short of it
    approach_speed_ratio: float   # the bump's mean speed over the first 80 % of the way, over the command's


def with_margin(spec, margin_rad: float):
    limits = spec.joint_limits
    region = limits.out_of_range.model_copy(update={"margin": float(margin_rad)})
    return spec.model_copy(update={"joint_limits": limits.model_copy(update={"out_of_range": region})})


def approaches(spec, speeds_deg_s=APPROACH_SPEEDS_DEG_S) -> list[tuple[str, float]]:
    return [(limit, s) for limit in ("upper", "lower") for s in speeds_deg_s]


SLOWEST_APPROACH = 0.6
"""The bump's approach runs at 0.63-0.86 x the command on the bundled specs (the attenuation slows
its last 20-30 deg): the runs allow for 0.6 x before the HOLD_S at the limit."""


def approach_duration_s(spec, speeds_deg_s=APPROACH_SPEEDS_DEG_S) -> float:
    """Time to reach a limit from the centre at the slowest speed (SLOWEST_APPROACH), then HOLD_S."""
    half_range_deg = math.degrees(spec.joint_limits.upper - spec.joint_limits.lower) / 2
    return half_range_deg / (SLOWEST_APPROACH * min(speeds_deg_s)) + HOLD_S


def margin_candidates(spec, span: float = 0.5) -> list[float]:
    """Margins (rad) that put the region's edge halfway between two neurons (or halfway to the first
    neuron past a limit): one for every distinct region whose gap overlaps (1 - span) to (1 + span)
    x the spec's margin, inside the out-of-range arc."""
    from ..ir.lower import wrap_angle

    limits = spec.joint_limits
    n = spec.ring.neurons
    centre = (limits.lower + limits.upper) / 2
    joint = centre + wrap_angle(2 * math.pi * np.arange(n) / n - centre)
    past = np.unique(np.round(np.concatenate([joint[joint > limits.upper] - limits.upper,
                                              limits.lower - joint[joint < limits.lower]]), 12))
    gaps = np.concatenate([[0.0], past])            # a margin inside gap k leaves neurons 0..k-1 past it stable
    outside = math.pi - (limits.upper - limits.lower) / 2
    low, high = (1 - span) * limits.out_of_range.margin, min((1 + span) * limits.out_of_range.margin, outside)
    return [float((a + b) / 2) for a, b in zip(gaps[:-1], gaps[1:]) if b > low and a < high and (a + b) / 2 < outside]


def _stops(trace_time_s, trace_angle_rad, settle_s: float, duration_s: float, limit_rad: float, direction: int,
           speed_deg_s: float) -> tuple[float, float]:
    """(past the limit deg, approach speed ratio) of one decoded approach."""
    t, angle = np.asarray(trace_time_s), np.asarray(trace_angle_rad)
    ok = np.isfinite(angle)                         # windows without spikes out first: unwrap spreads a NaN
    t, angle = t[ok], np.degrees(np.unwrap(angle[ok]))
    late = t > settle_s + duration_s - STOP_WINDOW_S
    if not late.any():
        return float("nan"), float("nan")
    past = direction * (float(np.median(angle[late])) - math.degrees(limit_rad))
    start = t > settle_s + 0.2
    if not start.any():
        return past, float("nan")
    t0, a0 = t[start][0], angle[start][0]
    goal = a0 + 0.8 * (math.degrees(limit_rad) - a0)
    reached = np.nonzero(start & (direction * (angle - goal) >= 0))[0]
    if len(reached) == 0:
        return past, float("nan")
    k = reached[0]
    ratio = direction * (angle[k] - a0) / max(t[k] - t0, 1e-9) / speed_deg_s
    return past, float(ratio)


def _direction(limit: str) -> int:
    """+1 towards the upper limit (v > 0), -1 towards the lower."""
    return 1 if limit == "upper" else -1


def rings_per_network(spec) -> int:
    """How many approach rings one network holds (MAX_BATCH_SYNAPSES, N^2 a ring)."""
    return max(1, MAX_BATCH_SYNAPSES // (spec.ring.neurons ** 2))


def measure_stops(specs, speeds_deg_s=APPROACH_SPEEDS_DEG_S, progress=None) -> list[list[Stop]]:
    """Per spec, its Stops (approaches() order), every approach a ring of a batched network cued at
    the joint's centre."""
    duration = approach_duration_s(specs[0], speeds_deg_s)
    cued = [s.model_copy(update={"cue": s.cue.model_copy(update={"angle": (s.joint_limits.lower + s.joint_limits.upper) / 2})})
            for s in specs]
    jobs = [(spec, limit, speed) for spec in cued for limit, speed in approaches(spec, speeds_deg_s)]
    per_network = rings_per_network(specs[0])
    stops: list[Stop] = []
    for first in range(0, len(jobs), per_network):
        chunk = jobs[first:first + per_network]
        runs = [(spec, math.radians(speed) * _direction(limit)) for spec, limit, speed in chunk]
        for (spec, limit, speed), (_, trace, settle) in zip(chunk, trials.constant_velocity_runs(runs, duration)):
            bound = spec.joint_limits.upper if limit == "upper" else spec.joint_limits.lower
            past, ratio = _stops(trace.time_s, trace.angle_rad, settle, duration, bound, _direction(limit), speed)
            stops.append(Stop(limit, speed, past, ratio))
        if progress:
            progress()
    per_spec = len(approaches(specs[0], speeds_deg_s))
    return [stops[i:i + per_spec] for i in range(0, len(stops), per_spec)]


def _distances(stops: list[Stop]) -> list[float]:
    """|stop - limit| of each approach, largest first; inf where nothing was decoded."""
    return sorted((abs(s.past_limit_deg) if np.isfinite(s.past_limit_deg) else math.inf for s in stops), reverse=True)


def worst_stop_deg(stops: list[Stop]) -> float:
    return _distances(stops)[0]


def minimax_key(stops: list[Stop]) -> tuple[float, ...]:
    """The stops' |distance to the limit|, largest first (to 0.01 deg): compared in order, the
    worst first, then the next worst, so an approach no margin changes (a stalled bump) does not
    hide the difference between margins in the others."""
    return tuple(round(v, 2) for v in _distances(stops))


def stalled(stops: list[dict], spacing_deg: float) -> list[str]:
    """The approaches whose bump stopped more than a neuron spacing short of the limit at the fitted
    margin: the margin moves every stop by about a spacing, so one left that far short stalled on
    the way (the ring's dead zone), whatever the margin."""
    return [f"{s['speed_deg_s']:g} deg/s ({s['limit']})" for s in stops if s["past_limit_deg"] < -spacing_deg]


def fit_margin(spec, speeds_deg_s=APPROACH_SPEEDS_DEG_S, progress=None) -> tuple[object, dict]:
    """(spec with the fitted margin, report): the spec's own margin and every candidate measured;
    the smallest worst-case |stop| wins (ties: the margin nearest the spec's). The spec's own
    margin stays when no candidate is better."""
    own = spec.joint_limits.out_of_range.margin
    margins = [own] + [m for m in margin_candidates(spec) if abs(m - own) > 1e-9]
    measured = measure_stops([with_margin(spec, m) for m in margins], speeds_deg_s, progress)
    worst = [worst_stop_deg(s) for s in measured]
    best = min(range(len(margins)), key=lambda i: (minimax_key(measured[i]), abs(margins[i] - own)))
    report = {"speeds_deg_s": list(speeds_deg_s), "tolerance_deg": STOP_TOLERANCE_DEG,
              "spacing_deg": 360.0 / spec.ring.neurons,
              "before": {"margin_rad": own, "worst_deg": worst[0], "stops": [s.__dict__ for s in measured[0]]},
              "after": {"margin_rad": margins[best], "worst_deg": worst[best],
                        "stops": [s.__dict__ for s in measured[best]]},
              "candidates": [{"margin_rad": m, "worst_deg": w} for m, w in zip(margins, worst)],
              "within_tolerance": bool(worst[best] <= STOP_TOLERANCE_DEG)}
    return with_margin(spec, margins[best]), report


def boundary_steps(spec) -> int:
    """How many networks fit_margin runs (its progress steps)."""
    runs = (1 + len(margin_candidates(spec))) * len(approaches(spec))
    return -(-runs // rings_per_network(spec))


def _span(report_side: dict) -> str:
    values = [s["past_limit_deg"] for s in report_side["stops"]]
    if not all(np.isfinite(values)):
        return "not measured (no bump decoded at the end of an approach)"
    return f"{min(values):+.2f}..{max(values):+.2f}"


def header_lines(report: dict) -> list[str]:
    """The calibrated spec's header lines for the boundary fit."""
    before, after = report["before"], report["after"]
    speeds = f"{min(report['speeds_deg_s']):g}-{max(report['speeds_deg_s']):g}"
    return [f"#   joint_limits.out_of_range.margin {math.degrees(before['margin_rad']):.1f} -> "
            f"{math.degrees(after['margin_rad']):.1f} deg: the bump stops {_span(before)} -> {_span(after)} deg past",
            f"#   the limits (constant {speeds} deg/s approaches from the centre, both sides; "
            f"{'within' if report['within_tolerance'] else 'NOT within'} {report['tolerance_deg']:g} deg)."]


def stop_lines(report: dict) -> list[str]:
    """What the command prints: the stops before and after, per limit and speed."""
    lines = []
    for when in ("before", "after"):
        r = report[when]
        by_limit = {limit: ", ".join(f"{s['past_limit_deg']:+.2f}" for s in r["stops"] if s["limit"] == limit)
                    for limit in ("upper", "lower")}
        ratios = [s["approach_speed_ratio"] for s in r["stops"] if np.isfinite(s["approach_speed_ratio"])]
        lines.append(f"boundary {when}: out_of_range.margin {math.degrees(r['margin_rad']):.1f} deg; the bump stops "
                     f"(deg past the limit, at {', '.join(f'{v:g}' for v in report['speeds_deg_s'])} deg/s) upper "
                     f"{by_limit['upper']}; lower {by_limit['lower']}; worst {r['worst_deg']:.2f} deg; approach at "
                     f"{min(ratios, default=float('nan')):.2f}-{max(ratios, default=float('nan')):.2f} x the command")
    met = report["within_tolerance"]
    lines.append(f"boundary: {'within' if met else 'NOT within'} {report['tolerance_deg']:g} deg of both limits"
                 + ("" if met else "; " + "; ".join(shortfall(report))))
    return lines


def shortfall(report: dict) -> list[str]:
    """Why the fitted margin misses the tolerance, as far as the measurement says."""
    after = report["after"]
    lost = [f"{s['speed_deg_s']:g} deg/s ({s['limit']})" for s in after["stops"] if not np.isfinite(s["past_limit_deg"])]
    if lost:
        return [f"no bump was decoded at the end of the approach at {', '.join(lost)}: nothing was measured there"]
    reasons = []
    stuck = stalled(after["stops"], report["spacing_deg"])
    if stuck:
        reasons.append(f"the bump stalled short of the limit at {', '.join(stuck)} (the ring's dead zone: no margin "
                       "moves it)")
    margins = [c["margin_rad"] for c in report["candidates"]]
    if after["margin_rad"] in (min(margins), max(margins)):
        reasons.append("the best margin is at the end of the range searched (0.5-1.5x the spec's): set the spec's "
                       "margin nearer and calibrate again")
    else:
        reasons.append("the region's edge moves one neuron at a time, so a margin alone gets no nearer on this ring")
    return reasons
