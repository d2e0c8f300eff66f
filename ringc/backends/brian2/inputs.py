"""IR -> the plain parameters and arrays that network_code.build_network takes: the network's
clock and seed, one parameter dict per ring, and every ring's arrays concatenated."""
from __future__ import annotations

import numpy as np

from ...errors import BackendError
from ...ir import IR, Kernel, Ring


def single_ring(ir: IR) -> Ring:
    """The IR's one ring, for what only makes sense per ring (a model's run(), the module's decoder)."""
    if len(ir.rings) != 1:
        raise BackendError(f"expected one ring, got {len(ir.rings)} ({', '.join(ir.ring_names)}); "
                           "use run_all() / decode per ring")
    return ir.rings[0]


def ring_params(ring: Ring, network_seed: int) -> dict:
    pop, cue = ring.population, ring.cue
    return {
        "name": ring.name, "n": int(pop.size),
        "tau_m_s": pop.tau_m_s, "tau_syn_s": pop.tau_syn_s, "refractory_s": pop.refractory_s,
        "threshold": pop.threshold, "reset": pop.reset, "noise_sigma": pop.noise_sigma,
        "initial_v": pop.initial_v, "seed": int(network_seed if ring.seed is None else ring.seed),
        "spike_scale": ring.recurrent.spike_scale,
        "cue_start_s": cue.start_s, "cue_stop_s": cue.start_s + cue.duration_s,
    }


def velocity_columns(ir: IR, velocity) -> np.ndarray:
    """[samples, rings]: each ring's velocity input (a Signal for every ring, or a dict ring name
    -> Signal), the shorter ones held at their last sample."""
    signals = velocity if isinstance(velocity, dict) else {name: velocity for name in ir.ring_names}
    missing = [name for name in ir.ring_names if name not in signals]
    if missing:
        raise BackendError(f"no velocity input for rings {missing}")
    columns = [np.asarray(signals[name].values, dtype=float) for name in ir.ring_names]
    length = max(len(c) for c in columns)
    return np.stack([np.concatenate([c, np.full(length - len(c), c[-1])]) for c in columns], axis=1)


def network_inputs(ir: IR) -> tuple[dict, list[dict], dict]:
    """(params, rings, arrays) for build_network, read from a fully passed IR."""
    kernels = [ring.require(Kernel, "the brian2 target") for ring in ir.rings]
    maps = [ring.velocity.precompensation for ring in ir.rings]

    def cat(values) -> np.ndarray:
        return np.concatenate([np.asarray(v, dtype=float).ravel() for v in values])

    arrays = {
        "preferred_angle_rad": cat(r.population.preferred_angle_rad for r in ir.rings),
        "drive": cat(r.drive.current for r in ir.rings),
        "cue_current": cat(r.cue.current for r in ir.rings),
        "w_sym": cat(k.W_sym for k in kernels),
        "w_asym_pos": cat(k.W_asym_pos for k in kernels),
        "w_asym_neg": cat(k.W_asym_neg for k in kernels),
    }
    if any(maps):
        arrays["velocity_map_joint_rad_s"] = cat(m.joint_rad_s if m else () for m in maps)
        arrays["velocity_map_input_rad_s"] = cat(m.input_rad_s if m else () for m in maps)
        arrays["velocity_map_offsets"] = np.concatenate([[0], np.cumsum([len(m.joint_rad_s) if m else 0
                                                                         for m in maps])]).astype(np.int64)
    return {"dt_s": ir.dt_s, "seed": int(ir.seed)}, [ring_params(r, ir.seed) for r in ir.rings], arrays
