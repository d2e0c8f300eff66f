"""`ringc tune SPEC --target dynapse1`: search the chip mapping that integrates
velocity best on the emulator, within the chip's limits.

Search space (why each axis is in it):
- populations x neurons per population: the paper's 10 x 4 hops between 36 deg
  lattice sites; finer rings (a core holds 255 neurons) remove the lattice, while
  frozen mismatch pins what the lattice does not;
- velocity.reach: connections dealt over the whole sin kernel land 90 deg ahead of
  the bump, on neurons it inhibits below threshold, and do nothing until the
  flank is reached (the onset at k = 4 of the paper's mapping); a reach of about
  the bump's half-width puts every connection on a flank;
- velocity.weight: one connection's size sets the speed step per connection;
- max_connections K: more, lighter connections give finer steps but take CAM
  entries from the kernel.
Every candidate is compiled (it must pass the DRC), calibrated on the emulator
(speed(k) table, k = -K..K) and then tracks neck trajectories with the
dithering host encoding; fitness is the mean MAE. Tuning uses its own mismatch
seed and trajectory seeds (TUNE_*); `ringc tune` then reports the winner on
held-out ones (REPORT_*).

A spec with `layout: ei_pool` (the paper group's excitatory ring and pool, with an explicit
CAM pattern and the neighbour velocity table) keeps its wiring; the search varies what its
speed and its stillness hang on instead: the NMDA weight (the neighbour connections and the
ring's +-1 links are NMDA), the GABA_B weight (the pool's and far populations' hold on the
bump), the ring's DC and the NMDA time constant. On every chip the ring's neurons are chosen
by a probe of all cores at PROBE_DC first (`ringc compile --profile`), as a user would."""
from __future__ import annotations

import math
import sys
import time
from dataclasses import asdict, dataclass, replace

import numpy as np

from ....errors import InputError
from ....results import public
from ... import EMULATED_TARGET, get_target

TUNE_MISMATCH_SEEDS = (100, 101)
TUNE_TRAJECTORY_SEEDS = (1000, 1001)
REPORT_MISMATCH_SEEDS = (1, 2, 3, 4, 5)
REPORT_TRAJECTORY_SEEDS = tuple(range(10))
CALIBRATION_POSITIONS = 3      # cued populations per k while tuning (10 in `ringc calibrate`)
PROBE_DC = (2, 80)             # IF_DC_P (coarse, fine) of the probe: an ei_pool ring's DC is below threshold,
                               # so neurons are probed at a current where all fire (README, mismatch-aware placement)


@dataclass(frozen=True)
class Candidate:
    populations: int
    neurons_per_population: int
    reach_deg: float | None
    weight: float
    max_connections: int

    def label(self) -> str:
        reach = "sin" if self.reach_deg is None else f"{self.reach_deg:g}deg"
        return (f"{self.populations}x{self.neurons_per_population} reach {reach} weight {self.weight:g} "
                f"K {self.max_connections}")


def candidates() -> list[Candidate]:
    """The paper's mapping first (the baseline), then flank-reaching connections on the
    paper's lattice and on finer rings, coarse steps first so a short budget sees each axis."""
    out = [Candidate(10, 4, None, 1.0, 8)]
    for weight, k in ((1.0, 8), (0.5, 12), (0.5, 8), (1.0, 12)):
        for pops, m in ((10, 4), (120, 1), (60, 2)):
            out.append(Candidate(pops, m, 36.0 if pops == 10 else 30.0, weight, k))
    return out


@dataclass(frozen=True)
class PoolCandidate:
    """An ei_pool ring's weights (threshold units per CAM entry), DC and NMDA time constant."""
    nmda_weight: float
    gaba_b_weight: float
    drive: float
    tau_nmda_ms: float

    def label(self) -> str:
        return (f"NMDA {self.nmda_weight:g} GABA_B {self.gaba_b_weight:g} drive {self.drive:g} "
                f"tau_NMDA {self.tau_nmda_ms:g} ms")


def pool_candidates(spec) -> list[PoolCandidate]:
    """The spec's own setting first, then one axis at a time around it (coarse steps, so a short
    budget sees each axis)."""
    d1 = spec.targets.dynapse1
    base = PoolCandidate(d1.weights.get("NMDA", 0.04), d1.weights.get("GABA_B", 0.043),
                         d1.drive if d1.drive is not None else spec.ring.neuron.drive,
                         1e3 * float(d1.synapse_tau.get("NMDA", spec.ring.neuron.tau_syn)))
    out = [base]
    for field, factors in (("nmda_weight", (0.75, 1.25)), ("gaba_b_weight", (0.7, 1.4)),
                           ("drive", (0.9, 1.05)), ("tau_nmda_ms", (0.6, 1.6))):
        out += [replace(base, **{field: round(getattr(base, field) * f, 4)}) for f in factors]
    return out


def candidate_of(spec, record: dict):
    """The candidate a search record names (tune.json keeps them as dicts)."""
    return (PoolCandidate if is_pool(spec) else Candidate)(**record)


def is_pool(spec) -> bool:
    return spec.targets.dynapse1.layout == "ei_pool"


def apply(spec, candidate):
    """The spec with the candidate's mapping (and the Brian2 view of the same neuron count)."""
    d1 = spec.targets.dynapse1
    field = get_target(EMULATED_TARGET).options_field
    if isinstance(candidate, PoolCandidate):
        d1 = d1.model_copy(update={
            "weights": {**d1.weights, "NMDA": candidate.nmda_weight, "GABA_B": candidate.gaba_b_weight},
            "drive": candidate.drive, "synapse_tau": {**d1.synapse_tau, "NMDA": candidate.tau_nmda_ms / 1e3}})
        return spec.model_copy(update={"targets": spec.targets.model_copy(update={field: d1})})
    velocity = d1.velocity.model_copy(update={
        "max_connections": candidate.max_connections, "weight": candidate.weight,
        "reach": None if candidate.reach_deg is None else math.radians(candidate.reach_deg)})
    d1 = d1.model_copy(update={"populations": candidate.populations,
                               "neurons_per_population": candidate.neurons_per_population, "velocity": velocity})
    ring = spec.ring.model_copy(update={"neurons": candidate.populations * candidate.neurons_per_population})
    return spec.model_copy(update={"ring": ring, "targets": spec.targets.model_copy(update={field: d1})})


def trajectories(seeds, regime: str = "limited", duration_s: float = 12.0):
    from ....trajectories.neck import neck_trajectory

    return [neck_trajectory(regime, duration_s, s) for s in seeds]


def track_errors(session, traj, seed: int = 0, reanchor_s: float | None = None) -> dict:
    """The errors (`mae_deg`, `still_mae_deg`, ...) of the calibrated chip on one neck trajectory
    (target-velocity commands), re-anchored every reanchor_s if given."""
    from ....trajectories.signals import Signal, hold_on_grid
    from .runs import track

    velocity = hold_on_grid(traj.time_s, traj.command_rad_s, traj.duration_s)
    truth = Signal(traj.time_s[1] - traj.time_s[0], traj.angle_rad)
    return track(session, velocity, traj.duration_s, float(traj.angle_rad[0]), truth, seed=seed,
                 reanchor_s=reanchor_s)["errors"]


def track_trajectory(session, traj, seed: int = 0) -> float:
    """MAE (deg) of the calibrated chip on one neck trajectory."""
    return track_errors(session, traj, seed)["mae_deg"]


def evaluate(spec, board, mismatch_seeds, trajs_by_set: dict, repetitions: int = 1,
             positions: int = CALIBRATION_POSITIONS, progress=None, keep_going: bool = False,
             noise_offset: int = 0) -> dict:
    """Compile, calibrate each mismatch seed once, track every trajectory of every set on it.
    Returns, per set, the MAE per seed (`per_seed`) and their mean (`mean_mae_deg`). A chip that
    holds no bump ends a search candidate (`failed`); with keep_going (a held-out report) it is
    listed in `failed_chips` and the other chips are still measured."""
    from .. import compile_placement
    from .protocols import ChipSession

    compiled = compile_placement(spec, board)
    if not compiled.fits:
        return {"fits": False, "error": compiled.errors[0].line()}
    from ....errors import NothingMeasured

    per_set = {name: [] for name in trajs_by_set}
    failed_chips = []
    for mseed in mismatch_seeds:
        placement = profiled_placement(spec, board, compiled.placement, mseed) if is_pool(spec) else compiled.placement
        try:
            calibrated, sweep = _calibrate(ChipSession(placement, mseed), repetitions, positions)
        except NothingMeasured as exc:       # this candidate holds no bump on this chip: a score, not the end
            failure = f"chip {mseed}: {str(exc).splitlines()[0]}"
            if not keep_going:
                return {"fits": True, "failed": failure}
            failed_chips.append(failure)
            continue
        session = ChipSession(calibrated, mseed)
        for name, trajs in trajs_by_set.items():
            per_set[name].append({"mismatch_seed": mseed,
                                  "mae_deg": [track_trajectory(session, t, seed=noise_offset + i)
                                              for i, t in enumerate(trajs)],
                                  "speed_table_deg_s": calibrated.ring_calibration(session.ring)["speed_table_deg_s"],
                                  "weighted_fit_all_k": sweep["weighted_fit"]})
        if progress:
            progress()
    return {"fits": True, "placement": compiled.placement, "failed_chips": failed_chips,
            "sets": {name: {"mean_mae_deg": (float(np.mean([m for s in rows for m in s["mae_deg"]])) if rows
                                             else None), "per_seed": rows} for name, rows in per_set.items()}}


def profiled_placement(spec, board, placement, mismatch_seed: int):
    """The placement with the ring's neurons chosen by a probe of every core of this chip
    (`ringc probe --cores all --dc PROBE_DC`, then `ringc compile --profile`)."""
    from .. import compile_placement
    from ..emulator.probe import probe

    result = probe(placement, mismatch_seed, "all", dc=PROBE_DC)
    profile = {(n["chip"], n["core"], n["neuron"]): n["rate_hz"] for n in result.neurons}
    return compile_placement(spec, board, profile=profile).placement


def _calibrate(session, repetitions, positions):
    from .protocols import cued_populations
    from .runs import calibrate

    return calibrate(session, repetitions=repetitions, populations=cued_populations(session, positions))


def search(spec, board, budget_s: float, log=print, pool: list[Candidate] | None = None,
           trajectory_s: float = 12.0, mismatch_seeds: tuple[int, ...] | None = None) -> dict:
    """Evaluate candidates in order until the budget is spent; the best (lowest MAE) wins.
    mismatch_seeds: the chips searched on (the transfer mode's 100-101 by default; one chip, the one
    the spec will run on, with `ringc tune --mismatch-seed S`)."""
    mismatch_seeds = TUNE_MISMATCH_SEEDS if mismatch_seeds is None else tuple(mismatch_seeds)
    start = time.monotonic()
    trajs = trajectories(TUNE_TRAJECTORY_SEEDS, duration_s=trajectory_s)
    tried = []
    if pool is None:
        pool = pool_candidates(spec) if is_pool(spec) else candidates()
    from ....parallel.distributed import SCHEDULER

    if SCHEDULER.get() is not None:      # a cluster evaluates every candidate at once: no budget to spend
        from ....parallel.pool import pool_map

        log(f"evaluating all {len(pool)} candidates as Dask tasks on {SCHEDULER.get()}")
        jobs = [(spec, board, c, trajs, mismatch_seeds) for c in pool]
        for cand, (record, seconds) in zip(pool, pool_map(_scored, jobs)):
            tried.append(_tried(cand, record, seconds))
            log(f"{cand.label()}: {_score(record)} ({seconds:g} s)")
        return {**_best(tried, start, trajectory_s), "tune_mismatch_seeds": list(mismatch_seeds)}
    for i, cand in enumerate(pool, start=1):
        if tried and time.monotonic() - start > budget_s:
            log(f"budget of {budget_s / 60:.1f} min spent after {len(tried)} candidates")
            break
        record, seconds = _scored((spec, board, cand, trajs, mismatch_seeds))
        tried.append(_tried(cand, record, seconds))
        log(f"[{i}/{len(pool)}] {cand.label()}: {_score(record)} ({seconds:g} s)")
    return {**_best(tried, start, trajectory_s), "tune_mismatch_seeds": list(mismatch_seeds)}


def _scored(job) -> tuple[dict, float]:
    """(the candidate's tuning-set record, seconds): one task of the search."""
    spec, board, cand, trajs, mismatch_seeds = job
    t0 = time.monotonic()
    record = evaluate(apply(spec, cand), board, mismatch_seeds, {"limited": trajs})
    record.pop("placement", None)          # the search keeps scores, not placements
    if record["fits"] and "failed" not in record:
        record.update(record.pop("sets")["limited"])
    return record, round(time.monotonic() - t0, 1)


def _tried(cand, record: dict, seconds: float) -> dict:
    return {"candidate": asdict(cand), "label": cand.label(), **record, "seconds": seconds}


def _score(record: dict) -> str:
    if not record["fits"]:
        return f"does not fit: {record['error']}"
    if "failed" in record:
        return f"measured nothing: {record['failed']}"
    return f"MAE {record['mean_mae_deg']:.2f} deg"


def _best(tried: list[dict], start: float, trajectory_s: float) -> dict:
    fitting = [t for t in tried if t["fits"]]
    if not fitting:
        raise InputError("no candidate mapping fits the board")
    fitting = [t for t in fitting if "failed" not in t]
    if not fitting:
        from ....errors import NothingMeasured

        raise NothingMeasured(f"none of the {len(tried)} candidates tried held a bump on the tuning chips (each "
                              "line above says why); nothing was written")
    best = min(fitting, key=lambda t: t["mean_mae_deg"])
    return {"best": best, "tried": tried, "elapsed_s": time.monotonic() - start, "trajectory_s": trajectory_s}


def public_record(found: dict) -> dict:
    """The search without placements (tune.json)."""
    return {"best": public(found["best"]), "tried": public(found["tried"]),
            "elapsed_s": found["elapsed_s"], "tune_mismatch_seeds": found["tune_mismatch_seeds"],
            "tune_trajectory_seeds": list(TUNE_TRAJECTORY_SEEDS), "trajectory_s": found["trajectory_s"]}


def tuned_yaml(spec, found: dict, origin: str, held_out: dict | None = None) -> str:
    """The winning spec with a header: what was searched, on which seeds, what each candidate scored."""
    from ....spec.derived import derived_spec_yaml

    best = found["best"]
    lines = [f"# Tuned by `ringc tune {origin} --target dynapse1` in {found['elapsed_s'] / 60:.1f} min.",
             "# Searched " + ("(weights NMDA and GABA_B, drive, synapse_tau NMDA); neurons chosen by a probe of "
                              f"all cores at IF_DC_P {PROBE_DC} on each chip;" if is_pool(spec) else
                              "(populations x neurons, velocity.reach, velocity.weight, velocity.max_connections);"),
             f"# each candidate compiled, calibrated (speed(k), k = -K..K, {CALIBRATION_POSITIONS} cued populations) "
             f"on mismatch seed(s) {found['tune_mismatch_seeds']},",
             f"# then tracked neck trajectories (limited, seeds {list(TUNE_TRAJECTORY_SEEDS)}, "
             f"{found['trajectory_s']:g} s) with the dithering host; MAE in deg:"]
    for t in found["tried"]:
        score = "does not fit" if not t["fits"] else "measured nothing" if "failed" in t else f"{t['mean_mae_deg']:.2f}"
        lines.append(f"#   {t['label']}: {score}")
    lines.append(f"# Best: {best['label']}.")
    for regime, rows in (held_out or {}).items():
        if not rows:
            lines.append(f"# Held out ({regime}): measured nothing (no bump held on a held-out chip)")
            continue
        lines.append(f"# Held out ({regime}, trajectory seeds {list(REPORT_TRAJECTORY_SEEDS)}): MAE per chip "
                     + ", ".join(f"seed {r['mismatch_seed']}: {r['mean_mae_deg']:.1f}" for r in rows) + " deg")
    return derived_spec_yaml(spec, "tuned", lines)


def report_held_out(spec, board, mismatch_seeds=REPORT_MISMATCH_SEEDS, trajectory_seeds=REPORT_TRAJECTORY_SEEDS,
                    regimes=("limited", "wide"), duration_s: float = 12.0, repetitions: int = 1,
                    positions: int = CALIBRATION_POSITIONS, log=None, noise_offset: int = 0) -> dict:
    """The tuned mapping on held-out chips and trajectories: per regime, MAE per mismatch seed
    (each chip calibrated once, on its own seed, then tracking every regime). noise_offset: the
    tracking runs' noise seeds start there (held out on the chip the search ran on: other trajectories
    and other noise)."""
    trajs = {regime: trajectories(trajectory_seeds, regime, duration_s) for regime in regimes}
    rec = evaluate(spec, board, mismatch_seeds, trajs, repetitions, positions,
                   progress=lambda: print(".", end="", file=sys.stderr, flush=True), keep_going=True,
                   noise_offset=noise_offset)
    if log:
        print(file=sys.stderr)
        for failure in rec.get("failed_chips", []):   # the tuned mapping holds no bump on this held-out chip
            log(f"held-out: measured nothing on {failure}")
    out = {}
    for regime in regimes:
        rows = rec["sets"][regime]["per_seed"] if "sets" in rec else []
        if log and rows:
            log(f"held-out {regime}: MAE per chip (seeds {[x['mismatch_seed'] for x in rows]}): "
                + ", ".join(f"{np.mean(x['mae_deg']):.1f}" for x in rows) + " deg")
        out[regime] = [{"mismatch_seed": s["mismatch_seed"], "mean_mae_deg": float(np.mean(s["mae_deg"])),
                        "sd_mae_deg": float(np.std(s["mae_deg"])), "trials": len(s["mae_deg"])} for s in rows]
    return out
