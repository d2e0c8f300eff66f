"""Trim a chip on itself: characterize it, choose the ring's neurons from what was measured, set the
ring's operating point where they fire a chosen rate alone, calibrate speed(k) on the same chip, and
accept the result or say which check failed.

Why each step (measured on ringc's emulator, docs/chip-calibration.md and the issue 28 note):
- **Choose**: at the board's mismatch (CV 0.2 per current family) the onset a DC sweep measures
  spreads with a CV of 0.35-0.39 over a core; a bump then sits on the most excitable neurons. The
  placer takes, per core, the neurons whose measured DC for the rate is nearest the core's median first and
  deals them to the populations in snake order of excitability (profile.typical_first,
  deal_by_rate), so each population's summed excitability is about the same. Chosen this way the
  ring's true onsets spread with a CV of about 0.06. The neurons are ranked by the DC at which each
  fires TRIM_RATE_HZ alone (the operating point, below).
- **Operating point**: the spec's `drive` is in units of the *nominal* rheobase; a chip's neurons
  sit elsewhere (median fitted / nominal 0.9-1.05), and a drive below their own onset holds a bump
  only through the emulator's analog noise (silent after the cue at noise 0). The ring's DC is set
  where the chosen neurons, alone, fire at TRIM_RATE_HZ (median; read off their measured f-I
  points): 20 Hz is an LIF's rate (tau 20 ms, t_ref 2 ms) at 1.1 x its onset, 1 / (2 ms + 20 ms
  ln 11), so at low noise this is just above their own threshold; unlike the fitted onset it still
  exists when the analog noise makes every neuron fire at every level.
- **Calibrate** and **accept**: the speed(k) sweep of `ringc calibrate` on the same chip, then the
  checks of ACCEPTANCE; a chip that fails one is exit 1 with the figures.

Every step runs through the host interface (host.py; the calibration: host_sweep.py), so the same
code trims the emulator and a board. Where the spec holds trim slots (targets.dynapse1.trim),
offsets.py then corrects each neuron's remaining offset with CAM entries from tonic neurons. What
it does not do: correct each neuron's gain (its charge per inhibitory or velocity pulse)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..biases import bias_current_A, current_to_bias
from ..hardware.placement import Placement

TRIM_RATE_HZ = 20.0   # the chosen neurons' median rate alone at the ring's DC (the operating point)
ACCEPTANCE = {"still_deg_s": 1.0, "r_squared": 0.95, "max_step_deg_s": 20.0, "top_deg_s": 150.0}


def dc_for_rate(document: dict, rate_hz: float) -> dict[tuple[int, int, int], float | None]:
    """(chip, core, neuron) -> the DC current at which the neuron, alone, fires at rate_hz: read off
    its measured f-I points (log-linear between the two levels around the crossing; no model); the
    lowest level for a neuron already at the rate there (it needs at most that: the most excitable);
    None where it never reaches the rate. Unlike the fitted onset this exists when the analog noise
    makes every neuron fire at every level (3x the default noise)."""
    levels = {(c["chip"], c["core"]): np.log(np.array(c["dc_levels_A"])) for c in document["cores"]}
    out = {}
    for n in document["neurons"]:
        log_i, rates = levels[n["chip"], n["core"]], np.array(n["rates_hz"])
        above = np.flatnonzero(rates >= rate_hz)
        if not len(above) or above[0] == 0:
            out[n["chip"], n["core"], n["neuron"]] = float(np.exp(log_i[0])) if len(above) else None
            continue
        j = int(above[0])
        frac = (rate_hz - rates[j - 1]) / (rates[j] - rates[j - 1])
        out[n["chip"], n["core"], n["neuron"]] = float(np.exp(log_i[j - 1] + frac * (log_i[j] - log_i[j - 1])))
    return out


def excitability_profile(document: dict, rate_hz: float = TRIM_RATE_HZ) -> dict[tuple[int, int, int], float]:
    """(chip, core, neuron) -> the core's nominal rheobase / the DC at which the neuron fires rate_hz
    alone (higher: more excitable; 0 where it was not measured, which the placer takes last)."""
    nominal = {(c["chip"], c["core"]): c["nominal_rheobase_A"] for c in document["cores"]}
    return {a: (nominal[a[0], a[1]] / value if value else 0.0) for a, value in dc_for_rate(document, rate_hz).items()}


@dataclass(frozen=True)
class OperatingPoint:
    placement: Placement
    cores: list[dict]                 # TrimmedCore records (placement_file.py)
    chosen_dc_cv: float | None        # the spread of the chosen neurons' DC-for-the-rate, each over its core's median


def set_operating_point(placement: Placement, document: dict, rate_hz: float = TRIM_RATE_HZ,
                        roles=("ring", "unstable"), quantile: float = 0.5) -> OperatingPoint:
    """Each core holding ring neurons: IF_DC_P at the median (or `quantile`: offsets.py raises it
    for inhibitory trims) over its ring neurons of the DC at which each fires rate_hz alone
    (dc_for_rate; the nearest coarse/fine value)."""
    board = placement.board
    needed = dc_for_rate(document, rate_hz)
    by_core: dict[tuple[int, int], list[float]] = {}
    for r in placement.neurons:
        if r.get("role") in roles:
            value = needed.get((r["chip"], r["core"], r["neuron"]))
            by_core.setdefault((r["chip"], r["core"]), []).append(np.nan if value is None else value)
    document_out = placement.document_copy()
    cores, chosen = [], []
    for c in document_out["cores"]:
        values = np.array(by_core.get((c["chip"], c["core"]), []), dtype=float)
        if not len(values):
            continue
        known = values[np.isfinite(values)]
        if len(known) < len(values) / 2:
            raise ValueError(f"C{c['chip']}c{c['core']}: only {len(known)} of its {len(values)} ring neurons reach "
                             f"{rate_hz:g} Hz alone within the measured DC levels (none below the lowest): no "
                             "operating point to set from them")
        median = float(np.median(known))
        chosen += list(known / median)          # relative to their core's: cores may sit at other levels
        dc = current_to_bias(board, "IF_DC_P", float(np.quantile(known, quantile)))
        c["biases"] = {**c["biases"], "IF_DC_P": list(dc)}
        cores.append({"chip": c["chip"], "core": c["core"], "ring_neurons": int(len(values)),
                      "median_dc_for_rate_A": median, "dc": list(dc),
                      "dc_A": bias_current_A(board, c["biases"], "IF_DC_P")})
    chosen_arr = np.array(chosen)
    cv = float(chosen_arr.std() / chosen_arr.mean()) if len(chosen_arr) > 1 else None
    return OperatingPoint(Placement(document_out, board), cores, cv)


def acceptance(sweep: dict, limits: dict | None = None) -> list[dict]:
    """The checks a trimmed, calibrated ring must pass (issue 28), each with what was measured:
    still at k = 0, monotone over k = 0..K (each direction), the weighted line's R^2 over k = 0..K,
    no step between neighbouring k's above the limit, the top speed at least the limit."""
    limits = {**ACCEPTANCE, **(limits or {})}
    table = {r["k"]: r["mean_deg_s"] for r in sweep["per_k"] if r["n"] > 0}
    ks = sorted(table)
    top_k = max(ks, default=0)
    checks = []

    def check(name, ok, measured, goal, change):
        checks.append({"check": name, "ok": bool(ok), "measured": measured, "goal": goal,
                       "what_to_change": None if ok else change})

    missing = [r["k"] for r in sweep["per_k"] if r["n"] == 0]
    check("every k measured", not missing, f"no speed at k {missing}" if missing else "all", "a speed at every k",
          "the bump was lost at those k (see the sweep): raise the drive or the recurrent weights")
    still = table.get(0)
    check("still at k = 0", still is not None and abs(still) < limits["still_deg_s"],
          None if still is None else round(still, 2), f"|speed| < {limits['still_deg_s']:g} deg/s",
          "the bump drifts without velocity: a lower analog noise share (a higher drive) or more trims")
    for sign, label in ((1, "k > 0"), (-1, "k < 0")):
        side = [k for k in ks if k * sign >= 0]
        speeds = [sign * table[k] for k in sorted(side, key=abs)]
        steps = np.diff(speeds) if len(speeds) > 1 else np.zeros(0)
        check(f"monotone, {label}", len(steps) and bool(np.all(steps >= 0)),
              [round(float(s), 1) for s in speeds], "speed rising with |k|",
              "a dead zone or a reversal: the velocity weight against the lattice and mismatch (see the sweep)")
        check(f"no step above {limits['max_step_deg_s']:g} deg/s, {label}",
              len(steps) and float(np.max(np.abs(steps))) <= limits["max_step_deg_s"],
              round(float(np.max(np.abs(steps))), 1) if len(steps) else None, f"<= {limits['max_step_deg_s']:g}",
              "a jump between neighbouring k: a smaller velocity.weight per connection, a broader bump")
    fit = sweep.get("weighted_fit")
    r2 = None if fit is None else fit["r_squared"]
    check("weighted line R^2, k = 0..K", r2 is not None and r2 >= limits["r_squared"],
          None if r2 is None else round(r2, 3), f">= {limits['r_squared']:g}", "the table is not a line (see above)")
    top = table.get(top_k)
    check("top speed", top is not None and top >= limits["top_deg_s"], None if top is None else round(top, 1),
          f">= {limits['top_deg_s']:g} deg/s at k = {top_k}", "too slow for a neck: a larger velocity.weight")
    return checks


def failed(checks: list[dict]) -> list[dict]:
    return [c for c in checks if not c["ok"]]


def check_lines(checks: list[dict]) -> list[str]:
    return [f"  {'ok  ' if c['ok'] else 'FAIL'} {c['check']}: {c['measured']} (goal {c['goal']})"
            + ("" if c["ok"] else f"; {c['what_to_change']}") for c in checks]


def trim_record(point: OperatingPoint, rate_hz: float, checks: list[dict], offsets: dict | None = None) -> dict:
    return {"rate_alone_hz": rate_hz, "chosen_dc_cv": point.chosen_dc_cv,
            "cores": point.cores, "accepted": not failed(checks), "checks": checks,
            **({"offsets": offsets} if offsets is not None else {})}
