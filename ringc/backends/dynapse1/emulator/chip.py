"""Run a placement as the chip would: `Chip(placement, board, mismatch_seed).run(...)`.

The host loop splits the run at every change of the velocity-connection count
k(t) (the host rewriting CAM slots) and hands each segment to the compiled
step loop with the delivery table for that k."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ....errors import InputError, Interrupted, checked_duration_s
from ....signals import raise_if_signalled, signal_received
from ..hardware.board import Mismatch
from ..hardware.placement import Placement
from .inputs import HostSchedule
from .kernel import IMEM, QUEUE_ROWS, run_segment, seeded_noise
from .params import neuron_params, pack, pulse_slots, tile
from .router import Deliveries, Router

PIECE_STEPS = 5000   # 0.5 s at the 0.1 ms step: the compiled loop returns this often, so a signal stops a run
                     # within a piece (tens of ms for a 1000-neuron batch), whichever thread runs it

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


def _segment_seed(noise_seed: int, segment: int) -> int:
    return int(np.random.SeedSequence([noise_seed, segment]).generate_state(1)[0] % (2**31 - 1))


def _k_at(changes: list[tuple[int, int]], step: int) -> int:
    """k in force at `step` (0 before the first change)."""
    k = 0
    for at, value in changes:
        if at <= step:
            k = value
    return k


def new_state(n: int, io: float, slots: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(soma [IMEM | IAHP, n] at rest, isyn [type, n] at Io, queued [slots, type, n] empty,
    counters [REFRACTORY_LEFT | PENDING, n + 1])."""
    soma = np.zeros((2, n))
    soma[IMEM] = io
    return soma, np.full((4, n), io), np.zeros((slots, QUEUE_ROWS, n)), np.zeros((2, n + 1), dtype=np.int64)


class Chip:
    def __init__(self, placement: Placement, mismatch_seed: int = 0, mismatch: Mismatch | float | None = None,
                 dt_s: float = MAX_DT_S):
        """mismatch: the board's `mismatch:` CVs (None), another Mismatch, or one CV for all families."""
        if not 0 < dt_s <= MAX_DT_S:
            raise InputError(f"emulator dt must be in (0, 0.1 ms] (got {dt_s * 1e3:g} ms)")
        self.placement = placement
        self.board = placement.board
        self.dt_s = dt_s
        self.router = Router(placement)
        self.params = neuron_params(placement, mismatch_seed, mismatch, dt_s)
        self.mismatch_seed, self.mismatch = mismatch_seed, mismatch
        self._silenced_cache: dict[tuple, np.ndarray] = {}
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
        return self.run_batch(duration_s, [schedule or HostSchedule()], [init_seed], [noise_seed], max_rate_hz)[0]

    def run_batch(self, duration_s: float, schedules: list[HostSchedule], init_seeds: list[int | None],
                  noise_seeds: list[int], max_rate_hz: float = 1000.0) -> list[ChipRun]:
        """B runs of this chip in one compiled call: B copies of its neurons, copy b driven by
        schedules[b] (its own k(t) and FPGA trains) from init_seeds[b], its analog noise from its
        own generator seeded as run() seeds it (noise_seeds[b], re-seeded at each of its own
        k changes). Copies never meet (the delivery table is block-diagonal), so each copy gives
        exactly the spikes of run() with the same arguments."""
        raise_if_signalled()       # a Ctrl-C dropped in a finalizer: do not start an emulation
        checked_duration_s(duration_s, InputError)
        copies = len(schedules)
        p = self.params
        n = self.router.n_neurons
        steps = int(round(duration_s / self.dt_s))
        soma, isyn, queued, counters = new_state(copies * n, p.io, pulse_slots(p))
        for b, seed in enumerate(init_seeds):
            if seed is not None:   # a random initial membrane state (repetitions differ like chip runs)
                soma[IMEM, b * n:(b + 1) * n] = p.io + np.random.default_rng(seed).uniform(0, 0.5, n) * p.ispkthr
        neuron, synapse, constants = self.packed
        neuron, synapse = tile(neuron, synapse, copies)
        in_step, in_source = self._batch_inputs(schedules, steps)
        capacity = int(copies * n * duration_s * max_rate_hz) + 16
        out_step = np.zeros(capacity, dtype=np.int64)
        out_neuron = np.zeros(capacity, dtype=np.int64)
        n_out = 0
        changes = [[(int(round(t / self.dt_s)), k) for t, k in s.k_changes()] for s in schedules]
        own_bounds = [sorted({0, steps} | {min(step, steps) for step, _ in c}) for c in changes]
        resets = [[(int(round(a / self.dt_s)), int(round(z / self.dt_s)), tuple(cores)) for a, z, cores in s.resets]
                  for s in schedules]
        bounds = sorted({b for own in own_bounds for b in own}
                        | {min(max(x, 0), steps) for r in resets for a, z, _ in r for x in (a, z)})
        noise_A = self.board.layout.membrane_noise_A
        stream, state = seeded_noise(np.zeros(copies), np.repeat(np.arange(copies), n))
        for start, stop in zip(bounds, bounds[1:]):
            for b, own in enumerate(own_bounds):          # a copy's generator restarts where its run() would
                if start in own:
                    state[b] = seeded_noise([_segment_seed(noise_seeds[b], own.index(start))])[1][0]
            ks = tuple(_k_at(c, start) for c in changes)
            d = self.batch_table(ks)
            segment_neuron = self._reset_neurons(neuron, n, [next((cores for a, z, cores in r if a <= start < z), None)
                                                             for r in resets])
            for first in range(start, stop, PIECE_STEPS):    # the state carries over: the same run, in pieces
                last = min(first + PIECE_STEPS, stop)
                lo, hi = np.searchsorted(in_step, [first, last])
                n_out = run_segment(last - first, first, self.dt_s, (stream, state), noise_A, soma, isyn, queued,
                                    counters, segment_neuron, synapse, constants, (d.indptr, d.post, d.syn, d.count),
                                    (in_step[lo:hi], in_source[lo:hi]), (out_step, out_neuron), n_out)
                if signal_received():      # Ctrl-C / SIGTERM: stop within a piece, in any thread (run_many's too)
                    raise Interrupted(signal_received())
        if n_out > capacity:
            raise InputError(f"more than {max_rate_hz:g} Hz per neuron on average; raise max_rate_hz")
        index = out_neuron[:n_out]
        time_s = out_step[:n_out] * self.dt_s
        runs = []
        for b in range(copies):
            mine = (index >= b * n) & (index < (b + 1) * n)
            local = index[mine] - b * n
            events = np.zeros(len(local), dtype=SPIKE_DTYPE)
            if len(local):
                events["chip"], events["core"], events["neuron"] = self.address[local].T
            events["t_us"] = np.rint(time_s[mine] * 1e6).astype(np.int64)
            runs.append(ChipRun(events, local, time_s[mine], duration_s, self.dt_s))
        return runs

    def _reset_neurons(self, neuron: np.ndarray, n: int, reset_cores: list) -> np.ndarray:
        """The packed neuron parameters of this segment: copy b's block taken from the chip with
        reset_cores[b]'s IF_TAU1_N at its maximum where the host holds a reset, else unchanged."""
        if all(cores is None for cores in reset_cores):
            return neuron
        out = neuron.copy()
        for b, cores in enumerate(reset_cores):
            if cores is not None:
                out[:, b * n:(b + 1) * n] = self._silenced(cores)
        return np.ascontiguousarray(out)

    def _silenced(self, cores: tuple) -> np.ndarray:
        """Packed neuron parameters with IF_TAU1_N at (top coarse, top fine) in `cores` (cached;
        the same mismatch draws: they depend on the seed only)."""
        key = tuple(sorted(tuple(c) for c in cores))
        if key not in self._silenced_cache:
            board = self.board
            top = (len(board.coarse_max_current_A) - 1, board.fine_steps - 1)
            document = self.placement.document_copy()
            for c in document["cores"]:
                if (c["chip"], c["core"]) in key:
                    c["biases"] = {**c["biases"], "IF_TAU1_N": list(top)}
            params = neuron_params(Placement(document, board), self.mismatch_seed, self.mismatch, self.dt_s)
            self._silenced_cache[key] = pack(params)[0]
        return self._silenced_cache[key]

    def batch_table(self, ks: tuple[int, ...]):
        """The block-diagonal delivery table of copies whose velocity slots are written for ks:
        neuron i of copy b is source and post b*n + i, generator g of copy b is source
        B*n + b*G + g (neurons first, as in one copy)."""
        if len(ks) == 1:
            return self.table(ks[0])
        if ks not in self._tables:
            copies, n, gens = len(ks), self.router.n_neurons, self.router.n_sources - self.router.n_neurons
            tables = [self.table(k) for k in ks]
            rows = [(b, s) for b in range(copies) for s in range(n)] + \
                   [(b, n + g) for b in range(copies) for g in range(gens)]
            lengths = np.array([tables[b].indptr[s + 1] - tables[b].indptr[s] for b, s in rows], dtype=np.int64)
            indptr = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
            post = np.concatenate([tables[b].post[tables[b].indptr[s]:tables[b].indptr[s + 1]] + b * n
                                   for b, s in rows]) if rows else np.zeros(0, np.int64)
            syn = np.concatenate([tables[b].syn[tables[b].indptr[s]:tables[b].indptr[s + 1]] for b, s in rows])
            count = np.concatenate([tables[b].count[tables[b].indptr[s]:tables[b].indptr[s + 1]] for b, s in rows])
            self._tables[ks] = Deliveries(indptr, post.astype(np.int64), syn.astype(np.int64), count.astype(np.int64))
        return self._tables[ks]

    def _batch_inputs(self, schedules: list[HostSchedule], steps: int) -> tuple[np.ndarray, np.ndarray]:
        """FPGA events of every copy, by step (stable: a copy's events keep their order)."""
        copies, n = len(schedules), self.router.n_neurons
        gens = self.router.n_sources - n
        parts = [self._input_events(s, steps) for s in schedules]
        step = np.concatenate([st for st, _ in parts])
        source = np.concatenate([np.where(src >= n, copies * n + b * gens + (src - n), src + b * n)
                                 for b, (_, src) in enumerate(parts)])
        order = np.argsort(step, kind="stable")
        return step[order], source[order].astype(np.int64)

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
