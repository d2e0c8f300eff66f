"""In-memory Brian2 model: an explicit brian2.Network plus handles and run()."""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import BackendError, checked_duration_s
from ...ir import IR
from ...trajectories.signals import VELOCITY_STEP_S, Signal
from .inputs import network_inputs, single_ring, velocity_columns


def cache_root() -> Path:
    """Persistent cache for generated code: $RINGC_CACHE_DIR or ~/.cache/ringc."""
    return Path(os.environ.get("RINGC_CACHE_DIR", Path.home() / ".cache" / "ringc"))


def content_hash(params: dict, arrays: dict, velocity: np.ndarray) -> str:
    digest = hashlib.sha256(json.dumps(params, sort_keys=True).encode())
    for key in sorted(arrays):
        digest.update(key.encode())
        digest.update(np.ascontiguousarray(arrays[key], dtype=float).tobytes())
    digest.update(np.ascontiguousarray(velocity, dtype=float).tobytes())
    return digest.hexdigest()[:16]


@dataclass(frozen=True)
class RunResult:
    """Spikes of one ring over [0, duration_s), with what is needed to decode them."""

    spike_times_s: np.ndarray
    spike_indices: np.ndarray
    preferred_angle_rad: np.ndarray
    duration_s: float
    joint_centre_rad: float
    velocity: Signal
    pva_window_s: float
    readout_step_s: float
    joint_limits_rad: tuple[float, float] | None = None


def _progress_reporter(total_s: float):
    from ...progress import Progress

    progress = Progress(f"simulating {total_s:g} s")

    def report(elapsed, completed, start, duration):
        progress.show(float(completed))
    return report


def _refuse_truncated(reached_s: float, target_s: float) -> None:
    """Brian2 turns Ctrl-C into "stop the run": the network returns early as if
    done. A truncated run would be saved as complete, so it becomes an interruption."""
    if reached_s < target_s - 1e-9:
        from ...errors import Interrupted

        raise Interrupted("SIGINT", f"the simulation stopped at {reached_s:.3f} s of {target_s:.3f} s")


def _columns(value, rings: list[str], samples: int | None) -> np.ndarray | None:
    """A velocity given for the rings as [samples, rings]: None (keep), a number or a 1-D array
    (every ring), a 2-D array (a column per ring) or a dict ring name -> number | 1-D array."""
    if value is None:
        return None
    if isinstance(value, dict):
        unknown = sorted(set(value) - set(rings))
        if unknown:
            raise BackendError(f"velocity for unknown rings {unknown}; the rings are {rings}")
        columns = [value.get(name, 0.0) for name in rings]
        length = samples or max((np.size(c) for c in columns if not np.isscalar(c)), default=1)
        return np.stack([np.full(length, float(c)) if np.isscalar(c) else np.asarray(c, float) for c in columns],
                        axis=1)
    if np.isscalar(value):
        return np.full((samples or 1, len(rings)), float(value))
    values = np.asarray(value, float)
    return np.repeat(values[:, None], len(rings), axis=1) if values.ndim == 1 else values


class Brian2Model:
    """Compiled rings in one brian2.Network: one joint's ring, several joints, or B trials of
    one ring. `run(duration_s, velocity=...)` simulates further and returns all spikes so far
    (one ring); `run_all` returns one RunResult per ring; `network` and `handles` are the
    Brian2 objects. `velocity` is a Signal for every ring, or a dict ring name -> Signal."""

    def __init__(self, ir: IR, velocity, device: str = "runtime", codegen: str = "numpy"):
        import brian2 as b2

        self.ir = ir
        self.rings = list(ir.rings)
        self.params, self.ring_params, self.arrays = network_inputs(ir)
        self.offsets = np.concatenate([[0], np.cumsum([r.size for r in self.rings])]).astype(int)
        self.device = device
        self._velocity = velocity_columns(ir, velocity)
        self._b2 = b2
        self._ran = False
        self.handles = None
        if device == "runtime":
            b2.prefs.codegen.target = codegen
            if codegen == "cython":
                b2.prefs.codegen.runtime.cython.cache_dir = str(cache_root() / "cython")
            self.handles = self._build()
        elif device != "cpp_standalone":
            raise BackendError(f"unknown brian2 device {device!r}; expected runtime or cpp_standalone")

    @property
    def ring(self):
        """The one ring of a single-ring model."""
        return single_ring(self.ir)

    @property
    def network(self):
        return None if self.handles is None else self.handles.network

    def _build(self):
        return self._build_with(self._velocity)

    def _build_with(self, velocity: np.ndarray):
        from .network_code import build_network

        return build_network(self.params, self.ring_params, self.arrays, velocity, VELOCITY_STEP_S, name=self.ir.name)

    def _now_s(self) -> float:
        return 0.0 if self.handles is None else float(self.handles.network.t / self._b2.second)

    def _set_velocity(self, velocity, now_s: float, duration_s: float) -> None:
        """Velocity from now on: None keeps the current signal; a number is constant; an array
        is sampled every VELOCITY_STEP_S starting now (see _columns for several rings)."""
        start = int(round(now_s / VELOCITY_STEP_S))
        stop = start + int(np.ceil(duration_s / VELOCITY_STEP_S - 1e-9))
        samples = _columns(velocity, self.ir.ring_names, stop - start)
        if samples is None:
            needed = stop - len(self._velocity)
            if needed > 0:
                self._velocity = np.concatenate([self._velocity, np.repeat(self._velocity[-1:], needed, axis=0)])
            return
        gap = np.zeros((max(0, start - len(self._velocity)), len(self.rings)))
        self._velocity = np.concatenate([self._velocity[:start], gap, samples])

    def run(self, duration_s: float, velocity=None, progress: bool = False) -> RunResult:
        """Simulate duration_s more of a single-ring model; all its spikes so far."""
        name = self.ring.name
        return self.run_all(duration_s, velocity, progress)[name]

    def run_all(self, duration_s: float, velocity=None, progress: bool = False) -> dict[str, RunResult]:
        """Simulate duration_s more of every ring; per ring name, all its spikes so far."""
        from ... import cost
        from ...signals import raise_if_signalled

        raise_if_signalled()       # a Ctrl-C dropped while the network was built: do not start
        checked_duration_s(duration_s, BackendError)
        cost.check(cost.brian2_run(int(self.offsets[-1]), duration_s, self.ir.dt_s,
                                   synapses=sum(float(r.size) ** 2 for r in self.rings)))
        b2 = self._b2
        now = self._now_s()
        self._set_velocity(velocity, now, duration_s)
        report = _progress_reporter(duration_s) if progress else None
        if self.device == "cpp_standalone":
            return self._run_standalone(duration_s, report)
        self.handles.set_velocity(self._velocity, VELOCITY_STEP_S)
        target_s = now + duration_s
        self.handles.network.run(duration_s * b2.second, report=report, report_period=1 * b2.second,
                                 namespace={})
        _refuse_truncated(float(self.handles.network.t / b2.second), target_s)
        return self._results(self.handles)

    def _run_standalone(self, duration_s: float, report) -> dict[str, RunResult]:
        """One build per network and input length: the project is keyed by everything but the
        velocity values, built with zero velocity, and each run hands the real v+/v- to the
        compiled binary as run_args (Brian2 >= 2.6), so runs with other inputs compile nothing."""
        b2 = self._b2
        if self._ran:
            raise BackendError("a cpp_standalone model runs once; compile again for another run")
        build_dir = cache_root() / "brian2-standalone" / content_hash(
            {"network": self.params, "rings": self.ring_params}, self.arrays, np.asarray(self._velocity.shape))
        b2.set_device("cpp_standalone", directory=str(build_dir), build_on_run=False)
        try:
            self.handles = self._build_with(np.zeros_like(self._velocity))
            self.handles.network.run(duration_s * b2.second, report="text" if report else None, namespace={})
            b2.device.build(directory=str(build_dir), compile=True, run=False)
            positive, negative = self.handles.velocity_inputs(self._velocity)
            namespace = self.handles.namespace
            b2.device.run(directory=str(build_dir), with_output=bool(report),
                          run_args={namespace["velocity_pos"]: positive, namespace["velocity_neg"]: negative})
            results = self._results(self.handles)
        finally:
            b2.device.reinit()
            b2.device.activate()
            b2.set_device("runtime")
        self._ran = True
        return results

    def _results(self, handles) -> dict[str, RunResult]:
        b2 = self._b2
        duration = float(handles.network.t / b2.second)
        times = np.asarray(handles.spikes.t / b2.second, dtype=float)
        indices = np.asarray(handles.spikes.i[:], dtype=int)
        samples = int(round(duration / VELOCITY_STEP_S))
        out = {}
        for r, ring in enumerate(self.rings):
            lo, hi = self.offsets[r], self.offsets[r + 1]
            mine = (indices >= lo) & (indices < hi)
            limits = ring.population.joint_limits_rad
            out[ring.name] = RunResult(
                spike_times_s=times[mine], spike_indices=indices[mine] - lo,
                preferred_angle_rad=self.arrays["preferred_angle_rad"][lo:hi],
                duration_s=duration, joint_centre_rad=float(ring.population.joint_centre_rad),
                velocity=Signal(VELOCITY_STEP_S, self._velocity[:samples, r].copy()),
                pva_window_s=float(ring.readout.window_s), readout_step_s=float(ring.readout.step_s),
                joint_limits_rad=None if limits is None else (float(limits[0]), float(limits[1])))
        return out


def batch_model(specs, names: list[str], velocities: dict | None = None, codegen: str = "numpy") -> Brian2Model:
    """The specs' rings, renamed `names`, as one Brian2 network (B trials, or points of a sweep):
    velocities maps a name to its Signal (default: each spec's own velocity input); codegen:
    Brian2's runtime target (numpy or cython)."""
    from ... import build_ir
    from ...ir import join
    from ...trajectories.signals import velocity_signal

    ir = join([build_ir(spec) for spec in specs], "batch", ring_names=names)
    return Brian2Model(ir, velocities or {name: velocity_signal(spec) for name, spec in zip(names, specs)},
                       codegen=codegen)
