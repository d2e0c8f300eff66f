"""A calibration must not make its spec worse: the spec before and after, on held-out trajectories
of both protocols, the same samples for both.

- ringc's protocol (study.neck's form): neck trajectories of seeds 1000-1004 (HELDOUT_FIRST_SEED,
  HELDOUT_TRIALS), limited and wide,
  HELDOUT_DURATION_S each; the study and its report use seeds 0-19 (size and rate 0-4), so these
  are trajectories no evaluation sees.
- The paper's protocol (study.neck_paper's form): alternating constant-speed sweeps, the ring
  given sign(velocity) x speed, MAE over 50 ms samples, limited and wide, at HELDOUT_SPEED_DEG_S
  instead of the evaluation's 60 deg/s (so its trajectory is not the evaluation's either). Only
  for a spec with joint limits (the sweeps run between them).

Per cell (protocol x regime) the MAE before and after; the verdict compares their mean over the
cells (each cell weighs the same, whatever its sample count), so a calibration that trades a
little in one cell for more in another passes, and one that loses overall is refused."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

HELDOUT_FIRST_SEED = 1000
HELDOUT_TRIALS = 5
HELDOUT_DURATION_S = 12.0
HELDOUT_SPEED_DEG_S = 45.0
HELDOUT_PAPER_DURATION_S = None      # the paper's sweep lengths (8.45 s limited, 13.95 s wide)
REGIMES = ("limited", "wide")


DECODED_SLACK = 0.02
"""A calibrated spec that decodes 2 % fewer samples than before is worse whatever its MAE: the MAE
counts only decoded samples, so a bump that dies half-way would score on its live half."""


@dataclass(frozen=True)
class Cell:
    protocol: str        # "ringc" or "paper"
    regime: str
    before_deg: float
    after_deg: float
    before_decoded: float = 1.0     # fraction of samples decoded
    after_decoded: float = 1.0

    @property
    def lost_samples(self) -> bool:
        return not math.isfinite(self.after_deg) or self.after_decoded < self.before_decoded - DECODED_SLACK

    @property
    def worse(self) -> bool:
        return self.lost_samples or self.after_deg > self.before_deg


def heldout_seeds(trials: int) -> list[int]:
    return [HELDOUT_FIRST_SEED + t for t in range(trials)]


def seeds_text(seeds: list[int]) -> str:
    return f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}-{seeds[-1]}"


def heldout_trials(spec, trials: int = HELDOUT_TRIALS, duration_s: float = HELDOUT_DURATION_S,
                   source: str = "auto") -> list[tuple[str, str, object, bool]]:
    """(protocol, regime, trajectory, paper samples?) of every held-out run of one spec."""
    from ..trajectories.neck import neck_trajectory
    from .trials import moving, paper_trajectory

    seeds = heldout_seeds(trials)
    runs = []
    for regime in REGIMES:
        trajectories = moving([neck_trajectory(regime, duration_s, seed, source) for seed in seeds], duration_s)
        runs += [("ringc", regime, tr, False) for tr in trajectories]
    if spec.joint_limits is not None:
        runs += [("paper", regime, paper_trajectory(spec, regime, source, speed_deg_s=HELDOUT_SPEED_DEG_S,
                                                    duration_s=HELDOUT_PAPER_DURATION_S), True)
                 for regime in REGIMES]
    return runs


def _cell_errors(runs, results) -> dict[tuple[str, str], tuple[float, float]]:
    """Per cell (MAE deg, fraction decoded): the paper's form over its 50 ms samples, ringc's over
    the trials' MAEs (NaN when a trial decoded nothing)."""
    errors: dict[tuple[str, str], list[float]] = {}
    decoded: dict[tuple[str, str], list[float]] = {}
    for (protocol, regime, _, samples), r in zip(runs, results):
        key = (protocol, regime)
        if samples:
            e = np.asarray(r["_samples"][1], float)
            errors.setdefault(key, []).extend(e[np.isfinite(e)].tolist())
            decoded.setdefault(key, []).append(float(np.isfinite(e).mean()) if len(e) else 0.0)
        else:
            errors.setdefault(key, []).append(r["mae_deg"])
            decoded.setdefault(key, []).append(r["decoded_fraction"])
    return {key: (float(np.mean(v)) if v else float("nan"), float(np.mean(decoded[key]))) for key, v in errors.items()}


def compare(before, after, trials: int = HELDOUT_TRIALS, duration_s: float = HELDOUT_DURATION_S,
            workers: int | None = None) -> list[Cell]:
    """Both specs on the same held-out runs (one batch of trials), a Cell per protocol x regime."""
    from .trials import Trial, run_trials

    runs = heldout_trials(before, trials, duration_s)
    jobs = [Trial(spec, tr, paper_samples=samples) for spec in (before, after) for _, _, tr, samples in runs]
    results = run_trials(jobs, workers, "held-out check")
    old, new = _cell_errors(runs, results[:len(runs)]), _cell_errors(runs, results[len(runs):])
    return [Cell(*key, old[key][0], new[key][0], old[key][1], new[key][1]) for key in old]


def overall(cells: list[Cell], when: str) -> float:
    return float(np.mean([getattr(c, f"{when}_deg") for c in cells]))


def made_worse(cells: list[Cell]) -> bool:
    """Worse: the mean MAE over the cells grew, or a cell lost decoded samples (a NaN never passes)."""
    after = overall(cells, "after")
    return any(c.lost_samples for c in cells) or not math.isfinite(after) or after > overall(cells, "before")


def check_lines(cells: list[Cell], trials: int) -> list[str]:
    """The table the command prints: each cell before -> after, then the verdict."""
    lines = [f"held-out check (trajectories no evaluation uses: ringc protocol {seeds_text(heldout_seeds(trials))}, "
             f"{paper_words(cells)}), MAE in deg, before -> after:"]
    for c in cells:
        lost = (f"   worse: decoded {100 * c.before_decoded:.0f} % -> {100 * c.after_decoded:.0f} % of samples"
                if c.lost_samples else "   worse" if c.worse else "")
        lines.append(f"  {c.protocol:<5} {c.regime:<7} {c.before_deg:6.2f} -> {c.after_deg:6.2f}{lost}")
    before, after = overall(cells, "before"), overall(cells, "after")
    lines.append(f"  mean of the {len(cells)} cells {before:.2f} -> {after:.2f} deg: "
                 + ("WORSE than the spec before calibration" if made_worse(cells) else "not worse"))
    return lines


def paper_words(cells: list[Cell]) -> str:
    return (f"paper sweeps at {HELDOUT_SPEED_DEG_S:g} deg/s" if any(c.protocol == "paper" for c in cells)
            else "no paper sweeps: the spec has no joint limits")


def check_record(cells: list[Cell], trials: int) -> dict:
    return {"seeds": heldout_seeds(trials), "paper_speed_deg_s": HELDOUT_SPEED_DEG_S, "paper": paper_words(cells),
            "cells": [{**c.__dict__, "worse": c.worse} for c in cells],
            "before_deg": overall(cells, "before"), "after_deg": overall(cells, "after"), "worse": made_worse(cells)}
