"""Several rings in one Brian2 network (joints, or trials of one ring): block-diagonal, a
velocity per ring, each ring exactly as it runs alone."""
from __future__ import annotations

import numpy as np
import pytest

import ringc
from ringc.analysis import bump_velocity
from ringc.backends.brian2.model import Brian2Model
from ringc.ir import join
from ringc.trajectories.signals import VELOCITY_STEP_S, Signal


def _spec(base, name, neurons, cue_deg, seed=1):
    return base.model_copy(update={
        "name": name,
        "ring": base.ring.model_copy(update={"neurons": neurons, "neuron": base.ring.neuron.model_copy(
            update={"initial_v": "uniform"})}),
        "cue": base.cue.model_copy(update={"angle": float(np.radians(cue_deg))}),
        "simulation": base.simulation.model_copy(update={"seed": seed})})


def _alone(spec, velocity_rad_s, duration_s):
    return ringc.compile(spec).run(duration_s, velocity=velocity_rad_s)


@pytest.mark.long
def test_two_rings_in_one_network_move_independently_and_match_each_alone(paper_spec):
    """Different sizes, cues, seeds and velocities: the network's rings give the alone runs' spikes."""
    a = _spec(paper_spec, "fast", 120, 90, seed=3)
    b = _spec(paper_spec, "still", 60, 200, seed=4)
    duration = 1.0
    va = np.concatenate([np.zeros(200), np.full(800, 3.0)])      # 1 ms samples
    vb = np.zeros(1000)
    ir = join([ringc.build_ir(a), ringc.build_ir(b)], "pair")
    model = Brian2Model(ir, {"fast": Signal(VELOCITY_STEP_S, va), "still": Signal(VELOCITY_STEP_S, vb)})
    together = model.run_all(duration)
    for spec, velocity in ((a, va), (b, vb)):
        alone = _alone(spec, velocity, duration)
        mine = together[spec.name]
        assert len(alone.spike_times_s) > 500
        assert np.array_equal(mine.spike_indices, alone.spike_indices)
        assert np.array_equal(mine.spike_times_s, alone.spike_times_s)
    traces = ringc.decode(together)
    assert bump_velocity(traces["fast"].time_s, traces["fast"].angle_rad, 0.4, 1.0).slope > 1.0
    assert abs(bump_velocity(traces["still"].time_s, traces["still"].angle_rad, 0.4, 1.0).slope) < 0.2


def test_trials_of_one_spec_get_their_own_names_and_velocities(paper_spec):
    """B trials of one ring: one network, a velocity column per trial, a result per trial."""
    spec = _spec(paper_spec, "trial", 60, 90)
    ir = join([ringc.build_ir(spec)] * 3, "batch", ring_names=["t0", "t1", "t2"])
    assert ir.ring_names == ["t0", "t1", "t2"] and ir.rings[1].recurrent.modulator == "t1.velocity"
    model = Brian2Model(ir, Signal(VELOCITY_STEP_S, np.zeros(500)))
    results = model.run_all(0.5, velocity={"t0": -2.0, "t1": 0.0, "t2": 2.0})
    alone = _alone(spec, 2.0, 0.5)
    assert np.array_equal(results["t2"].spike_indices, alone.spike_indices)
    assert not np.array_equal(results["t0"].spike_indices, results["t2"].spike_indices)
    with pytest.raises(ringc.errors.BackendError, match="run_all"):
        model.run(0.1)
