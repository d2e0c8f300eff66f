"""Pass `boundary`: joint limits on a bounded ring.

- Ring angle = joint angle mod 2 pi; the joint angle of a neuron is its ring
  angle unwrapped into (centre - pi, centre + pi], centre = (theta_0 + theta_l)/2.
- a+(theta), used when v > 0, is 1 up to `theta_l - zero_inside - ramp_width`,
  falls linearly to 0 at `theta_l - zero_inside`, and is 0 beyond; a-(theta)
  mirrors it at theta_0. They scale the velocity coupling by the presynaptic
  neuron's angle: W_asym_pos[post, pre] *= a+(theta_pre) (paper, bounded ring:
  a±(theta_j) multiplies the asymmetric term).
- Out-of-range neurons (outside [theta_0, theta_l], an arc centred at
  theta_m* = centre + pi) more than `margin` past a limit form the unstable
  region: their drive is lowered, so no bump holds there."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..ir import IR, Kernel, Limits, Ring
from ..ir.lower import wrap_angle

LIMIT_TOLERANCE_RAD = 1e-9
"""A neuron exactly at a limit is in range, whatever the last bit of the wrapped angle."""


def joint_angle(ring_angle_rad: np.ndarray, centre_rad: float) -> np.ndarray:
    return centre_rad + wrap_angle(np.asarray(ring_angle_rad) - centre_rad)


def attenuation_plus(joint_rad: np.ndarray, upper_rad: float, zero_inside_rad: float, ramp_rad: float) -> np.ndarray:
    return np.clip((upper_rad - zero_inside_rad - joint_rad) / ramp_rad, 0.0, 1.0)


def attenuation_minus(joint_rad: np.ndarray, lower_rad: float, zero_inside_rad: float, ramp_rad: float) -> np.ndarray:
    return np.clip((joint_rad - lower_rad - zero_inside_rad) / ramp_rad, 0.0, 1.0)


def bounded_ring(ring: Ring) -> Ring:
    """The ring with its in-range mask, Limits, lowered unstable drive and attenuated couplings."""
    if ring.boundary is None:
        return ring
    pop, rule = ring.population, ring.boundary
    lower, upper = pop.joint_limits_rad
    joint = joint_angle(pop.preferred_angle_rad, pop.joint_centre_rad)
    in_range = (joint >= lower - LIMIT_TOLERANCE_RAD) & (joint <= upper + LIMIT_TOLERANCE_RAD)
    a_plus = attenuation_plus(joint, upper, rule.zero_inside_rad, rule.ramp_width_rad)
    a_minus = attenuation_minus(joint, lower, rule.zero_inside_rad, rule.ramp_width_rad)
    margin = rule.out_of_range_margin_rad
    # past the margin by more than the tolerance: a neuron at a limit (margin 0) is in range, not unstable
    unstable = (joint < lower - margin - LIMIT_TOLERANCE_RAD) | (joint > upper + margin + LIMIT_TOLERANCE_RAD)
    drive = ring.drive.current.copy()
    drive[unstable] += rule.out_of_range_drive_offset
    kernel = ring.require(Kernel, "the boundary pass")
    kernel = replace(kernel, W_asym_pos=kernel.W_asym_pos * a_plus[None, :],
                     W_asym_neg=kernel.W_asym_neg * a_minus[None, :])
    out = replace(ring, population=replace(pop, in_range=in_range), drive=replace(ring.drive, current=drive))
    return out.with_product(kernel).with_product(Limits(unstable=unstable, a_plus=a_plus, a_minus=a_minus))


def boundary(ir: IR) -> IR:
    return ir.map_rings(bounded_ring)
