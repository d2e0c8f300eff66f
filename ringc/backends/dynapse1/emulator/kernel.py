"""The analog layer, one 0.1 ms step at a time (compiled with Numba).

Per neuron, the standard DPI equations in current mode (Chicca et al. 2014,
Proc. IEEE 102(9); as in teili's DPI neuron, DSIM and Rockpool's SE1 model;
facts 3.1-3.4):
- each of the four DPI synapses follows the full (non-linear) DPI equation
  (Bartolozzi & Indiveri 2007, Neural Comput. 19(10); Chicca et al. 2014, Proc. IEEE
  102(9); teili's `DPISyn` is its Euler form per pulse):
      tau (1 + Ig/I) dI/dt = (Ig/Itau) Iw_in(t) - Ig - I,   tau = C Ut / (kappa Itau),
  with Iw_in = m Iw while a pulse of m coincident CAM matches lasts (t_pulse) and 0
  otherwise. Written as dI/dt = -I/tau + (Ig Iw_in / (Itau tau)) I / (I + Ig), the decay is
  exactly exp(-dt/tau) per step, and a pulse adds the integral of the second term over
  t_pulse (`_dpi_pulse`, exact) at the step of its midpoint (t_pulse/2 after it arrives, to the
  nearest step), which makes the current after the pulse exact to second order in
  t_pulse/tau in both regimes (the paper group's ring core runs 1 ms pulses). For I >> Ig
  a pulse adds Ig m Iw t_pulse / (Itau tau), the linear regime's increment
  (what Rockpool's SE1 simulator and DSIM use, kept as the board's `layout.synapse_model:
  linear`); for I << Ig it only multiplies I by exp(m Iw t_pulse / (Itau tau)), so the
  synapse charges from rest only while the pulses' duty cycle times m Iw / Itau exceeds 1.
  Pulses reaching one synapse in the same 0.1 ms step are merged into one pulse of the
  summed weight current (exact for one source's multiplicity; overlapping pulses add
  their inputs, as their currents add on the chip). Within a pulse the current is not
  resolved (a step to its post-pulse value at the midpoint). I >= Io (the output
  transistor's leakage);
- Iin = Idc + I_AMPA + I_NMDA / (1 + Inmda_thr / Imem) - I_GABA_B, clipped at 0
  (NMDA gated by the membrane, GABA_B subtractive);
- the soma, with Ig = Igain (IF_THR_N), Ia = Ifb_gain / (1 + exp(-(Imem - Ifb_th) / Ifb_norm))
  the positive feedback, Ishunt = I_GABA_A, Iahp the adaptation:
      tau (1 + Ig/Imem) dImem/dt = (Ig/Itau)(Iin + Ia - Ishunt - Iahp) - Ig
                                   - (1 + (Ishunt + Iahp - Ia)/Itau) Imem,
  so the feedback multiplies (Imem + Ig)/Itau and shunt and adaptation act on the
  input as well as on the leak. It is integrated in log space,
  Imem <- Imem exp(dt dImem/dt / Imem) (exact while Imem << Ig, where Imem grows
  exponentially from reset; first-order accurate above), in sub-steps where
  ln(Imem) moves by more than 0.1 in one step; Imem >= Io;
- analog noise: Imem gets sqrt(1 - exp(-2 dt / tau)) sigma z per step, z ~ N(0, 1) approximately
  (the increment of an OU process of stationary SD sigma relaxing at 1/tau; the DPI relaxes
  at a state-dependent rate, so sigma is the noise's scale, not its exact SD), from a
  xorshift64* generator seeded per run segment (an emulator choice: the chip's noise
  has no published figure);
- Imem > Ispkthr: a spike; Imem = Ireset, refractory for t_ref (Imem held at reset),
  I_ahp += jump.
A spike at step n reaches its targets' synapses at step n + 1 (routing takes
well under 1 ms on the chip, facts 1.7), FPGA events in their own step; each pulse
takes effect PULSE_DELAY steps later (its midpoint, at most MAX_PULSE_DELAY_STEPS)."""
from __future__ import annotations

import math

import numba
import numpy as np

from .dpi import soma_log_rate

_soma_log_rate = numba.njit(inline="always")(soma_log_rate)

AMPA, NMDA, GABA_A, GABA_B = 0, 1, 2, 3
HALF_UNIT = 1.0 / 4294967296.0   # 2**-32


@numba.njit(inline="always")
def _xorshift(x):
    """xorshift64* (Vigna 2016): (output, next state) of one 64-bit step of a cheap, well-mixed
    generator (the state stays in a register: no memory round trip per draw)."""
    x ^= x >> numba.uint64(12)
    x ^= x << numba.uint64(25)
    x ^= x >> numba.uint64(27)
    return x * numba.uint64(2685821657736338717), x


@numba.njit(inline="always")
def _normal(x):
    """(z, next state): z approximately N(0, 1), the sum of four uniforms, centred and scaled
    (Irwin-Hall, var 4/12), the four taken as the 32-bit halves of two draws. Cheap draws cost
    less than one exact normal, and analog noise needs no exact tails."""
    total = 0.0
    for _ in range(2):
        r, x = _xorshift(x)
        # each half is below 2**32, so converting it as a signed integer gives the same double
        # (and one instruction, where an unsigned 64-bit conversion takes several without AVX-512)
        total += numba.int64(r >> numba.uint64(32)) * HALF_UNIT + numba.int64(r & numba.uint64(0xFFFFFFFF)) * HALF_UNIT
    return (total - 2.0) * 1.7320508075688772, x


@numba.njit(inline="always")
def _log_drift(im, tau, itau, gain_ratio, iin, ishunt, fb_gain, fb_th, fb_norm):
    """d ln(Imem)/dt of the standard DPI soma (module docstring); ishunt = GABA_A + adaptation."""
    ia = 0.0
    if im > fb_th - 14.0 * fb_norm:   # below, the sigmoid is < 1e-6 of its gain (< 1e-16 A here)
        ia = fb_gain / (1.0 + math.exp(-(im - fb_th) / fb_norm))
    return _soma_log_rate(im, tau, itau, gain_ratio, iin, ishunt, ia)


@numba.njit(inline="always")
def _exp_small(y):
    """exp(y) for |y| <= 0.1 to 5th order (relative error < 2e-9), cheaper than math.exp."""
    return 1.0 + y * (1.0 + y * (0.5 + y * (0.16666666666666666 + y * (0.041666666666666664
                                                                         + y * 0.008333333333333333))))


@numba.njit(inline="always")
def _dpi_pulse(i0, w_ratio, ig, pulse_over_tau):
    """The DPI synapse's current after the input of one pulse (m coincident CAM matches:
    w_ratio = m Iw / Itau) lasting pulse_over_tau time constants, from i0: the input part of
    the DPI equation, dI/ds = D I / (I + Ig), D = Ig w, s = t / tau (module docstring; the
    decay is the steps' exp(-dt/tau)). Its solution I1 is the root of
        I1 + Ig ln I1 = I0 + Ig ln I0 + D s,
    found by Newton's method to 1e-10 relative: from I0 >= Ig in I itself (one log per
    iteration, started one fixed-point step from I0 + D s, stopped when the next correction
    would be below 1e-10), from I0 < Ig in y = ln I1, where the equation is convex, started
    at the smaller of the upper bounds ln(I0 + D s) and ln I0 + D s / Ig (one exp per
    iteration, monotone)."""
    drive = ig * w_ratio * pulse_over_tau
    if drive <= 0.0:
        return i0
    if i0 >= ig:
        i = i0 + drive - ig * math.log1p(drive / i0)    # one fixed-point step: error O((Ig/I)^2)
        for _ in range(60):
            step = (i - i0 - drive + ig * math.log(i / i0)) / (1.0 + ig / i)
            i -= step
            if abs(step) < 1e-5 * i:     # Newton's next error, about (step/i)^2 Ig/(2 I), is below 1e-10
                break
        return i
    y0 = math.log(i0)
    target = i0 + ig * y0 + drive
    y = math.log(i0 + drive)
    if y0 + drive / ig < y:
        y = y0 + drive / ig
    for _ in range(60):
        e = math.exp(y)
        step = (e + ig * y - target) / (e + ig)
        y -= step
        if step < 1e-5:      # the next correction, at most step^2 / 2, is below 1e-10
            break
    return math.exp(y)


@numba.njit(inline="always")
def _queue_pulses(source, step, deliveries, delay, queued):
    """The CAM matches of one source's spike, queued for the step of each pulse's midpoint."""
    indptr, post, syn, count = deliveries
    slots = queued.shape[0]
    for e in range(indptr[source], indptr[source + 1]):
        slot = (step + delay[post[e]]) % slots
        queued[slot, syn[e], post[e]] += count[e]
        queued[slot, ANY, post[e]] += count[e]


@numba.njit(inline="always")
def _soma_step(im, y, dt, tau, itau, gain_ratio, iin, ishunt, fb_gain, fb_th, fb_norm):
    """One step of Imem in log space, given y = dt d ln(Imem)/dt at its start; split into
    sub-steps where ln(Imem) would change by more than 0.1 and Imem comes near Ig (the end of
    the fast rise after a reset)."""
    if -0.1 <= y <= 0.1:
        return im * _exp_small(y)
    grown = im * math.exp(y)
    if y > 0.0 and grown < 0.05 * gain_ratio * itau:
        return grown    # far below Ig the log-drift is (Iin/Itau - 1)/tau to within 5 %: one exp step
    n_sub = int(min(abs(y) / 0.1, 1000.0)) + 1
    h = dt / n_sub
    for _ in range(n_sub):
        y_sub = h * _log_drift(im, tau, itau, gain_ratio, iin, ishunt, fb_gain, fb_th, fb_norm)
        im *= _exp_small(y_sub) if -0.1 <= y_sub <= 0.1 else math.exp(y_sub)
    return im


@numba.njit(inline="always")
def _indices(flags, n, out):
    """The indices of the set flags, into out; their count. No branch per element (a flag
    that is set one step and not the next costs a mispredicted branch, not a vector loop)."""
    count = 0
    for i in range(n):
        out[count] = i
        count += flags[i]
    return count


# Row indices of the packed arrays the step loop takes (params.pack, chip.new_state).
TAU_MEM, GAIN_RATIO, ITAU_MEM, IDC, ISPKTHR, REFRACTORY_STEPS, INMDA_THR, AHP_DECAY, AHP_JUMP, PULSE_DELAY = range(10)
NEURON_ROWS = 10                                        # neuron[row, i]: per-neuron parameters
IRESET, IO, FB_GAIN, FB_TH, FB_NORM, SYNAPSE_MODEL = range(6)   # constants[...]: board-wide values
DECAY, JUMP, IGAIN, W_RATIO, PULSE_OVER_TAU = range(5)  # synapse[row, type, i]
SYNAPSE_ROWS = 5
FULL_DPI, LINEAR = 0.0, 1.0                             # constants[SYNAPSE_MODEL]
IMEM, IAHP = 0, 1                                       # soma[row, i]: state
ANY = 4                                                 # queued[slot, ANY, i]: pulses of any type
QUEUE_ROWS = 5
REFRACTORY_LEFT, PENDING = 0, 1                         # counters[row, ...]: integer state


def seeded_noise(seeds, stream=0) -> tuple[np.ndarray, np.ndarray]:
    """(stream, state): neuron i draws its noise from generator stream[i] (stream: an array, or
    a neuron count for one generator); generator g starts from seeds[g] (an LCG step mixes the
    seed into 64 bits)."""
    state = np.asarray(seeds, dtype=np.uint64) * np.uint64(6364136223846793005) + np.uint64(1442695040888963407)
    stream = np.zeros(stream, dtype=np.int64) if np.isscalar(stream) else np.asarray(stream, dtype=np.int64)
    return stream, state


@numba.njit(inline="always")
def _per_neuron_steps(neuron, n, dt, tau_mem, noise_A, slots):
    """(refractory period in steps, pulse delay in steps, the analog noise's step) per neuron; the
    noise's step is exact for an Ornstein-Uhlenbeck process of time constant tau_mem:
    noise_A sqrt(1 - exp(-2 dt / tau_mem))."""
    refractory_steps = np.empty(n, dtype=np.int64)
    for i in range(n):
        refractory_steps[i] = int(neuron[REFRACTORY_STEPS, i] + 0.5)
    delay = np.empty(n, dtype=np.int64)
    for i in range(n):
        delay[i] = int(neuron[PULSE_DELAY, i] + 0.5)
        if delay[i] >= slots:
            raise ValueError("a pulse delay does not fit the pulse queue (new_state's slots)")
    noise_step = np.empty(n)
    for i in range(n):
        noise_step[i] = noise_A * math.sqrt(-math.expm1(-2.0 * dt / tau_mem[i]))
    return refractory_steps, delay, noise_step


@numba.njit(inline="always")
def _deliver(step, pending, input_step, input_source, k_in, deliveries, delay, queued, isyn, linear, syn_jump,
             syn_w_ratio, syn_igain, syn_pulse):
    """Queue the pulses of last step's spikes, then of this step's FPGA events (inputs from index
    k_in on), and add to each synapse the pulses whose midpoint is this step. Returns the next k_in."""
    for p in range(pending[0]):
        _queue_pulses(pending[1 + p], step, deliveries, delay, queued)
    n_in = input_step.shape[0]
    while k_in < n_in and input_step[k_in] < step:
        k_in += 1
    while k_in < n_in and input_step[k_in] == step:
        _queue_pulses(input_source[k_in], step, deliveries, delay, queued)
        k_in += 1
    now = queued[step % queued.shape[0]]
    for i in range(isyn.shape[1]):        # the pulses whose midpoint is this step (few neurons per step)
        if now[ANY, i] > 0.0:
            now[ANY, i] = 0.0
            for t in range(4):
                m = now[t, i]
                if m > 0.0:
                    now[t, i] = 0.0
                    if linear:
                        isyn[t, i] += m * syn_jump[t, i]
                    else:
                        isyn[t, i] = _dpi_pulse(isyn[t, i], m * syn_w_ratio[t, i], syn_igain[t, i],
                                                syn_pulse[t, i])
    return k_in


@numba.njit(inline="always")
def _decay_and_input(n, isyn, syn_decay, floor, iahp, ahp_decay, refractory_left, refractory_now, imem, inmda_thr,
                     idc, input_now, in_feedback, feedback_from, feedback):
    """Every neuron: the synapses' decay (held at the floor, Io: the output transistor's leakage),
    the AHP's decay, Iin, and whether it is in the positive feedback's range (its Ia zeroed)."""
    for i in range(n):
        ampa = max(isyn[AMPA, i] * syn_decay[AMPA, i], floor)
        nmda = max(isyn[NMDA, i] * syn_decay[NMDA, i], floor)
        gaba_a = max(isyn[GABA_A, i] * syn_decay[GABA_A, i], floor)
        gaba_b = max(isyn[GABA_B, i] * syn_decay[GABA_B, i], floor)
        isyn[AMPA, i], isyn[NMDA, i], isyn[GABA_A, i], isyn[GABA_B, i] = ampa, nmda, gaba_a, gaba_b
        iahp[i] *= ahp_decay[i]
        refractory_now[i] = refractory_left[i] > 0
        inmda = nmda / (1.0 + inmda_thr[i] / imem[i])      # inmda_thr 0: exactly the NMDA current
        input_now[i] = max(idc[i] + ampa + inmda - gaba_b, 0.0)
        in_feedback[i] = imem[i] > feedback_from
        feedback[i] = 0.0


@numba.njit(inline="always")
def _soma_easy_steps(n, dt, imem, refractory_now, input_now, isyn, iahp, io, itau_mem, tau_mem, gain_ratio, feedback,
                     no_feedback_at_rest, ireset, slow, log_step):
    """Imem's step where it is easy (reset while refractory, Io at rest, one log-space step of at
    most 0.1); the others are flagged `slow`, with their log step y in log_step."""
    for i in range(n):
        im = imem[i]
        refractory = refractory_now[i]
        iin = input_now[i]
        ishunt = isyn[GABA_A, i] + iahp[i]
        at_rest = (im <= io) & (iin - ishunt <= itau_mem[i]) & no_feedback_at_rest
        y = dt * _soma_log_rate(im, tau_mem[i], itau_mem[i], gain_ratio[i], iin, ishunt, feedback[i])
        easy = (y >= -0.1) & (y <= 0.1)
        stepped = im * _exp_small(y)
        imem[i] = ireset if refractory else (io if at_rest else (stepped if easy else im))
        slow[i] = (not refractory) & (not at_rest) & (not easy)
        log_step[i] = y


@numba.njit(inline="always")
def _noise_and_threshold(step, n, stream, state, noise_A, noise_step, imem, io, ispkthr, ireset, refractory_now,
                         refractory_left, refractory_steps, iahp, ahp_jump, spiking, out_step, out_neuron, n_out):
    """Analog noise (each generator's draws in neuron order; refractory neurons draw none), the
    floor Io and the threshold: a spike resets Imem, starts the refractory period, adds the AHP's
    jump and is written to the outputs. Returns (spikes this step, n_out)."""
    n_spiking = 0
    g = stream[0] if n > 0 else 0
    x = state[g] if n > 0 else numba.uint64(0)
    for i in range(n):
        if refractory_now[i]:
            refractory_left[i] -= 1
            continue
        if noise_A > 0.0:
            if stream[i] != g:    # the next copy's generator (a copy's neurons are contiguous)
                state[g] = x
                g = stream[i]
                x = state[g]
            z, x = _normal(x)
            imem[i] += noise_step[i] * z
        if imem[i] < io:
            imem[i] = io
        if imem[i] > ispkthr[i]:
            imem[i] = ireset
            refractory_left[i] = refractory_steps[i]
            iahp[i] += ahp_jump[i]
            spiking[n_spiking] = i
            n_spiking += 1
            if n_out < out_step.shape[0]:
                out_step[n_out] = step
                out_neuron[n_out] = i
            n_out += 1
    if noise_A > 0.0 and n > 0:
        state[g] = x
    return n_spiking, n_out


@numba.njit(cache=True, nogil=True, error_model="numpy")
def run_segment(n_steps, first_step, dt, noise, noise_A, soma, isyn, queued, counters, neuron, synapse, constants,
                deliveries, inputs, outputs, n_out):
    """Advance the state n_steps; spikes go to outputs = (step, neuron) arrays from n_out on.

    State (updated in place): soma [IMEM | IAHP, n], isyn [type, n], queued [slots, QUEUE_ROWS, n] (the
    CAM matches whose pulse midpoint falls at step s, per type and in all (ANY), in slot s % slots;
    slots > every PULSE_DELAY),
    counters [REFRACTORY_LEFT, n + 1] and [PENDING, n + 1] (last step's spiking neurons, their
    count first). Parameters: neuron [NEURON_ROWS, n], synapse [SYNAPSE_ROWS, type, n], constants
    (IRESET ... SYNAPSE_MODEL).
    deliveries = (indptr, post, syn, count) CSR by source; inputs = (step, source) of FPGA events;
    noise = (stream [n], state [generators]) from seeded_noise: each generator's state carries over
    between calls, so B copies of a chip (one generator each) draw what B separate runs draw.
    Returns n_out."""
    imem, iahp = soma[IMEM], soma[IAHP]
    refractory_left, pending = counters[REFRACTORY_LEFT], counters[PENDING]
    tau_mem, gain_ratio, itau_mem, idc = neuron[TAU_MEM], neuron[GAIN_RATIO], neuron[ITAU_MEM], neuron[IDC]
    ispkthr, inmda_thr, ahp_decay, ahp_jump = neuron[ISPKTHR], neuron[INMDA_THR], neuron[AHP_DECAY], neuron[AHP_JUMP]
    syn_decay, syn_jump, syn_igain = synapse[DECAY], synapse[JUMP], synapse[IGAIN]
    syn_w_ratio, syn_pulse = synapse[W_RATIO], synapse[PULSE_OVER_TAU]
    input_step, input_source = inputs
    linear = constants[SYNAPSE_MODEL] == LINEAR
    floor = 0.0 if linear else constants[IO]     # the full DPI's output never drops below Io
    no_feedback_at_rest = constants[IO] < constants[FB_TH] - 14.0 * constants[FB_NORM]
    ireset, io = constants[IRESET], constants[IO]
    fb_gain, fb_th, fb_norm = constants[FB_GAIN], constants[FB_TH], constants[FB_NORM]
    out_step, out_neuron = outputs
    n = soma.shape[1]
    stream, state = noise
    spiking = np.empty(n, dtype=np.int64)
    refractory_steps, delay, noise_step = _per_neuron_steps(neuron, n, dt, tau_mem, noise_A, queued.shape[0])
    feedback_from = fb_th - 14.0 * fb_norm    # below, the feedback sigmoid is < 1e-6 of its gain (_log_drift)
    refractory_now = np.empty(n, dtype=np.bool_)
    slow = np.empty(n, dtype=np.bool_)
    in_feedback = np.empty(n, dtype=np.bool_)
    ids = np.empty(n, dtype=np.int64)        # the neurons a flag selects (_indices)
    feedback = np.empty(n)                   # Ia of this step
    log_step = np.empty(n)                   # y = dt d ln(Imem)/dt of this step
    input_now = np.empty(n)                  # Iin of this step
    k_in = 0
    for step in range(first_step, first_step + n_steps):
        k_in = _deliver(step, pending, input_step, input_source, k_in, deliveries, delay, queued, isyn, linear,
                        syn_jump, syn_w_ratio, syn_igain, syn_pulse)
        # the passes below touch every neuron with the same operations (no calls, selects rather
        # than branches) so the compiler can vectorise them; each neuron's arithmetic is the one
        # the module docstring gives, in the same order as a neuron-at-a-time loop
        _decay_and_input(n, isyn, syn_decay, floor, iahp, ahp_decay, refractory_left, refractory_now, imem,
                         inmda_thr, idc, input_now, in_feedback, feedback_from, feedback)
        n_fb = _indices(in_feedback, n, ids)
        for j in range(n_fb):     # the feedback's sigmoid (_log_drift's), where it is not negligible
            i = ids[j]
            feedback[i] = fb_gain / (1.0 + math.exp(-(imem[i] - fb_th) / fb_norm))
        _soma_easy_steps(n, dt, imem, refractory_now, input_now, isyn, iahp, io, itau_mem, tau_mem, gain_ratio,
                         feedback, no_feedback_at_rest, ireset, slow, log_step)
        n_slow = _indices(slow, n, ids)
        for j in range(n_slow):   # the rest: one exp step far below Ig, else sub-steps
            i = ids[j]
            imem[i] = _soma_step(imem[i], log_step[i], dt, tau_mem[i], itau_mem[i], gain_ratio[i], input_now[i],
                                 isyn[GABA_A, i] + iahp[i], fb_gain, fb_th, fb_norm)
        n_spiking, n_out = _noise_and_threshold(step, n, stream, state, noise_A, noise_step, imem, io, ispkthr, ireset,
                                                refractory_now, refractory_left, refractory_steps, iahp, ahp_jump,
                                                spiking, out_step, out_neuron, n_out)
        pending[0] = n_spiking
        for p in range(n_spiking):
            pending[1 + p] = spiking[p]
    return n_out
