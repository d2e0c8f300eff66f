# Bounded ring for the iCub 2.x neck yaw joint (limits -50..+50 deg).
format: ringc.spec
version: 1
name: icub_neck_yaw
description: Bounded ring, iCub 2.x neck yaw, the paper's gains with boundary attenuation and an out-of-range arc.

ring:
  neurons: 120            # paper: N = 120
  neuron:
    tau_m: 10 ms          # ring-models 4.1 (verified set)
    tau_syn: 10 ms        # ring-models 4.1: bump speed ~ v with g_sin = 0.13
    refractory: 2 ms      # ring-models 4.1
    threshold: 1.0        # threshold units
    reset: 0.0            # ring-models 4.1
    drive: 2.5            # supra-threshold: every recurrent weight inhibits (g_inh + g_cos < 0)
    noise_sigma: 0.0      # deterministic, as paper_ring120
    initial_v: reset      # ring-models 4.1

kernel:
  g_inh: -16.46           # paper
  g_cos: 15.86            # paper
  g_sin: 0.13             # paper
  normalisation: 1/N      # Noorman et al. 2024
  charge_per_spike: 20 ms # ring-models 4.1
  charge_scaling:          # kappa x (N / 120)^-0.25 at other sizes: N = 60 keeps up with N = 120
    reference_neurons: 120  # (fitted on tuning trajectories: examples/charge_scaling_fit.py, docs/study.md)
    exponent: -0.25

joint_limits:
  lower: -50 deg          # iCub 2.x URDFs (icub-models), neck_yaw [-50, +50] deg (ring-models 5.1)
  upper: 50 deg
  attenuation:            # a+/a- shapes are not in the paper; measured (README, bounded ring):
    ramp_width: 5 deg     #   a+ falls 1 -> 0 over the last 5 deg before the upper limit
    zero_inside: 0 deg    #   a zero further inside stopped slow bumps 10-28 deg short
  out_of_range:
    drive_offset: -1.6    # drive 2.5 -> 0.9 (below threshold): -0.3 (ring-models 4.1) let a bump cued at 180 deg hold
    margin: 32 deg        # region starts 32 deg past a limit: the bump (half-width ~50 deg) rests 1-5 deg inside; `ringc calibrate` fits it (35.5 deg: within 1 deg)

cue:
  angle: 0 deg            # neck straight ahead
  start: 0 ms
  duration: 100 ms        # paper
  amplitude: 3.0          # ring-models 4.1
  width: 3 deg            # one neuron spacing

velocity:
  kind: constant          # a push toward the upper limit; the joint stops at +50 deg
  value: 60 deg/s         # inside the Gazebo neck limit of 100 deg/s (ring-models 5.1)

readout:
  pva_window: 50 ms
  step: 10 ms

simulation:
  dt: 0.1 ms
  duration: 3 s
  seed: 1

targets:
  brian2:
    device: runtime
    codegen: numpy
