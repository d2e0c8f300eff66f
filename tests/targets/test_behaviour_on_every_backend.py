"""Behaviours that a ring must show whatever runs it, checked on Brian2 and on the emulated
DYNAP-SE1 chip through one fixture: a cued bump holds near its cue, and a positive
velocity input moves it towards larger angles (a negative one the other way)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from helpers import PAPER_SPEC, RING40_SPEC


@dataclass
class Ring:
    """One backend's ring: `run(seconds, direction)` -> (time_s, decoded angle rad) with the
    velocity input off (0) or on in a direction (+1 / -1) after the cue."""

    name: str
    cue_rad: float
    spacing_deg: float      # the angular lattice: neurons (Brian2) or populations (chip) apart
    run: object


def _brian2_ring() -> Ring:
    import ringc
    from ringc.spec import load_spec

    spec = load_spec(PAPER_SPEC)

    def run(seconds: float, direction: int):
        model = ringc.compile(spec)
        model.run(0.2)
        trace = ringc.decode(model.run(seconds - 0.2, velocity=1.5 * direction))
        return trace.time_s, trace.angle_rad

    return Ring("brian2", spec.cue.angle, 360.0 / spec.ring.neurons, run)


def _chip_ring() -> Ring:
    from ringc import compile_loaded
    from ringc.backends.dynapse1.experiments.protocols import ChipSession
    from ringc.spec import load_spec

    spec = load_spec(RING40_SPEC)
    compiled = compile_loaded(spec, RING40_SPEC, "dynapse1")
    session = ChipSession(compiled.placement, mismatch_seed=1)
    cue_population = int(np.argmin(np.abs(np.angle(np.exp(1j * (session.angles - spec.cue.angle))))))

    def run(seconds: float, direction: int):
        steps = [(1.0, direction * session.max_k)] if direction else []
        _, trace = session.run(seconds, cue_population, k_steps=steps, seed=3)
        return trace.time_s, trace.angle_rad

    return Ring("dynapse1", float(session.angles[cue_population]), 360.0 / session.populations, run)


@pytest.fixture(scope="module", params=["brian2", "dynapse1"])
def ring(request) -> Ring:
    return _brian2_ring() if request.param == "brian2" else _chip_ring()


def _error_deg(angle_rad, reference_rad) -> np.ndarray:
    return np.degrees(np.abs(np.angle(np.exp(1j * (np.asarray(angle_rad) - reference_rad)))))


@pytest.mark.long
def test_a_cued_bump_holds_near_the_cue_and_stays_put(ring):
    """Near: within two lattice steps (mismatch pins a chip bump up to ~1.5 populations from its
    cue, the drift protocol's figure); stays put: it neither dies nor wanders (< 5 deg/s)."""
    time_s, angle = ring.run(4.0, 0)
    late = time_s > 1.5
    assert np.isfinite(angle[late]).mean() > 0.9, f"{ring.name}: the bump died"
    assert np.median(_error_deg(angle[late], ring.cue_rad)) <= max(20.0, 2 * ring.spacing_deg), ring.name
    held = late & np.isfinite(angle)
    wander = np.polyfit(time_s[held], np.unwrap(angle[held]), 1)[0]
    assert abs(math.degrees(wander)) < 5.0, (ring.name, math.degrees(wander))


@pytest.mark.long
@pytest.mark.parametrize("direction", [1, -1])
def test_velocity_moves_the_bump_in_its_direction(ring, direction):
    time_s, angle = ring.run(4.0, direction)
    keep = (time_s > 1.2) & np.isfinite(angle)
    slope = np.polyfit(time_s[keep], np.unwrap(angle[keep]), 1)[0]
    assert math.copysign(1.0, slope) == direction and abs(math.degrees(slope)) > 20.0, (ring.name, math.degrees(slope))
