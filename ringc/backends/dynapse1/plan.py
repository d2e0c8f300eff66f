"""From the quantized IR to per-ring plans: what each ring needs from the chip.

A plan holds, per ring neuron, its population, angle and role (`ring`, or
`unstable` for a bounded ring's out-of-range populations, which need a lower
DC bias and hence their own core), the integer CAM counts per synapse type (the IR's
Projections, from `quantize` or the spec's explicit `recurrent` pattern), the velocity connections
(ranked, or the neighbour table), the cue generators' rates and the full bias set
of each role: board defaults < biases derived from the spec's LIF parameters
(biases.py) < the spec's `targets.dynapse1.biases` overrides. Layout ei_pool adds
an inhibitory pool: neurons size..size+pool_size-1 of the plan, role `inhibitory`,
no population, its own bias set (pattern.py)."""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError, Problem
from ...ir import IR, Projections, Ring
from ...ir.lower import wrap_angle
from ...spec.models import Dynapse1Options
from .biases import derive_biases
from .hardware.board import Board, bias_problem
from .pattern import neighbour_velocity
from .products import Coarsening, Quantisation


@dataclass
class RingPlan:
    name: str
    populations: int
    neurons_per_population: int
    population: np.ndarray          # per neuron
    angle_deg: np.ndarray           # per neuron, population angle
    role: list[str]                 # per neuron, the pool's after the ring's
    projections: Projections        # the IR's populations and typed [post, pre] multiplicities
    velocity: np.ndarray            # rows (post, direction, rank, pre)
    unit_weight: float
    velocity_coupling_per_rad_s: float   # sum of the excitatory sin coupling a neuron gets, per rad/s of v
    kernel_quantization: dict
    options: Dynapse1Options
    biases: dict[str, dict[str, tuple[int, int]]]   # role -> full bias set
    cue_rates_hz: np.ndarray        # per population
    cue_angle_deg: float
    cue_start_s: float
    allowed_chips: list[int] = field(default_factory=list)

    @property
    def size(self) -> int:
        """Ring neurons (the pool's come after them)."""
        return self.populations * self.neurons_per_population

    @property
    def pool_size(self) -> int:
        return int(self.projections.pool_size)

    @property
    def all_neurons(self) -> int:
        return self.size + self.pool_size

    def blocks(self) -> list[tuple[str, int, int]]:
        """(role, first neuron, neurons) of every unit that stays within one core: the
        populations in ring order, then the pool."""
        m = self.neurons_per_population
        out = [(self.role[p * m], p * m, m) for p in range(self.populations)]
        if self.pool_size:
            out.append(("inhibitory", self.size, self.pool_size))
        return out

    def connections(self) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]:
        """(synapse type, post, pre, multiplicity) over all of the plan's static synapses,
        indices into the plan's neurons (ring, then pool)."""
        first = {"ring": 0, "pool": self.size}
        out = []
        for pre, post in (("ring", "ring"), ("ring", "pool"), ("pool", "ring")):
            for syn, counts in self.projections.between(pre, post).items():
                posts, pres = np.nonzero(counts)
                out.append((syn, posts + first[post], pres + first[pre], counts[posts, pres]))
        return out

    def bias_key(self, role: str) -> tuple:
        """What a core shares: its bias set; a pool keeps a core of its own whatever its biases."""
        return (role == "inhibitory", *sorted(self.biases[role].items()))

    def bias_group(self, role: str) -> str:
        """Names the bias set, not the ring: rings whose sets agree may share a core."""
        digest = hashlib.sha1(repr(self.bias_key(role)).encode()).hexdigest()[:8]
        return f"{role}-{digest}"


def resolve_biases(board: Board, options: Dynapse1Options, derived: dict[str, dict], spec_file: str) -> dict:
    problems = []
    out = {}
    for role in sorted(set(derived) | set(options.biases)):
        merged = dict(board.default_biases)
        merged.update(derived.get(role, {}))
        for name, value in options.biases.get(role, {}).items():
            problem = bias_problem(board, name, value)
            if problem:
                problems.append(Problem(spec_file, None, None, f"targets.dynapse1.biases.{role}.{name}", problem))
            merged[name] = tuple(value)
        out[role] = {name: tuple(merged[name]) for name in sorted(merged)}
    if problems:
        raise InputError(problems)
    return out


def cue_rates(angle_deg_per_population: np.ndarray, cue_angle_rad: float, peak_hz: float, width_rad: float) -> np.ndarray:
    """Gaussian rates over populations, centred at the cue angle (distance on the ring)."""
    d = wrap_angle(np.radians(angle_deg_per_population) - cue_angle_rad)
    return peak_hz * np.exp(-0.5 * (d / width_rad) ** 2)


def ring_plans(ir: IR, options: Dynapse1Options, board: Board, spec_file: str = "<spec>") -> list[RingPlan]:
    allowed = options.chips if options.chips is not None else board.chip_ids
    unknown = [c for c in allowed if c not in board.chip_ids]
    if unknown:
        raise InputError([Problem(spec_file, None, None, "targets.dynapse1.chips",
                                  f"expected chips of board {board.name!r} ({board.chip_ids}) (got {unknown})")])
    return [ring_plan(ring, options, board, allowed, spec_file) for ring in ir.rings]


def ring_plan(ring: Ring, options: Dynapse1Options, board: Board, allowed: list[int], spec_file: str) -> RingPlan:
    coarse = ring.require(Coarsening, "a DYNAP-SE1 plan")
    counts = ring.require(Quantisation, "a DYNAP-SE1 plan")
    roles = ["unstable" if u else "ring" for u in ring.unstable]
    angles_deg = np.degrees(ring.population.preferred_angle_rad)
    m, populations = coarse.neurons_per_population, coarse.populations
    cue = ring.cue
    layout = ring.require(Projections, "a DYNAP-SE1 plan")
    if options.velocity.pattern == "neighbour":
        velocity = neighbour_velocity(populations, m, options.velocity.max_connections)
    else:
        velocity = np.asarray(counts.velocity_connections)
    roles += ["inhibitory"] * layout.pool_size
    return RingPlan(
        name=ring.name, populations=populations, neurons_per_population=m,
        population=np.asarray(coarse.population), angle_deg=angles_deg, role=roles,
        projections=layout, velocity=velocity,
        unit_weight=1.0 if options.recurrent is not None else counts.unit_weight,
        velocity_coupling_per_rad_s=counts.velocity_coupling_per_rad_s,
        kernel_quantization={} if options.recurrent is not None else counts.kernel_quantization.as_dict(),
        options=options,
        biases=resolve_biases(board, options, _derived_biases(ring, board, options, set(roles)), spec_file),
        cue_rates_hz=cue_rates(angles_deg[::m], cue.angle_rad, options.cue.peak_rate, options.cue.width),
        cue_angle_deg=float(np.degrees(cue.angle_rad)), cue_start_s=float(cue.start_s), allowed_chips=list(allowed))


def _weight_units(ring: Ring, options: Dynapse1Options) -> dict[str, float]:
    """One CAM entry's pulse per synapse type, in threshold units: the spec's `weights` with an
    explicit pattern (the velocity type's times velocity.weight); else the quantised kernel's unit
    weight (velocity: times velocity.weight). The spec model refuses a velocity.weight that would
    be lost (a type shared with other entries, or set by `weights` or a weight bias)."""
    trim = {options.trim.synapse: options.trim.weight} if options.trim.cam_slots else {}
    if options.recurrent is not None:     # the spec's weights; velocity.weight scales a velocity type of its own
        weights = dict(options.weights)
        v = options.velocity
        if v.weight != 1.0 and v.synapse in weights:
            weights[v.synapse] = weights[v.synapse] * v.weight
        return {**weights, **trim}
    span = ring.population.threshold - ring.population.reset
    unit = float(ring.recurrent.spike_scale * ring.require(Quantisation, "bias derivation").unit_weight / span)
    # the velocity type first, so a type it shares with the kernel or the cue keeps the kernel's unit
    weights = {options.velocity.synapse: unit * options.velocity.weight}
    weights.update({t: unit for t in (options.excitatory_synapse, options.inhibitory_synapse, options.cue.synapse)})
    weights.update(options.weights)
    return {**weights, **trim}


def role_drive_units(ring: Ring, options: Dynapse1Options, role: str) -> float:
    """A role's constant input in threshold units above reset: the pool's own; the ring's (the
    chip's `drive` where the spec sets one; the unstable region keeps its offset from it)."""
    if role == "inhibitory":
        return float(options.pool.drive)
    pop = ring.population
    drive_units = (ring.drive.current - pop.reset) / (pop.threshold - pop.reset)
    in_range = drive_units[~ring.unstable].mean() if (~ring.unstable).any() else 0.0
    if options.drive is not None:
        drive_units = drive_units - in_range + options.drive
    return float(drive_units[ring.unstable if role == "unstable" else ~ring.unstable].mean())


@dataclass(frozen=True)
class LifView:
    """What the chip realises, in the spec's LIF terms (threshold units): the biases derive from
    it (biases.py), and the Brian2 twin of a placement runs it (experiments/twin.py)."""

    tau_m_s: float
    refractory_s: float
    tau_syn_s: dict[str, float]       # per synapse type
    weight: dict[str, float]          # one CAM entry's pulse, per synapse type
    drive: dict[str, float]           # per role


def lif_view(ring: Ring, options: Dynapse1Options, roles) -> LifView:
    pop = ring.population
    return LifView(tau_m_s=float(pop.tau_m_s), refractory_s=float(pop.refractory_s),
                   tau_syn_s=options.synapse_tau_s(pop.tau_syn_s), weight=_weight_units(ring, options),
                   drive={role: role_drive_units(ring, options, role) for role in sorted(set(roles))})


def _derived_biases(ring: Ring, board: Board, options: Dynapse1Options, roles: set[str]) -> dict:
    """Per role, the biases realising the ring's LIF parameters (the unstable role: its lower
    drive; the pool: its own drive)."""
    view = lif_view(ring, options, roles)
    return {role: derive_biases(board, tau_m_s=view.tau_m_s, tau_syn_s=view.tau_syn_s,
                                refractory_s=view.refractory_s, drive_units=view.drive[role],
                                weight_units=view.weight)
            for role in roles}
