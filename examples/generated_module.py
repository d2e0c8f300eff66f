"""Compile the paper's ring to a stand-alone Brian2 module, import it, run it, decode it.

    python examples/generated_module.py [OUT_DIR]

The generated module needs only brian2 and numpy (it carries its own PVA decoder);
ringc is used here only to compile it. Without OUT_DIR it is written to a temporary
folder, so running the example leaves nothing behind in the source tree."""
import importlib.util
import sys
import tempfile
from pathlib import Path

import brian2 as b2
import numpy as np

import ringc
from ringc.analysis import bump_velocity
from ringc.backends.brian2 import emit_module
from ringc.spec import load_spec
from ringc.trajectories.signals import velocity_signal

out_dir = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="ringc-example-"))

spec = load_spec("paper_ring120")          # a bundled spec, by name
module_path, _weights, _requirements = emit_module(ringc.build_ir(spec), velocity_signal(spec), out_dir,
                                                   spec_origin="paper_ring120.yaml")

loader = importlib.util.spec_from_file_location("paper_ring120", module_path)
paper_ring120 = importlib.util.module_from_spec(loader)
loader.loader.exec_module(paper_ring120)

# 0.2 s still (the cue lasts 0.1 s), then 1.0 rad/s for 1.3 s; 1 ms samples
velocity = np.concatenate([np.zeros(200), np.full(1300, 1.0)])
handles = paper_ring120.build(velocity_rad_per_s=velocity)
handles.network.run(1.5 * b2.second, namespace={})

time_s, angle_rad, _, _ = paper_ring120.decode_handles(handles)   # the module's own numpy PVA
speed = bump_velocity(time_s, angle_rad, 0.4, 1.5).slope
print(f"{len(handles.spikes.t)} spikes; decoded angle at 0.2 s {np.degrees(angle_rad[19]):.1f} deg, "
      f"at 1.5 s {np.degrees(angle_rad[-1]):.1f} deg; bump speed {speed:.2f} rad/s for v = 1.0 rad/s")
print(f"(module written to {module_path})")
