"""The emulator's analog layer against the DPI equations as published, integrated here
independently (scipy's solve_ivp, adaptive RK45 at tight tolerance, in the linear
variables Imem and Isyn, every pulse a real interval of t_pulse), with currents chosen
in this file: nothing of ringc's bias model or parameter code is used, only the compiled
step loop (`run_segment`) is under test.

Soma (Chicca et al. 2014, Proc. IEEE 102(9); teili's DPI neuron, DSIM):
    tau (1 + Ig/I) dI/dt = (Ig/Itau)(Iin + Ia - Ishunt) - Ig - (1 + (Ishunt - Ia)/Itau) I,
    Ia = fb_gain / (1 + exp(-(I - fb_th)/fb_norm)), tau = C Ut / (kappa Itau);
    Iin = Idc + I_AMPA + I_NMDA / (1 + Inmda_thr / I) - I_GABA_B (>= 0), Ishunt = I_GABA_A;
    spike at Ispkthr, reset to Ireset, held there for t_ref.
Synapse (Bartolozzi & Indiveri 2007, Neural Comput. 19(10); Chicca et al. 2014):
    tau_s (1 + Igs/Is) dIs/dt = (Igs/Itau_s) Iw_in(t) - Igs - Is,
    Iw_in = m Iw during each pulse [t_k, t_k + t_pulse), 0 otherwise; Is >= Io.
Synapses with no input sit at Io (their output transistors' leakage), so they add Io to
the input (AMPA, NMDA), remove it (GABA_B) or shunt with it (GABA_A), as on the chip."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ringc.backends.dynapse1.emulator.kernel import AMPA, GABA_A, GABA_B, NMDA, QUEUE_ROWS, run_segment, seeded_noise
from ringc.backends.dynapse1.emulator.params import NeuronParams, pack, pulse_slots

DT_S = 1e-4
UT, KAPPA, IO = 0.025, 0.705, 5e-13
C_MEM, C_SYN = 3e-12, 25e-12
T_PULSE_S = 1e-5
ITAU_MEM = C_MEM * UT / (KAPPA * 0.020)          # tau_mem 20 ms
IGAIN_MEM = 4 * ITAU_MEM
ISPKTHR, IRESET = 1e-9, 5e-13
FEEDBACK = (1e-10, 8e-10, 5e-11)                 # gain, threshold, norm (A)
T_REF_S = 2e-3


def soma_only_rheobase_A() -> float:
    """Largest input at which the noise-free soma has a rest point below Ispkthr (dI/dt = 0),
    from the soma equation above, on a fine grid."""
    imem = np.linspace(IO, ISPKTHR, 200001)
    ia = FEEDBACK[0] / (1 + np.exp(-(imem - FEEDBACK[1]) / FEEDBACK[2]))
    iin = ((IGAIN_MEM + imem) * (ITAU_MEM + IO - ia) - IGAIN_MEM * IO) / IGAIN_MEM    # GABA_A shunt at Io
    return float(iin.max())


def params(idc_A: float, syn: int = AMPA, tau_syn_s: float = 0.01, igain_syn_A: float = 1e-11,
           iw_A: float = 0.0, inmda_thr_A: float = 0.0, pulse_s: float = T_PULSE_S) -> NeuronParams:
    """One neuron's parameters, built from this file's currents (no ringc bias code)."""
    itau_syn = C_SYN * UT / (KAPPA * tau_syn_s)
    syn_decay = np.full((4, 1), math.exp(-DT_S / 0.01))
    syn_decay[syn] = math.exp(-DT_S / tau_syn_s)
    igain = np.full((4, 1), 1e-11)
    igain[syn] = igain_syn_A
    w_ratio = np.zeros((4, 1))
    w_ratio[syn] = iw_A / itau_syn
    pulse = np.full((4, 1), pulse_s / 0.01)
    pulse[syn] = pulse_s / tau_syn_s
    one = lambda v: np.array([v], dtype=float)   # noqa: E731
    return NeuronParams(
        dt_s=DT_S, tau_mem_s=one(C_MEM * UT / (KAPPA * ITAU_MEM)), gain_ratio=one(IGAIN_MEM / ITAU_MEM),
        itau_mem=one(ITAU_MEM), idc=one(idc_A), ispkthr=one(ISPKTHR), ireset=IRESET, io=IO,
        refractory_steps=np.array([int(round(T_REF_S / DT_S))]), inmda_thr=one(inmda_thr_A),
        ahp_decay=one(1.0), ahp_jump=one(0.0), syn_decay=syn_decay, syn_igain=igain,
        syn_w_ratio=w_ratio, syn_pulse_over_tau=pulse, pulse_delay_steps=np.array([int(round(pulse_s / (2 * DT_S)))]),
        feedback=FEEDBACK)


def emulate(p: NeuronParams, duration_s: float, pulse_steps=(), syn: int = AMPA, multiplicity: int = 1,
            sample_every: int = 1):
    """Spike times (s) and the trace of synapse `syn` sampled at the end of every `sample_every`-th
    step (steps sample_every - 1, 2 sample_every - 1, ...)."""
    n_steps = int(round(duration_s / DT_S))
    soma = np.array([[IO], [0.0]])
    isyn = np.full((4, 1), IO)
    queued = np.zeros((pulse_slots(p), QUEUE_ROWS, 1))
    counters = np.zeros((2, 2), dtype=np.int64)
    neuron, synapse, constants = pack(p)
    indptr = np.array([0, 0, 1], dtype=np.int64)       # source 0: the neuron (no edges); source 1: the input
    deliveries = (indptr, np.zeros(1, dtype=np.int64), np.full(1, syn, dtype=np.int64),
                  np.full(1, multiplicity, dtype=np.int64))
    in_step = np.asarray(pulse_steps, dtype=np.int64)
    outputs = (np.zeros(200_000, dtype=np.int64), np.zeros(200_000, dtype=np.int64))
    trace = np.zeros(n_steps // sample_every)
    n_out = 0
    for k, start in enumerate(range(0, n_steps - sample_every + 1, sample_every)):
        a, b = np.searchsorted(in_step, [start, start + sample_every])
        n_out = run_segment(sample_every, start, DT_S, seeded_noise([0], 1), 0.0, soma, isyn, queued, counters, neuron,
                            synapse, constants, deliveries, (in_step[a:b], np.ones(b - a, dtype=np.int64)), outputs,
                            n_out)
        trace[k] = isyn[syn, 0]
    return outputs[0][:n_out] * DT_S, trace


def reference(p: NeuronParams, duration_s: float, pulse_times_s, syn: int, tau_syn_s: float, iw_A: float,
              multiplicity: int = 1, sample_dt_s: float = DT_S, pulse_s: float = T_PULSE_S):
    """Spike times and the synapse trace (sampled at (k + 1) dt) of the ODEs in the module docstring;
    overlapping pulses add their weight currents."""
    igs = float(p.syn_igain[syn, 0])
    itau_s = C_SYN * UT / (KAPPA * tau_syn_s)
    tau_mem = C_MEM * UT / (KAPPA * ITAU_MEM)
    thr = float(p.inmda_thr[0])
    idc = float(p.idc[0])
    pulse_times_s = np.asarray(pulse_times_s, dtype=float)

    def rhs(_t, y, on, refractory):
        imem, isyn = max(y[0], IO), max(y[1], IO)
        w_in = on * multiplicity * iw_A
        d_syn = ((igs / itau_s) * w_in - igs - isyn) / (tau_syn_s * (1 + igs / isyn))
        if y[1] <= IO and d_syn < 0:
            d_syn = 0.0
        if refractory:
            return [0.0, d_syn]
        syn_now = {AMPA: IO, NMDA: IO, GABA_A: IO, GABA_B: IO}
        syn_now[syn] = isyn
        nmda = syn_now[NMDA] / (1 + thr / imem) if thr > 0 else syn_now[NMDA]
        iin = max(0.0, idc + syn_now[AMPA] + nmda - syn_now[GABA_B])
        ishunt = syn_now[GABA_A]
        ia = FEEDBACK[0] / (1 + math.exp(-(imem - FEEDBACK[1]) / FEEDBACK[2]))
        d_mem = ((IGAIN_MEM / ITAU_MEM) * (iin + ia - ishunt) - IGAIN_MEM
                 - (1 + (ishunt - ia) / ITAU_MEM) * imem) / (tau_mem * (1 + IGAIN_MEM / imem))
        if y[0] <= IO and d_mem < 0:
            d_mem = 0.0
        return [d_mem, d_syn]

    crossing = lambda _t, y, *_: y[0] - ISPKTHR   # noqa: E731
    crossing.terminal, crossing.direction = True, 1
    edges = sorted({0.0, duration_s, *pulse_times_s, *(pulse_times_s + pulse_s)})
    edges = [e for e in edges if e <= duration_s]
    samples = (np.arange(int(round(duration_s / sample_dt_s))) + 1) * sample_dt_s
    trace = np.zeros(len(samples))
    spikes, y, refractory_until = [], [IO, IO], -1.0
    for a, b in zip(edges[:-1], edges[1:]):
        on = int(np.sum((pulse_times_s <= a) & (a < pulse_times_s + pulse_s)))    # pulses active
        t = a
        while t < b:
            refractory = t < refractory_until
            stop = min(b, refractory_until) if refractory else b
            sol = solve_ivp(rhs, (t, stop), y, args=(on, refractory), events=None if refractory else crossing,
                            rtol=1e-9, atol=1e-18, max_step=pulse_s / 4 if on else 1e-3, dense_output=True)
            end = sol.t[-1]
            inside = (samples > t) & (samples <= end)
            if inside.any():
                trace[inside] = sol.sol(samples[inside])[1]
            y = [float(sol.y[0, -1]), float(sol.y[1, -1])]
            if not refractory and sol.status == 1:
                spikes.append(end)
                refractory_until = end + T_REF_S
                y[0] = IRESET
            t = end
    return np.array(spikes), trace


SAMPLE_EVERY = 10       # the traces of the Poisson tests are compared every 1 ms


def poisson_steps(rate_hz: float, duration_s: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.flatnonzero(rng.random(int(round(duration_s / DT_S))) < rate_hz * DT_S)


# (synapse, tau_s, its gain current, weight current, Poisson rate, bounds of the regime's
# mean Isyn/Igain, Idc in rheobases). The soma's rheobase is about 140 pA (Ispkthr Itau/Igain),
# so each synapse carries about 100 pA: the regime is set by Igain.
REGIMES = {
    "Isyn/Igain~0.1 (GABA_B)": (GABA_B, 0.1, 1e-9, 1.2e-8, 100.0, (0.03, 0.3), 2.5),
    "Isyn/Igain~1 (AMPA)": (AMPA, 0.02, 1e-10, 4.4e-8, 200.0, (0.3, 3.0), 0.6),
    "Isyn/Igain~10 (AMPA)": (AMPA, 0.02, 1e-11, 2.4e-7, 200.0, (3.0, 30.0), 0.6),
    "Isyn/Igain~1 (NMDA, gated)": (NMDA, 0.1, 1e-10, 1.8e-8, 100.0, (0.3, 3.0), 0.6),
}


@pytest.mark.long
@pytest.mark.parametrize("regime", list(REGIMES))
def test_neuron_and_synapse_under_poisson_input_match_the_dpi_odes_within_3_percent(regime):
    syn, tau_syn, igain, iw, rate, (low, high), drive = REGIMES[regime]
    p = params(drive * soma_only_rheobase_A(), syn, tau_syn, igain, iw, inmda_thr_A=1e-11 if syn == NMDA else 0.0)
    duration = 2.0
    steps = poisson_steps(rate, duration, seed=3)
    spikes, trace = emulate(p, duration, steps, syn, sample_every=SAMPLE_EVERY)
    ref_spikes, ref_trace = reference(p, duration, steps * DT_S, syn, tau_syn, iw, sample_dt_s=SAMPLE_EVERY * DT_S)
    settled = slice(int(0.3 / (SAMPLE_EVERY * DT_S)), None)
    ratio = ref_trace[settled].mean() / igain
    assert low <= ratio <= high, f"the test's input is not in its regime: mean Isyn/Igain {ratio:.3g}"
    assert len(ref_spikes) >= 20, "the reference neuron must fire for its rate to be compared"
    assert len(spikes) == pytest.approx(len(ref_spikes), rel=0.03)
    assert trace[settled].mean() == pytest.approx(ref_trace[settled].mean(), rel=0.03)
    # sample by sample, where the trace is above a tenth of its mean (its tail after a gap is tiny)
    big = ref_trace[settled] > 0.1 * ref_trace[settled].mean()
    error = np.abs(trace[settled] - ref_trace[settled])[big] / ref_trace[settled][big]
    assert np.percentile(error, 95) <= 0.03


# 1 ms pulses, as the paper group's ring core runs (PULSE_PWLK_P (2,106)): a weight current below
# Itau charges the synapse only where pulses overlap; above it, every pulse does.
LONG_PULSES = {"m Iw/Itau 0.5, 4 kHz (GABA_B)": (GABA_B, 0.009, 1e-10, 0.5, 4000.0, 2.5),
               "m Iw/Itau 16, 150 Hz (NMDA)": (NMDA, 0.018, 1e-10, 16.0, 150.0, 0.6)}


@pytest.mark.long
@pytest.mark.parametrize("case", list(LONG_PULSES))
def test_long_overlapping_pulses_match_the_dpi_odes_within_3_percent(case):
    syn, tau_syn, igain, w, rate, drive = LONG_PULSES[case]
    iw = w * C_SYN * UT / (KAPPA * tau_syn)
    p = params(drive * soma_only_rheobase_A(), syn, tau_syn, igain, iw, pulse_s=1e-3)
    steps = poisson_steps(rate, 2.0, seed=5)
    spikes, trace = emulate(p, 2.0, steps, syn, sample_every=SAMPLE_EVERY)
    ref_spikes, ref_trace = reference(p, 2.0, steps * DT_S, syn, tau_syn, iw, pulse_s=1e-3,
                                      sample_dt_s=SAMPLE_EVERY * DT_S)
    settled = slice(int(0.3 / (SAMPLE_EVERY * DT_S)), None)
    assert ref_trace[settled].mean() > 3 * IO, "the synapse must charge for the comparison to mean anything"
    assert trace[settled].mean() == pytest.approx(ref_trace[settled].mean(), rel=0.03)
    assert len(ref_spikes) >= 20
    assert len(spikes) == pytest.approx(len(ref_spikes), rel=0.03)


@pytest.mark.parametrize("pulses_per_train", [1, 8])
def test_a_pulse_far_below_igain_adds_only_about_isyn_over_isyn_plus_igain_of_the_linear_increment(pulses_per_train):
    """The DPI's defining non-linearity: at Isyn << Igain one pulse multiplies Isyn by about
    exp((m Iw/Itau - 1) t_pulse/tau), far less than the linear regime's Igain m Iw t_pulse / (Itau tau)."""
    tau, igain, iw = 0.01, 1e-10, 1e-9
    p = params(0.0, AMPA, tau, igain, iw)
    steps = np.arange(10, 10 + pulses_per_train)
    _, trace = emulate(p, 0.01, steps)
    _, ref = reference(p, 0.01, steps * DT_S, AMPA, tau, iw)
    after = steps[-1]
    assert trace[after] == pytest.approx(ref[after], rel=0.01)
    itau = C_SYN * UT / (KAPPA * tau)
    linear_increment = pulses_per_train * igain * iw / itau * T_PULSE_S / tau
    assert ref[after] - IO < 0.2 * linear_increment


@pytest.mark.long
@pytest.mark.parametrize("drive_rheobases", [0.8, 1.05, 1.2, 1.5, 2.5, 5.0, 20.0])
def test_soma_f_i_curve_matches_the_dpi_ode_within_3_percent(drive_rheobases):
    """From below threshold (0 Hz) through the bump's range to near saturation."""
    p = params(drive_rheobases * soma_only_rheobase_A())
    duration, settle = 2.2, 0.2
    spikes, _ = emulate(p, duration, sample_every=100)
    ref_spikes, _ = reference(p, duration, [], AMPA, 0.01, 0.0, sample_dt_s=0.1)
    rate = np.sum(spikes >= settle) / (duration - settle)
    expected = np.sum(ref_spikes >= settle) / (duration - settle)
    if drive_rheobases < 1:
        assert rate == expected == 0
    else:
        assert expected > 5
        assert rate == pytest.approx(expected, rel=0.03)


def test_the_linear_synapse_adds_rockpools_increment_per_pulse():
    """layout.synapse_model: linear (the DPI's I >> Igain limit, Rockpool's SE1 simulator): each pulse
    adds (1 - exp(-t_pulse/tau)) Igain Iw / Itau at once, then the current decays by exp(-dt/tau)."""
    import dataclasses

    tau, igain, iw = 0.01, 1e-11, 1e-9
    itau = C_SYN * UT / (KAPPA * tau)
    jump = (1 - math.exp(-T_PULSE_S / tau)) * igain * iw / itau
    p = params(0.0, AMPA, tau, igain, iw)
    p = dataclasses.replace(p, synapse_model="linear", pulse_delay_steps=np.zeros(1, dtype=np.int64))
    _, trace = emulate(p, 0.005, [10, 20, 21])
    decay = math.exp(-DT_S / tau)
    assert trace[10] == pytest.approx((trace[9] + jump) * decay, rel=1e-9)
    assert trace[21] == pytest.approx(((trace[19] * decay + jump) * decay + jump) * decay, rel=1e-9)
