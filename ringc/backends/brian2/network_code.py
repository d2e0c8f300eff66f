"""Build a ring attractor as an explicit brian2.Network.

This file depends only on brian2 and numpy: ringc runs it in memory, and
`ringc compile --target brian2` copies it verbatim into the generated module,
so both paths build the same network and give the same spikes.

Model (threshold units, ring-models section 4.1):
    tau_m dV/dt = -V + drive_i + I_syn + I_cue(t) [+ sigma sqrt(2 tau_m) xi]
    tau_syn dI_syn/dt = -I_syn
    V >= threshold -> spike, V = reset, refractory for t_ref
    on a spike of pre onto post:
    I_syn += spike_scale * (W_sym + v+(t) W_asym_pos + v-(t) W_asym_neg)[post, pre]
with v+ = max(v, 0), v- = min(v, 0) the joint velocity in rad/s and
spike_scale = kappa / tau_syn / N. Brian2's i is presynaptic, j postsynaptic.
With a velocity map (arrays velocity_map_joint_rad_s / velocity_map_input_rad_s,
measured by `ringc calibrate`), v is replaced by the input interpolated at v
(precompensate): the bump's speed-vs-input curve is inverted.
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
"""
NOISE_TERM = " + noise_sigma*sqrt(2/tau_m)*xi"  # left out when noise_sigma = 0: no random draws
SYNAPSE_MODEL = """
w_sym : 1 (constant)
w_asym_pos : 1 (constant)
w_asym_neg : 1 (constant)
"""
# v+ and v- are two TimedArrays (split once in set_velocity, not per spike)
ON_PRE = "I_syn_post += spike_scale*(w_sym + velocity_pos(t)*w_asym_pos + velocity_neg(t)*w_asym_neg)"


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


class RingHandles:
    """What a user needs after building: the Network and the objects in it."""

    def __init__(self, network, neurons, synapses, spikes, namespace, velocity_step_s, velocity_map=(None, None)):
        self.velocity_map = velocity_map
        self.network = network
        self.neurons = neurons
        self.synapses = synapses
        self.spikes = spikes
        self.namespace = namespace
        self.velocity_step_s = velocity_step_s

    def set_velocity(self, velocity_rad_per_s, step_s=None):
        """Replace the joint velocity input (rad/s, sample k holds over [k*step, (k+1)*step) of
        absolute network time; the last sample holds afterwards). Takes effect at the next run()."""
        step_s = self.velocity_step_s if step_s is None else step_s
        values = np.asarray(velocity_rad_per_s, dtype=float)
        if values.ndim != 1 or values.size == 0:
            raise ValueError("velocity must be a non-empty 1-D array of rad/s samples")
        values = precompensate(values, *self.velocity_map)
        self.namespace["velocity_pos"] = b2.TimedArray(np.maximum(values, 0.0), dt=step_s * b2.second)
        self.namespace["velocity_neg"] = b2.TimedArray(np.minimum(values, 0.0), dt=step_s * b2.second)
        self.velocity_step_s = step_s


def build_network(params, arrays, velocity_rad_per_s, velocity_step_s, name="ring"):
    """Return RingHandles for one ring.

    params: n, tau_m_s, tau_syn_s, refractory_s, threshold, reset, noise_sigma,
            initial_v ('reset' | 'uniform'), spike_scale, cue_start_s, cue_stop_s, dt_s, seed
    arrays: preferred_angle_rad, drive, cue_current [n]; W_sym, W_asym_pos, W_asym_neg [post, pre];
            optional velocity_map_joint_rad_s, velocity_map_input_rad_s (precompensate)
    """
    n = int(params["n"])
    namespace = {
        "tau_m": params["tau_m_s"] * b2.second,
        "tau_syn": params["tau_syn_s"] * b2.second,
        "noise_sigma": float(params["noise_sigma"]),
        "cue_start": params["cue_start_s"] * b2.second,
        "cue_stop": params["cue_stop_s"] * b2.second,
        "spike_scale": float(params["spike_scale"]),
        "threshold_v": float(params["threshold"]),
        "reset_v": float(params["reset"]),
    }
    clock = b2.Clock(dt=params["dt_s"] * b2.second, name=f"{name}_clock")
    equations = NEURON_EQUATIONS.format(noise=NOISE_TERM if params["noise_sigma"] > 0 else "")
    neurons = b2.NeuronGroup(n, equations, threshold="v >= threshold_v", reset="v = reset_v",
                             refractory=params["refractory_s"] * b2.second, method="euler",
                             namespace=namespace, clock=clock, name=f"{name}_neurons")
    neurons.drive = arrays["drive"]
    neurons.cue_current = arrays["cue_current"]
    neurons.preferred_angle = arrays["preferred_angle_rad"]
    rng = np.random.default_rng(int(params["seed"]))
    if params["initial_v"] == "uniform":
        neurons.v = params["reset"] + (params["threshold"] - params["reset"]) * rng.random(n)
    else:
        neurons.v = params["reset"]
    synapses = b2.Synapses(neurons, neurons, SYNAPSE_MODEL, on_pre=ON_PRE, namespace=namespace,
                           clock=clock, name=f"{name}_synapses")
    # all-to-all, self-connections included (W_sym[i, i] = g_inh + g_cos); explicit index
    # arrays fix the synapse order, so weights can be set without reading i, j back
    # (cpp_standalone cannot read them before the run)
    post, pre = np.divmod(np.arange(n * n), n)
    synapses.connect(i=pre, j=post)
    synapses.w_sym = np.asarray(arrays["W_sym"])[post, pre]
    synapses.w_asym_pos = np.asarray(arrays["W_asym_pos"])[post, pre]
    synapses.w_asym_neg = np.asarray(arrays["W_asym_neg"])[post, pre]
    spikes = b2.SpikeMonitor(neurons, name=f"{name}_spikes")
    network = b2.Network(neurons, synapses, spikes, name=f"{name}_network")
    velocity_map = (arrays.get("velocity_map_joint_rad_s"), arrays.get("velocity_map_input_rad_s"))
    handles = RingHandles(network, neurons, synapses, spikes, namespace, velocity_step_s, velocity_map)
    handles.set_velocity(velocity_rad_per_s, velocity_step_s)
    b2.seed(int(params["seed"]))
    return handles
