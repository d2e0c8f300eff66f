"""Is a measured speed(k) table one number of deg/s per connection? (issue 33)

A velocity sweep gives the bump's mean speed at each k (connections switched on). ringc stores
a calibration as a line (deg/s per connection) and as the table itself; a line is honest only
where the chip's transfer is one: the bump moves at enough k's, in one direction, faster with
every connection, without a jump or a k where it stops again, and the line explains the table.
Each failed condition is named with the k's where it fails, so a user sees *where* the table is
not linear (dead zone, jump, reversal), which k's the fit used and its intercept, instead of a
slope and an R^2 that read as success. Pure functions of the sweep's per-k statistics."""
from __future__ import annotations

import math

MOVING_DEG_S = 1.0          # a mean speed at or below this is "the bump does not move" (protocols.py)
MIN_MOVING_KS = 3           # a line through fewer moving k's says nothing about the next one
MIN_R_SQUARED = 0.9         # the weighted line must explain the table where the bump moves
JUMP_RATIO = 2.5            # a step between successive k's this many times the median step is a jump
NECK_SPEED_DEG_S = 100.0    # iCub neck yaw moves up to ~100 deg/s (shared/reference/ring-models.md)


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def transfer_shape(per_k: list[dict], fit_moving: dict | None) -> dict:
    """per_k: [{"k", "mean_deg_s", "ci95_half_width_deg_s", "n"}] for k >= 0 (others ignored);
    fit_moving: the weighted fit over the moving k's (protocols.sweep_summary) or None.
    Returns {"linear": bool, "problems": [text], "notes": [text], "moving_ks", "dead_zone_ks",
    "unmeasured_ks", "slowest_moving_deg_s"}: problems make a line a misleading summary; notes
    are true either way (an onset dead zone, the range of speeds)."""
    rows = sorted((r for r in per_k if r["k"] > 0), key=lambda r: r["k"])
    unmeasured = [r["k"] for r in rows if not r["n"] or not _finite(r["mean_deg_s"])]
    measured = [r for r in rows if r["k"] not in unmeasured]
    moving = [r for r in measured if abs(r["mean_deg_s"]) > MOVING_DEG_S]
    problems, notes = [], []
    if unmeasured:
        problems.append(f"no speed measured at k {_ks(unmeasured)} (the bump was lost on every run there)")
    if len(moving) < MIN_MOVING_KS:
        problems.append(f"the bump moves (|speed| > {MOVING_DEG_S:g} deg/s) at {len(moving)} k's"
                        + (f" (k {_ks([r['k'] for r in moving])})" if moving else "")
                        + f"; a line needs at least {MIN_MOVING_KS}")
    onset = moving[0]["k"] if moving else None
    dead = [r["k"] for r in measured if onset is None or r["k"] < onset]
    stops_again = [r["k"] for r in measured if onset is not None and r["k"] > onset and r not in moving]
    if dead and moving:
        notes.append(f"dead zone: k {_ks(dead)} does not move the bump (onset at k {onset})")
    if stops_again:
        problems.append(f"the bump stops again at k {_ks(stops_again)} after moving at k {onset}")
    signs = {math.copysign(1.0, r["mean_deg_s"]) for r in moving}
    if len(signs) > 1:
        problems.append("the speed changes sign: " + ", ".join(f"k {r['k']} {r['mean_deg_s']:+.1f}" for r in moving))
    for a, b in zip(moving, moving[1:]):
        slack = (a["ci95_half_width_deg_s"] or 0.0) + (b["ci95_half_width_deg_s"] or 0.0) + MOVING_DEG_S
        if abs(b["mean_deg_s"]) < abs(a["mean_deg_s"]) - slack:
            problems.append(f"slower with more connections: k {a['k']} {a['mean_deg_s']:.1f} -> k {b['k']} "
                            f"{b['mean_deg_s']:.1f} deg/s (beyond both 95% CIs)")
    jump = _jump(moving, dead, measured)
    if jump:
        problems.append(jump)
    if fit_moving and len(moving) >= MIN_MOVING_KS:
        r2 = fit_moving.get("r_squared")
        if not _finite(r2) or r2 < MIN_R_SQUARED:
            problems.append(f"the line explains little of the table (weighted R^2 {r2:.3f} < {MIN_R_SQUARED:g})")
    slowest = min((abs(r["mean_deg_s"]) for r in moving), default=None)
    if slowest is not None:
        fastest = max(abs(r["mean_deg_s"]) for r in moving)
        notes.append(f"speeds from {slowest:.1f} to {fastest:.1f} deg/s")
        if slowest > NECK_SPEED_DEG_S:
            notes.append(f"no k moves the bump slower than {slowest:.0f} deg/s: a joint moving below that "
                         "(a neck: up to ~100 deg/s) is only reached by switching between k = 0 and the onset")
    return {"linear": not problems, "problems": problems, "notes": notes, "moving_ks": [r["k"] for r in moving],
            "dead_zone_ks": dead, "unmeasured_ks": unmeasured, "slowest_moving_deg_s": slowest}


def _jump(moving: list[dict], dead: list[int], measured: list[dict]) -> str | None:
    """A step between successive k's (from the last still k into the onset, or between moving k's)
    JUMP_RATIO times the median step between moving k's."""
    if len(moving) < MIN_MOVING_KS:
        return None
    steps = sorted(abs(b["mean_deg_s"] - a["mean_deg_s"]) / (b["k"] - a["k"]) for a, b in zip(moving, moving[1:]))
    median = steps[len(steps) // 2]
    if median <= 0:
        return None
    before = [r for r in measured if r["k"] < moving[0]["k"]]
    pairs = ([(before[-1], moving[0])] if before else []) + list(zip(moving, moving[1:]))
    for a, b in pairs:
        step = abs(b["mean_deg_s"] - a["mean_deg_s"]) / (b["k"] - a["k"])
        if step > JUMP_RATIO * median:
            return (f"a jump between k {a['k']} and k {b['k']} ({a['mean_deg_s']:.1f} -> {b['mean_deg_s']:.1f} deg/s; "
                    f"the median step between moving k's is {median:.1f} deg/s per connection)")
    return None


def _ks(ks: list[int]) -> str:
    """[2, 3, 4, 7] -> '2..4, 7'."""
    out, start = [], None
    for i, k in enumerate(ks):
        if start is None:
            start = k
        if i + 1 == len(ks) or ks[i + 1] != k + 1:
            out.append(f"{start}" if start == k else f"{start}..{k}")
            start = None
    return ", ".join(out)
