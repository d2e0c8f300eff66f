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

import networkx as nx
import numpy as np

from ..ir.lower import wrap_angle

LIMIT_TOLERANCE_RAD = 1e-9
"""A neuron exactly at a limit is in range, whatever the last bit of the wrapped angle."""


def joint_angle(ring_angle_rad: np.ndarray, centre_rad: float) -> np.ndarray:
    return centre_rad + wrap_angle(np.asarray(ring_angle_rad) - centre_rad)


def attenuation_plus(joint_rad: np.ndarray, upper_rad: float, zero_inside_rad: float, ramp_rad: float) -> np.ndarray:
    return np.clip((upper_rad - zero_inside_rad - joint_rad) / ramp_rad, 0.0, 1.0)


def attenuation_minus(joint_rad: np.ndarray, lower_rad: float, zero_inside_rad: float, ramp_rad: float) -> np.ndarray:
    return np.clip((joint_rad - lower_rad - zero_inside_rad) / ramp_rad, 0.0, 1.0)


def boundary(ir: nx.DiGraph) -> nx.DiGraph:
    out = ir.copy()
    for node, pop in out.nodes(data=True):
        if pop["kind"] != "population" or pop["joint_limits_rad"] is None:
            continue
        lower, upper = pop["joint_limits_rad"]
        params = pop["boundary"]
        joint = joint_angle(pop["preferred_angle_rad"], pop["joint_centre_rad"])
        in_range = (joint >= lower - LIMIT_TOLERANCE_RAD) & (joint <= upper + LIMIT_TOLERANCE_RAD)
        a_plus = attenuation_plus(joint, upper, params["zero_inside_rad"], params["ramp_width_rad"])
        a_minus = attenuation_minus(joint, lower, params["zero_inside_rad"], params["ramp_width_rad"])
        margin = params["out_of_range_margin_rad"]
        unstable = (joint < lower - margin) | (joint > upper + margin)
        out.nodes[node].update(in_range=in_range, unstable=unstable, a_plus=a_plus, a_minus=a_minus)
        for src in out.predecessors(node):
            if out.nodes[src]["kind"] == "drive":
                drive = out.nodes[src]["current"].copy()
                drive[unstable] += params["out_of_range_drive_offset"]
                out.nodes[src]["current"] = drive
        edge = out.edges[node, node]
        edge["W_asym_pos"] = edge["W_asym_pos"] * a_plus[None, :]
        edge["W_asym_neg"] = edge["W_asym_neg"] * a_minus[None, :]
    return out
