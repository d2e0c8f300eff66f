"""`ringc demo`: the default spec tracking a velocity profile with a known true angle."""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from ..analysis.truth import Truth
from ..fileio import make_dir
from ..spec import load_spec
from ..spec.csvfile import write_columns
from ..trajectories.generators import demo_profile
from ..trajectories.signals import integrate_angle
from .tracking import run_tracking, summary_lines, write_outputs


def default_spec_path() -> Path:
    return Path(__file__).resolve().parent.parent / "data" / "specs" / "paper_ring120.yaml"


def run_demo(out_dir: str | Path) -> int:
    spec_path = default_spec_path()
    velocity, start_rad = demo_profile()
    duration = len(velocity.values) * velocity.step_s
    spec = load_spec(spec_path)
    spec = spec.model_copy(update={"cue": spec.cue.model_copy(update={"angle": start_rad})})
    time_s = np.arange(0, int(round(duration / 1e-3)) + 1) * 1e-3
    truth = Truth(time_s, integrate_angle(start_rad, velocity, time_s, start_s=0.0))
    print(f"ringc demo: {spec_path.name}, {spec.ring.neurons} neurons, cue at {math.degrees(start_rad):g} deg, "
          f"{duration:g} s of piecewise-constant velocity (-1.5 .. 2 rad/s)")
    tracking = run_tracking(spec, velocity=velocity, truth=truth, duration_s=duration, progress=sys.stderr.isatty())
    print("\n".join(summary_lines(tracking)))
    out = Path(out_dir)
    make_dir(out)
    write_columns(out / "velocity.csv", {"time": ("s", np.arange(len(velocity.values)) * velocity.step_s),
                                         "velocity": ("rad/s", velocity.values)})
    write_columns(out / "truth.csv", {"time": ("s", truth.time_s), "angle": ("deg", np.degrees(truth.angle_rad))})
    paths = write_outputs(tracking, out, plot=True)
    print(f"wrote {out}/: velocity.csv, truth.csv, " + ", ".join(p.name for p in paths))
    return 0
