# Calibrated by `ringc calibrate specs/icub_neck_yaw.yaml`.
# Fitted: g_sin by secant steps so that bump angular velocity = joint velocity, on cued bumps
#   at v = 0.35, 0.7, 1.05, 1.4, 1.75, -1.05 rad/s (3 s each, line fit to the unwrapped PVA trace; ring without joint limits).
#   gain 1.1315 -> 0.9922 (g_sin 0.13 -> 0.1105), a fit through the origin: no intercept is applied (a line through the same speeds would have
#   -0.0452 rad/s; measured at v = 0: +0.0000 rad/s over 3 s).
#   (g_inh, g_cos) = (-16.46, 15.86) from a 3x3 grid: stable bump, peak 113 Hz nearest 100 Hz, 21 neurons above half-peak.
#   joint_limits.out_of_range.margin 32.0 -> 35.5 deg: the bump stops -3.55..-2.06 -> -0.31..+0.65 deg past
#   the limits (constant 30-120 deg/s approaches from the centre, both sides; within 1 deg).
# Held-out check (ringc protocol seeds 1000-1004, paper sweeps at 45 deg/s; mean MAE of 4 cells): 8.60 -> 5.94 deg, not worse.
format: ringc.spec
version: 1
name: icub_neck_yaw_calibrated
description: The iCub neck-yaw ring (icub_neck_yaw.yaml) with g_sin and the out-of-range margin fitted by `ringc calibrate`.
ring:
  neurons: 120
  neuron:
    tau_m: 10 ms
    tau_syn: 10 ms
    refractory: 2 ms
    threshold: 1.0
    reset: 0.0
    drive: 2.5
    noise_sigma: 0.0
    initial_v: reset
kernel:
  g_inh: -16.46
  g_cos: 15.86
  g_sin: 0.1105
  normalisation: 1/N
  charge_per_spike: 20 ms
  charge_scaling:
    reference_neurons: 120
    exponent: -0.25
  velocity_map: null
joint_limits:
  lower: -50 deg
  upper: 50 deg
  attenuation:
    ramp_width: 5 deg
    zero_inside: 0 deg
  out_of_range:
    drive_offset: -1.6
    margin: 35.5 deg
cue:
  angle: 0 deg
  start: 0 s
  duration: 100 ms
  amplitude: 3.0
  width: 3 deg
velocity:
  kind: constant
  value: 60 deg/s
  start: null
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
  dynapse1:
    populations: 10
    neurons_per_population: 4
    excitatory_synapse: AMPA
    inhibitory_synapse: GABA_B
    layout: sign
    recurrent: null
    weights: {}
    synapse_tau: {}
    drive: null
    pool: null
    velocity:
      max_connections: 8
      synapse: NMDA
      weight: 1.0
      reach: null
      pattern: ranked
    cue:
      synapse: AMPA
      cam_slots: 2
      peak_rate: 200.0 Hz
      width: 20 deg
      duration: 1 s
    trim:
      cam_slots: 0
      synapse: GABA_A
      weight: 0.01
      tau: 50 ms
    chips: null
    biases: {}
joints: null
