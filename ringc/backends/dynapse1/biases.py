"""Biases <-> currents, and the biases that realise a spec's LIF ring on a core.

The DPI neuron in current mode, well above threshold, is a first-order low-pass
tau_mem dImem/dt = -Imem + (Igain/Itau) Iin, tau_mem = C Ut / (kappa Itau)
(facts 3.2-3.4). With v = Imem / Ispkthr this is the spec's LIF
tau_m dv/dt = -v + drive + I_syn in threshold units, so ringc asks for:
- IF_TAU1_N = Itau_mem giving tau_m; IF_THR_N = gain_ratio * Itau_mem;
- IF_DC_P   = drive_units * Ispkthr / gain_ratio (drive above reset, in threshold units);
- IF_RFR_N  = Von C_ref / refractory;  PULSE_PWLK_P = Von C_pulse / pulse_width;
- per synapse type: NPDPI*_TAU = Itau giving tau_syn, NPDPI*_THR = gain * Itau,
  PS_WEIGHT_* so that one pulse adds u threshold units, u = spike_scale x unit_weight
  (the Brian2 weight per spike of one CAM entry's share of the kernel):
  dI = (1 - exp(-t_pulse / tau_s)) Igain_s Iw / Itau_s, u = (Igain/Itau)_mem dI / Ispkthr.
Each current is then rounded to the (coarse, fine) pair of the board's table with
the finest step (the smallest coarse range that holds it). The emulator reads
the biases back through the same table, so the rounding is part of what it runs."""
from __future__ import annotations

import math

from .board import Board

SYNAPSE_BIASES = {  # type -> (tau bias, gain bias)
    "AMPA": ("NPDPIE_TAU_F_P", "NPDPIE_THR_F_P"),
    "NMDA": ("NPDPIE_TAU_S_P", "NPDPIE_THR_S_P"),
    "GABA_A": ("NPDPII_TAU_F_P", "NPDPII_THR_F_P"),
    "GABA_B": ("NPDPII_TAU_S_P", "NPDPII_THR_S_P"),
}


def current_to_bias(board: Board, current_A: float) -> tuple[int, int]:
    """(coarse, fine) closest to current_A, from the smallest coarse range that holds it."""
    if current_A <= 0:
        return 0, 0
    top = board.fine_steps - 1
    for coarse, i_max in enumerate(board.coarse_max_current_A):
        if current_A <= i_max or coarse == len(board.coarse_max_current_A) - 1:
            fine = int(min(top, max(1, round(current_A / i_max * top))))
            return coarse, fine
    raise AssertionError("unreachable")


def bias_current_A(board: Board, biases: dict, name: str) -> float:
    coarse, fine = biases[name]
    return board.coarse_fine_to_current_A(coarse, fine)


def derive_biases(board: Board, *, tau_m_s: float, tau_syn_s: float, refractory_s: float, drive_units: float,
                  weight_units: dict[str, float]) -> dict[str, tuple[int, int]]:
    """The biases that realise a LIF ring's role on one core (see the module docstring).
    weight_units: per synapse type in use, one pulse's weight in threshold units."""
    lay = board.layout
    itau_mem = lay.tau_current_A(lay.membrane_capacitance_F, tau_m_s)
    out = {
        "IF_TAU1_N": current_to_bias(board, itau_mem),
        "IF_THR_N": current_to_bias(board, lay.membrane_gain_ratio * itau_mem),
        "IF_DC_P": current_to_bias(board, max(drive_units, 0.0) * lay.spike_threshold_A / lay.membrane_gain_ratio),
        "PULSE_PWLK_P": current_to_bias(board, lay.on_voltage_V * lay.pulse_capacitance_F / lay.pulse_width_s),
    }
    if refractory_s > 0:
        out["IF_RFR_N"] = current_to_bias(board, lay.on_voltage_V * lay.refractory_capacitance_F / refractory_s)
    for syn, (tau_name, gain_name) in SYNAPSE_BIASES.items():
        itau = lay.tau_current_A(lay.synapse_capacitance_F[syn], tau_syn_s)
        out[tau_name] = current_to_bias(board, itau)
        out[gain_name] = current_to_bias(board, lay.synapse_gain_ratio * itau)
        weight = 0.0
        if syn in weight_units:
            jump_A = weight_units[syn] * lay.spike_threshold_A / lay.membrane_gain_ratio
            pulse_fraction = 1.0 - math.exp(-lay.pulse_width_s / tau_syn_s)
            weight = jump_A / (pulse_fraction * lay.synapse_gain_ratio)
        out[board.weight_bias[syn]] = current_to_bias(board, weight)
    return out
