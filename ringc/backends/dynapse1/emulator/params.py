"""Per-neuron analog parameters: each core's biases through the board's
coarse/fine table, times frozen device mismatch.

Mismatch (facts 3.5): every current of a neuron, and the tau, gain and weight
currents of each of its four synapse types, is scaled by max(0.1, 1 + cv z),
z ~ N(0, 1), cv the board's `mismatch:` CV of the current's family. The factors
are drawn once for every physical neuron of the board in a fixed order from the
mismatch seed, so a seed *is* a chip: the same neuron has the same factors
whatever is placed on it."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..biases import SYNAPSE_BIASES, bias_current_A
from ..hardware.board import Board, Mismatch
from ..hardware.placement import Placement
from .router import SYN_INDEX

NEURON_CURRENTS = ("itau_mem", "igain_mem", "idc", "iref", "ispkthr", "itau_ahp", "igain_ahp", "iw_ahp", "inmda")
SYNAPSE_CURRENTS = ("itau", "igain", "iw")


@dataclass
class NeuronParams:
    """Arrays over placed neurons (index = placement order); synapse arrays are [4, N] (SYN_INDEX)."""

    dt_s: float
    tau_mem_s: np.ndarray
    gain_ratio: np.ndarray      # Igain / Itau of the soma
    itau_mem: np.ndarray
    idc: np.ndarray
    ispkthr: np.ndarray
    ireset: float
    io: float
    refractory_steps: np.ndarray
    inmda_thr: np.ndarray
    ahp_decay: np.ndarray
    ahp_jump: np.ndarray
    syn_decay: np.ndarray       # exp(-dt / tau_s)
    syn_igain: np.ndarray       # Igain_s
    syn_w_ratio: np.ndarray     # Iw / Itau_s: one CAM match's input relative to the leak
    syn_pulse_over_tau: np.ndarray   # t_pulse / tau_s
    pulse_delay_steps: np.ndarray    # steps from a pulse's arrival to its midpoint, round(t_pulse / (2 dt))
    feedback: tuple[float, float, float]
    synapse_model: str = "full_dpi"


MAX_PULSE_DELAY_STEPS = 100   # a pulse longer than 20 ms (PULSE_PWLK_P at coarse 0-1) acts 10 ms after it starts


def pulse_delay_steps(t_pulse_s: np.ndarray, dt_s: float, synapse_model: str) -> np.ndarray:
    """Steps from a pulse's arrival to its midpoint (kernel.py), at most MAX_PULSE_DELAY_STEPS; 0 for
    the linear synapse, which adds its increment at once (Rockpool's SE1 simulator, DSIM)."""
    if synapse_model == "linear":
        return np.zeros(len(t_pulse_s), dtype=np.int64)
    return np.minimum(np.rint(t_pulse_s / (2 * dt_s)), MAX_PULSE_DELAY_STEPS).astype(np.int64)


def pulse_slots(p: NeuronParams) -> int:
    """The pulse queue's length (kernel.run_segment `queued`): one more than the longest delay."""
    return int(np.max(p.pulse_delay_steps, initial=0)) + 1


def pack(p: NeuronParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(neuron [NEURON_ROWS, n], synapse [SYNAPSE_ROWS, type, n], constants): the step loop's
    parameters as three arrays (kernel.py's row indices) instead of 20 arguments."""
    from . import kernel as k

    rows = {k.TAU_MEM: p.tau_mem_s, k.GAIN_RATIO: p.gain_ratio, k.ITAU_MEM: p.itau_mem, k.IDC: p.idc,
            k.ISPKTHR: p.ispkthr, k.REFRACTORY_STEPS: p.refractory_steps, k.INMDA_THR: p.inmda_thr,
            k.AHP_DECAY: p.ahp_decay, k.AHP_JUMP: p.ahp_jump, k.PULSE_DELAY: p.pulse_delay_steps}
    neuron = np.ascontiguousarray(np.stack([np.asarray(rows[r], dtype=float) for r in range(k.NEURON_ROWS)]))
    # the linear regime's charge during one pulse towards I_inf = Igain Iw / Itau (Rockpool SE1 simulator)
    linear_jump = (1.0 - np.exp(-p.syn_pulse_over_tau)) * p.syn_igain * p.syn_w_ratio
    synapse_rows = {k.DECAY: p.syn_decay, k.JUMP: linear_jump, k.IGAIN: p.syn_igain, k.W_RATIO: p.syn_w_ratio,
                    k.PULSE_OVER_TAU: p.syn_pulse_over_tau}
    synapse = np.ascontiguousarray(np.stack([np.asarray(synapse_rows[r], dtype=float) for r in range(k.SYNAPSE_ROWS)]))
    model = k.LINEAR if p.synapse_model == "linear" else k.FULL_DPI
    constants = np.array([p.ireset, p.io, *p.feedback, model], dtype=float)
    return neuron, synapse, constants


def tile(neuron: np.ndarray, synapse: np.ndarray, copies: int) -> tuple[np.ndarray, np.ndarray]:
    """The packed parameters of `copies` copies of the same neurons, side by side (copy b's neuron i
    at b * n + i), as the step loop takes them."""
    if copies == 1:
        return neuron, synapse
    return np.ascontiguousarray(np.tile(neuron, (1, copies))), np.ascontiguousarray(np.tile(synapse, (1, 1, copies)))


# which Mismatch family (board `mismatch:`) scales each current
FAMILY = {"itau_mem": "membrane", "igain_mem": "membrane", "idc": "dc_input", "iref": "refractory",
          "ispkthr": "spike_threshold", "itau_ahp": "adaptation", "igain_ahp": "adaptation",
          "iw_ahp": "adaptation", "inmda": "nmda_gate",
          "syn_itau": "synapse_tau", "syn_igain": "synapse_gain", "syn_iw": "synapse_weight"}


def mismatch_factors(board: Board, seed: int, mismatch: Mismatch | None = None) -> dict[str, np.ndarray]:
    """name -> factors over the whole board [chip index, core, neuron] (synapse ones [4, chip, core, neuron]).
    The normal draws come in a fixed order whatever the CVs, so a seed is the same chip at every CV."""
    mismatch = board.mismatch if mismatch is None else mismatch
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x51]))
    shape = (len(board.chips), board.cores_per_chip, board.neurons_per_core)
    out = {}
    for name in NEURON_CURRENTS:
        out[name] = np.maximum(0.1, 1.0 + getattr(mismatch, FAMILY[name]) * rng.standard_normal(shape))
    for name in SYNAPSE_CURRENTS:
        cv = getattr(mismatch, FAMILY[f"syn_{name}"])
        out[f"syn_{name}"] = np.maximum(0.1, 1.0 + cv * rng.standard_normal((4, *shape)))
    return out


def neuron_params(placement: Placement, seed: int, mismatch: Mismatch | float | None = None,
                  dt_s: float = 1e-4) -> NeuronParams:
    """The analog parameters of the placement's neurons (placement order) on the chip of mismatch
    seed `seed`; mismatch: the board's (None), another Mismatch, or one CV for every family."""
    biases = {(c["chip"], c["core"]): c["biases"] for c in placement.cores}
    addresses = [(r["chip"], r["core"], r["neuron"]) for r in placement.neurons]
    return params_at(placement.board, addresses, [biases[a[0], a[1]] for a in addresses], seed, mismatch, dt_s)


def params_at(board: Board, addresses: list[tuple[int, int, int]], neuron_biases: list[dict], seed: int,
              mismatch: Mismatch | float | None = None, dt_s: float = 1e-4) -> NeuronParams:
    """The analog parameters of physical neurons `addresses` (chip, core, neuron), neuron i under
    the biases neuron_biases[i], on the chip of mismatch seed `seed`."""
    if isinstance(mismatch, (int, float)):
        mismatch = Mismatch.uniform(float(mismatch))
    lay = board.layout
    factors = mismatch_factors(board, seed, mismatch)
    chip_row = {c.id: i for i, c in enumerate(board.chips)}
    n = len(addresses)
    where = tuple(np.array([[chip_row[chip], core, neuron] for chip, core, neuron in addresses], dtype=np.int64).T) \
        if n else (np.zeros(0, int),) * 3
    groups: dict[int, int] = {}
    group_of = np.array([groups.setdefault(id(b), len(groups)) for b in neuron_biases], dtype=np.int64)
    group_biases = list({id(b): b for b in neuron_biases}.values())

    def per_neuron(bias_name: str) -> np.ndarray:
        """The bias's current for every neuron (computed once per distinct bias set)."""
        return np.array([bias_current_A(board, b, bias_name) for b in group_biases])[group_of] if n else np.zeros(0)

    def mm(name: str) -> np.ndarray:
        return factors[name][where]


    itau = np.maximum(per_neuron("IF_TAU1_N") * mm("itau_mem"), lay.dark_current_A)   # a 0 bias leaves the leakage
    igain = per_neuron("IF_THR_N") * mm("igain_mem")
    iref = per_neuron("IF_RFR_N") * mm("iref")
    t_ref = np.where(iref > 0, lay.on_time_s(lay.refractory_capacitance_F, iref), 0.0)
    ipulse = per_neuron("PULSE_PWLK_P")
    t_pulse = np.where(ipulse > 0, lay.on_time_s(lay.pulse_capacitance_F, ipulse), 0.0)
    itau_ahp = per_neuron("IF_AHTAU_N") * mm("itau_ahp")
    tau_ahp = lay.tau_s(lay.ahp_capacitance_F, itau_ahp)
    iw_ahp = per_neuron("IF_AHW_P") * mm("iw_ahp")
    gain_ahp = per_neuron("IF_AHTHR_N") * mm("igain_ahp") / np.maximum(itau_ahp, 1e-30)
    syn_decay, syn_igain, syn_w_ratio, syn_pulse = (np.zeros((4, n)) for _ in range(4))
    for syn, (tau_name, gain_name) in SYNAPSE_BIASES.items():
        k = SYN_INDEX[syn]
        i_tau = per_neuron(tau_name) * factors["syn_itau"][k][where]
        i_gain = per_neuron(gain_name) * factors["syn_igain"][k][where]
        i_w = per_neuron(board.weight_bias[syn]) * factors["syn_iw"][k][where]
        tau_syn = lay.tau_s(lay.synapse_capacitance_F[syn], i_tau)
        syn_decay[k] = np.exp(-dt_s / tau_syn)
        syn_igain[k] = i_gain
        syn_w_ratio[k] = i_w / np.maximum(i_tau, 1e-30)
        syn_pulse[k] = t_pulse / tau_syn
    return NeuronParams(
        dt_s=dt_s,
        tau_mem_s=lay.tau_s(lay.membrane_capacitance_F, itau),
        gain_ratio=igain / np.maximum(itau, 1e-30), itau_mem=itau,
        idc=per_neuron("IF_DC_P") * mm("idc"),
        ispkthr=lay.spike_threshold_A * mm("ispkthr"),
        ireset=lay.reset_current_A, io=lay.dark_current_A,
        refractory_steps=np.rint(t_ref / dt_s).astype(np.int64),
        inmda_thr=per_neuron("IF_NMDA_N") * mm("inmda"),
        ahp_decay=np.exp(-dt_s / tau_ahp),
        ahp_jump=np.array([(1 - math.exp(-tp / ta)) if ta > 0 else 0.0 for tp, ta in zip(t_pulse, tau_ahp)])
        * gain_ahp * iw_ahp,
        syn_decay=syn_decay, syn_igain=syn_igain, syn_w_ratio=syn_w_ratio,
        syn_pulse_over_tau=syn_pulse, pulse_delay_steps=pulse_delay_steps(t_pulse, dt_s, lay.synapse_model),
        feedback=(lay.feedback_gain_A, lay.feedback_threshold_A, lay.feedback_norm_A),
        synapse_model=lay.synapse_model,
    )
