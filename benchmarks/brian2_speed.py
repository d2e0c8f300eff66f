"""Simulated seconds per wall second for N = 120: ringc's network vs a plain
hand-written Brian2 script of the same model, on each device, in one run; and the
per-trial throughput of ringc running B trials as one network (`batchB`) against the
plain script run trial by trial.

    python benchmarks/brian2_speed.py [--duration 5] [--devices numpy,cython,cpp_standalone] [--batch 40]

Every measurement runs in a fresh subprocess (Brian2 devices are global state).
"build" is code generation + compilation (for runtime: the first 10 ms run),
reported apart from the simulation."""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from _say import say  # run as a script: benchmarks/ is on sys.path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "specs" / "paper_ring120.yaml"


def plain_network(b2):
    """The model written by hand, as a user would without ringc (ring-models 4.1)."""
    import numpy as np

    n = 120
    theta = 2 * np.pi * np.arange(n) / n
    tau_m, tau_s, mu, scale = 10 * b2.ms, 10 * b2.ms, 2.5, 0.02 / 0.01 / n
    vel = b2.TimedArray(np.ones(10_000), dt=1 * b2.ms)
    eqs = """dv/dt = (-v + mu + I + cue*int(t < 100*ms))/tau_m : 1 (unless refractory)
             dI/dt = -I/tau_s : 1
             cue : 1"""
    neurons = b2.NeuronGroup(n, eqs, threshold="v >= 1", reset="v = 0", refractory=2 * b2.ms, method="euler",
                             namespace={"mu": mu, "tau_m": tau_m, "tau_s": tau_s})
    distance = np.angle(np.exp(1j * (theta - np.pi / 2)))
    neurons.cue = 3.0 * np.exp(-0.5 * (distance / np.radians(3)) ** 2)
    syn = b2.Synapses(neurons, neurons, "w_sym : 1\nw_asym : 1", on_pre="I_post += scale*(w_sym + vel(t)*w_asym)",
                      namespace={"scale": scale, "vel": vel})
    post, pre = np.divmod(np.arange(n * n), n)
    syn.connect(i=pre, j=post)
    dtheta = theta[post] - theta[pre]
    syn.w_sym = -16.46 + 15.86 * np.cos(dtheta)
    syn.w_asym = 0.13 * np.sin(dtheta)
    spikes = b2.SpikeMonitor(neurons)
    return b2.Network(neurons, syn, spikes), spikes


def ringc_network(b2, trials: int = 1):
    """ringc's network of `trials` copies of the ring (trials > 1: a batch, one network)."""
    import numpy as np

    from ringc import build_ir
    from ringc.backends.brian2.inputs import network_inputs
    from ringc.backends.brian2.network_code import build_network
    from ringc.ir import join
    from ringc.spec import load_spec

    ir = build_ir(load_spec(SPEC))
    if trials > 1:
        ir = join([ir] * trials, "batch", ring_names=[f"trial{i}" for i in range(trials)])
    params, rings, arrays = network_inputs(ir)
    handles = build_network(params, rings, arrays, np.ones(10_000), 1e-3)
    return handles.network, handles.spikes


def worker(impl: str, device: str, duration_s: float) -> dict:
    import functools

    import brian2 as b2

    b2.defaultclock.dt = 0.1 * b2.ms
    if impl.startswith("batch"):
        build_network = functools.partial(ringc_network, trials=int(impl[5:]))
    else:
        build_network = ringc_network if impl == "ringc" else plain_network
    if device == "cpp_standalone":
        build_dir = ROOT / ".build" / "bench-standalone" / impl
        b2.set_device("cpp_standalone", directory=str(build_dir), build_on_run=False)
        net, spikes = build_network(b2)
        net.run(duration_s * b2.second, namespace={})
        t0 = time.perf_counter()
        b2.device.build(directory=str(build_dir), compile=True, run=False)
        t1 = time.perf_counter()
        b2.device.run(directory=str(build_dir), with_output=False)
        t2 = time.perf_counter()
        return {"build_s": t1 - t0, "run_s": t2 - t1, "spikes": int(spikes.num_spikes)}
    b2.prefs.codegen.target = device
    b2.prefs.codegen.runtime.cython.cache_dir = str(ROOT / ".build" / "cython")
    net, spikes = build_network(b2)
    t0 = time.perf_counter()
    net.run(10 * b2.ms, namespace={})
    t1 = time.perf_counter()
    net.run(duration_s * b2.second, namespace={})
    t2 = time.perf_counter()
    return {"build_s": t1 - t0, "run_s": t2 - t1, "spikes": int(spikes.num_spikes)}


def measure(impl: str, device: str, duration_s: float) -> dict:
    proc = subprocess.run([sys.executable, __file__, "--worker", impl, device, str(duration_s)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{impl}/{device} failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds per measurement")
    parser.add_argument("--devices", default="numpy,cython,cpp_standalone")
    parser.add_argument("--batch", type=int, default=40, help="trials in the batched case (one network)")
    parser.add_argument("--worker", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        impl, device, duration = args.worker
        print(json.dumps(worker(impl, device, float(duration))))
        return
    print(f"N = 120, dt = 0.1 ms, {args.duration:g} s simulated per run, v = 1 rad/s")
    print(f"{'device':<16}{'impl':<8}{'build s':>9}{'run s':>9}{'sim s/wall s':>14}{'ratio ringc/plain':>19}")
    batch = f"batch{args.batch}"
    for device in args.devices.split(","):
        say(f"{device}: the hand-written ring, ringc's, ringc's batch of {args.batch}")
        rows = {impl: measure(impl, device, args.duration) for impl in ("plain", "ringc", batch)}
        for impl, row in rows.items():
            speed = args.duration / row["run_s"]
            ratio = (rows["plain"]["run_s"] / rows["ringc"]["run_s"]) if impl == "ringc" else 1.0
            if impl == batch:
                ratio = None
            print(f"{device:<16}{impl:<8}{row['build_s']:>9.2f}{row['run_s']:>9.2f}{speed:>14.2f}"
                  + (f"{ratio:>19.2f}" if ratio is not None else f"{'':>19}"), flush=True)
        per_trial = (args.batch * args.duration / rows[batch]["run_s"]) / (args.duration / rows["plain"]["run_s"])
        print(f"{device:<16}per-trial throughput, ringc batch of {args.batch} / plain trial by trial: {per_trial:.1f}x")


if __name__ == "__main__":
    main()
