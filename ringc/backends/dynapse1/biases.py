"""Biases <-> currents, and the biases that realise a spec's LIF ring on a core.

The soma is the standard DPI (Chicca et al. 2014; emulator/kernel.py). Without
feedback, in its linear regime (Imem >> Igain), it is a first-order low-pass
tau_mem dImem/dt = -Imem + (Igain/Itau) Iin - Igain, tau_mem = C Ut / (kappa Itau)
(facts 3.1-3.4), which is the spec's LIF tau_m dv/dt = -v + drive + I_syn with
the input measured in units of the neuron's *rheobase* I_rh: the smallest
constant Iin at which no steady state below Ispkthr is left, so the neuron fires
(`rheobase_input_A`: the -Igain term and the positive feedback both move it, the
feedback by about a factor 2 with the bundled layout). ringc asks for:
- IF_TAU1_N = Itau_mem giving tau_m; IF_THR_N = gain_ratio * Itau_mem;
- IF_DC_P   = drive_units * I_rh (drive above reset, in threshold units);
- IF_RFR_N  = Von C_ref / refractory;  PULSE_PWLK_P = Von C_pulse / pulse_width;
- per synapse type: NPDPI*_TAU = Itau giving tau_syn; NPDPI*_THR (Igain) and PS_WEIGHT_*
  (Iw) so that one pulse adds u threshold units of input, u = spike_scale x unit_weight
  (the Brian2 weight per spike of one CAM entry's share of the kernel):
  dI = (1 - exp(-t_pulse / tau_s)) Igain_s Iw / Itau_s = u I_rh. That is the DPI's
  increment in its linear regime, Isyn >> Igain; below Igain the full DPI adds only
  about Isyn / Igain of it (emulator/kernel.py). So Igain is made as small as the
  largest weight current allows (at least Io), and Iw carries the weight; a type with
  no weight keeps Igain = synapse_gain_ratio x Itau.
Each current is rounded to the (coarse, fine) pair of the board's table with the
finest step (the smallest coarse range that holds it), through the bias's factor
(circuit current = table current x `bias_factors[name]`, the board file). The emulator reads the
biases back through the same table, so the rounding is part of what it runs; I_rh
is computed from the rounded Itau and Igain."""
from __future__ import annotations

import math

import numpy as np

from .hardware.board import Board

SYNAPSE_BIASES = {  # type -> (tau bias, gain bias)
    "AMPA": ("NPDPIE_TAU_F_P", "NPDPIE_THR_F_P"),
    "NMDA": ("NPDPIE_TAU_S_P", "NPDPIE_THR_S_P"),
    "GABA_A": ("NPDPII_TAU_F_P", "NPDPII_THR_F_P"),
    "GABA_B": ("NPDPII_TAU_S_P", "NPDPII_THR_S_P"),
}


def current_to_bias(board: Board, name: str, current_A: float) -> tuple[int, int]:
    """(coarse, fine) closest to current_A for bias `name`, from the smallest coarse range that holds it."""
    if current_A <= 0:
        return 0, 0
    table_A = current_A / board.bias_factor(name)
    top = board.fine_steps - 1
    for coarse, i_max in enumerate(board.coarse_max_current_A):
        if table_A <= i_max or coarse == len(board.coarse_max_current_A) - 1:
            fine = int(min(top, max(1, round(table_A / i_max * top))))
            return coarse, fine
    raise AssertionError("unreachable")


def bias_current_A(board: Board, biases: dict, name: str) -> float:
    coarse, fine = biases[name]
    return board.coarse_fine_to_current_A(coarse, fine) * board.bias_factor(name)


def feedback_A(layout, imem_A):
    """The soma's positive feedback Ia = gain / (1 + exp(-(Imem - th) / norm)) (teili, DSIM)."""
    return layout.feedback_gain_A / (1.0 + np.exp(-(np.asarray(imem_A) - layout.feedback_threshold_A)
                                                  / layout.feedback_norm_A))


def rheobase_input_A(layout, itau_A: float, igain_A: float, spike_threshold_A: float | None = None) -> float:
    """Smallest constant input current at which the DPI soma fires.

    At rest the soma's drift is zero where Iin = (Igain + Imem)(Itau - Ia(Imem)) / Igain;
    the neuron fires once Iin exceeds the largest such value below Ispkthr (found on a
    fine grid of Imem between Io and Ispkthr)."""
    top = layout.spike_threshold_A if spike_threshold_A is None else spike_threshold_A
    imem = np.linspace(layout.dark_current_A, top, 20001)
    balance = (igain_A + imem) * (itau_A - feedback_A(layout, imem)) / igain_A
    return float(balance.max())


def derive_biases(board: Board, *, tau_m_s: float, tau_syn_s: float | dict[str, float], refractory_s: float,
                  drive_units: float, weight_units: dict[str, float]) -> dict[str, tuple[int, int]]:
    """The biases that realise a LIF ring's role on one core (see the module docstring).
    tau_syn_s: one time constant, or one per synapse type; weight_units: per synapse type in
    use, one pulse's weight in threshold units."""
    taus = tau_syn_s if isinstance(tau_syn_s, dict) else dict.fromkeys(SYNAPSE_BIASES, tau_syn_s)
    lay = board.layout
    itau_mem = lay.tau_current_A(lay.membrane_capacitance_F, tau_m_s)
    out = {
        "IF_TAU1_N": current_to_bias(board, "IF_TAU1_N", itau_mem),
        "IF_THR_N": current_to_bias(board, "IF_THR_N", lay.membrane_gain_ratio * itau_mem),
        "PULSE_PWLK_P": current_to_bias(board, "PULSE_PWLK_P",
                                        lay.on_voltage_V * lay.pulse_capacitance_F / lay.pulse_width_s),
    }
    unit_A = rheobase_input_A(lay, bias_current_A(board, out, "IF_TAU1_N"), bias_current_A(board, out, "IF_THR_N"))
    out["IF_DC_P"] = current_to_bias(board, "IF_DC_P", max(drive_units, 0.0) * unit_A)
    if refractory_s > 0:
        out["IF_RFR_N"] = current_to_bias(board, "IF_RFR_N",
                                          lay.on_voltage_V * lay.refractory_capacitance_F / refractory_s)
    for syn, (tau_name, gain_name) in SYNAPSE_BIASES.items():
        itau = lay.tau_current_A(lay.synapse_capacitance_F[syn], taus[syn])
        pulse_fraction = 1.0 - math.exp(-lay.pulse_width_s / taus[syn])
        igain = lay.synapse_gain_ratio * itau
        weight = 0.0
        if weight_units.get(syn, 0.0) > 0:
            jump_A = weight_units[syn] * unit_A
            weight_max_A = board.coarse_max_current_A[-1] * board.bias_factor(board.weight_bias[syn])
            igain = max(lay.dark_current_A, jump_A * itau / (pulse_fraction * weight_max_A))
            weight = jump_A * itau / (pulse_fraction * igain)
        out[tau_name] = current_to_bias(board, tau_name, itau)
        out[gain_name] = current_to_bias(board, gain_name, igain)
        out[board.weight_bias[syn]] = current_to_bias(board, board.weight_bias[syn], weight)
    return out
