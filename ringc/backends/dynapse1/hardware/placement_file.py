"""placement.json: the schema (structure only; the DRC judges limits) and reading it
back, with located errors, as a Placement (placement.py).

Ranges are only the bit widths of the hardware fields; whether an id fits
the board is a design rule (DRC101...), so a hand-edited file that breaks a
rule loads and is reported, not rejected."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ....errors import DataFileError, Problem, expected_message
from .board import Board
from .placement import FORMAT, VERSION, Placement

Syn = Literal["AMPA", "NMDA", "GABA_A", "GABA_B"]
Where = tuple[int, int, int]
Bits2 = Field(ge=0, le=3)


class _S(BaseModel):
    """Strict: a hand-edited `"chip": "0"` is an error, not a silent conversion; no NaN/Infinity."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class CamEntry(_S):
    tag: int = Field(ge=0, le=1023)
    syn: Syn


class SramEntry(_S):
    target_chip: int = Field(ge=0, le=15)
    core_mask: int = Field(ge=0, le=15)
    virtual_core: int = Bits2
    sx: int = Field(ge=0, le=1)
    dx: int = Bits2
    sy: int = Field(ge=0, le=1)
    dy: int = Bits2


class NeuronRecord(_S):
    chip: int = Field(ge=0)
    core: int = Field(ge=0)
    neuron: int = Field(ge=0)
    role: str
    ring: str = ""
    population: int | None = None
    angle_deg: float | None = None
    bias_group: str = ""
    cam: list[CamEntry]
    sram: list[SramEntry]


class CoreRecord(_S):
    chip: int = Field(ge=0)
    core: int = Field(ge=0)
    bias_group: str = ""
    biases: dict[str, tuple[int, int]]


class Schedule(_S):
    kind: Literal["regular"]
    start_s: float = Field(ge=0)
    stop_s: float = Field(ge=0)
    rate_hz: float = Field(ge=0)
    isi_ticks: int = Field(ge=0)


class SpikeGenerator(_S):
    id: int
    tag: int
    target_chip: int
    core_mask: int
    role: str
    ring: str = ""
    population: int | None = None
    schedule: Schedule | None = None


class VelocityConnection(_S):
    neuron: Where
    cam_slot: int = Field(ge=0, le=63)
    tag: int = Field(ge=0, le=1023)
    pre: Where
    syn: Syn
    direction: Literal[1, -1]
    rank: int = Field(ge=1)


class RingRecord(_S):
    """What the report, the emulator and decoding read of a ring (route._ring_record)."""

    model_config = ConfigDict(extra="allow", frozen=True, strict=True, allow_inf_nan=False)
    name: str = Field(min_length=1)
    populations: int = Field(ge=1)
    neurons_per_population: int = Field(ge=1)
    population_angle_deg: list[float] = Field(min_length=1)
    excitatory_synapse: Syn
    inhibitory_synapse: Syn
    velocity_synapse: Syn
    velocity_max_connections: int = Field(ge=0, le=63)
    cue_synapse: Syn
    cue_cam_slots: int = Field(ge=0, le=64)
    cue_angle_deg: float
    cue_peak_rate_hz: float = Field(gt=0)
    cue_width_deg: float = Field(gt=0)
    cue_duration_s: float = Field(gt=0)
    unit_weight: float

    @model_validator(mode="after")
    def _angles(self) -> "RingRecord":
        if len(self.population_angle_deg) != self.populations:
            raise ValueError(f"population_angle_deg must list {self.populations} angles "
                             f"(got {len(self.population_angle_deg)})")
        return self


SpeedTable = dict[Annotated[str, Field(pattern=r"^-?[0-9]+$")], Annotated[float, Field(allow_inf_nan=False)]]


class RingCalibration(_S):
    """One ring's velocity calibration on a placement of several rings (`ringc calibrate --joint`)."""

    deg_per_s_per_connection: float | None = None
    calibration: dict | None = None
    speed_table_deg_s: SpeedTable | None = None


class Velocity(_S):
    connections: list[VelocityConnection]
    deg_per_s_per_connection: float | None = None
    calibration: dict | None = None     # how deg_per_s_per_connection was measured (ringc calibrate)
    # measured mean bump speed per k = -K..K (keys are k as text, JSON objects have string keys)
    speed_table_deg_s: SpeedTable | None = None
    rings: dict[str, RingCalibration] | None = None     # several rings: each its own (the fields above unused)


class Connection(_S):
    pre: Union[Where, Annotated[str, Field(pattern=r"^gen:[0-9]+$")]] = Field(union_mode="left_to_right")
    post: Where
    syn: Syn
    count: int = Field(ge=1)


class PlacementSchema(_S):
    format: Literal["ringc.dynapse1.placement"]
    version: Literal[1]
    spec: str = ""
    target: Board
    rings: list[RingRecord] = Field(min_length=1)
    neurons: list[NeuronRecord]
    cores: list[CoreRecord]
    spike_generators: list[SpikeGenerator]
    velocity: Velocity
    connections: list[Connection]
    unplaced: list[dict] = []


def _path(loc) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in loc).lstrip(".")


def parse_placement(text: str, file: str = "<placement>") -> Placement:
    """Validate the structure; the Placement of the document and its board (the file's `target`)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataFileError([Problem(file, exc.lineno, exc.colno, "", f"invalid JSON: {exc.msg}")]) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise DataFileError([Problem(file, 1, 1, "format", f"expected a {FORMAT!r} file "
                                     f"(got {data.get('format') if isinstance(data, dict) else type(data).__name__!r})")])
    try:
        model = PlacementSchema.model_validate_json(text)
    except ValidationError as exc:
        problems = [Problem(file, None, None, _path(e["loc"]), expected_message(e["msg"])
                            + (f" (got {e['input']!r})" if not isinstance(e.get("input"), (dict, list)) else ""))
                    for e in exc.errors(include_url=False)[:50]]
        raise DataFileError(problems) from None
    if model.version != VERSION:
        raise DataFileError([Problem(file, None, None, "version", f"expected version {VERSION}")])
    return Placement(data, model.target)


MAX_PLACEMENT_BYTES = 512 * 2**20


def load_placement(path: str | Path) -> Placement:
    from ....fileio import read_input_text

    text = read_input_text(path, MAX_PLACEMENT_BYTES, "a placement file", DataFileError)
    return parse_placement(text, str(path))
