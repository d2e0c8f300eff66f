"""The emulated chip advanced a few milliseconds at a time, its state kept between calls: what a
live host loop drives (`ringc live`). The same step loop as Chip.run (run_segment), the same
packed parameters and delivery tables; the analog noise runs on from one seed (a batch run
re-seeds it at each k change, so a live run is statistically, not spike for spike, the same)."""
from __future__ import annotations

import numpy as np

from .chip import IMEM, Chip, _segment_seed, new_state
from .inputs import HostSchedule, Train
from .kernel import run_segment, seeded_noise
from .params import pulse_slots


class LiveChip:
    """advance(steps, k) -> (step, neuron index) of the spikes in those steps."""

    def __init__(self, placement, trains: list[Train], mismatch_seed: int = 0, seed: int = 0,
                 max_rate_hz: float = 1000.0, inputs_s: float = 60.0):
        self.chip = Chip(placement, mismatch_seed)
        p, n = self.chip.params, self.chip.router.n_neurons
        self.n = n
        self.dt_s = self.chip.dt_s
        self.soma, self.isyn, self.queued, self.counters = new_state(n, p.io, pulse_slots(p))
        self.soma[IMEM] = p.io + np.random.default_rng(seed).uniform(0, 0.5, n) * p.ispkthr
        self.neuron, self.synapse, self.constants = self.chip.packed
        self.stream, self.state = seeded_noise(np.zeros(1), np.zeros(n, dtype=np.int64))
        self.state[0] = seeded_noise([_segment_seed(seed, 0)])[1][0]
        self.noise_A = self.chip.board.layout.membrane_noise_A
        self.in_step, self.in_source = self.chip._batch_inputs([HostSchedule([], trains)],
                                                               int(round(inputs_s / self.dt_s)))
        self.max_rate_hz = max_rate_hz
        self.step = 0

    @property
    def time_s(self) -> float:
        return self.step * self.dt_s

    def advance(self, steps: int, k: int) -> tuple[np.ndarray, np.ndarray]:
        if steps <= 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        start, stop = self.step, self.step + steps
        d = self.chip.table(k)
        lo, hi = np.searchsorted(self.in_step, [start, stop])
        capacity = int(self.n * steps * self.dt_s * self.max_rate_hz) + 64
        out_step, out_neuron = np.zeros(capacity, np.int64), np.zeros(capacity, np.int64)
        n_out = run_segment(steps, start, self.dt_s, (self.stream, self.state), self.noise_A, self.soma, self.isyn,
                            self.queued, self.counters, self.neuron, self.synapse, self.constants,
                            (d.indptr, d.post, d.syn, d.count), (self.in_step[lo:hi], self.in_source[lo:hi]),
                            (out_step, out_neuron), 0)
        if n_out > capacity:
            from ....errors import InputError

            raise InputError(f"more than {self.max_rate_hz:g} Hz per neuron on average; raise max_rate_hz")
        self.step = stop
        return out_step[:n_out].copy(), out_neuron[:n_out].copy()

    def warm(self, ks) -> None:
        """Load the compiled step loop and build the delivery tables of ks now, not on the clock."""
        for k in ks:
            self.chip.table(k)
        d = self.chip.table(0)
        run_segment(0, self.step, self.dt_s, (self.stream, self.state), self.noise_A, self.soma, self.isyn,
                    self.queued, self.counters, self.neuron, self.synapse, self.constants,
                    (d.indptr, d.post, d.syn, d.count), (self.in_step[:0], self.in_source[:0]),
                    (np.zeros(1, np.int64), np.zeros(1, np.int64)), 0)
