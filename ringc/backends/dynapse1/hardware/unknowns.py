"""The board file's numbers that no source measures on silicon, each named, with a plausible
range and the reason for it.

A board file (targets/dynapse1.yaml) mixes chip facts (table sizes, the coarse current table,
capacitances from the layout) with numbers the emulator needs and nobody has published for a
DYNAP-SE1: how much current a bias generator's setting gives in each circuit (the bias factors),
how much the devices of one kind differ (mismatch CVs) and the analog noise. Each of those is an
`Unknown` here. Several board fields may move together as one unknown (the eight synapse TAU and
THR factors: the board's own assumption is that they share one factor), so a fit never has more
parameters than the assumptions it questions.

Status of an unknown on a board: `fitted` when the board file's `fitted:` section holds it (what
`ringc fit-board` writes, with its uncertainty and the measurement it came from), else the
status below: `sourced` (a published value for this chip) or `assumed` (a guess, or the smallest
assumption that makes a qualitative statement of a source hold: targets/dynapse1.yaml says which).
None is `sourced` today: the one published factor (Rockpool's IF_TAU1_N 1e-4) is called "neither
experimental nor theoretical" by Rockpool itself.

The functions below take `board`, a hardware.board.Board, without importing it: board.py
imports this module (its `fitted:` names are these), and they read only its fields."""
from __future__ import annotations

from dataclasses import dataclass

MISMATCH_FAMILIES = ("membrane", "dc_input", "refractory", "spike_threshold", "adaptation", "nmda_gate",
                     "synapse_tau", "synapse_gain", "synapse_weight")


@dataclass(frozen=True)
class Unknown:
    name: str
    fields: tuple[str, ...]          # board paths it sets, e.g. "bias_factors.IF_TAU1_N", "mismatch.dc_input"
    low: float
    high: float
    status: str                      # "sourced" or "assumed" (a board's `fitted:` section makes it "fitted")
    reason: str                      # why this range, and where today's value comes from


_SYNAPSE_TAU_THR = tuple(f"bias_factors.NPDPI{p}_{k}_{s}_P" for p in "EI" for k in ("TAU", "THR") for s in "FS")

UNKNOWNS: tuple[Unknown, ...] = (
    Unknown("membrane_noise_A", ("layout.membrane_noise_A",), 0.0, 5e-10, "assumed",
            "analog noise on Imem: no datasheet figure; 0 (noiseless) to half the spike threshold current "
            "(1 nA), beyond which no neuron has an onset left (README: 3e-10 already hides it)"),
    Unknown("leak_factor", ("bias_factors.IF_TAU1_N", "bias_factors.IF_TAU2_N", "bias_factors.IF_AHTAU_N"),
            2e-5, 5e-4, "assumed",
            "Rockpool SE1's IF_TAU1_N factor 1e-4 ('neither experimental nor theoretical'); the INI how-to's "
            "~40 ms at a medium leak bias holds within 0.2-5x of it"),
    Unknown("dc_factor", ("bias_factors.IF_DC_P",), 0.2, 5.0, "assumed",
            "IF_DC_P factor 1 (Rockpool, the samna 'DC on' example); the how-to's '(200, 3) is subthreshold' "
            "would need far less, so the range spans 25x"),
    Unknown("gain_factor", ("bias_factors.IF_THR_N",), 0.2, 5.0, "assumed",
            "IF_THR_N factor 1 (Rockpool); no statement constrains it"),
    Unknown("refractory_factor", ("bias_factors.IF_RFR_N",), 3e-3, 3e-2, "assumed",
            "the how-to's 200-300 Hz maximum rate at the stock IF_RFR_N (4,128): 1e-2; 3x either way puts "
            "the maximum rate at about 80 Hz or 750 Hz"),
    Unknown("synapse_tau_factor", _SYNAPSE_TAU_THR, 5e-4, 5e-3, "assumed",
            "one factor for the synapses' eight TAU and THR biases: the how-to's slow/fast synapse time "
            "constants ask for 3.3e-3 and 8.3e-4, the board takes their geometric mean 1.67e-3"),
    Unknown("excitatory_weight_factor", ("bias_factors.PS_WEIGHT_EXC_F_N", "bias_factors.PS_WEIGHT_EXC_S_N"),
            1e-4, 2e-3, "assumed",
            "fitted to one silicon figure, the paper group's cue-phase event count (3.75e-4); the grid that "
            "found it spans 2.5e-4 to 5e-4, the range 4x beyond"),
    Unknown("inhibitory_weight_factor", ("bias_factors.PS_WEIGHT_INH_F_N", "bias_factors.PS_WEIGHT_INH_S_N"),
            1e-4, 2e-3, "assumed",
            "taken equal to the excitatory one: no source measures an inhibitory weight"),
    Unknown("pulse_factor", ("bias_factors.PULSE_PWLK_P",), 0.1, 10.0, "assumed",
            "PULSE_PWLK_P factor 1 (Rockpool: about 10 us pulses at the stock bias); the charge per pulse is "
            "weight x width, so it trades with the weight factors"),
    *(Unknown(f"mismatch_{family}", (f"mismatch.{family}",), 0.0, 0.4, "assumed",
              "no DYNAP-SE1 CV published (teili, Rockpool VirtualDynapse 0.2; DynapSim 0.1); above 0.4 "
              "the emulator's floor max(0.1, 1 + cv z) bites")
      for family in MISMATCH_FAMILIES),
)
BY_NAME = {u.name: u for u in UNKNOWNS}


def field_value(board, path: str) -> float:
    """The board's value at a path: 'layout.x' and 'mismatch.x' read the field; 'bias_factors.B'
    reads B's factor (1 where the board lists none)."""
    section, key = path.split(".", 1)
    if section == "bias_factors":
        return float(board.bias_factors.get(key, 1.0))
    return float(getattr(getattr(board, section), key))


def value(board, unknown: Unknown) -> float:
    """The unknown's value on this board: its first field's (the others move with it)."""
    return field_value(board, unknown.fields[0])


def with_values(board, values: dict[str, float], name: str | None = None):
    """A copy of `board` with each named unknown set (every one of its fields, scaled together
    so that fields that differed keep their ratio to the first)."""
    data = board.model_dump(mode="python")
    for unknown_name, new in values.items():
        unknown = BY_NAME[unknown_name]
        old = value(board, unknown)
        for path in unknown.fields:
            section, key = path.split(".", 1)
            current = field_value(board, path)
            scaled = new if old == 0 or path == unknown.fields[0] else current * new / old
            if section == "bias_factors":
                data["bias_factors"][key] = float(scaled)
            else:
                data[section][key] = float(scaled)
    if name is not None:
        data["name"] = name
    return type(board).model_validate(data)


def status(board, unknown: Unknown) -> str:
    return "fitted" if unknown.name in board.fitted else unknown.status


def unknowns_lines(board) -> list[str]:
    """`ringc check --target BOARD`: every unknown with its value, range and status (and a fitted
    one's uncertainty and source)."""
    lines = [f"board {board.name}: {len(UNKNOWNS)} numbers no source measures on silicon "
             f"({sum(status(board, u) == 'fitted' for u in UNKNOWNS)} fitted, "
             f"{sum(status(board, u) == 'assumed' for u in UNKNOWNS)} assumed, "
             f"{sum(status(board, u) == 'sourced' for u in UNKNOWNS)} sourced)"]
    for u in UNKNOWNS:
        fit = board.fitted.get(u.name)
        how = (f"fitted +- {fit.uncertainty:.2g} from {fit.source}" if fit is not None
               else f"{u.status}: {u.reason}")
        lines.append(f"  {u.name} = {value(board, u):.3g} (range {u.low:.3g}..{u.high:.3g}); {how}")
    return lines
