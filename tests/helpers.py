"""Test helpers: bundled spec paths and spec variants built in code."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
PAPER_SPEC = SPECS / "paper_ring120.yaml"
NECK_SPEC = SPECS / "icub_neck_yaw.yaml"
RING40_SPEC = SPECS / "dynapse1_ring40.yaml"
DATA = ROOT / "tests" / "data"
STANDIN = ROOT / "tests" / "samna_standin"      # the strict samna stand-in (the `samna` fixture, conftest.py)


class FakeClock:
    """time.monotonic / time.sleep for the bundle's loader: a recording of T s takes no wall time."""

    def __init__(self):
        self.now = 0.0

    def monotonic(self):
        return self.now

    def sleep(self, seconds):
        self.now += seconds


def dynapse1_spec(name: str, joint_limits=None, **dynapse1):
    """A spec whose targets.dynapse1 section is `dynapse1` (plain values, SI units), with
    ring.neurons equal to the chip mapping's size (no DRC203 coarsening warning)."""
    from ringc.spec import Spec

    neurons = dynapse1.get("populations", 10) * dynapse1.get("neurons_per_population", 4)
    return Spec.model_validate({"name": name, "joint_limits": joint_limits, "ring": {"neurons": neurons},
                                "targets": {"dynapse1": dynapse1}})


def with_cue(spec, angle_deg: float):
    return spec.model_copy(update={"cue": spec.cue.model_copy(update={"angle": math.radians(angle_deg)})})


def decoded_deg(spec, duration_s: float, velocity=0.0) -> tuple[np.ndarray, np.ndarray]:
    """(time_s, decoded angle in deg) of a Brian2 run of spec."""
    import ringc

    trace = ringc.decode(ringc.compile(spec).run(duration_s, velocity=velocity))
    return trace.time_s, np.degrees(trace.angle_rad)


def decoded_many(cases, duration_s: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """decoded_deg of each (spec, constant velocity), all as rings of one Brian2 network (each
    ring gives the spikes of its own run): parametrized tests share one simulation."""
    import ringc
    from ringc.backends.brian2.model import batch_model

    names = [f"case{i}" for i in range(len(cases))]
    model = batch_model([spec for spec, _ in cases], names)
    results = model.run_all(duration_s, velocity={name: float(v) for name, (_, v) in zip(names, cases)})
    traces = ringc.decode(results)
    return [(traces[name].time_s, np.degrees(traces[name].angle_rad)) for name in names]


def profile_document(seed: int = 4, rate_seed: int = 3) -> dict:
    """A probe.json (`ringc probe --cores all`) of chip 0 measured on mismatch seed `seed`: rates alone
    lognormal around 80 Hz (CV ~0.3), 5 % silent."""
    rng = np.random.default_rng(rate_seed)
    rates = 80.0 * rng.lognormal(0.0, 0.3, (4, 256))
    rates[rng.random((4, 256)) < 0.05] = 0.0
    return {"format": "ringc.dynapse1.probe", "version": 1, "mismatch_seed": seed,
            "neurons": [{"chip": 0, "core": core, "neuron": n, "rate_hz": float(rates[core, n]),
                         "rate_low_hz": float(rates[core, n]) / 2} for core in range(4) for n in range(256)]}
