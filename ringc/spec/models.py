"""The spec: pydantic models of a ring attractor for one joint.

Quantities are stored in SI (s, rad, rad/s) after parsing unit strings; the
names of fields say what they hold. Defaults are the paper's values or the
verified LIF set of `shared/reference/ring-models.md` section 4.1.

Length (over 500 lines): every model of the spec's schema is here, in the order the YAML reads,
so that a section's validators sit beside the fields they check across sections."""
from __future__ import annotations

import math
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, create_model, model_validator

from .units import Angle, AngularVelocity, Frequency, Time

SPEC_FORMAT = "ringc.spec"
SPEC_VERSION = 1


def _bool_named(value):
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, list):
        return [_bool_named(v) for v in value]
    return value


class Strict(BaseModel):
    """Base: unknown keys are errors (reported with a did-you-mean); numbers must be
    finite (YAML's .inf, .nan and 1e400 are refused); a boolean is not a number
    (pydantic would read `true` as 1)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _no_bool_for_numbers(cls, data):
        """A boolean becomes a string that names it, which every number field refuses
        at its own location (and a string field would show as what it was)."""
        if isinstance(data, dict):
            return {name: _bool_named(value) if name in cls.model_fields and
                    cls.model_fields[name].annotation is not bool else value for name, value in data.items()}
        return data


class Neuron(Strict):
    """Current-based LIF in threshold units: tau_m dV/dt = -V + drive + I_syn + I_cue."""

    tau_m: Time = Field(0.010, ge=1e-5, le=10.0, description="membrane time constant (ring-models 4.1: 10 ms)")
    tau_syn: Time = Field(0.010, ge=1e-5, le=10.0, description="synaptic current decay (10 ms gives bump speed ~ v)")
    refractory: Time = Field(0.002, ge=0.0, le=1.0, description="absolute refractory period")
    threshold: float = Field(1.0, ge=-1e3, le=1e3, description="spike threshold (threshold units)")
    reset: float = Field(0.0, ge=-1e3, le=1e3, description="reset and resting potential (threshold units)")
    drive: float = Field(2.5, ge=-1e3, le=1e3,
                         description="constant input; must reach threshold since every recurrent weight inhibits")
    noise_sigma: float = Field(0.0, ge=0.0, le=100.0,
                               description="std of membrane noise (OU, threshold units); 0 = deterministic")
    initial_v: Literal["reset", "uniform"] = Field(
        "reset", description="'reset': all membranes at reset (ring-models 4.1); 'uniform': seeded uniform in [reset, threshold)")

    @model_validator(mode="after")
    def _check(self) -> "Neuron":
        if self.tau_m <= 0 or self.tau_syn <= 0:
            raise ValueError("expected tau_m and tau_syn > 0")
        if not self.threshold > self.reset:
            raise ValueError(f"expected threshold > reset (got threshold {self.threshold}, reset {self.reset})")
        return self


class Ring(Strict):
    neurons: int = Field(120, gt=2, le=100_000, description="number of neurons; preferred angles 2*pi*i/N")
    neuron: Neuron = Neuron()


class VelocityMap(Strict):
    """Velocity precompensation (written by `ringc calibrate`): the network is fed
    input(v), interpolated in this table, instead of the joint velocity v, so that the
    bump's measured speed-vs-input curve (dead zone near 0, gain error) is inverted.
    Beyond the table's ends the last point's ratio input/joint continues."""

    joint_rad_s: list[float] = Field(min_length=2, description="bump (= joint) velocities, increasing, rad/s")
    input_rad_s: list[float] = Field(min_length=2, description="the network input that gives each, rad/s")

    @model_validator(mode="after")
    def _monotone(self) -> "VelocityMap":
        joint, given = np.asarray(self.joint_rad_s), np.asarray(self.input_rad_s)
        if joint.shape != given.shape:
            raise ValueError(f"joint_rad_s and input_rad_s must have the same length (got {joint.size} and {given.size})")
        if not (np.all(np.isfinite(joint)) and np.all(np.isfinite(given))):
            raise ValueError("velocity map values must be finite")
        if np.any(np.diff(joint) <= 0) or np.any(np.diff(given) < 0):
            raise ValueError("joint_rad_s must increase and input_rad_s must not decrease")
        if joint[0] * joint[-1] >= 0:
            raise ValueError("the velocity map must span both directions (joint_rad_s from < 0 to > 0)")
        return self


class ChargeScaling(Strict):
    """The per-spike charge as a function of the ring's size: kappa (N / reference_neurons)^exponent,
    so a spec tuned at one N keeps its bump at another.

    Why: a smaller ring's bump spans fewer neurons and pins to the lattice (at N = 60 with the
    N = 120 kappa a 0.5 rad/s input moved the bump at 0.006 rad/s), and the charge per spike changes
    how it moves. Which way helps tracking was measured, not derived: the exponent is fitted
    (examples/charge_scaling_fit.py) on trajectories the study's evaluation does not use, where -0.25
    (N = 60's spikes 1.19x stronger) made N = 60 track nearly as well as N = 120 (docs/study.md)."""

    reference_neurons: int = Field(120, gt=2, le=100_000, description="the N at which charge_per_spike holds as given")
    exponent: float = Field(0.5, ge=-2.0, le=2.0, description="kappa scales as (N / reference_neurons)^exponent")


class Kernel(Strict):
    """W_sym = g_inh + g_cos cos(dtheta), W_asym = g_sin sin(dtheta), dtheta = theta_post - theta_pre."""

    g_inh: float = Field(-16.46, ge=-1e4, le=1e4, description="global inhibition (paper)")
    g_cos: float = Field(15.86, ge=-1e4, le=1e4, description="cosine gain, sets bump width (paper)")
    g_sin: float = Field(0.13, ge=-1e4, le=1e4, description="velocity gain (paper, after calibration)")
    normalisation: Literal["1/N", "none"] = Field("1/N", description="weights divided by N as in Noorman et al. 2024")
    charge_per_spike: Time = Field(
        0.020, gt=0.0, le=1.0, description="kappa: each spike adds (kappa / tau_syn) * W / N to I_syn (ring-models 4.1)")
    charge_scaling: ChargeScaling | None = Field(
        None, description="kappa per ring size: kappa (N / reference_neurons)^exponent (none: kappa at every N)")
    velocity_map: VelocityMap | None = Field(None, description="velocity precompensation (ringc calibrate)")


class Attenuation(Strict):
    """Piecewise-linear a+ (used for v > 0) and a- (v < 0) of the presynaptic angle.

    a+ is 1 below `upper - zero_inside - ramp_width`, falls linearly to 0 at
    `upper - zero_inside` and stays 0 above; a- mirrors it at the lower limit.
    Alone, a ramp ending at the limit overshoots by 15-38 deg because the bump
    is ~100 deg wide (ring-models 4.1); with the out-of-range region's drive
    offset beginning `margin` past the limit the bump stops 1-5 deg inside it
    for 0.3-3 rad/s (tests/test_bounded.py). A zero further inside stops slow
    bumps early: the approach slows as the flank enters the ramp. As the
    presynaptic angle is attenuated, the bump slows from the moment its leading
    flank (~50 deg ahead of its centre) reaches the ramp; a negative zero_inside
    puts the zero past the limit, so the bump keeps its speed longer and the
    out-of-range region stops it."""

    ramp_width: Angle = Field(math.radians(5.0), gt=0.0, le=math.pi)
    zero_inside: Angle = Field(0.0, ge=-math.pi, le=math.pi,
                               description="how far inside the limit a+ (a-) reaches 0; negative: past the limit")


class OutOfRange(Strict):
    """Neurons more than `margin` outside the limits get less drive, so no bump
    can hold there. -1.6 takes the default drive 2.5 to 0.9, below threshold:
    -0.3 (ring-models 4.1) left a bump cued at 180 deg in place. The margin
    keeps this "unstable region" from pushing a bump that rests at a limit back
    into the range: the bump's flank reaches ~50 deg past its centre."""

    drive_offset: float = Field(-1.6, ge=-1e3, lt=0.0, description="added to the drive of neurons in the unstable region")
    margin: Angle = Field(math.radians(32.0), ge=0.0, le=math.pi, description="distance beyond a limit where the region starts")


class JointLimits(Strict):
    lower: Angle = Field(ge=-2 * math.pi, le=2 * math.pi)
    upper: Angle = Field(ge=-2 * math.pi, le=2 * math.pi)
    attenuation: Attenuation = Attenuation()
    out_of_range: OutOfRange = OutOfRange()

    @model_validator(mode="after")
    def _check(self) -> "JointLimits":
        lo, hi = math.degrees(self.lower), math.degrees(self.upper)
        if not self.lower < self.upper:
            raise ValueError(f"expected lower < upper (got lower {lo:g} deg, upper {hi:g} deg); swap them")
        if self.upper - self.lower >= 2 * math.pi:
            raise ValueError(f"expected a range shorter than 360 deg (got {hi - lo:g} deg); drop joint_limits for a full ring")
        half = (self.upper - self.lower) / 2
        outside = math.pi - half
        if self.out_of_range.margin >= outside:
            raise ValueError(f"expected out_of_range.margin < {math.degrees(outside):g} deg, the half-width of the "
                             f"out-of-range arc (got {math.degrees(self.out_of_range.margin):g} deg)")
        a = self.attenuation
        if -a.zero_inside >= outside:
            raise ValueError(f"expected attenuation.zero_inside > -{math.degrees(outside):g} deg, the half-width of the "
                             f"out-of-range arc: a zero further past the limit is never reached "
                             f"(got {math.degrees(a.zero_inside):g} deg)")
        if a.zero_inside + a.ramp_width > half:
            raise ValueError(
                f"expected attenuation.zero_inside + ramp_width <= half the range ({math.degrees(half):g} deg) "
                f"(got {math.degrees(a.zero_inside + a.ramp_width):g} deg)")
        return self


class Cue(Strict):
    """Gaussian current at the true angle that starts the bump (paper: 100 ms)."""

    angle: Angle = Field(math.pi / 2, ge=-2 * math.pi, le=2 * math.pi)
    start: Time = Field(0.0, ge=0.0, le=1e6)
    duration: Time = Field(0.100, gt=0.0, le=1e6)
    amplitude: float = Field(3.0, gt=0.0, le=1e3, description="peak extra current (threshold units)")
    width: Angle = Field(math.radians(3.0), gt=0.0, le=math.pi, description="Gaussian standard deviation")


class NoVelocity(Strict):
    kind: Literal["none"]


class ConstantVelocity(Strict):
    kind: Literal["constant"]
    value: AngularVelocity = Field(ge=-1e3, le=1e3)
    start: Time | None = Field(None, ge=0.0, le=1e6, description="default: when the cue ends")


class ListVelocity(Strict):
    """Samples held constant for `step` each, starting at t = 0."""

    kind: Literal["list"]
    step: Time = Field(gt=0.0, le=1e6)
    values: list[Annotated[AngularVelocity, Field(ge=-1e3, le=1e3)]] = Field(min_length=1, max_length=100_000)


class CsvVelocity(Strict):
    """CSV with a header naming columns and units, e.g. `time [s],velocity [deg/s]`.

    The path is relative to the spec file. Samples are held until the next one."""

    kind: Literal["csv"]
    file: str = Field(min_length=1)
    time_column: str = "time"
    velocity_column: str = "velocity"


Velocity = Annotated[Union[NoVelocity, ConstantVelocity, ListVelocity, CsvVelocity], Field(discriminator="kind")]


class Readout(Strict):
    pva_window: Time = Field(0.050, gt=0.0, le=10.0, description="spikes in (t - window, t] enter the PVA")
    step: Time = Field(0.010, gt=0.0, le=10.0, description="spacing of the decoded angle trace")


class Simulation(Strict):
    dt: Time = Field(0.0001, ge=1e-6, le=0.001)
    duration: Time = Field(5.0, gt=0.0, le=1e6)
    seed: int = Field(1, ge=0, le=2**32 - 1)


class Brian2Options(Strict):
    device: Literal["runtime", "cpp_standalone"] = "runtime"
    codegen: Literal["numpy", "cython"] = Field("numpy", description="runtime code generation target")


SynapseType = Literal["AMPA", "NMDA", "GABA_A", "GABA_B"]
BiasSetting = tuple[Annotated[int, Field(ge=0, le=7)], Annotated[int, Field(ge=0, le=255)]]


class Dynapse1Velocity(Strict):
    """Direction-selective velocity connections the host adds and removes at run time."""

    max_connections: int = Field(8, ge=0, le=63, description="CAM slots reserved per ring neuron (ranks 1..K)")
    synapse: SynapseType = Field("NMDA", description="its own type, so its weight bias is its own")
    weight: float = Field(1.0, gt=0.0, le=1e3, description="one connection's weight, in recurrent unit weights")
    reach: Angle | None = Field(None, gt=0.0, le=math.pi, description="deal connections only from pre neurons within this "
                                "angle of the post neuron (default: the whole sin kernel)")
    pattern: Literal["ranked", "neighbour"] = Field(
        "ranked", description="ranked: ranks dealt over the sin kernel (D'Hondt); neighbour: the paper group's table, "
        "rank r from neuron (q - r + 1) mod M of the population directly behind (k = M: all-to-all, then repeats)")


class Dynapse1Cue(Strict):
    """The cue as FPGA spike generators, one per population (the paper: a Gaussian input via a relay)."""

    synapse: SynapseType = "AMPA"
    cam_slots: int = Field(2, ge=0, le=64, description="CAM entries per ring neuron for its population's generator")
    peak_rate: Frequency = Field(200.0, gt=0.0, le=1e5, description="rate of the generator at the cue angle")
    width: Angle = Field(math.radians(20.0), gt=0.0, le=2 * math.pi, description="Gaussian width of the rates over populations")
    duration: Time = Field(1.0, gt=0.0, le=1e6, description="paper: 1 s cue")


class Dynapse1Trim(Strict):
    """CAM slots per ring neuron that `ringc trim` fills, on the chip it measured, with entries from
    tonic sources (spare neurons of a DC-driven core) of a synapse type nothing else on the ring
    uses: each neuron's offset corrected by the number of its entries (experiments/offsets.py)."""

    cam_slots: int = Field(0, ge=0, le=63, description="CAM slots per ring neuron held for trim entries (0: no trim)")
    synapse: SynapseType = Field("GABA_A", description="a type of its own: its weight and time constant are the trim's")
    weight: float = Field(0.01, gt=0.0, le=1e3, description="one trim entry's pulse, in threshold units")
    tau: Time = Field(0.05, gt=0.0, le=10.0, description="the trim synapse's time constant (long: a smooth tonic current)")


CamCounts = dict[SynapseType, Annotated[int, Field(ge=0, le=64)]]


class Dynapse1Pool(Strict):
    """The inhibitory population of layout ei_pool, on a core and bias set of its own (Dale's law:
    ring neurons only excite, the pool only inhibits; the paper group's chip: 4 neurons, NMDA x1
    from every ring neuron, GABA_B x1 onto every ring neuron)."""

    neurons: int = Field(4, ge=1, le=256)
    from_ring: CamCounts = Field(default_factory=lambda: {"NMDA": 1}, description="CAM entries of a pool neuron per "
                                 "ring neuron it listens to (all of them, or an even share where its CAM is too small)")
    to_ring: CamCounts = Field(default_factory=lambda: {"GABA_B": 1},
                               description="CAM entries of a ring neuron per pool neuron")
    drive: float = Field(0.0, ge=-1e3, le=1e3, description="the pool's constant input (threshold units above reset)")


class Dynapse1Options(Strict):
    """How the ring maps onto DYNAP-SE1 (paper: 10 populations x 4 neurons)."""

    populations: int = Field(10, ge=3, le=1024, description="populations on the ring, evenly spaced")
    neurons_per_population: int = Field(4, ge=1, le=256)
    excitatory_synapse: Literal["AMPA", "NMDA"] = "AMPA"
    inhibitory_synapse: Literal["GABA_A", "GABA_B"] = Field(
        "GABA_B", description="GABA_B subtracts (like a negative weight); GABA_A shunts")
    layout: Literal["sign", "local_global", "ei_pool"] = Field(
        "sign", description="sign: the kernel as exc = max(W,0), inh = max(-W,0) (fewest CAMs); "
        "local_global: exc = g_cos max(cos,0), inh = the rest (local excitation, broad inhibition); "
        "ei_pool: the paper group's chip, an excitatory ring from `recurrent` plus an inhibitory `pool`")
    recurrent: dict[Annotated[int, Field(ge=0, le=512)], CamCounts] | None = Field(
        None, description="explicit CAM pattern instead of the quantised kernel: population offset d -> "
        "{synapse type: entries per pre neuron} from every neuron of populations p+d and p-d (d = 0: the "
        "post neuron's own population, itself excluded)")
    weights: dict[SynapseType, Annotated[float, Field(gt=0.0, le=1e3)]] = Field(
        default_factory=dict, description="with `recurrent` or a pool: one CAM entry's pulse, per synapse type, in "
        "threshold units (the Brian2 weight per spike); biases derive from it")
    synapse_tau: dict[SynapseType, Time] = Field(
        default_factory=dict, description="time constant per synapse type (default: ring.neuron.tau_syn)")
    drive: float | None = Field(None, ge=-1e3, le=1e3, description="the ring's constant input on the chip "
                                "(threshold units above reset; default ring.neuron.drive; 0 where excitation "
                                "sustains the bump)")
    pool: Dynapse1Pool | None = Field(None, description="the inhibitory population (layout ei_pool)")
    velocity: Dynapse1Velocity = Dynapse1Velocity()
    cue: Dynapse1Cue = Dynapse1Cue()
    trim: Dynapse1Trim = Dynapse1Trim()
    chips: list[Annotated[int, Field(ge=0, le=15)]] | None = Field(
        None, min_length=1, description="chips the ring may use (default: every chip of the board)")
    biases: dict[Literal["ring", "unstable", "inhibitory"], dict[str, BiasSetting]] = Field(
        default_factory=dict, description="per role (inhibitory: the pool): bias NAME -> [coarse, fine] "
        "(samna convention, 7 = max)")

    @model_validator(mode="before")
    @classmethod
    def _renamed(cls, data):
        if isinstance(data, dict) and "kernel_split" in data:
            raise ValueError(f"kernel_split is now layout (sign | local_global | ei_pool): write "
                             f"layout: {data['kernel_split']}")
        return data

    @model_validator(mode="after")
    def _layout(self) -> "Dynapse1Options":
        if self.layout == "ei_pool" and (self.pool is None or self.recurrent is None):
            raise ValueError("layout ei_pool expects `pool` (the inhibitory population) and `recurrent` (the ring's "
                             "CAM pattern; a kernel-derived ei_pool is not built yet)")
        if self.layout != "ei_pool" and self.pool is not None:
            raise ValueError(f"expected layout: ei_pool with a pool (got layout {self.layout})")
        far = sorted(d for d in self.recurrent or {} if d > self.populations // 2)
        if far:
            raise ValueError(f"expected population offsets up to {self.populations // 2} on a ring of "
                             f"{self.populations} populations (got {far}) in recurrent")
        on_ring = {t for counts in (self.recurrent or {}).values() for t, n in counts.items() if n}
        if self.recurrent is not None:      # no quantised kernel gives the cue and velocity a unit weight
            on_ring |= {self.cue.synapse} if self.cue.cam_slots else set()
            on_ring |= {self.velocity.synapse} if self.velocity.max_connections else set()
        on_pool = set()
        if self.pool is not None:
            on_ring |= {t for t, n in self.pool.to_ring.items() if n}
            on_pool = {t for t, n in self.pool.from_ring.items() if n}
        self._velocity_weight_realisable(on_ring)
        self._trim_synapse_free(on_ring | on_pool)
        missing = sorted((on_ring - set(self.weights) - self._biased_types("ring"))
                         | (on_pool - set(self.weights) - self._biased_types("inhibitory")))
        if missing:
            raise ValueError(f"expected weights for {', '.join(missing)} (threshold units per CAM entry's pulse): "
                             "the CAM pattern uses them; or set their PS_WEIGHT_* bias under biases")
        return self

    def _velocity_weight_realisable(self, on_ring: set[str]) -> None:
        """velocity.weight scales the velocity synapse's weight bias, which a core shares by every
        CAM entry of that type: a type the recurrent pattern, the pool or the cue also uses cannot
        take another weight (it was ignored without a word: the same spikes at weight 1 and 4)."""
        v = self.velocity
        if v.weight == 1.0 or not v.max_connections:
            return
        if self.recurrent is not None:
            others = {t for counts in self.recurrent.values() for t, n in counts.items() if n}
            others |= {self.cue.synapse} if self.cue.cam_slots else set()
            others |= {t for t, n in self.pool.to_ring.items() if n} if self.pool is not None else set()
        else:
            others = {self.excitatory_synapse, self.inhibitory_synapse} | ({self.cue.synapse} if self.cue.cam_slots
                                                                         else set())
        if self.recurrent is None and v.synapse in self.weights:
            raise ValueError(f"velocity.weight {v.weight:g}: weights.{v.synapse} already sets the velocity synapse's "
                             f"weight (a kernel-derived mapping takes `weights` as given); give one of the two")
        if v.synapse in self._biased_types("ring"):
            raise ValueError(f"velocity.weight {v.weight:g}: biases.ring sets the velocity synapse {v.synapse}'s weight "
                             "bias directly, so there is nothing to scale; give one of the two")
        if v.synapse in others:
            free = sorted({"AMPA", "NMDA"} - others)     # an excitatory type no other entry of the ring uses
            raise ValueError(
                f"velocity.weight {v.weight:g}: the velocity synapse {v.synapse} shares its weight bias with the ring's "
                f"other {v.synapse} entries (a DYNAP-SE1 core has one weight bias per synapse type), so the chip cannot "
                f"weight it apart; give velocity a synapse type of its own ({' or '.join(free) or 'none is free'}) or "
                "weight 1")

    def _trim_synapse_free(self, on_ring: set[str]) -> None:
        """The trim's weight and time constant are its synapse type's, shared by every entry of that
        type on the core: a type the ring already uses would change the ring with every trim."""
        t = self.trim
        if not t.cam_slots:
            return
        used = set(on_ring)
        if self.recurrent is None:
            used |= {self.excitatory_synapse, self.inhibitory_synapse}
            used |= {self.cue.synapse} if self.cue.cam_slots else set()
            used |= {self.velocity.synapse} if self.velocity.max_connections else set()
        if t.synapse in used:
            free = sorted({"AMPA", "NMDA", "GABA_A", "GABA_B"} - used)
            raise ValueError(f"trim.synapse {t.synapse}: the ring already uses it (a core has one weight bias per type, "
                             f"so every trim entry would change the ring's own); give a free type "
                             f"({' or '.join(free) or 'none is free'})")
        if t.synapse in self.weights or t.synapse in self.synapse_tau or t.synapse in self._biased_types("ring"):
            raise ValueError(f"trim.synapse {t.synapse}: weights, synapse_tau or biases.ring already set it; the trim "
                             "sets its own (trim.weight, trim.tau)")

    def _biased_types(self, role: str) -> set[str]:
        """Synapse types whose weight bias the spec sets for `role`."""
        names = {"AMPA": "PS_WEIGHT_EXC_F_N", "NMDA": "PS_WEIGHT_EXC_S_N", "GABA_A": "PS_WEIGHT_INH_F_N",
                 "GABA_B": "PS_WEIGHT_INH_S_N"}
        return {t for t, b in names.items() if b in self.biases.get(role, {})}

    def synapse_tau_s(self, tau_syn_s: float) -> dict[str, float]:
        """Every synapse type's time constant (s): the spec's per type, else the ring's tau_syn."""
        out = {t: float(self.synapse_tau.get(t, tau_syn_s)) for t in ("AMPA", "NMDA", "GABA_A", "GABA_B")}
        if self.trim.cam_slots:
            out[self.trim.synapse] = float(self.trim.tau)
        return out


class Targets(Strict):
    """One optional section per target with options. The bundled targets' are fields here; a
    target registered later (`ringc.backends.register`) brings its own options model
    (`Target.options_model`) and its section is checked against that, so adding a target
    touches neither this model nor the spec layer."""

    model_config = ConfigDict(extra="allow", frozen=True, allow_inf_nan=False)
    brian2: Brian2Options = Brian2Options()
    dynapse1: Dynapse1Options = Dynapse1Options()

    @model_validator(mode="after")
    def _registered_sections(self) -> "Targets":
        extra = self.__pydantic_extra__ or {}
        if not extra:
            return self
        import difflib

        from pydantic import ValidationError

        from ..backends import options_models

        models = options_models(exclude=set(type(self).model_fields))
        known = [*type(self).model_fields, *models]
        for name, value in extra.items():
            if name not in models:
                close = difflib.get_close_matches(name, known, n=1)
                raise ValueError(f"expected a section of a target with options ({', '.join(known)}) (got {name!r})"
                                 + (f"; did you mean {close[0]!r}?" if close else ""))
            try:
                extra[name] = models[name].model_validate(value)
            except ValidationError as exc:
                from ..errors import expected_message

                first = exc.errors(include_url=False)[0]
                where = ".".join(str(p) for p in ("targets", name, *first["loc"]))
                raise ValueError(f"{expected_message(first['msg'])} at {where} (got {first.get('input')!r})") from None
        return self


JOINT_SECTIONS = ("description", "ring", "kernel", "joint_limits", "cue", "velocity", "readout")
"""The sections a joint of a multi-joint spec may set for itself (the rest is the network's)."""


class Spec(Strict):
    format: Literal["ringc.spec"] = SPEC_FORMAT
    version: Literal[1] = SPEC_VERSION
    name: str = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$", description="identifier; names generated files")
    description: str = ""
    ring: Ring = Ring()
    kernel: Kernel = Kernel()
    joint_limits: JointLimits | None = None
    cue: Cue = Cue()
    velocity: Velocity = NoVelocity(kind="none")
    readout: Readout = Readout()
    simulation: Simulation = Simulation()
    targets: Targets = Targets()
    joints: list["Joint"] | None = Field(None, min_length=1, description="several joints, one ring each, in one "
                                       "network; the sections above are their defaults")

    @model_validator(mode="after")
    def _distinct_joints(self) -> "Spec":
        names = [j.name for j in self.joints or ()]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"expected distinct joint names (got {', '.join(twice)} more than once)")
        return self

    def joint_specs(self) -> list["Spec"]:
        """One single-ring Spec per joint (named after it), or [self] for a one-ring spec."""
        if not self.joints:
            return [self]
        base = self.model_dump(mode="json", exclude={"joints"})
        return [Spec.model_validate({**base, "name": j.name,
                                     **{k: v for k, v in j.model_dump(mode="json").items()
                                        if k in JOINT_SECTIONS and k in j.model_fields_set}})
                for j in self.joints]

    def joint(self, name: str) -> "Spec":
        """The single-ring Spec of joint `name`."""
        for spec in self.joint_specs():
            if spec.name == name:
                return spec
        raise KeyError(name)


Joint = create_model(
    "Joint", __base__=Strict,
    __doc__="""One joint of a multi-joint spec: its ring. Every section left out is the spec's own
    (top level); `joint_limits: null` makes this joint unbounded under a bounded top level.""",
    name=(str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$", description="the joint's (and its ring's) name")),
    **{section: (Spec.model_fields[section].annotation, Spec.model_fields[section]) for section in JOINT_SECTIONS})
Spec.model_rebuild()
