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

import networkx as nx
import numpy as np

from ...errors import InputError, Problem
from ...ir.lower import populations as ring_names
from ...ir.lower import wrap_angle
from ...spec.models import Dynapse1Options
from .biases import derive_biases
from .board import Board, bias_problem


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


def ring_plans(ir: nx.DiGraph, options: Dynapse1Options, board: Board, spec_file: str = "<spec>") -> list[RingPlan]:
    plans = []
    for name in ring_names(ir):
        pop = ir.nodes[name]
        edge = ir.edges[name, name]
        unstable = np.asarray(pop.get("unstable", np.zeros(pop["size"], dtype=bool)))
        roles = ["unstable" if u else "ring" for u in unstable]
        cue = ir.nodes[f"{name}.cue"]
        angles_deg = np.degrees(pop["preferred_angle_rad"])
        m = pop["neurons_per_population"]
        allowed = options.chips if options.chips is not None else board.chip_ids
        unknown = [c for c in allowed if c not in board.chip_ids]
        if unknown:
            raise InputError([Problem(spec_file, None, None, "targets.dynapse1.chips",
                                      f"expected chips of board {board.name!r} ({board.chip_ids}) (got {unknown})")])
        plans.append(RingPlan(
            name=name, populations=pop["populations"], neurons_per_population=m,
            population=np.asarray(pop["population"]), angle_deg=angles_deg, role=roles,
            count_exc=np.asarray(edge["count_exc"]), count_inh=np.asarray(edge["count_inh"]),
            velocity=np.asarray(edge["velocity_connections"]), unit_weight=edge["unit_weight"],
            velocity_coupling_per_rad_s=edge["velocity_coupling_per_rad_s"],
            kernel_quantization=edge["kernel_quantization"], options=options,
            biases=resolve_biases(board, options, _derived_biases(ir, name, board, options, set(roles)), spec_file),
            cue_rates_hz=cue_rates(angles_deg[::m], cue["angle_rad"], options.cue.peak_rate, options.cue.width),
            cue_angle_deg=float(np.degrees(cue["angle_rad"])), cue_start_s=float(cue["start_s"]), allowed_chips=list(allowed)))
    return plans


def _derived_biases(ir: nx.DiGraph, name: str, board: Board, options: Dynapse1Options, roles: set[str]) -> dict:
    """Per role, the biases realising the ring's LIF parameters (the unstable role: its lower drive)."""
    pop = ir.nodes[name]
    edge = ir.edges[name, name]
    drive = np.asarray(ir.nodes[f"{name}.drive"]["current"])
    unstable = np.asarray(pop.get("unstable", np.zeros(pop["size"], dtype=bool)))
    span = pop["threshold"] - pop["reset"]
    unit = float(edge["spike_scale"] * edge["unit_weight"] / span)
    # the velocity type first, so a type it shares with the kernel or the cue keeps the kernel's unit
    weights = {options.velocity.synapse: unit * options.velocity.weight}
    weights.update({t: unit for t in (options.excitatory_synapse, options.inhibitory_synapse, options.cue.synapse)})
    out = {}
    for role in roles:
        mask = unstable if role == "unstable" else ~unstable
        out[role] = derive_biases(
            board, tau_m_s=pop["tau_m_s"], tau_syn_s=pop["tau_syn_s"], refractory_s=pop["refractory_s"],
            drive_units=float((drive[mask].mean() - pop["reset"]) / span),
            weight_units=weights)
    return out
