"""The emulator's analog layer against the standard DPI equations integrated
independently (scipy's solve_ivp, adaptive RK45 at tight tolerance, in the
linear variable Imem rather than the emulator's log-space step).

Soma (Chicca et al. 2014; teili, DSIM, Rockpool SE1):
    tau (1 + Ig/I) dI/dt = (Ig/Itau)(Iin + Ia) - Ig - (1 - Ia/Itau) I,
    Ia = gain / (1 + exp(-(I - th)/norm)); spike at Ispkthr, reset, refractory.
Synapse (DPI in its linear regime): tau dI/dt = -I + I_inf during each pulse, -I after."""
from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import RING40_SPEC
from scipy.integrate import solve_ivp

from ringc.backends.dynapse1 import Placement, compile_placement, load_board
from ringc.backends.dynapse1.biases import rheobase_input_A
from ringc.emulator.chip import new_state
from ringc.emulator.kernel import AMPA, IDC, run_segment, seeded_noise
from ringc.emulator.params import neuron_params, pack
from ringc.spec import load_spec

BOARD = load_board()
NOISE_FREE = BOARD.model_copy(update={"layout": BOARD.layout.model_copy(update={"membrane_noise_A": 0.0})})
DT_S = 1e-4


@pytest.fixture(scope="module")
def one_neuron():
    """The analog parameters of the paper ring's first neuron, no mismatch."""
    placement = compile_placement(load_spec(RING40_SPEC), BOARD).placement
    p = neuron_params(Placement(placement.document, NOISE_FREE), seed=0, cv=0.0, dt_s=DT_S)
    return p


def emulate(p, idc_A: float, duration_s: float, inputs=(), syn_trace=False):
    """Run neuron 0 alone (no recurrent edges); inputs: steps at which source 1 sends a pulse
    into neuron 0's AMPA synapse with multiplicity 1. Returns spike steps (and the AMPA trace)."""
    n_steps = int(round(duration_s / DT_S))
    soma, isyn, counters = new_state(1, p.io)
    neuron, synapse, constants = pack(p)
    neuron, synapse = np.ascontiguousarray(neuron[:, :1]), np.ascontiguousarray(synapse[..., :1])
    neuron[IDC, 0] = idc_A
    indptr = np.array([0, 0, 1], dtype=np.int64)          # source 0: the neuron (no edges); source 1: input
    deliveries = (indptr, np.zeros(1, dtype=np.int64), np.full(1, AMPA, dtype=np.int64), np.ones(1, dtype=np.int64))
    in_step = np.asarray(inputs, dtype=np.int64)
    inputs = (in_step, np.ones(len(in_step), dtype=np.int64))
    outputs = (np.zeros(100_000, dtype=np.int64), np.zeros(100_000, dtype=np.int64))
    args = (soma, isyn, counters, neuron, synapse, constants, deliveries, inputs, outputs, 0)
    if not syn_trace:
        n = run_segment(n_steps, 0, DT_S, seeded_noise([0], 1), 0.0, *args)
        return outputs[0][:n]
    trace = np.zeros(n_steps)
    for step in range(n_steps):
        run_segment(1, step, DT_S, seeded_noise([0], 1), 0.0, *args)
        trace[step] = isyn[AMPA, 0]
    return trace


def reference_rate_hz(p, idc_A: float, duration_s: float, settle_s: float) -> float:
    """Spikes per second of the soma ODE (solve_ivp), reset and refractory as on the chip."""
    itau, ig, tau = p.itau_mem[0], p.gain_ratio[0] * p.itau_mem[0], p.tau_mem_s[0]
    gain, th, norm = p.feedback
    t_ref = p.refractory_steps[0] * DT_S

    def rhs(_t, y):
        i = max(y[0], p.io)
        ia = gain / (1.0 + math.exp(-(i - th) / norm))
        drift = (ig / itau) * (idc_A + ia) - ig - (1.0 - ia / itau) * i
        return [drift * i / (tau * (i + ig))]

    crossing = lambda _t, y: y[0] - p.ispkthr[0]   # noqa: E731
    crossing.terminal, crossing.direction = True, 1
    t, y, spikes = 0.0, p.io, []
    while t < duration_s:
        sol = solve_ivp(rhs, (t, duration_s), [y], events=crossing, rtol=1e-9, atol=1e-16, max_step=1e-3)
        if sol.status != 1:
            break
        spikes.append(sol.t_events[0][0])
        t, y = sol.t_events[0][0] + t_ref, p.ireset
    spikes = np.array(spikes)
    return float(np.sum(spikes >= settle_s) / (duration_s - settle_s))


def test_rheobase_divides_silence_from_firing(one_neuron):
    p = one_neuron
    rheobase = rheobase_input_A(NOISE_FREE.layout, p.itau_mem[0], p.gain_ratio[0] * p.itau_mem[0], p.ispkthr[0])
    assert len(emulate(p, 0.97 * rheobase, 2.0)) == 0
    assert len(emulate(p, 1.03 * rheobase, 2.0)) > 5


@pytest.mark.parametrize("drive_units", [0.8, 1.05, 1.2, 1.5, 2.5, 5.0, 20.0])
def test_f_i_curve_matches_the_dpi_ode_within_3_percent(one_neuron, drive_units):
    """From below threshold (0 Hz) through the bump's range (2.5) to near saturation."""
    p = one_neuron
    rheobase = rheobase_input_A(NOISE_FREE.layout, p.itau_mem[0], p.gain_ratio[0] * p.itau_mem[0], p.ispkthr[0])
    idc = drive_units * rheobase
    settle_s, duration_s = 0.2, 2.2
    spikes = emulate(p, idc, duration_s) * DT_S
    rate = np.sum(spikes >= settle_s) / (duration_s - settle_s)
    expected = reference_rate_hz(p, idc, duration_s, settle_s)
    if drive_units < 1:
        assert rate == expected == 0
    else:
        assert expected > 5
        assert rate == pytest.approx(expected, rel=0.03)


def test_synapse_response_to_a_pulse_train_matches_the_dpi_ode_within_3_percent(one_neuron):
    p = one_neuron
    lay = NOISE_FREE.layout
    tau = -DT_S / math.log(p.syn_decay[AMPA, 0])
    t_pulse = lay.pulse_width_s
    i_inf = p.syn_jump[AMPA, 0] / (1.0 - math.exp(-t_pulse / tau))   # the DPI's charging target
    steps = np.array([50, 150, 200, 230, 250, 600, 610, 620, 630, 640])   # 5 ms .. 64 ms, bursts and gaps
    trace = emulate(p, 0.0, 0.1, inputs=steps, syn_trace=True)

    def rhs(t, y):
        on = np.any((t >= steps * DT_S) & (t < steps * DT_S + t_pulse))
        return [(-y[0] + (i_inf if on else 0.0)) / tau]

    edges = np.unique(np.concatenate([[0.0, 0.1], steps * DT_S, steps * DT_S + t_pulse]))
    sample_t = (np.arange(len(trace)) + 1) * DT_S
    reference = np.zeros(len(trace))
    y = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(rhs, (a, b), [y], rtol=1e-10, atol=1e-20, dense_output=True, max_step=t_pulse / 4)
        inside = (sample_t > a) & (sample_t <= b)
        if inside.any():
            reference[inside] = sol.sol(sample_t[inside])[0]
        y = sol.y[0, -1]
    after_first = sample_t > steps[0] * DT_S + DT_S
    assert np.max(np.abs(trace - reference)[after_first]) <= 0.03 * np.max(reference)
    assert np.all(np.abs(trace - reference)[after_first] <= 0.03 * reference[after_first] + 1e-15)
