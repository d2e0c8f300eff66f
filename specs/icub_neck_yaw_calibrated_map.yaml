# Calibrated by `ringc calibrate specs/icub_neck_yaw.yaml --no-grid --velocity-map`.
# Fitted: g_sin by secant steps so that bump angular velocity = joint velocity, on cued bumps
#   at v = 0.35, 0.7, 1.05, 1.4, 1.75, -1.05 rad/s (3 s each, line fit to the unwrapped PVA trace; ring without joint limits).
#   gain 1.1315 -> 0.9922 (g_sin 0.13 -> 0.1105), a fit through the origin: no intercept is applied (a line through the same speeds would have
#   -0.0452 rad/s; measured at v = 0: +0.0000 rad/s over 3 s).
#   kernel.velocity_map: the inverse of the bump speed measured at constant inputs (rad/s,
#   input->speed, 4 s each, mean of 2 cues half a neuron apart, mirrored for v < 0): 0.05->0.035, 0.1->0.050, 0.175->0.106, 0.25->0.247, 0.35->0.286, 0.5->0.551, 0.7->0.825, 1->1.169, 1.4->1.414, 1.75->1.595, 2.5->2.351.
#   joint_limits.out_of_range.margin 32.0 -> 35.5 deg: the bump stops -3.13..-1.74 -> -0.22..+0.79 deg past
#   the limits (constant 30-120 deg/s approaches from the centre, both sides; within 1 deg).
# Held-out check (ringc protocol seeds 1000-1004, paper sweeps at 45 deg/s; mean MAE of 4 cells): 8.60 -> 4.87 deg, not worse.
format: ringc.spec
version: 1
name: icub_neck_yaw_calibrated_map
description: The iCub neck-yaw ring (icub_neck_yaw.yaml) with g_sin, a velocity map and the out-of-range margin fitted by
  `ringc calibrate --velocity-map`; boundary attenuation and an out-of-range arc.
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
  velocity_map:
    joint_rad_s:
    - -2.3506408436533164
    - -1.5954994508619804
    - -1.4139753722732729
    - -1.168624966075262
    - -0.8247564696177778
    - -0.5508149345233724
    - -0.2861341497019822
    - -0.24729943452569553
    - -0.10633533014942269
    - -0.05009181807099401
    - -0.03473097469551602
    - 0.0
    - 0.03473097469551602
    - 0.05009181807099401
    - 0.10633533014942269
    - 0.24729943452569553
    - 0.2861341497019822
    - 0.5508149345233724
    - 0.8247564696177778
    - 1.168624966075262
    - 1.4139753722732729
    - 1.5954994508619804
    - 2.3506408436533164
    input_rad_s:
    - -2.5
    - -1.75
    - -1.4
    - -1.0
    - -0.7
    - -0.5
    - -0.35
    - -0.25
    - -0.175
    - -0.1
    - -0.05
    - 0.0
    - 0.05
    - 0.1
    - 0.175
    - 0.25
    - 0.35
    - 0.5
    - 0.7
    - 1.0
    - 1.4
    - 1.75
    - 2.5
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
