"""The Brian2 network behaves like the paper's ring (spikes from real simulations)."""
from __future__ import annotations

import importlib.util
import sys

import numpy as np
import pytest
from helpers import decoded_deg, decoded_many, with_cue

import ringc
from ringc.analysis import bump_velocity, line_fit
from ringc.backends.brian2 import emit_module
from ringc.trajectories.signals import velocity_signal


@pytest.mark.parametrize("velocity", [1.5, -1.5])
def test_velocity_sign_moves_bump_the_same_way(paper_spec, velocity):
    time_s, angle = decoded_deg(paper_spec, 1.0, velocity=velocity)
    fit = bump_velocity(time_s, np.radians(angle), 0.2, 1.0)
    assert np.sign(fit.slope) == np.sign(velocity)
    assert abs(fit.slope) > 0.5 * abs(velocity)


CUES = [0.0, 90.0, 200.0, 315.0]


@pytest.fixture(scope="module")
def held(paper_spec):
    """The paper ring cued at each angle, 5 s at v = 0 (one network, a ring each)."""
    return dict(zip(CUES, decoded_many([(with_cue(paper_spec, c), 0.0) for c in CUES], 5.0)))


@pytest.mark.long
@pytest.mark.parametrize("cue_deg", CUES)
def test_bump_persists_5_s_at_the_cue(held, cue_deg):
    time_s, angle = held[cue_deg]
    after_cue = time_s > 0.15
    assert np.isfinite(angle[after_cue]).all(), "bump died"
    error = np.abs((angle[after_cue] - cue_deg + 180) % 360 - 180)
    assert error.max() <= 10.0


@pytest.mark.long
def test_bump_speed_is_linear_in_velocity(paper_spec, record_property):
    velocities = np.array([0.5, 1.0, 2.0, 3.0, 4.0])
    speeds = []
    for v in velocities:
        time_s, angle = decoded_deg(paper_spec, 1.5, velocity=float(v))
        speeds.append(bump_velocity(time_s, np.radians(angle), 0.4, 1.5).slope)
    fit = line_fit(velocities, speeds)
    record_property("gain_rad_per_s_per_unit_v", fit.slope)
    record_property("r_squared", fit.r_squared)
    print(f"bump speed = {fit.slope:.3f} v + {fit.intercept:.3f} rad/s, R^2 = {fit.r_squared:.4f}")
    assert fit.r_squared >= 0.98
    assert 0.5 < fit.slope < 2.0


def _import_generated(path, name):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def test_generated_module_gives_identical_spikes(paper_spec, tmp_path):
    noisy = paper_spec.model_copy(update={
        "name": "noisy_ring",
        "ring": paper_spec.ring.model_copy(update={"neuron": paper_spec.ring.neuron.model_copy(
            update={"noise_sigma": 0.1, "initial_v": "uniform"})}),
        "simulation": paper_spec.simulation.model_copy(update={"seed": 7}),
    })
    velocity = np.concatenate([np.zeros(100), np.full(700, 1.2)])  # 1 ms samples, 0.8 s
    in_memory = ringc.compile(noisy).run(0.8, velocity=velocity)

    paths = emit_module(ringc.build_ir(noisy), velocity_signal(noisy), tmp_path, spec_origin="test")
    module = _import_generated(paths[0], "noisy_ring_generated")
    import brian2 as b2

    handles = module.build(velocity_rad_per_s=velocity)
    handles.network.run(0.8 * b2.second, namespace={})
    assert len(in_memory.spike_times_s) > 1000
    assert np.array_equal(np.asarray(handles.spikes.i[:]), in_memory.spike_indices)
    assert np.array_equal(np.asarray(handles.spikes.t / b2.second), in_memory.spike_times_s)
    assert "tau_syn_s" in module.__doc__ and "g_inh = -16.46" in module.__doc__


def test_seed_changes_noisy_spikes(paper_spec):
    def spikes(seed):
        spec = paper_spec.model_copy(update={
            "ring": paper_spec.ring.model_copy(update={"neuron": paper_spec.ring.neuron.model_copy(
                update={"noise_sigma": 0.1})}),
            "simulation": paper_spec.simulation.model_copy(update={"seed": seed})})
        return ringc.compile(spec).run(0.3).spike_indices
    first, again, other = spikes(3), spikes(3), spikes(4)
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)


def test_run_continues_with_new_velocity(paper_spec):
    model = ringc.compile(paper_spec)
    model.run(0.5, velocity=0.0)
    result = model.run(0.5, velocity=2.0)
    assert result.duration_s == pytest.approx(1.0)
    trace = ringc.decode(result)
    before = trace.angle_rad[(trace.time_s > 0.2) & (trace.time_s <= 0.5)]
    assert np.ptp(np.degrees(before)) < 1.0
    assert bump_velocity(trace.time_s, trace.angle_rad, 0.6, 1.0).slope > 1.0
    for bad in (float("nan"), -1.0, "2 s", None):          # before: Brian2's "cannot convert float NaN to integer"
        with pytest.raises(ringc.errors.BackendError, match="expected a finite number of seconds >= 0"):
            model.run(bad)
    assert model.run(np.float32(0.1)).duration_s == pytest.approx(1.1)     # a NumPy number is a number


@pytest.mark.long
def test_cpp_standalone_matches_runtime(paper_spec, tmp_path, monkeypatch):
    monkeypatch.setenv("RINGC_CACHE_DIR", str(tmp_path / "cache"))
    velocity = np.concatenate([np.zeros(200), np.full(300, -1.0)])
    runtime = ringc.compile(paper_spec).run(0.5, velocity=velocity)
    model = ringc.compile(paper_spec, device="cpp_standalone")
    standalone = model.run(0.5, velocity=velocity)
    build_dirs = list((tmp_path / "cache" / "brian2-standalone").iterdir())
    assert len(build_dirs) == 1 and len(build_dirs[0].name) == 16  # content-addressed
    assert np.array_equal(standalone.spike_indices, runtime.spike_indices)
    assert np.allclose(standalone.spike_times_s, runtime.spike_times_s)
    with pytest.raises(ringc.errors.BackendError, match="runs once"):
        model.run(0.1)
    # another input of the same length: the same build (run_args), the other input's spikes
    other = np.concatenate([np.zeros(200), np.full(300, 2.0)])
    again = ringc.compile(paper_spec, device="cpp_standalone").run(0.5, velocity=other)
    assert list((tmp_path / "cache" / "brian2-standalone").iterdir()) == build_dirs
    assert np.array_equal(again.spike_indices, ringc.compile(paper_spec).run(0.5, velocity=other).spike_indices)
    assert not np.array_equal(again.spike_indices, standalone.spike_indices)
