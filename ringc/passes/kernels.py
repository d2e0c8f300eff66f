"""Pass `kernels`: the recurrent weight matrices of every ring.

W_sym[post, pre]  = g_inh + g_cos cos(theta_post - theta_pre)
W_asym[post, pre] = g_sin sin(theta_post - theta_pre)
(paper, Network architecture; Brian2's i is presynaptic, j postsynaptic, so the
paper's sin(theta_j - theta_i) is sin(theta_post - theta_pre)). With this sign
a positive velocity moves the bump to larger angles (tests/test_brian2_behaviour).
W_asym_pos and W_asym_neg are the couplings used for v > 0 and v < 0; they are
equal until the `boundary` pass attenuates them."""
from __future__ import annotations

import networkx as nx
import numpy as np


def angle_difference(post_rad: np.ndarray, pre_rad: np.ndarray) -> np.ndarray:
    """[post, pre] matrix of theta_post - theta_pre."""
    return post_rad[:, None] - pre_rad[None, :]


def symmetric_kernel(dtheta: np.ndarray, g_inh: float, g_cos: float) -> np.ndarray:
    return g_inh + g_cos * np.cos(dtheta)


def asymmetric_kernel(dtheta: np.ndarray, g_sin: float) -> np.ndarray:
    return g_sin * np.sin(dtheta)


def kernels(ir: nx.DiGraph) -> nx.DiGraph:
    out = ir.copy()
    for pre, post, edge in out.edges(data=True):
        if edge["kind"] != "recurrent":
            continue
        dtheta = angle_difference(out.nodes[post]["preferred_angle_rad"], out.nodes[pre]["preferred_angle_rad"])
        w_asym = asymmetric_kernel(dtheta, edge["g_sin"])
        edge["W_sym"] = symmetric_kernel(dtheta, edge["g_inh"], edge["g_cos"])
        edge["W_asym_pos"] = w_asym
        edge["W_asym_neg"] = w_asym.copy()
    return out
