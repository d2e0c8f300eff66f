# Unbounded 360-degree ring with the paper's gains (Ferrari et al., Network architecture).
format: ringc.spec
version: 1
name: paper_ring120
description: Unbounded ring, N = 120, the paper's kernel gains; LIF set verified in ring-models 4.1.

ring:
  neurons: 120            # paper: N = 120 LIF neurons, theta_i = 2 pi i / N
  neuron:
    tau_m: 10 ms          # ring-models 4.1 (verified set)
    tau_syn: 10 ms        # ring-models 4.1: with g_sin = 0.13 the bump speed is ~ v (rad/s)
    refractory: 2 ms      # ring-models 4.1
    threshold: 1.0        # threshold units (1 unit = 15 mV for E_L -65 mV, V_th -50 mV)
    reset: 0.0            # reset = rest, ring-models 4.1
    drive: 2.5            # supra-threshold: g_inh + g_cos = -0.60 < 0, every recurrent weight inhibits
    noise_sigma: 0.0      # the paper names no noise; 0 keeps runs exactly reproducible
    initial_v: reset      # all membranes at reset, else a bump can form away from the cue (ring-models 4.1)

kernel:
  g_inh: -16.46           # paper: global inhibition
  g_cos: 15.86            # paper: bump width
  g_sin: 0.13             # paper: velocity gain after calibration
  normalisation: 1/N      # Noorman et al. 2024 (ring-models 1.1); the paper gives no scale
  charge_per_spike: 20 ms # kappa, ring-models 4.1: jump (kappa / tau_syn) W / N per spike

cue:
  angle: 90 deg           # any angle; the paper cues the true joint angle
  start: 0 ms
  duration: 100 ms        # paper: brief 100 ms initialisation current
  amplitude: 3.0          # ring-models 4.1: +3 threshold units
  width: 3 deg            # one neuron spacing (360/120) as Gaussian SD

velocity:
  kind: none              # `ringc run --velocity FILE` or the demo supplies one

readout:
  pva_window: 50 ms       # ring-models 4.1: counts in a 20-50 ms window
  step: 10 ms

simulation:
  dt: 0.1 ms              # ring-models 4.1 (Euler, 0.1 ms)
  duration: 5 s           # the persistence test's horizon
  seed: 1

targets:
  brian2:
    device: runtime       # numpy runtime: no compiler needed; cpp_standalone is faster for long runs
    codegen: numpy
