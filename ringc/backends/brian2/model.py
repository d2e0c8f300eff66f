"""In-memory Brian2 model: an explicit brian2.Network plus handles and run()."""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import BackendError
from ...ir import IR
from ...trajectories.signals import VELOCITY_STEP_S, Signal
from .inputs import network_inputs, single_ring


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


class Brian2Model:
    """A compiled ring. `run(duration_s, velocity=...)` simulates further and
    returns all spikes so far; `network` and `handles` are the Brian2 objects."""

    def __init__(self, ir: IR, velocity: Signal, device: str = "runtime", codegen: str = "numpy"):
        import brian2 as b2

        self.ir = ir
        self.ring = single_ring(ir)
        self.params, self.arrays = network_inputs(ir)
        self.device = device
        self._velocity = velocity.values.copy()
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
    def network(self):
        return None if self.handles is None else self.handles.network

    def _build(self):
        from .network_code import build_network

        return build_network(self.params, self.arrays, self._velocity, VELOCITY_STEP_S, name=self.ring.name)

    def _now_s(self) -> float:
        return 0.0 if self.handles is None else float(self.handles.network.t / self._b2.second)

    def _set_velocity(self, velocity, now_s: float, duration_s: float) -> None:
        """Velocity from now on: None keeps the current signal; a number is constant; an array
        is sampled every VELOCITY_STEP_S starting now."""
        start = int(round(now_s / VELOCITY_STEP_S))
        stop = start + int(np.ceil(duration_s / VELOCITY_STEP_S - 1e-9))
        if velocity is None:
            needed = stop - len(self._velocity)
            if needed > 0:
                self._velocity = np.concatenate([self._velocity, np.full(needed, self._velocity[-1])])
            return
        samples = np.full(stop - start, float(velocity)) if np.isscalar(velocity) else np.asarray(velocity, float)
        self._velocity = np.concatenate([self._velocity[:start], np.zeros(max(0, start - len(self._velocity))), samples])

    def run(self, duration_s: float, velocity=None, progress: bool = False) -> RunResult:
        from ... import cost

        cost.check(cost.brian2_run(self.ring.size, duration_s, self.ir.dt_s))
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
        return self._result(self.handles)

    def _run_standalone(self, duration_s: float, report) -> RunResult:
        b2 = self._b2
        if self._ran:
            raise BackendError("a cpp_standalone model runs once; compile again for another run")
        build_dir = cache_root() / "brian2-standalone" / content_hash(self.params, self.arrays, self._velocity)
        b2.set_device("cpp_standalone", directory=str(build_dir), build_on_run=True)
        try:
            self.handles = self._build()
            self.handles.network.run(duration_s * b2.second, report="text" if report else None, namespace={})
            result = self._result(self.handles)
        finally:
            b2.device.reinit()
            b2.device.activate()
            b2.set_device("runtime")
        self._ran = True
        return result

    def _result(self, handles) -> RunResult:
        b2 = self._b2
        duration = float(handles.network.t / b2.second)
        readout = self.ring.readout
        limits = self.ring.population.joint_limits_rad
        return RunResult(
            spike_times_s=np.asarray(handles.spikes.t / b2.second, dtype=float),
            spike_indices=np.asarray(handles.spikes.i[:], dtype=int),
            preferred_angle_rad=self.arrays["preferred_angle_rad"],
            duration_s=duration,
            joint_centre_rad=float(self.ring.population.joint_centre_rad),
            velocity=Signal(VELOCITY_STEP_S, self._velocity[: int(round(duration / VELOCITY_STEP_S))].copy()),
            pva_window_s=float(readout.window_s),
            readout_step_s=float(readout.step_s),
            joint_limits_rad=None if limits is None else (float(limits[0]), float(limits[1])),
        )
