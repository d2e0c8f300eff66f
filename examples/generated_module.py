"""Compile the paper's ring to a stand-alone Brian2 module, import it, run it, decode it.

    python examples/generated_module.py [OUT_DIR]

The generated module needs only brian2 and numpy; ringc is used here to
compile it and to decode the spikes."""
import importlib.util
import sys
from pathlib import Path

import brian2 as b2
import numpy as np

import ringc
from ringc.analysis import bump_velocity, pva
from ringc.backends.brian2 import emit_module
from ringc.spec import load_spec
from ringc.trajectories.signals import velocity_signal

HERE = Path(__file__).resolve().parent
out_dir = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "generated"

spec = load_spec(HERE.parent / "specs" / "paper_ring120.yaml")
module_path, _weights = emit_module(ringc.build_ir(spec), velocity_signal(spec), out_dir, spec_origin="paper_ring120.yaml")

loader = importlib.util.spec_from_file_location("paper_ring120", module_path)
paper_ring120 = importlib.util.module_from_spec(loader)
loader.loader.exec_module(paper_ring120)

# 0.2 s still (the cue lasts 0.1 s), then 1.0 rad/s for 1.3 s; 1 ms samples
velocity = np.concatenate([np.zeros(200), np.full(1300, 1.0)])
handles = paper_ring120.build(velocity_rad_per_s=velocity)
handles.network.run(1.5 * b2.second, namespace={})

trace = pva(handles.spikes.t / b2.second, handles.spikes.i[:], handles.neurons.preferred_angle[:],
            duration_s=1.5, window_s=0.05, step_s=0.01)
speed = bump_velocity(trace.time_s, trace.angle_rad, 0.4, 1.5).slope
print(f"{len(handles.spikes.t)} spikes; decoded angle at 0.2 s {np.degrees(trace.angle_rad[19]):.1f} deg, "
      f"at 1.5 s {np.degrees(trace.angle_rad[-1]):.1f} deg; bump speed {speed:.2f} rad/s for v = 1.0 rad/s")
