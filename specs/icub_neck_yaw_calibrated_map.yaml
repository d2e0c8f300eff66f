# Calibrated by `ringc calibrate specs/icub_neck_yaw.yaml --no-grid --velocity-map`.
# Fitted: g_sin by secant steps so that bump angular velocity = joint velocity, on cued bumps
#   at v = 0.35, 0.7, 1.05, 1.4, 1.75, -1.05 rad/s (3 s each, line fit to the unwrapped PVA trace; ring without joint limits).
#   gain 1.1315 -> 1.0106 (g_sin 0.13 -> 0.107); intercept +0.0258 rad/s.
#   kernel.velocity_map: the inverse of the bump speed measured at constant inputs (rad/s,
#   input->speed, 4 s each, mean of 2 cues half a neuron apart, mirrored for v < 0): 0.05->0.069, 0.1->0.040, 0.175->0.085, 0.25->0.098, 0.35->0.343, 0.5->0.525, 0.7->0.777, 1->1.158, 1.4->1.379, 1.75->1.633, 2.5->2.353.
format: ringc.spec
version: 1
name: icub_neck_yaw_calibrated_map
description: The iCub neck-yaw ring (icub_neck_yaw.yaml) with g_sin and a velocity map fitted by `ringc calibrate --velocity-map`; boundary attenuation
  and an out-of-range arc.
ring:
  neurons: 120
  neuron:
    tau_m: 0.01 s
    tau_syn: 0.01 s
    refractory: 0.002 s
    threshold: 1.0
    reset: 0.0
    drive: 2.5
    noise_sigma: 0.0
    initial_v: reset
kernel:
  g_inh: -16.46
  g_cos: 15.86
  g_sin: 0.1069955480922618
  normalisation: 1/N
  charge_per_spike: 0.02 s
  velocity_map:
    joint_rad_s:
    - -2.3532591189515335
    - -1.6330138530826006
    - -1.3787702055190092
    - -1.1580786607608542
    - -0.7767251624351683
    - -0.5247665922481214
    - -0.3433590456216279
    - -0.09810936355712818
    - -0.08493069462653563
    - -0.06890522908767266
    - 0.0
    - 0.06890522908767266
    - 0.08493069462653563
    - 0.09810936355712818
    - 0.3433590456216279
    - 0.5247665922481214
    - 0.7767251624351683
    - 1.1580786607608542
    - 1.3787702055190092
    - 1.6330138530826006
    - 2.3532591189515335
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
    - -0.05
    - 0.0
    - 0.05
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
  lower: -0.8726646259971648 rad
  upper: 0.8726646259971648 rad
  attenuation:
    ramp_width: 0.08726646259971647 rad
    zero_inside: 0.0 rad
  out_of_range:
    drive_offset: -1.6
    margin: 0.5585053606381855 rad
cue:
  angle: 0.0 rad
  start: 0.0 s
  duration: 0.1 s
  amplitude: 3.0
  width: 0.05235987755982989 rad
velocity:
  kind: constant
  value: 1.0471975511965976 rad/s
  start: null
readout:
  pva_window: 0.05 s
  step: 0.01 s
simulation:
  dt: 0.0001 s
  duration: 3.0 s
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
    velocity:
      max_connections: 8
      synapse: NMDA
      weight: 1.0
      reach: null
    cue:
      synapse: AMPA
      cam_slots: 2
      peak_rate: 200.0 Hz
      width: 0.3490658503988659 rad
      duration: 1.0 s
    chips: null
    biases: {}
