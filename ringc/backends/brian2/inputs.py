"""IR -> the plain parameters and arrays that network_code.build_network takes."""
from __future__ import annotations

import numpy as np

from ...errors import BackendError
from ...ir import IR, Kernel, Ring


def single_ring(ir: IR) -> Ring:
    if len(ir.rings) != 1:
        raise BackendError(f"the brian2 target builds one ring per network for now (got {len(ir.rings)}: "
                           f"{ir.ring_names})")
    return ir.rings[0]


def network_inputs(ir: IR) -> tuple[dict, dict]:
    """(params, arrays) for build_network, read from a fully passed IR."""
    ring = single_ring(ir)
    pop, cue = ring.population, ring.cue
    kernel = ring.require(Kernel, "the brian2 target")
    params = {
        "n": int(pop.size),
        "tau_m_s": pop.tau_m_s, "tau_syn_s": pop.tau_syn_s, "refractory_s": pop.refractory_s,
        "threshold": pop.threshold, "reset": pop.reset, "noise_sigma": pop.noise_sigma,
        "initial_v": pop.initial_v, "spike_scale": ring.recurrent.spike_scale,
        "cue_start_s": cue.start_s, "cue_stop_s": cue.start_s + cue.duration_s,
        "dt_s": ir.dt_s, "seed": int(ir.seed),
    }
    arrays = {
        "preferred_angle_rad": np.asarray(pop.preferred_angle_rad, dtype=float),
        "drive": np.asarray(ring.drive.current, dtype=float),
        "cue_current": np.asarray(cue.current, dtype=float),
        "W_sym": np.asarray(kernel.W_sym, dtype=float),
        "W_asym_pos": np.asarray(kernel.W_asym_pos, dtype=float),
        "W_asym_neg": np.asarray(kernel.W_asym_neg, dtype=float),
    }
    vmap = ring.velocity.precompensation
    if vmap:
        arrays["velocity_map_joint_rad_s"] = np.asarray(vmap.joint_rad_s, dtype=float)
        arrays["velocity_map_input_rad_s"] = np.asarray(vmap.input_rad_s, dtype=float)
    return params, arrays
