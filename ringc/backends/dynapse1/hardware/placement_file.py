"""placement.json: the schema (structure only; the DRC judges limits) and reading it
back, with located errors, as a Placement (placement.py).

Ranges are only the bit widths of the hardware fields; whether an id fits
the board is a design rule (DRC101...), so a hand-edited file that breaks a
rule loads and is reported, not rejected. What no tool could use is refused at
load: a bias outside its 3-bit coarse / 8-bit fine field or one of the 25 missing
(the emulator and the report read every one), a ring name that is not an
identifier (it names output files: `../../x` would write outside -o) and a
speed-table key that is not a k in -K..K. The text is bounded first
(readers.loads_json: nesting, number length, NaN)."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, model_validator

from ....errors import DataFileError, Problem, expected_message
from .board import BIAS_NAMES, Board
from .placement import FORMAT, VERSION, Placement

Syn = Literal["AMPA", "NMDA", "GABA_A", "GABA_B"]
Where = tuple[int, int, int]
Bits2 = Field(ge=0, le=3)
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,199}")      # a spec's (joint's) name, as spec.models allows it
K_TEXT = re.compile(r"-?(0|[1-9][0-9]{0,2})")


def _short(text: str) -> str:
    return repr(text) if len(text) <= 40 else repr(text[:30]) + f"... ({len(text)} characters)"


def _identifier(name: str) -> str:
    if not IDENTIFIER.fullmatch(name):
        raise ValueError(f"expected an identifier (letters, digits and _, not starting with a digit, as a spec's "
                         f"name: it names output files) (got {_short(name)})")
    return name


def _optional_identifier(name: str) -> str:
    return name and _identifier(name)


def _k_text(key: str) -> str:
    if not K_TEXT.fullmatch(key):
        raise ValueError(f"expected a k = -K..K as text, e.g. \"-3\" (got {_short(key)})")
    return key


Name = Annotated[str, AfterValidator(_identifier)]
OptionalName = Annotated[str, AfterValidator(_optional_identifier)]
COARSE_MAX, FINE_MAX = 7, 255                  # the bias fields' widths: 3 and 8 bits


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
    ring: OptionalName = ""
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

    @model_validator(mode="after")
    def _every_bias_in_its_field(self) -> "CoreRecord":
        """All 25 biases, each [coarse 0-7, fine 0-255]: the emulator, the report and the samna
        bundle read every one (a missing IF_DC_P or a coarse 9 was a crash in each)."""
        core = f"core C{self.chip}c{self.core}"
        missing = [b for b in BIAS_NAMES if b not in self.biases]
        if missing:
            raise ValueError(f"expected all {len(BIAS_NAMES)} biases in {core} (missing {', '.join(missing)})")
        for name, (coarse, fine) in self.biases.items():
            if name not in BIAS_NAMES:
                raise ValueError(f"expected the {len(BIAS_NAMES)} DYNAP-SE1 biases in {core} (got unknown {name!r})")
            if not (0 <= coarse <= COARSE_MAX and 0 <= fine <= FINE_MAX):
                raise ValueError(f"expected {core} bias {name} as [coarse 0-{COARSE_MAX}, fine 0-{FINE_MAX}] "
                                 f"(got [{coarse}, {fine}])")
        return self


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
    ring: OptionalName = ""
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
    name: Name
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


SpeedTable = dict[Annotated[str, AfterValidator(_k_text)], Annotated[float, Field(allow_inf_nan=False)]]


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
    rings: dict[Name, RingCalibration] | None = None     # several rings: each its own (the fields above unused)


class Connection(_S):
    pre: Union[Where, Annotated[str, Field(pattern=r"^gen:[0-9]+$")]] = Field(union_mode="left_to_right")
    post: Where
    syn: Syn
    count: int = Field(ge=1)


class MeasuredOn(_S):
    """The chip (emulator mismatch seed) a placement's measurements (profile, characterization, trim,
    calibration) were taken on, each with its own seed."""

    mismatch_seed: int = Field(ge=0, le=2**32 - 1)
    measurements: dict[Literal["profile", "characterization", "trim", "calibration"],
                       Annotated[int, Field(ge=0, le=2**32 - 1)]] = {}


class TrimmedCore(_S):
    """One ring core's operating point as `ringc trim` set it from the chip's own measurements."""

    chip: int = Field(ge=0, le=15)
    core: int = Field(ge=0, le=3)
    ring_neurons: int = Field(ge=1)
    median_dc_for_rate_A: float = Field(gt=0)
    dc: tuple[int, int]
    dc_A: float = Field(ge=0)


class TrimRecord(_S):
    """What `ringc trim` did to the placement (experiments/trim.py): the neurons chosen by the
    characterization, the DC set where they fire rate_alone_hz alone, and the acceptance checks."""

    rate_alone_hz: float = Field(gt=0)
    chosen_dc_cv: float | None = Field(None, ge=0)
    cores: list[TrimmedCore]
    accepted: bool
    checks: list[dict] = []
    offsets: dict | None = None       # the per-neuron offset trims (experiments/offsets.py), where the spec holds slots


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
    measured_on: MeasuredOn | None = None
    trim: TrimRecord | None = None

    @model_validator(mode="after")
    def _rings_named_and_speed_tables_within_k(self) -> "PlacementSchema":
        """Per-ring calibrations, neurons and spike generators name rings of this placement (a neuron of
        no ring decodes to NaN), and every speed-table key is a k in -K..K of its ring
        (K = velocity_max_connections)."""
        max_k = {r.name: r.velocity_max_connections for r in self.rings}
        tables = [("velocity.speed_table_deg_s", self.velocity.speed_table_deg_s, max(max_k.values()))]
        for name, calibration in (self.velocity.rings or {}).items():
            if name not in max_k:
                raise ValueError(f"expected velocity.rings to name rings of this placement ({', '.join(max_k)}; "
                                 f"got {name!r})")
            tables.append((f"velocity.rings.{name}.speed_table_deg_s", calibration.speed_table_deg_s, max_k[name]))
        for kind, records in (("neurons", self.neurons), ("spike_generators", self.spike_generators)):
            stray = next((i for i, r in enumerate(records) if r.ring and r.ring not in max_k), None)
            if stray is not None:
                raise ValueError(f"expected {kind}[{stray}].ring to name a ring of this placement ({', '.join(max_k)}; "
                                 f"got {records[stray].ring!r})")
        for where, table, k_max in tables:
            outside = [k for k in table or {} if abs(int(k)) > k_max]
            if outside:
                raise ValueError(f"expected {where} keys k in -{k_max}..{k_max} (velocity_max_connections; got "
                                 f"{outside[0][:20]!r})")
        return self


def _path(loc) -> str:
    """pydantic's location as a field path; a key of a forged file is cut short (it may be 5,000 digits)."""
    def part(p) -> str:
        return f"[{p}]" if isinstance(p, int) else f".{p if len(str(p)) <= 40 else str(p)[:30] + '...'}"

    return "".join(part(p) for p in loc).lstrip(".")


def _problem(file: str, error: dict) -> Problem:
    message = expected_message(error["msg"])
    given = error.get("input")
    if "(got " not in message and not isinstance(given, (dict, list)):
        message += f" (got {_short(given) if isinstance(given, str) else repr(given)[:60]})"
    return Problem(file, None, None, _path(error["loc"]), message)


def parse_placement(text: str, file: str = "<placement>") -> Placement:
    """Validate the structure; the Placement of the document and its board (the file's `target`)."""
    from ....readers import loads_json

    data = loads_json(text, file, "a placement file", DataFileError)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = repr(str(data.get("format"))[:40]) if isinstance(data, dict) else type(data).__name__
        raise DataFileError([Problem(file, 1, 1, "format", f"expected a {FORMAT!r} file (got {got})")])
    try:
        model = PlacementSchema.model_validate_json(text)
    except ValidationError as exc:
        problems = [_problem(file, e) for e in exc.errors(include_url=False)[:50]]
        raise DataFileError(problems) from None
    if model.version != VERSION:
        raise DataFileError([Problem(file, None, None, "version", f"expected version {VERSION}")])
    return Placement(data, model.target)


MAX_PLACEMENT_BYTES = 512 * 2**20


def load_placement(path: str | Path) -> Placement:
    from ....fileio import read_input_text

    text = read_input_text(path, MAX_PLACEMENT_BYTES, "a placement file", DataFileError)
    return parse_placement(text, str(path))
