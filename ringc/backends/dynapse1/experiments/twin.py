"""The Brian2 twin of a placement: the same neurons and synapses as the chip (every CAM entry
of `connections`, the velocity table switched by k(t), the cue generators' trains), run as the
spec's ideal LIF in threshold units (plan.LifView), without mismatch, analog noise or the DPI's
nonlinearity. What the chip's circuits add or lose is then the difference between a protocol on
the emulator and the same protocol on the twin (`ringc run SPEC --target dynapse1 --protocol P
--compare`).

Per neuron: tau_m dv/dt = -v + drive + I_AMPA + I_NMDA - I_GABA_A - I_GABA_B (reset 0, threshold
1, refractory); per synapse type tau_x dI_x/dt = -I_x; a pulse through c CAM entries adds c * w_x
to I_x (the increment derive_biases gives the chip's DPI in its linear regime). Simplified:
GABA_A subtracts here (it shunts on the chip); NMDA is not voltage-gated (IF_NMDA_N 0, as ringc
sets it). Repetitions differ by their initial membranes (uniform in [0, 0.9), seeded)."""
from __future__ import annotations

import numpy as np

from ....analysis.populations import population_trace
from ..emulator import cue_trains
from ..hardware.placement import Placement
from ..plan import LifView
from .protocols import WINDOW_S

SYNAPSE_SIGN = {"AMPA": 1.0, "NMDA": 1.0, "GABA_A": -1.0, "GABA_B": -1.0}
HOST_DT_S = 1e-3           # k(t) is sampled on this grid (the host changes it every 50 ms)


class TwinRun:
    """Spikes of one copy: time_s and the ring's local neuron index."""

    def __init__(self, time_s: np.ndarray, neuron_index: np.ndarray, duration_s: float):
        self.time_s, self.neuron_index, self.duration_s = time_s, neuron_index, duration_s


def _k_table(jobs: list, duration_s: float) -> np.ndarray:
    """k(t) of every copy (columns) on the host grid (rows, HOST_DT_S apart): each job's (time, k) steps held."""
    grid = np.arange(int(np.ceil(duration_s / HOST_DT_S)) + 1) * HOST_DT_S
    k_table = np.zeros((len(grid), len(jobs)))
    for c, (_, steps, _) in enumerate(jobs):
        for t, k in sorted(steps):
            k_table[grid >= t - 1e-12, c] = k
    return k_table


class TwinSession:
    """One ring of a placement on Brian2, with the interface of protocols.ChipSession that the
    protocols use (run, run_many, populations, angles, max_k)."""

    def __init__(self, placement: Placement, view: LifView, ring: str | None = None, dt_s: float = 1e-4):
        self.placement, self.view, self.dt_s = placement, view, dt_s
        self.record = placement.ring(ring)
        self.ring = self.record["name"]
        self.mismatch_seed = None
        mine = [i for i, r in enumerate(placement.neurons) if r.get("ring") == self.ring]
        self.local = {(placement.neurons[i]["chip"], placement.neurons[i]["core"], placement.neurons[i]["neuron"]): j
                      for j, i in enumerate(mine)}
        records = [placement.neurons[i] for i in mine]
        self.population = np.array([-1 if r.get("population") is None else r["population"] for r in records])
        self.role = [r["role"] for r in records]
        self.angles = np.radians(self.record["population_angle_deg"])
        self.populations = len(self.angles)
        self.max_k = self.record["velocity_max_connections"]

    @property
    def board(self):
        return self.placement.board

    def tables(self):
        """(static, generator, velocity) synapse rows of this ring, local indices."""
        static, from_generator = [], []
        for c in self.placement.connections:
            post = self.local.get(tuple(c["post"]))
            if post is None:
                continue
            if isinstance(c["pre"], str):
                from_generator.append((int(c["pre"].split(":")[1]), post, c["syn"], c["count"]))
            elif tuple(c["pre"]) in self.local:
                static.append((self.local[tuple(c["pre"])], post, c["syn"], c["count"]))
        velocity = [(self.local[tuple(v["pre"])], self.local[tuple(v["neuron"])], v["syn"], v["direction"], v["rank"])
                    for v in self.placement.velocity["connections"] if tuple(v["neuron"]) in self.local]
        return static, from_generator, velocity

    def run(self, duration_s: float, cue_population: int, k_steps=(), cue_s: float = 1.0, seed: int = 0):
        return self.run_many(duration_s, [(cue_population, list(k_steps), seed)], cue_s)[0]

    def run_many(self, duration_s: float, jobs: list[tuple[int, list, int]], cue_s: float = 1.0,
                 progress=None) -> list:
        """(run, trace) per job (cue population, k steps, seed), all jobs as copies of the ring in
        one Brian2 network."""
        import brian2 as b2

        b2.prefs.codegen.target = "numpy"
        view, n, copies = self.view, len(self.population), len(jobs)
        static, from_generator, velocity = self.tables()
        types = sorted({row[2] for row in static + from_generator + velocity})
        currents = " + ".join(f"{SYNAPSE_SIGN[t]:+g} * I_{t}" for t in types) or "0"
        equations = (f"dv/dt = (-v + drive + {currents}) / tau_m : 1 (unless refractory)\n"
                     + "".join(f"dI_{t}/dt = -I_{t} / tau_{t} : 1\n" for t in types)
                     + "drive : 1 (constant)\ncopy : integer (constant)\n")
        namespace = {"tau_m": view.tau_m_s * b2.second,
                     **{f"tau_{t}": view.tau_syn_s[t] * b2.second for t in types}}
        namespace["k_of"] = b2.TimedArray(_k_table(jobs, duration_s), dt=HOST_DT_S * b2.second)

        net = b2.Network()
        group = b2.NeuronGroup(n * copies, equations, threshold="v > 1", reset="v = 0",
                               refractory=view.refractory_s * b2.second, method="exponential_euler", namespace=namespace,
                               dt=self.dt_s * b2.second)
        drives = np.array([view.drive[role] for role in self.role])
        group.drive = np.tile(drives, copies)
        group.copy = np.repeat(np.arange(copies), n)
        group.v = np.concatenate([np.random.default_rng(seed).uniform(0.0, 0.9, n) for _, _, seed in jobs])
        net.add(group)

        def offsets(rows_index, size=n):
            """Index rows_index of every copy (copy c's block starts at c * size)."""
            return (np.arange(copies)[:, None] * size + np.asarray(rows_index)[None, :]).ravel()

        def add_counted(source, t, pre, post, count):
            """Synapses of type t adding count * w_t per pulse, from `source` into the ring's copies."""
            syn = b2.Synapses(source, group, "count : 1 (constant)", on_pre=f"I_{t}_post += w * count",
                              namespace={"w": view.weight[t]}, dt=self.dt_s * b2.second)
            syn.connect(i=pre, j=offsets(post))
            syn.count = np.tile(count, copies)
            net.add(syn)

        for t in types:
            rows = [r for r in static if r[2] == t]
            if rows:
                add_counted(group, t, offsets([r[0] for r in rows]), [r[1] for r in rows], [r[3] for r in rows])
            rows = [r for r in velocity if r[2] == t]
            if rows:
                syn = b2.Synapses(group, group, "direction : 1 (constant)\nrank : 1 (constant)",
                                  on_pre=f"I_{t}_post += w * int(direction * k_of(t, copy_post) >= rank)",
                                  namespace={"w": view.weight[t], "k_of": namespace["k_of"]},
                                  dt=self.dt_s * b2.second)
                syn.connect(i=offsets([r[0] for r in rows]), j=offsets([r[1] for r in rows]))
                syn.direction = np.tile([r[3] for r in rows], copies)
                syn.rank = np.tile([r[4] for r in rows], copies)
                net.add(syn)
        generator_ids = sorted({r[0] for r in from_generator})
        if generator_ids:
            slot = {g: s for s, g in enumerate(generator_ids)}
            indices, times = self._cue_spikes(jobs, slot, cue_s)
            source = b2.SpikeGeneratorGroup(len(slot) * copies, indices, times * b2.second, dt=self.dt_s * b2.second)
            net.add(source)
            for t in types:
                rows = [r for r in from_generator if r[2] == t]
                if not rows:
                    continue
                add_counted(source, t, offsets([slot[r[0]] for r in rows], len(slot)), [r[1] for r in rows],
                            [r[3] for r in rows])
        monitor = b2.SpikeMonitor(group)
        net.add(monitor)
        net.run(duration_s * b2.second)
        out = self._per_copy(np.asarray(monitor.i), np.asarray(monitor.t / b2.second), copies, duration_s)
        if progress:
            progress(copies)
        return out

    def _cue_spikes(self, jobs: list, slot: dict, cue_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(generator index, time s) of every copy's cue: copy c's generators are c * len(slot) + slot[id];
        at most one spike per twin step (Brian2 refuses two in one step)."""
        indices, times = [], []
        for c, (q, _, seed) in enumerate(jobs):
            trains = cue_trains(self.placement, self.ring, float(self.angles[q]), 0.0, cue_s, kind="relay",
                                tick_s=self.board.fpga.tick_s, rng=np.random.default_rng(seed))
            for train in trains:
                if train.generator_id in slot:
                    steps = np.unique(np.round(np.asarray(train.times_s) / self.dt_s).astype(np.int64))
                    indices.append(np.full(len(steps), c * len(slot) + slot[train.generator_id]))
                    times.append(steps * self.dt_s)
        return (np.concatenate(indices) if indices else np.zeros(0, int),
                np.concatenate(times) if times else np.zeros(0))

    def _per_copy(self, index: np.ndarray, time_s: np.ndarray, copies: int, duration_s: float) -> list:
        """The network's spikes split into (TwinRun, population trace) per copy of the ring."""
        n = len(self.population)
        out = []
        for c in range(copies):
            mine = (index // n) == c
            local, t = index[mine] % n, time_s[mine]
            ring = self.population[local] >= 0
            trace = population_trace(t[ring], self.population[local[ring]], self.angles, duration_s, WINDOW_S)
            out.append((TwinRun(t, local, duration_s), trace))
        return out


def twin_session(spec, placement: Placement, ring: str | None = None) -> TwinSession:
    """The twin of `ring` of a placement compiled from `spec` (a single-ring spec, or a joint's):
    the spec gives the LIF view the placement's biases were derived from."""
    from ....ir import lower
    from ....passes import run_passes
    from ..compile import dynapse1_passes
    from ..plan import lif_view

    name = placement.ring(ring)["name"]
    joint = next(s for s in spec.joint_specs() if s.name == name)
    options = joint.targets.dynapse1
    ir_ring = run_passes(lower(joint), dynapse1_passes(options, placement.board)).rings[0]
    roles = {r["role"] for r in placement.neurons if r.get("ring") == name}
    view = lif_view(ir_ring, options, roles)
    session = TwinSession(placement, view, name)
    static, from_generator, velocity = session.tables()
    missing = sorted({row[2] for row in static + from_generator + velocity} - set(view.weight))
    if missing:
        from ....errors import InputError

        raise InputError(f"the Brian2 twin needs targets.dynapse1.weights for {', '.join(missing)} (this spec "
                         "sets their PS_WEIGHT_* biases instead, which have no LIF weight)")
    return session
