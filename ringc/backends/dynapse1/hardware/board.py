"""The DYNAP-SE1 board as data (targets/dynapse1.yaml or a user's own file).

Nothing in ringc hard-codes a chip count, CAM size or bias name: every rule
reads them from this model, so a single-chip board or a board with SRAM 0
freed for the network is one edited YAML file away."""
from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from ....errors import Problem, SpecError
from .unknowns import BY_NAME as UNKNOWN_NAMES

SYNAPSE_NAMES = ("GABA_B", "GABA_A", "NMDA", "AMPA")
BIAS_NAMES = (
    "IF_AHTAU_N", "IF_AHTHR_N", "IF_AHW_P", "IF_BUF_P", "IF_CASC_N", "IF_DC_P", "IF_NMDA_N", "IF_RFR_N",
    "IF_TAU1_N", "IF_TAU2_N", "IF_THR_N", "NPDPIE_TAU_F_P", "NPDPIE_TAU_S_P", "NPDPIE_THR_F_P",
    "NPDPIE_THR_S_P", "NPDPII_TAU_F_P", "NPDPII_TAU_S_P", "NPDPII_THR_F_P", "NPDPII_THR_S_P",
    "PS_WEIGHT_EXC_F_N", "PS_WEIGHT_EXC_S_N", "PS_WEIGHT_INH_F_N", "PS_WEIGHT_INH_S_N", "PULSE_PWLK_P", "R2R_P",
)
"""The 25 per-core biases (dynapse1constants BIAS_NAMES)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Chip(_Strict):
    id: int = Field(ge=0, le=15)
    x: int = Field(ge=0, le=3)
    y: int = Field(ge=0, le=3)


class Fpga(_Strict):
    spike_generators: int = Field(1024, ge=0)
    clock_hz: float = Field(90e6, gt=0)
    isi_base: int = Field(900, ge=1)
    isi_max_ticks: int = Field(65534, ge=1, le=65534, description="samna: isi < 65535")
    max_stimulus_events: int = Field(32766, ge=1, le=32766, description="samna: fewer than 32767 events")
    poisson_max_rate_hz: float = Field(4300.0, gt=0)

    @property
    def tick_s(self) -> float:
        """One ISI tick: isi_base clock cycles of the 90 MHz FPGA clock (isi_base 90 = 1 us)."""
        return self.isi_base / self.clock_hz


BiasValue = tuple[int, int]


class Layout(_Strict):
    """Analog constants no bias sets (facts 3.1-3.3)."""

    kappa: float = Field(gt=0)
    thermal_voltage_V: float = Field(gt=0)
    dark_current_A: float = Field(gt=0)
    on_voltage_V: float = Field(gt=0)
    membrane_capacitance_F: float = Field(gt=0)
    refractory_capacitance_F: float = Field(gt=0)
    pulse_capacitance_F: float = Field(gt=0)
    ahp_capacitance_F: float = Field(gt=0)
    synapse_capacitance_F: dict[str, float]
    spike_threshold_A: float = Field(gt=0)
    reset_current_A: float = Field(gt=0)
    feedback_gain_A: float = Field(ge=0)
    feedback_threshold_A: float = Field(gt=0)
    feedback_norm_A: float = Field(gt=0)
    pulse_width_s: float = Field(gt=0)
    membrane_noise_A: float = Field(0.0, ge=0)
    membrane_gain_ratio: float = Field(gt=0)
    synapse_gain_ratio: float = Field(gt=0)
    synapse_model: Literal["full_dpi", "linear"] = Field(
        "full_dpi", description="full_dpi: the DPI equation in every regime; linear: its I >> Igain limit "
                                "(Rockpool's SE1 simulator, DSIM)")

    def tau_current_A(self, capacitance_F: float, tau_s: float) -> float:
        """I_tau giving time constant tau: tau = C Ut / (kappa I_tau)."""
        return capacitance_F * self.thermal_voltage_V / (self.kappa * tau_s)

    def tau_s(self, capacitance_F: float, current_A):
        """The DPI time constant of a current (a number or a NumPy array): tau = C Ut / (kappa I_tau)."""
        return capacitance_F * self.thermal_voltage_V / (self.kappa * np.maximum(current_A, 1e-30))

    def on_time_s(self, capacitance_F: float, current_A):
        """Pulse and refractory durations (a number or a NumPy array): t = Von C / I."""
        return self.on_voltage_V * capacitance_F / np.maximum(current_A, 1e-30)


class Mismatch(_Strict):
    """Frozen device mismatch: the coefficient of variation of each family of a neuron's
    currents (every current of the family gets its own factor max(0.1, 1 + cv z), z ~ N(0, 1),
    drawn once per physical neuron). No measured DYNAP-SE1 figure is published that ringc
    could find; the defaults are teili's and Rockpool VirtualDynapse's 0.2 (Rockpool DynapSim: 0.1)."""

    membrane: float = Field(0.2, ge=0.0, le=1.0, description="the soma's leak (IF_TAU) and gain (IF_THR) currents")
    dc_input: float = Field(0.2, ge=0.0, le=1.0, description="IF_DC_P's current")
    refractory: float = Field(0.2, ge=0.0, le=1.0, description="IF_RFR_N's current")
    spike_threshold: float = Field(0.2, ge=0.0, le=1.0, description="the layout's spike threshold")
    adaptation: float = Field(0.2, ge=0.0, le=1.0, description="the adaptation's tau, gain and weight currents")
    nmda_gate: float = Field(0.2, ge=0.0, le=1.0, description="IF_NMDA_N's current")
    synapse_tau: float = Field(0.2, ge=0.0, le=1.0, description="each synapse's TAU current")
    synapse_gain: float = Field(0.2, ge=0.0, le=1.0, description="each synapse's THR (gain) current")
    synapse_weight: float = Field(0.2, ge=0.0, le=1.0, description="each synapse's weight current")

    @classmethod
    def uniform(cls, cv: float) -> "Mismatch":
        return cls(**{name: cv for name in cls.model_fields})


class FittedValue(_Strict):
    """An unknown (hardware/unknowns.py) that `ringc fit-board` fitted: its value is in the board's own
    field; this says how well it is known and from what."""

    uncertainty: float = Field(ge=0, description="one standard error, in the value's units")
    source: str = Field(description="the measurement it was fitted from (file, chip)")


class Board(_Strict):
    format: Literal["ringc.target.dynapse1"] = "ringc.target.dynapse1"
    version: Literal[1] = 1
    name: str
    chips: list[Chip] = Field(min_length=1)
    cores_per_chip: int = Field(ge=1, le=4)
    neurons_per_core: int = Field(ge=2, le=256)
    cam_per_neuron: int = Field(ge=1, le=64)
    sram_per_neuron: int = Field(ge=1, le=4)
    usable_sram_per_neuron: int = Field(ge=1, le=4)
    reserved_sram: list[int] = Field([], description="SRAM slots the board keeps for itself (libcaer: 0)")
    tag_bits: int = Field(10, ge=1, le=10)
    max_hops: int = Field(3, ge=0, le=3)
    synapse_types: dict[str, int]
    hazardous_column_crossing: bool = True
    fpga: Fpga = Fpga()
    coarse_max_current_A: list[float] = Field(min_length=8, max_length=8)
    fine_steps: int = Field(256, ge=2, le=4096)
    coarse_convention: Literal["samna_7_is_max"] = "samna_7_is_max"
    default_biases: dict[str, BiasValue]
    low_current_biases: list[str] = []
    bias_factors: dict[str, float] = Field(
        {}, description="per bias: circuit current / bias generator current (1 for a bias not listed)")
    weight_bias: dict[str, str]
    layout: Layout
    mismatch: Mismatch = Mismatch()
    fitted: dict[str, FittedValue] = Field(
        {}, description="the unknowns (ringc check --target BOARD lists them) fitted from a chip's measurements")

    def record(self) -> dict:
        """The board as a placement records it (`target`): a board without fitted values as before
        the `fitted:` section existed, so those placements keep their bytes."""
        return self.model_dump(mode="json", exclude={"fitted"} if not self.fitted else None)

    @model_validator(mode="before")
    @classmethod
    def _renamed(cls, data):
        """Board files written before the bias model: say what replaced the old keys."""
        if isinstance(data, dict):
            if "mismatch_cv" in data:
                raise ValueError("mismatch: {membrane: 0.2, dc_input: 0.2, ...}, a CV per current family, instead "
                                 "of mismatch_cv (see the bundled targets/dynapse1.yaml)")
            if "low_current_factor" in data:
                raise ValueError("bias_factors: {IF_TAU1_N: 1.0e-4, ...}, a factor per bias, instead of "
                                 "low_current_factor (see the bundled targets/dynapse1.yaml)")
        return data

    @model_validator(mode="after")
    def _check(self) -> "Board":
        problems = []
        problems += [f"fitted: {name!r} is not one of the board's unknowns ({', '.join(UNKNOWN_NAMES)})"
                     for name in self.fitted if name not in UNKNOWN_NAMES]
        ids = [c.id for c in self.chips]
        if len(set(ids)) != len(ids):
            problems.append(f"chip ids must be distinct (got {ids})")
        if len({(c.x, c.y) for c in self.chips}) != len(self.chips):
            problems.append("two chips sit at the same (x, y)")
        if self.usable_sram_per_neuron + len(self.reserved_sram) > self.sram_per_neuron:
            problems.append(f"usable_sram_per_neuron {self.usable_sram_per_neuron} + reserved {self.reserved_sram} "
                            f"exceeds sram_per_neuron {self.sram_per_neuron}")
        if set(self.synapse_types) != set(SYNAPSE_NAMES):
            problems.append(f"synapse_types must name exactly {', '.join(SYNAPSE_NAMES)}")
        codes = list(self.synapse_types.values())
        if sorted(codes) != [0, 1, 2, 3]:
            problems.append(f"synapse_types must give each type its own code 0..3 (got {self.synapse_types})")
        bad_reserved = [s for s in self.reserved_sram if not 0 <= s < self.sram_per_neuron]
        if bad_reserved or len(set(self.reserved_sram)) != len(self.reserved_sram):
            problems.append(f"reserved_sram must hold distinct slots in 0..{self.sram_per_neuron - 1} "
                            f"(got {self.reserved_sram})")
        currents = self.coarse_max_current_A
        if any(not c > 0 for c in currents) or any(b <= a for a, b in zip(currents, currents[1:])):
            problems.append(f"coarse_max_current_A must be positive and increasing, coarse 0 to 7 (got {currents})")
        if any(not v > 0 for v in self.layout.synapse_capacitance_F.values()):
            problems.append("layout.synapse_capacitance_F values must be > 0")
        missing = [n for n in BIAS_NAMES if n not in self.default_biases]
        unknown = [n for n in self.default_biases if n not in BIAS_NAMES]
        if missing or unknown:
            problems.append(f"default_biases must list the 25 bias names (missing {missing}, unknown {unknown})")
        for name, value in self.default_biases.items():
            problem = bias_problem(self, name, value)
            if problem:
                problems.append(f"default_biases.{name}: {problem}")
        unknown_low = [n for n in self.low_current_biases if n not in BIAS_NAMES]
        if unknown_low:
            problems.append(f"low_current_biases: unknown bias names {unknown_low}")
        unknown_factor = [n for n in self.bias_factors if n not in BIAS_NAMES]
        bad_factor = [n for n, f in self.bias_factors.items() if not 0 < f <= 1e3]
        if unknown_factor or bad_factor:
            problems.append(f"bias_factors: unknown bias names {unknown_factor}, factors outside (0, 1000] {bad_factor}")
        if set(self.layout.synapse_capacitance_F) != set(SYNAPSE_NAMES):
            problems.append(f"layout.synapse_capacitance_F must name exactly {', '.join(SYNAPSE_NAMES)}")
        if problems:
            raise ValueError("; ".join(problems))
        return self

    @functools.cached_property
    def chip_ids(self) -> list[int]:
        """The chips' ids in board order (computed once: the design rules ask per neuron)."""
        return [c.id for c in self.chips]

    @property
    def n_tags(self) -> int:
        return 1 << self.tag_bits

    def chip(self, chip_id: int) -> Chip:
        return next(c for c in self.chips if c.id == chip_id)

    def coarse_fine_to_current_A(self, coarse: int, fine: int) -> float:
        """I = I_max(coarse) * fine / (fine_steps - 1), samna convention (coarse 7 = largest) [facts 2.2]."""
        return self.coarse_max_current_A[coarse] * fine / (self.fine_steps - 1)

    def high_current(self, bias_name: str) -> bool:
        """The level flag a cAER bias line carries (High, or Low for `low_current_biases`) [facts 3.1]."""
        return bias_name not in self.low_current_biases

    def bias_factor(self, bias_name: str) -> float:
        """The circuit current a bias drives per ampere of its generator's output (the board file's
        `bias_factors`, with their sources there)."""
        return self.bias_factors.get(bias_name, 1.0)


def bias_problem(board: Board, name: str, value) -> str | None:
    """Why (name, [coarse, fine]) is not a valid bias on this board, or None."""
    if name not in BIAS_NAMES:
        import difflib

        close = difflib.get_close_matches(name, BIAS_NAMES, n=1, cutoff=0.6)
        return f"unknown bias {name!r}" + (f"; did you mean {close[0]!r}?" if close else "")
    coarse, fine = value
    if not 0 <= coarse < len(board.coarse_max_current_A):
        return f"expected coarse in 0..{len(board.coarse_max_current_A) - 1} (got {coarse})"
    if not 0 <= fine < board.fine_steps:
        return f"expected fine in 0..{board.fine_steps - 1} (got {fine})"
    return None


def hops(board: Board, source_chip: int, target_chip: int) -> dict[str, int]:
    """SRAM hop/sign fields from source to target chip (netgen check_and_write_pre_sram):
    d = x_post - x_pre: sx = (d < 0) (1 = west), dx = |d|; d = y_post - y_pre:
    sy = (d > 0) (1 = south), dy = |d|."""
    pre, post = board.chip(source_chip), board.chip(target_chip)
    d_x, d_y = post.x - pre.x, post.y - pre.y
    return {"sx": int(d_x < 0), "dx": abs(d_x), "sy": int(d_y > 0), "dy": abs(d_y)}


def hop_target(board: Board, source_chip: int, sx: int, dx: int, sy: int, dy: int) -> int | None:
    """The chip an SRAM entry's hop fields lead to from source_chip, or None (off the board)."""
    pre = board.chip(source_chip)
    x = pre.x - dx if sx else pre.x + dx
    y = pre.y + dy if sy else pre.y - dy
    return next((c.id for c in board.chips if (c.x, c.y) == (x, y)), None)


@functools.cache
def _bundled_text(name: str) -> str:
    return resources.files("ringc.data.targets").joinpath(f"{name}.yaml").read_text(encoding="utf-8")


def bundled_board_names() -> list[str]:
    return sorted(p.name[:-5] for p in resources.files("ringc.data.targets").iterdir() if p.name.endswith(".yaml"))


def is_board_file(selector: str | Path) -> bool:
    """A `--target` value that names a user's board description, not a registered target."""
    return str(selector).endswith((".yaml", ".yml"))


def load_board(name_or_path: str | Path = "dynapse1") -> Board:
    """A bundled board by name (`dynapse1`) or a user's YAML file; errors located as FILE:LINE:COL."""
    from ....spec.loader import parse_model_text

    text_name = str(name_or_path)
    if is_board_file(text_name) or "/" in text_name:
        from ....fileio import read_input_text

        text, file = read_input_text(text_name, 4 * 2**20, "a board file", SpecError), text_name
    elif text_name in bundled_board_names():
        text, file = _bundled_text(text_name), f"<bundled target {text_name}>"
    else:
        raise SpecError([Problem("ringc", None, None, "--target",
                                 f"expected a target name ({', '.join(['brian2', *bundled_board_names()])}) "
                                 f"or a board .yaml file (got {text_name!r})")])
    return parse_model_text(text, file, Board, what="a DYNAP-SE1 board description")[0]
