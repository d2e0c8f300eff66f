"""IR -> the plain parameters and arrays that network_code.build_network takes."""
from __future__ import annotations

import networkx as nx
import numpy as np

from ...errors import BackendError
from ...ir.lower import populations


def single_ring(ir: nx.DiGraph) -> str:
    rings = populations(ir)
    if len(rings) != 1:
        raise BackendError(f"the brian2 target builds one ring per network for now (got {len(rings)}: {rings})")
    return rings[0]


def network_inputs(ir: nx.DiGraph) -> tuple[dict, dict]:
    """(params, arrays) for build_network, read from a fully passed IR."""
    ring = single_ring(ir)
    pop = ir.nodes[ring]
    edge = ir.edges[ring, ring]
    cue_node = ir.nodes[f"{ring}.cue"]
    params = {
        "n": int(pop["size"]),
        "tau_m_s": pop["tau_m_s"], "tau_syn_s": pop["tau_syn_s"], "refractory_s": pop["refractory_s"],
        "threshold": pop["threshold"], "reset": pop["reset"], "noise_sigma": pop["noise_sigma"],
        "initial_v": pop["initial_v"], "spike_scale": edge["spike_scale"],
        "cue_start_s": cue_node["start_s"], "cue_stop_s": cue_node["start_s"] + cue_node["duration_s"],
        "dt_s": ir.graph["dt_s"], "seed": int(ir.graph["seed"]),
    }
    arrays = {
        "preferred_angle_rad": np.asarray(pop["preferred_angle_rad"], dtype=float),
        "drive": np.asarray(ir.nodes[f"{ring}.drive"]["current"], dtype=float),
        "cue_current": np.asarray(ir.edges[f"{ring}.cue", ring]["current"], dtype=float),
        "W_sym": np.asarray(edge["W_sym"], dtype=float),
        "W_asym_pos": np.asarray(edge["W_asym_pos"], dtype=float),
        "W_asym_neg": np.asarray(edge["W_asym_neg"], dtype=float),
    }
    vmap = ir.nodes[f"{ring}.velocity"].get("precompensation")
    if vmap:
        arrays["velocity_map_joint_rad_s"] = np.asarray(vmap["joint_rad_s"], dtype=float)
        arrays["velocity_map_input_rad_s"] = np.asarray(vmap["input_rad_s"], dtype=float)
    return params, arrays
