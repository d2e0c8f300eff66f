"""Run a placement as the chip would: `Chip(placement, board, mismatch_seed).run(...)`.

The host loop splits the run at every change of the velocity-connection count
k(t) (the host rewriting CAM slots) and hands each segment to the compiled
step loop with the delivery table for that k."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..backends.dynapse1.hardware.placement import Placement
from ..errors import InputError
from .inputs import HostSchedule
from .kernel import IMEM, run_segment
from .params import neuron_params, pack
from .router import Router

SPIKE_DTYPE = np.dtype([("chip", np.int16), ("core", np.int16), ("neuron", np.int16), ("t_us", np.int64)])
MAX_DT_S = 1e-4


@dataclass
class ChipRun:
    """Output spikes as samna-like events (chip, core, neuron, t_us), plus their placement indices."""

    events: np.ndarray
    neuron_index: np.ndarray
    time_s: np.ndarray
    duration_s: float
    dt_s: float


def new_state(n: int, io: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(soma [IMEM | IAHP, n] at rest, isyn [type, n], counters [REFRACTORY_LEFT | PENDING, n + 1])."""
    soma = np.zeros((2, n))
    soma[IMEM] = io
    return soma, np.zeros((4, n)), np.zeros((2, n + 1), dtype=np.int64)


class Chip:
    def __init__(self, placement: Placement, mismatch_seed: int = 0, mismatch_cv: float | None = None,
                 dt_s: float = MAX_DT_S):
        if not 0 < dt_s <= MAX_DT_S:
            raise InputError(f"emulator dt must be in (0, 0.1 ms] (got {dt_s * 1e3:g} ms)")
        self.placement = placement
        self.board = placement.board
        self.dt_s = dt_s
        self.router = Router(placement)
        self.params = neuron_params(placement, mismatch_seed, mismatch_cv, dt_s)
        self.packed = pack(self.params)
        self._tables: dict[int, object] = {}
        neurons = placement.neurons
        self.address = np.array([[r["chip"], r["core"], r["neuron"]] for r in neurons], dtype=np.int16).reshape(-1, 3)
        self.generator_source = {g: self.router.n_neurons + j for j, g in enumerate(self.router.generator_ids)}

    def table(self, k: int):
        if k not in self._tables:
            self._tables[k] = self.router.deliveries(k)
        return self._tables[k]

    def run(self, duration_s: float, schedule: HostSchedule | None = None, init_seed: int | None = None,
            noise_seed: int = 0, max_rate_hz: float = 1000.0) -> ChipRun:
        """Emulate duration_s. init_seed: random initial membranes (None: all at Io);
        noise_seed seeds the analog noise (the board's layout.membrane_noise_A)."""
        schedule = schedule or HostSchedule()
        p = self.params
        n = self.router.n_neurons
        steps = int(round(duration_s / self.dt_s))
        soma, isyn, counters = new_state(n, p.io)
        if init_seed is not None:   # a random initial membrane state (repetitions differ like chip runs)
            soma[IMEM] = p.io + np.random.default_rng(init_seed).uniform(0, 0.5, n) * p.ispkthr
        neuron, synapse, constants = self.packed
        in_step, in_source = self._input_events(schedule, steps)
        capacity = int(n * duration_s * max_rate_hz) + 16
        out_step = np.zeros(capacity, dtype=np.int64)
        out_neuron = np.zeros(capacity, dtype=np.int64)
        n_out = 0
        bounds = [(0, 0)] + [(int(round(t / self.dt_s)), k) for t, k in schedule.k_changes()]
        noise_A = self.board.layout.membrane_noise_A
        for segment, ((start, k), (stop, _)) in enumerate(zip(bounds, bounds[1:] + [(steps, 0)])):
            start, stop = min(start, steps), min(max(stop, start), steps)
            if stop <= start:
                continue
            d = self.table(k)
            lo, hi = np.searchsorted(in_step, [start, stop])
            seed = int(np.random.SeedSequence([noise_seed, segment]).generate_state(1)[0] % (2**31 - 1))
            n_out = run_segment(stop - start, start, self.dt_s, seed, noise_A, soma, isyn, counters,
                                neuron, synapse, constants, (d.indptr, d.post, d.syn, d.count),
                                (in_step[lo:hi], in_source[lo:hi]), (out_step, out_neuron), n_out)
        if n_out > capacity:
            raise InputError(f"more than {max_rate_hz:g} Hz per neuron on average; raise max_rate_hz")
        index = out_neuron[:n_out]
        time_s = out_step[:n_out] * self.dt_s
        events = np.zeros(n_out, dtype=SPIKE_DTYPE)
        if n_out:
            events["chip"], events["core"], events["neuron"] = self.address[index].T
        events["t_us"] = np.rint(time_s * 1e6).astype(np.int64)
        return ChipRun(events, index, time_s, duration_s, self.dt_s)

    def _input_events(self, schedule: HostSchedule, steps: int) -> tuple[np.ndarray, np.ndarray]:
        steps_list, sources = [], []
        for train in schedule.trains:
            if train.generator_id not in self.generator_source:
                raise InputError(f"no spike generator {train.generator_id} in this placement")
            s = np.rint(np.asarray(train.times_s) / self.dt_s).astype(np.int64)
            s = s[(s >= 0) & (s < steps)]
            steps_list.append(s)
            sources.append(np.full(len(s), self.generator_source[train.generator_id], dtype=np.int64))
        if not steps_list:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        step = np.concatenate(steps_list)
        source = np.concatenate(sources)
        order = np.argsort(step, kind="stable")
        return step[order], source[order]
