"""Lowering: Spec -> IR (one Ring per joint; the spec's name is the ring's).

Weight matrices are left to the passes."""
from __future__ import annotations

import numpy as np

from ..spec.models import Spec
from .connection import Recurrent
from .inputs import Cue, Drive, VelocityInput, VelocityMap
from .network import IR, Ring
from .population import Population
from .products import Boundary
from .readout import Readout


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


def charge_per_spike_s(kernel, n: int) -> float:
    """kappa of a ring of n neurons: the spec's, scaled by (n / reference_neurons)^exponent when the
    kernel has a charge_scaling (ChargeScaling's docstring says why)."""
    scaling = kernel.charge_scaling
    if scaling is None:
        return kernel.charge_per_spike
    return kernel.charge_per_spike * (n / scaling.reference_neurons) ** scaling.exponent


def lower(spec: Spec) -> IR:
    """The spec's ring (named after the spec), or one ring per joint of a multi-joint spec
    (named after the joints), as one IR; weights are left to the passes."""
    from .. import cost

    joints = spec.joint_specs()
    cost.check(cost.dense_irs([joint.ring.neurons for joint in joints]))
    return IR(name=spec.name, dt_s=spec.simulation.dt, duration_s=spec.simulation.duration,
              seed=spec.simulation.seed, rings=tuple(lower_ring(j) for j in joints))


def lower_ring(spec: Spec) -> Ring:
    name = spec.name
    n = spec.ring.neurons
    neuron = spec.ring.neuron
    angles = preferred_angles(n)
    limits = spec.joint_limits
    population = Population(
        size=n, preferred_angle_rad=angles, tau_m_s=neuron.tau_m, tau_syn_s=neuron.tau_syn,
        refractory_s=neuron.refractory, threshold=neuron.threshold, reset=neuron.reset,
        noise_sigma=neuron.noise_sigma, initial_v=neuron.initial_v,
        joint_limits_rad=None if limits is None else (limits.lower, limits.upper),
        joint_centre_rad=0.0 if limits is None else (limits.lower + limits.upper) / 2)
    cue = spec.cue
    vmap = spec.kernel.velocity_map
    scale = charge_per_spike_s(spec.kernel, n) / neuron.tau_syn * (1.0 / n if spec.kernel.normalisation == "1/N" else 1.0)
    boundary = None if limits is None else Boundary(
        ramp_width_rad=limits.attenuation.ramp_width, zero_inside_rad=limits.attenuation.zero_inside,
        out_of_range_drive_offset=limits.out_of_range.drive_offset,
        out_of_range_margin_rad=limits.out_of_range.margin)
    return Ring(
        name=name, population=population,
        drive=Drive(current=np.full(n, neuron.drive)),
        cue=Cue(angle_rad=cue.angle, start_s=cue.start, duration_s=cue.duration, amplitude=cue.amplitude,
                width_rad=cue.width, current=cue_current(angles, cue.angle, cue.amplitude, cue.width)),
        velocity=VelocityInput(unit="rad/s", source=spec.velocity.model_dump(mode="json"),
                               precompensation=None if vmap is None else VelocityMap(vmap.joint_rad_s, vmap.input_rad_s)),
        recurrent=Recurrent(g_inh=spec.kernel.g_inh, g_cos=spec.kernel.g_cos, g_sin=spec.kernel.g_sin,
                            spike_scale=scale, normalisation=spec.kernel.normalisation, modulator=f"{name}.velocity"),
        readout=Readout(method="pva", window_s=spec.readout.pva_window, step_s=spec.readout.step),
        boundary=boundary)


