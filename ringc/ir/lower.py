"""Lowering: Spec -> IR graph (networkx.DiGraph).

One ring per joint; node ids are prefixed with the ring's name so several
rings (joints) can share one graph. Weight matrices are left to the passes."""
from __future__ import annotations

import networkx as nx
import numpy as np

from ..spec.models import Spec

IR_FORMAT = "ringc.ir"
IR_VERSION = 1


def wrap_angle(angle_rad):
    """Wrap into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle_rad, dtype=float), 2 * np.pi)


def preferred_angles(n: int) -> np.ndarray:
    """theta_i = 2 pi i / N (paper, Network architecture)."""
    return 2 * np.pi * np.arange(n) / n


def cue_current(angles_rad: np.ndarray, cue_angle_rad: float, amplitude: float, width_rad: float) -> np.ndarray:
    """Gaussian bump of current centred at the cue angle, distance measured on the ring."""
    distance = wrap_angle(angles_rad - cue_angle_rad)
    return amplitude * np.exp(-0.5 * (distance / width_rad) ** 2)


def lower(spec: Spec) -> nx.DiGraph:
    from .. import cost

    ring = spec.name
    n = spec.ring.neurons
    cost.check(cost.dense_ir(n))
    neuron = spec.ring.neuron
    angles = preferred_angles(n)
    limits = spec.joint_limits
    ir = nx.DiGraph(format=IR_FORMAT, version=IR_VERSION, name=spec.name,
                    dt_s=spec.simulation.dt, duration_s=spec.simulation.duration, seed=spec.simulation.seed)
    ir.add_node(ring, kind="population", size=n, preferred_angle_rad=angles,
                tau_m_s=neuron.tau_m, tau_syn_s=neuron.tau_syn, refractory_s=neuron.refractory,
                threshold=neuron.threshold, reset=neuron.reset, noise_sigma=neuron.noise_sigma,
                initial_v=neuron.initial_v,
                joint_limits_rad=None if limits is None else [limits.lower, limits.upper],
                joint_centre_rad=0.0 if limits is None else (limits.lower + limits.upper) / 2,
                in_range=np.ones(n, dtype=bool))
    ir.add_node(f"{ring}.drive", kind="drive", current=np.full(n, neuron.drive))
    ir.add_edge(f"{ring}.drive", ring, kind="current")
    cue = spec.cue
    ir.add_node(f"{ring}.cue", kind="cue", angle_rad=cue.angle, start_s=cue.start, duration_s=cue.duration,
                amplitude=cue.amplitude, width_rad=cue.width)
    ir.add_edge(f"{ring}.cue", ring, kind="current",
                current=cue_current(angles, cue.angle, cue.amplitude, cue.width))
    vmap = spec.kernel.velocity_map
    ir.add_node(f"{ring}.velocity", kind="velocity", unit="rad/s",
                source=spec.velocity.model_dump(mode="json"),
                precompensation=None if vmap is None else {"joint_rad_s": list(vmap.joint_rad_s),
                                                           "input_rad_s": list(vmap.input_rad_s)})
    scale = spec.kernel.charge_per_spike / neuron.tau_syn * (1.0 / n if spec.kernel.normalisation == "1/N" else 1.0)
    ir.add_edge(ring, ring, kind="recurrent", modulator=f"{ring}.velocity",
                g_inh=spec.kernel.g_inh, g_cos=spec.kernel.g_cos, g_sin=spec.kernel.g_sin,
                spike_scale=scale, normalisation=spec.kernel.normalisation)
    if limits is not None:
        ir.nodes[ring]["boundary"] = {
            "ramp_width_rad": limits.attenuation.ramp_width,
            "zero_inside_rad": limits.attenuation.zero_inside,
            "out_of_range_drive_offset": limits.out_of_range.drive_offset,
            "out_of_range_margin_rad": limits.out_of_range.margin,
        }
    ir.add_node(f"{ring}.readout", kind="readout", method="pva",
                window_s=spec.readout.pva_window, step_s=spec.readout.step)
    ir.add_edge(ring, f"{ring}.readout", kind="spikes")
    return ir


def populations(ir: nx.DiGraph) -> list[str]:
    return [n for n, d in ir.nodes(data=True) if d["kind"] == "population"]
