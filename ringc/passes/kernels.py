"""Pass `kernels`: the recurrent weight matrices of every ring.

W_sym[post, pre]  = g_inh + g_cos cos(theta_post - theta_pre)
W_asym[post, pre] = g_sin sin(theta_post - theta_pre)
(paper, Network architecture; Brian2's i is presynaptic, j postsynaptic, so the
paper's sin(theta_j - theta_i) is sin(theta_post - theta_pre)). With this sign
a positive velocity moves the bump to larger angles (tests/test_brian2_behaviour).
W_asym_pos and W_asym_neg are the couplings used for v > 0 and v < 0; they are
equal until the `boundary` pass attenuates them."""
from __future__ import annotations

import numpy as np

from ..ir import IR, Kernel, Ring


def angle_difference(post_rad: np.ndarray, pre_rad: np.ndarray) -> np.ndarray:
    """[post, pre] matrix of theta_post - theta_pre."""
    return post_rad[:, None] - pre_rad[None, :]


def symmetric_kernel(dtheta: np.ndarray, g_inh: float, g_cos: float) -> np.ndarray:
    return g_inh + g_cos * np.cos(dtheta)


def asymmetric_kernel(dtheta: np.ndarray, g_sin: float) -> np.ndarray:
    return g_sin * np.sin(dtheta)


def ring_kernel(ring: Ring) -> Kernel:
    angles = ring.population.preferred_angle_rad
    dtheta = angle_difference(angles, angles)
    w_asym = asymmetric_kernel(dtheta, ring.recurrent.g_sin)
    return Kernel(W_sym=symmetric_kernel(dtheta, ring.recurrent.g_inh, ring.recurrent.g_cos),
                  W_asym_pos=w_asym, W_asym_neg=w_asym)


def kernels(ir: IR) -> IR:
    return ir.map_rings(lambda ring: ring.with_product(ring_kernel(ring)))
