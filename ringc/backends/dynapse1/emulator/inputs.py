"""Host-side inputs: FPGA spike trains and the velocity-connection schedule.

FPGA events carry ISIs in ticks of isi_base/90 us (facts 1.6), so every
generated spike time is rounded to a tick, then to the emulator's step. The cue
is a Gaussian over populations, turned into spikes as the paper did by a LIF
relay per population (constant current -> regular train at the LIF rate), or
as regular or Poisson trains at the Gaussian's rates."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ....ir.lower import wrap_angle


@dataclass(frozen=True)
class Train:
    generator_id: int
    times_s: np.ndarray


@dataclass
class HostSchedule:
    """k(t) as steps [(t_s, k), ...] and the FPGA trains; k = 0 before the first step. resets:
    [(start_s, stop_s, ((chip, core), ...))]: from start to stop the host holds those cores'
    IF_TAU1_N at its largest current, which silences their neurons (the paper group's reset
    between runs: ut.set_neuron_tau1(..., (7, 255)) for 0.5 s), then restores it."""

    k_steps: list[tuple[float, int]] = field(default_factory=list)
    trains: list[Train] = field(default_factory=list)
    resets: list[tuple[float, float, tuple]] = field(default_factory=list)

    def k_changes(self) -> list[tuple[float, int]]:
        return sorted(self.k_steps)


RELAY_TAU_S = 0.01           # the host's LIF relay neuron (the spec's verified LIF set)
RELAY_REFRACTORY_S = 0.002


def lif_relay_rate_hz(current: float, tau_s: float = RELAY_TAU_S, refractory_s: float = RELAY_REFRACTORY_S) -> float:
    """Rate of a LIF (threshold 1, reset 0) under constant current (threshold units):
    1 / (t_ref + tau ln(I / (I - 1))) above threshold, 0 below."""
    if current <= 1.0:
        return 0.0
    return 1.0 / (refractory_s + tau_s * math.log(current / (current - 1.0)))


def lif_relay_current(rate_hz: float, tau_s: float = RELAY_TAU_S, refractory_s: float = RELAY_REFRACTORY_S) -> float:
    """The constant current at which the relay fires at rate_hz (inverse of lif_relay_rate_hz)."""
    if not 0 < rate_hz < 1.0 / refractory_s:
        raise ValueError(f"a LIF relay with a {refractory_s * 1e3:g} ms refractory period fires at 0-"
                         f"{1 / refractory_s:g} Hz (asked {rate_hz:g} Hz)")
    return 1.0 / (1.0 - math.exp(-(1.0 / rate_hz - refractory_s) / tau_s))


def regular_train(rate_hz: float, start_s: float, stop_s: float, tick_s: float) -> np.ndarray:
    if rate_hz <= 0 or stop_s <= start_s:
        return np.zeros(0)
    isi_ticks = max(1, round(1.0 / (rate_hz * tick_s)))
    isi = isi_ticks * tick_s
    return start_s + isi * np.arange(int(math.ceil((stop_s - start_s) / isi - 1e-9)))


def poisson_train(rate_hz: float, start_s: float, stop_s: float, tick_s: float, rng: np.random.Generator) -> np.ndarray:
    if rate_hz <= 0 or stop_s <= start_s:
        return np.zeros(0)
    n = rng.poisson(rate_hz * (stop_s - start_s))
    return np.unique(np.round(np.sort(rng.uniform(start_s, stop_s, n)) / tick_s) * tick_s)


def cue_trains(placement, ring: str, cue_angle_rad: float, start_s: float, duration_s: float, *,
               kind: str = "relay", peak_rate_hz: float | None = None, width_rad: float | None = None,
               tick_s: float = 1e-5, rng: np.random.Generator | None = None) -> list[Train]:
    """One train per cue generator of `ring`: a Gaussian over its populations centred at cue_angle_rad.

    kind: `relay` (LIF relay: Gaussian current whose peak gives peak_rate_hz), `regular`, `poisson`."""
    record = placement.ring(ring)
    peak = record["cue_peak_rate_hz"] if peak_rate_hz is None else peak_rate_hz
    width = math.radians(record["cue_width_deg"]) if width_rad is None else width_rad
    angles = np.radians(record["population_angle_deg"])
    gauss = np.exp(-0.5 * (wrap_angle(angles - cue_angle_rad) / width) ** 2)
    if kind == "relay":
        # the current whose LIF rate is the peak rate, scaled by the Gaussian
        i_peak = lif_relay_current(min(peak, 0.95 / RELAY_REFRACTORY_S))
        rates = np.array([lif_relay_rate_hz(i_peak * g) for g in gauss])
    else:
        rates = peak * gauss
    rng = rng or np.random.default_rng(0)
    out = []
    for g in placement.spike_generators:
        if g.get("ring") != ring or g.get("role") != "cue":
            continue
        rate = float(rates[g["population"]])
        times = (poisson_train(rate, start_s, start_s + duration_s, tick_s, rng) if kind == "poisson"
                 else regular_train(rate, start_s, start_s + duration_s, tick_s))
        out.append(Train(g["id"], times))
    return out
