"""The paper's DYNAP-SE1 protocols, run on the emulator from a placement
(Ferrari et al., Hardware validation; Fig. 3):

- drift: 1 s cue, 5 s free; error = distance of the peak-firing population
  from the cued one in 0.5 s windows, pooled over cued populations;
- translation: cue 0-1 s, no velocity connections until 2 s, k connections
  2-9 s, removed 9-12 s;
- velocity-sweep: for each k, repetitions per cued population (every population
  of a ring of up to 10, else 10 evenly spaced ones); speed from a line
  fit to the unwrapped PVA trace over 2.5-9.0 s; mean +- t*SEM per k and the
  inverse-variance weighted fit (w = 1/SEM^2) with its R^2;
- acceleration: connections added one per step, then removed one per step.

Repetitions differ by their random initial membranes and analog noise
(seeded); the chip (mismatch seed) is the same for all of them."""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from ....analysis.populations import angular_speed, events_trace, mean_ci, population_distance, weighted_fit
from ..emulator import Chip, HostSchedule, cue_trains
from ..hardware.board import Board, Mismatch
from ..hardware.placement import Placement

PROTOCOLS = ("drift", "translation", "velocity-sweep", "acceleration")
BATCH_NEURONS = 1000     # chip copies per compiled call: about 1000 neurons (25 runs of the paper ring)
THREADS = os.cpu_count() or 1   # run_many's threads: every core
WINDOW_S = 0.05          # PVA window of the hardware analysis
SWEEP_FIT_S = (2.5, 9.0)                  # a sweep's speed: the line fit over this span (k from 2 s to 9 s)
SWEEP_RUN_S = SWEEP_FIT_S[1] + WINDOW_S   # a sweep run ends with the fit's last PVA window (the translation
                                          # protocol's 9-12 s recovery does not enter the speed)


@dataclass
class ChipSession:
    """One emulated chip running one ring of a placement."""

    placement: Placement
    mismatch_seed: int = 0
    ring: str | None = None
    mismatch: Mismatch | float | None = None     # the board's CVs (None), other CVs, or one CV for all

    def __post_init__(self):
        self.record = self.placement.ring(self.ring)
        self.ring = self.record["name"]
        self.chip = Chip(self.placement, self.mismatch_seed, self.mismatch)
        # -1: another ring's neuron, or one of this ring's without a population (an inhibitory pool)
        self.population = np.array([r["population"] if r.get("ring") == self.ring and r.get("population") is not None
                                    else -1 for r in self.placement.neurons])
        self.angles = np.radians(self.record["population_angle_deg"])
        self.populations = len(self.angles)
        self.max_k = self.record["velocity_max_connections"]
        # (chip, core) of every core holding one of this ring's neurons (its pool's too): what a reset silences
        self.ring_cores = tuple(sorted({(r["chip"], r["core"]) for r in self.placement.neurons
                                        if r.get("ring") == self.ring}))

    @property
    def board(self) -> Board:
        return self.placement.board

    def schedule(self, cue_population: int, k_steps=(), cue_s: float = 1.0, seed: int = 0,
                 cue_kind: str = "relay", later_cues=(), resets=()) -> HostSchedule:
        """The cue at a population from 0 to cue_s, k(t), later cues (angle_rad, start_s, duration_s)
        and resets (start_s, stop_s) of the ring's cores (HostSchedule.resets)."""
        rng = np.random.default_rng(seed)
        trains = []
        for angle, start, duration in [(float(self.angles[cue_population]), 0.0, cue_s), *later_cues]:
            trains += cue_trains(self.placement, self.ring, angle, start, duration, kind=cue_kind,
                                 tick_s=self.board.fpga.tick_s, rng=rng)
        return HostSchedule(list(k_steps), trains, [(a, z, self.ring_cores) for a, z in resets])

    def trace(self, run, duration_s: float):
        mine = self.population[run.neuron_index] >= 0
        return events_trace(run.events["t_us"][mine], self.population[run.neuron_index[mine]], self.angles,
                            duration_s, WINDOW_S)

    def run(self, duration_s: float, cue_population: int, k_steps=(), cue_s: float = 1.0, seed: int = 0,
            cue_kind: str = "relay", later_cues=(), resets=()):
        run = self.chip.run(duration_s, self.schedule(cue_population, k_steps, cue_s, seed, cue_kind, later_cues,
                                                      resets), init_seed=seed, noise_seed=seed)
        return run, self.trace(run, duration_s)

    def run_many(self, duration_s: float, jobs: list[tuple[int, list, int]], cue_s: float = 1.0,
                 progress=None) -> list:
        """(run, trace) for each job (cue population, k steps, seed): the same as run() for each,
        computed as batches of chip copies in one compiled call (run_batch), BATCH_NEURONS neurons
        per batch, the batches on THREADS threads (the step loop releases the GIL)."""
        from concurrent.futures import ThreadPoolExecutor

        per_batch = max(1, BATCH_NEURONS // max(1, self.chip.router.n_neurons))
        chunks = [jobs[i:i + per_batch] for i in range(0, len(jobs), per_batch)]

        def batch(chunk):
            runs = self.chip.run_batch(duration_s, [self.schedule(q, steps, cue_s, seed) for q, steps, seed in chunk],
                                       [seed for _, _, seed in chunk], [seed for _, _, seed in chunk])
            if progress:
                progress(len(chunk))
            return [(run, self.trace(run, duration_s)) for run in runs]

        with ThreadPoolExecutor(max_workers=min(THREADS, len(chunks) or 1)) as pool:
            return [x for done in pool.map(batch, chunks) for x in done]


def drift(session: ChipSession, cue_s: float = 1.0, free_s: float = 5.0, window_s: float = 0.5,
          repetitions: int = 1) -> dict:
    n_windows = int(round(free_s / window_s))
    errors = [[] for _ in range(n_windows)]
    cued = cued_populations(session)
    jobs = [(q, [], 1000 * q + rep) for q in cued for rep in range(repetitions)]
    lost = []
    for (q, _, _), (_, trace) in zip(jobs, session.run_many(cue_s + free_s, jobs, cue_s=cue_s)):
        at = bump_lost_at(trace, cue_s + free_s)
        if at is not None:
            lost.append({"population": q, "lost_at_s": round(at, 3)})
        per = int(round(window_s / WINDOW_S))
        for w in range(n_windows):
            rows = slice(int(round(cue_s / WINDOW_S)) + w * per, int(round(cue_s / WINDOW_S)) + (w + 1) * per)
            counts = trace.counts[rows].sum(axis=0)
            peak = int(counts.argmax()) if counts.sum() else None
            errors[w].append(float(population_distance(peak, q, session.populations)) if peak is not None
                             else float("nan"))
    pooled = np.array([e for window in errors for e in window])
    return {
        "protocol": "drift", "cue_s": cue_s, "free_s": free_s, "window_s": window_s, "populations": session.populations,
        "cued_populations": len(cued), "repetitions": repetitions,
        "windows_s": [[w * window_s, (w + 1) * window_s] for w in range(n_windows)],   # after cue offset
        "error_populations": errors,
        "median_error_populations": [float(np.nanmedian(e)) if np.isfinite(e).any() else None
                                     for e in map(np.asarray, errors)],
        "pooled_median_error_populations": float(np.nanmedian(pooled)) if np.isfinite(pooled).any() else None,
        "population_spacing_deg": 360.0 / session.populations,
        "median_error_deg": [float(np.nanmedian(e)) * 360.0 / session.populations if np.isfinite(e).any() else None
                             for e in map(np.asarray, errors)],
        "pooled_median_error_deg": (float(np.nanmedian(pooled)) * 360.0 / session.populations
                                    if np.isfinite(pooled).any() else None),
        "bump_lost_fraction": float(np.isnan(pooled).mean()),
        "runs": len(jobs), "lost": lost,      # runs whose bump died before the end, and when
        # the median hides populations that drift: the last window's error for every cue
        "cue_population": cued,
        "last_window_error_per_cue_populations": [
            float(np.nanmean(errors[-1][i * repetitions:(i + 1) * repetitions]))
            if np.isfinite(errors[-1][i * repetitions:(i + 1) * repetitions]).any() else None
            for i in range(len(cued))],
    }


def translation(session: ChipSession, k: int | None = None, cue_population: int = 0, seed: int = 0) -> dict:
    """k defaults to the whole velocity reserve K (the paper does not say how many it used;
    below the onset, about K/2 on the paper's mapping, the bump does not move)."""
    k = max(1, session.max_k) if k is None else k
    run, trace = session.run(12.0, cue_population, k_steps=[(2.0, k), (9.0, 0)], seed=seed)
    return {
        "protocol": "translation", "k": k, "cue_population": cue_population, "seed": seed,
        "phases": {name: {"t_s": [a, b], "speed_deg_s": math.degrees(angular_speed(trace, a, b))}
                   for name, (a, b) in {"baseline": (1.0, 2.0), "translation": (2.5, 9.0),
                                        "recovery": (9.5, 12.0)}.items()},
        "bump_lost_at_s": bump_lost_at(trace, 12.0),
        "_run": run, "_trace": trace,
    }


MAX_CUED_POPULATIONS = 10   # the paper cued each of its 10 populations; finer rings: 10 evenly spaced


def cued_populations(session: ChipSession, limit: int = MAX_CUED_POPULATIONS) -> list[int]:
    """Every population of a ring of up to `limit`, else `limit` evenly spaced ones."""
    if session.populations <= limit:
        return list(range(session.populations))
    return [int(q) for q in np.round(np.arange(limit) * session.populations / limit).astype(int)]


LOST_AFTER_S = 0.5   # no spike of the ring for this long (to the run's end) = the bump is gone


def bump_lost_at(trace, duration_s: float) -> float | None:
    """When the ring fell silent for good: the end of its last window with a spike, if that is
    LOST_AFTER_S or more before the run ends (0.0 for a ring that never fired); None if it held."""
    active = np.flatnonzero(trace.counts.sum(axis=1) > 0)
    last_end = float(trace.time_s[active[-1]] + WINDOW_S) if len(active) else 0.0
    return last_end if duration_s - last_end >= LOST_AFTER_S - 1e-9 else None


def sweep_measure(session: ChipSession, ks, repetitions: int, progress=None,
                  populations: list[int] | None = None) -> tuple[dict[int, list[float]], dict[int, list[dict]]]:
    """(bump speed in deg/s over 2.5-9.0 s for every k, cued population and repetition (nan where
    the bump was not there to measure); the runs whose bump was lost, per k: {"population", "lost_at_s"}).
    All runs batched: session.run_many."""
    populations = cued_populations(session) if populations is None else populations
    jobs = [(k, q, 100_000 * abs(k) + 1000 * q + rep + (50_000_000 if k < 0 else 0))
            for k in ks for q in populations for rep in range(repetitions)]
    runs = session.run_many(SWEEP_RUN_S, [(q, [(2.0, k), (SWEEP_FIT_S[1], 0)], seed) for k, q, seed in jobs],
                            progress=progress)
    speeds, lost = {k: [] for k in ks}, {k: [] for k in ks}
    for (k, q, _), (_, trace) in zip(jobs, runs):
        speeds[k].append(math.degrees(angular_speed(trace, *SWEEP_FIT_S)))
        at = bump_lost_at(trace, SWEEP_RUN_S)
        if at is not None:
            lost[k].append({"population": q, "lost_at_s": round(at, 3)})
    return speeds, lost


def sweep_speeds(session: ChipSession, ks, repetitions: int, progress=None,
                 populations: list[int] | None = None) -> dict[int, list[float]]:
    """The speeds of sweep_measure alone."""
    return sweep_measure(session, ks, repetitions, progress, populations)[0]


def velocity_sweep(session: ChipSession, ks=None, repetitions: int = 10, progress=None,
                   populations: list[int] | None = None) -> dict:
    ks = list(range(0, session.max_k + 1)) if ks is None else list(ks)
    populations = cued_populations(session) if populations is None else populations
    return sweep_summary(session, ks, repetitions, populations,
                         *sweep_measure(session, ks, repetitions, progress, populations))


def sweep_summary(session: ChipSession, ks: list[int], repetitions: int, populations: list[int],
                  speeds: dict[int, list[float]], lost: dict[int, list[dict]] | None = None) -> dict:
    """The velocity-sweep result from the speeds of its runs (sweep_measure) for ks: per k the mean
    +- CI over the runs that gave a speed, how many runs there were and which lost the bump (and
    when), the weighted fits, and whether the table is a line (transfer.transfer_shape)."""
    from .transfer import transfer_shape

    lost = lost or {}
    speeds = {k: speeds[k] for k in ks}
    summary = {k: mean_ci(v) for k, v in speeds.items()}
    measured = [k for k in ks if summary[k].n > 0]
    fit = weighted_fit(measured, [summary[k].mean for k in measured], [summary[k].sem for k in measured]) \
        if len(measured) >= 2 else None
    moving = [k for k in ks if k > 0 and abs(summary[k].mean) > 1.0]
    above = None
    if len(moving) >= 3:
        f = weighted_fit(moving, [summary[k].mean for k in moving], [summary[k].sem for k in moving])
        above = {"ks": moving, "slope_deg_s_per_connection": f.slope, "intercept_deg_s": f.intercept,
                 "r_squared": f.r_squared}
    per_k = [{"k": k, "mean_deg_s": summary[k].mean, "sem_deg_s": summary[k].sem,
              "ci95_half_width_deg_s": summary[k].half_width, "n": summary[k].n, "runs": len(speeds[k]),
              "lost": lost.get(k, [])} for k in ks]
    mirrored = [{**r, "k": -r["k"], "mean_deg_s": -r["mean_deg_s"]} for r in per_k if r["k"] < 0]
    return {
        "protocol": "velocity-sweep", "repetitions_per_population": repetitions,
        "populations": session.populations, "cued_populations": populations, "window_s": list(SWEEP_FIT_S),
        "per_k": per_k,
        # a fit over k's with no speed is no fit: None when fewer than two k's gave one
        "weighted_fit": ({"ks": measured, "slope_deg_s_per_connection": fit.slope, "intercept_deg_s": fit.intercept,
                          "r_squared": fit.r_squared} if len(measured) >= 2 else None),
        "weighted_fit_moving": above,
        "transfer": transfer_shape(per_k, above),
        "transfer_negative": transfer_shape(mirrored, None) if mirrored else None,
        "runs": sum(len(v) for v in speeds.values()),
        "runs_measured": sum(summary[k].n for k in ks),
        "speeds_deg_s": {str(k): v for k, v in speeds.items()},
    }


def acceleration(session: ChipSession, step_s: float = 1.0, cue_population: int = 0, seed: int = 0) -> dict:
    k_max = session.max_k
    steps = [(2.0 + i * step_s, i + 1) for i in range(k_max)]
    t_top = 2.0 + k_max * step_s
    steps += [(t_top + i * step_s, k_max - 1 - i) for i in range(k_max)]
    duration = t_top + k_max * step_s + 1.0
    run, trace = session.run(duration, cue_population, k_steps=steps, seed=seed)
    phases = [{"t_s": [t, t + step_s], "k": k,
               "speed_deg_s": math.degrees(angular_speed(trace, t + 0.2, t + step_s))} for t, k in steps]
    return {"protocol": "acceleration", "step_s": step_s, "phases": phases, "duration_s": duration,
            "bump_lost_at_s": bump_lost_at(trace, duration), "_run": run, "_trace": trace}
