"""From the quantized IR to per-ring plans: what each ring needs from the chip.

A plan holds, per ring neuron, its population, angle and role (`ring`, or
`unstable` for a bounded ring's out-of-range populations, which need a lower
DC bias and hence their own core), the integer CAM counts from `quantize`, the
ranked velocity connections, the cue generators' rates and the full bias set of
each role: board defaults < biases derived from the spec's LIF parameters
(biases.py) < the spec's `targets.dynapse1.biases` overrides."""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError, Problem
from ...ir import IR, Ring
from ...ir.lower import wrap_angle
from ...spec.models import Dynapse1Options
from .biases import derive_biases
from .hardware.board import Board, bias_problem
from .products import Coarsening, Quantisation


@dataclass
class RingPlan:
    name: str
    populations: int
    neurons_per_population: int
    population: np.ndarray          # per neuron
    angle_deg: np.ndarray           # per neuron, population angle
    role: list[str]                 # per neuron
    count_exc: np.ndarray           # [post, pre] multiplicities
    count_inh: np.ndarray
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
        return self.populations * self.neurons_per_population

    def bias_key(self, role: str) -> tuple:
        return tuple(sorted(self.biases[role].items()))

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
    m = coarse.neurons_per_population
    cue = ring.cue
    return RingPlan(
        name=ring.name, populations=coarse.populations, neurons_per_population=m,
        population=np.asarray(coarse.population), angle_deg=angles_deg, role=roles,
        count_exc=np.asarray(counts.count_exc), count_inh=np.asarray(counts.count_inh),
        velocity=np.asarray(counts.velocity_connections), unit_weight=counts.unit_weight,
        velocity_coupling_per_rad_s=counts.velocity_coupling_per_rad_s,
        kernel_quantization=counts.kernel_quantization.as_dict(), options=options,
        biases=resolve_biases(board, options, _derived_biases(ring, board, options, set(roles)), spec_file),
        cue_rates_hz=cue_rates(angles_deg[::m], cue.angle_rad, options.cue.peak_rate, options.cue.width),
        cue_angle_deg=float(np.degrees(cue.angle_rad)), cue_start_s=float(cue.start_s), allowed_chips=list(allowed))


def _derived_biases(ring: Ring, board: Board, options: Dynapse1Options, roles: set[str]) -> dict:
    """Per role, the biases realising the ring's LIF parameters (the unstable role: its lower drive)."""
    pop = ring.population
    drive = ring.drive.current
    unstable = ring.unstable
    span = pop.threshold - pop.reset
    unit = float(ring.recurrent.spike_scale * ring.require(Quantisation, "bias derivation").unit_weight / span)
    # the velocity type first, so a type it shares with the kernel or the cue keeps the kernel's unit
    weights = {options.velocity.synapse: unit * options.velocity.weight}
    weights.update({t: unit for t in (options.excitatory_synapse, options.inhibitory_synapse, options.cue.synapse)})
    out = {}
    for role in roles:
        mask = unstable if role == "unstable" else ~unstable
        out[role] = derive_biases(
            board, tau_m_s=pop.tau_m_s, tau_syn_s=pop.tau_syn_s, refractory_s=pop.refractory_s,
            drive_units=float((drive[mask].mean() - pop.reset) / span),
            weight_units=weights)
    return out
