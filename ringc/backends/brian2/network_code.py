"""Build one or several ring attractors as one explicit brian2.Network.

This file depends only on brian2 and numpy: ringc runs it in memory, and
`ringc compile --target brian2` copies it verbatim into the generated module,
so both paths build the same network and give the same spikes.

Model (threshold units, ring-models section 4.1), for neuron i of ring r:
    tau_m dV/dt = -V + drive_i + I_syn + I_cue(t) [+ sigma sqrt(2 tau_m) xi]
    tau_syn dI_syn/dt = -I_syn
    V >= threshold -> spike, V = reset, refractory for t_ref
    on a spike of pre onto post (both in ring r: the connectivity is block-diagonal):
    I_syn += spike_scale * (W_sym + v+_r(t) W_asym_pos + v-_r(t) W_asym_neg)[post, pre]
with v+ = max(v, 0), v- = min(v, 0) ring r's joint velocity in rad/s and
spike_scale = kappa / tau_syn / N. Brian2's i is presynaptic, j postsynaptic.
Every ring has its own parameters, velocity and cue, so rings of several joints, or B trials
of one ring, run as one network: a parameter all rings share is a constant of the equations,
one that differs a per-neuron constant. A ring gives the same spikes alone or beside rings
with its neuron parameters (noise off); beside rings with other time constants the per-neuron
form may round differently in the last bit. With a velocity map (measured by `ringc calibrate`),
v is replaced by the input interpolated at v (precompensate): the bump's speed-vs-input
curve is inverted.
"""
import brian2 as b2
import numpy as np

NEURON_EQUATIONS = """
dv/dt = (-v + drive + I_syn + I_cue)/tau_m{noise} : 1 (unless refractory)
dI_syn/dt = -I_syn/tau_syn : 1
I_cue = cue_current*int(t >= cue_start)*int(t < cue_stop) : 1
drive : 1 (constant)
cue_current : 1 (constant)
preferred_angle : 1 (constant)
ring : integer (constant)
"""
NOISE_TERM = " + noise_sigma*sqrt(2/tau_m)*xi"  # left out when every noise_sigma = 0: no random draws
SYNAPSE_MODEL = """
w_sym : 1 (constant)
w_asym_pos : 1 (constant)
w_asym_neg : 1 (constant)
"""
# v+ and v- are two TimedArrays [time, ring] (split once in set_velocity, not per spike)
ON_PRE = "I_syn_post += {scale}*(w_sym + velocity_pos(t, ring_post)*w_asym_pos + velocity_neg(t, ring_post)*w_asym_neg)"
PER_RING = {  # name in the equations: (ring parameter, unit); a constant if every ring agrees, else per neuron
    "tau_m": ("tau_m_s", b2.second), "tau_syn": ("tau_syn_s", b2.second),
    "refractory_time": ("refractory_s", b2.second), "threshold_v": ("threshold", 1), "reset_v": ("reset", 1),
    "noise_sigma": ("noise_sigma", 1), "cue_start": ("cue_start_s", b2.second), "cue_stop": ("cue_stop_s", b2.second),
    "spike_scale": ("spike_scale", 1),
}


def precompensate(velocity_rad_per_s, joint_rad_s=None, input_rad_s=None):
    """The network input for joint velocities v: linear interpolation in the map, and beyond its
    ends the end point's ratio input/joint (no map: v unchanged)."""
    values = np.asarray(velocity_rad_per_s, dtype=float)
    if joint_rad_s is None or len(joint_rad_s) == 0:
        return values
    joint, given = np.asarray(joint_rad_s, dtype=float), np.asarray(input_rad_s, dtype=float)
    out = np.interp(values, joint, given)
    high, low = values > joint[-1], values < joint[0]
    out[high] = values[high] * given[-1] / joint[-1]
    out[low] = values[low] * given[0] / joint[0]
    return out


def ring_offsets(rings):
    """Index of each ring's first neuron, and the total: [0, n_0, n_0 + n_1, ...]."""
    return np.concatenate([[0], np.cumsum([int(r["n"]) for r in rings])]).astype(int)


def block_synapses(rings):
    """(pre, post) of every ring's all-to-all block (self-connections included), ring after ring,
    post-major inside a block: the weights of ring r are W[post, pre] of that ring, flattened."""
    offsets = ring_offsets(rings)
    pre, post = [], []
    for r, ring in enumerate(rings):
        n = int(ring["n"])
        p, q = np.divmod(np.arange(n * n), n)
        post.append(p + offsets[r])
        pre.append(q + offsets[r])
    return np.concatenate(pre), np.concatenate(post)


class RingHandles:
    """What a user needs after building: the Network and the objects in it. Ring r's neurons
    are neurons[offsets[r]:offsets[r + 1]] (ring_names[r])."""

    def __init__(self, network, neurons, synapses, spikes, namespace, velocity_step_s, rings, velocity_maps):
        self.network = network
        self.neurons = neurons
        self.synapses = synapses
        self.spikes = spikes
        self.namespace = namespace
        self.velocity_step_s = velocity_step_s
        self.ring_names = [r["name"] for r in rings]
        self.offsets = ring_offsets(rings)
        self.velocity_maps = velocity_maps

    def set_velocity(self, velocity_rad_per_s, step_s=None):
        """Replace the joint velocity input (rad/s, sample k holds over [k*step, (k+1)*step) of
        absolute network time; the last sample holds afterwards). A 1-D array drives every ring;
        a 2-D array [samples, rings] one column per ring. Takes effect at the next run()."""
        step_s = self.velocity_step_s if step_s is None else step_s
        positive, negative = self.velocity_inputs(velocity_rad_per_s)
        self.namespace["velocity_pos"] = b2.TimedArray(positive, dt=step_s * b2.second)
        self.namespace["velocity_neg"] = b2.TimedArray(negative, dt=step_s * b2.second)
        self.velocity_step_s = step_s

    def velocity_inputs(self, velocity_rad_per_s):
        """(v+, v-) [samples, rings] of a joint velocity: what set_velocity puts in the two
        TimedArrays (also the values a cpp_standalone run takes as run_args)."""
        values = np.asarray(velocity_rad_per_s, dtype=float)
        rings = len(self.ring_names)
        if values.ndim == 1:
            values = np.repeat(values[:, None], rings, axis=1)
        if values.ndim != 2 or values.shape[0] == 0 or values.shape[1] != rings:
            raise ValueError(f"velocity must be a non-empty array of rad/s samples, 1-D or [samples, {rings}]")
        values = np.stack([precompensate(values[:, r], *self.velocity_maps[r]) for r in range(rings)], axis=1)
        return np.maximum(values, 0.0), np.minimum(values, 0.0)

    def ring_spikes(self, r):
        """(times in s, indices within ring r) of ring r's spikes so far."""
        t = np.asarray(self.spikes.t / b2.second)
        i = np.asarray(self.spikes.i[:])
        mine = (i >= self.offsets[r]) & (i < self.offsets[r + 1])
        return t[mine], i[mine] - self.offsets[r]


def velocity_maps(rings, arrays):
    """Per ring, its (joint_rad_s, input_rad_s) velocity map or (None, None)."""
    edges = arrays.get("velocity_map_offsets")
    if edges is None:
        return [(None, None)] * len(rings)
    joint, given = arrays["velocity_map_joint_rad_s"], arrays["velocity_map_input_rad_s"]
    return [(joint[edges[r]:edges[r + 1]], given[edges[r]:edges[r + 1]]) if edges[r + 1] > edges[r] else (None, None)
            for r in range(len(rings))]


def initial_membranes(rings):
    """Per ring: all at reset, or uniform in [reset, threshold) from the ring's own seed."""
    out = []
    for ring in rings:
        n = int(ring["n"])
        if ring["initial_v"] == "uniform":
            rng = np.random.default_rng(int(ring["seed"]))
            out.append(ring["reset"] + (ring["threshold"] - ring["reset"]) * rng.random(n))
        else:
            out.append(np.full(n, float(ring["reset"])))
    return np.concatenate(out)


def build_network(params, rings, arrays, velocity_rad_per_s, velocity_step_s, name="ring"):
    """Return RingHandles for the rings, in one Network.

    params: dt_s, seed (the network's random draws: noise)
    rings: per ring: name, n, tau_m_s, tau_syn_s, refractory_s, threshold, reset, noise_sigma,
           initial_v ('reset' | 'uniform'), seed (its initial membranes), spike_scale, cue_start_s, cue_stop_s
    arrays: preferred_angle_rad, drive, cue_current [all neurons, ring after ring];
            w_sym, w_asym_pos, w_asym_neg [every ring's W[post, pre] flattened, ring after ring];
            optional velocity_map_joint_rad_s, velocity_map_input_rad_s, velocity_map_offsets (precompensate)
    """
    offsets = ring_offsets(rings)
    n = int(offsets[-1])
    clock = b2.Clock(dt=params["dt_s"] * b2.second, name=f"{name}_clock")
    noisy = any(float(r["noise_sigma"]) > 0 for r in rings)
    shared = {variable: len({float(r[key]) for r in rings}) == 1 for variable, (key, _) in PER_RING.items()}
    declarations = "".join(f"{v} : {'second' if unit is b2.second else '1'} (constant)\n"
                           for v, (_, unit) in PER_RING.items() if not shared[v])
    equations = NEURON_EQUATIONS.format(noise=NOISE_TERM if noisy else "") + declarations
    namespace = {v: float(rings[0][key]) * unit for v, (key, unit) in PER_RING.items() if shared[v]}
    neurons = b2.NeuronGroup(n, equations, threshold="v >= threshold_v", reset="v = reset_v",
                             refractory="refractory_time", method="euler", namespace=namespace, clock=clock,
                             name=f"{name}_neurons")
    sizes = np.diff(offsets)
    for variable, (key, unit) in PER_RING.items():
        if not shared[variable]:
            setattr(neurons, variable, np.repeat([float(r[key]) for r in rings], sizes) * unit)
    neurons.ring = np.repeat(np.arange(len(rings)), sizes)
    neurons.drive = arrays["drive"]
    neurons.cue_current = arrays["cue_current"]
    neurons.preferred_angle = arrays["preferred_angle_rad"]
    neurons.v = initial_membranes(rings)
    on_pre = ON_PRE.format(scale="spike_scale" if shared["spike_scale"] else "spike_scale_post")
    synapses = b2.Synapses(neurons, neurons, SYNAPSE_MODEL, on_pre=on_pre, namespace=namespace,
                           clock=clock, name=f"{name}_synapses")
    # explicit index arrays fix the synapse order, so weights can be set without reading i, j
    # back (cpp_standalone cannot read them before the run)
    pre, post = block_synapses(rings)
    synapses.connect(i=pre, j=post)
    synapses.w_sym = np.asarray(arrays["w_sym"])
    synapses.w_asym_pos = np.asarray(arrays["w_asym_pos"])
    synapses.w_asym_neg = np.asarray(arrays["w_asym_neg"])
    spikes = b2.SpikeMonitor(neurons, name=f"{name}_spikes")
    network = b2.Network(neurons, synapses, spikes, name=f"{name}_network")
    handles = RingHandles(network, neurons, synapses, spikes, namespace, velocity_step_s, rings,
                          velocity_maps(rings, arrays))
    handles.set_velocity(velocity_rad_per_s, velocity_step_s)
    b2.seed(int(params["seed"]))
    return handles
