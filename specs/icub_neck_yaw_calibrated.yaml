# Calibrated by `ringc calibrate specs/icub_neck_yaw.yaml`.
# Fitted: g_sin by secant steps so that bump angular velocity = joint velocity, on cued bumps
#   at v = 0.35, 0.7, 1.05, 1.4, 1.75, -1.05 rad/s (3 s each, line fit to the unwrapped PVA trace; ring without joint limits).
#   gain 1.1315 -> 1.0106 (g_sin 0.13 -> 0.107); intercept +0.0258 rad/s.
#   (g_inh, g_cos) = (-16.46, 15.86) from a 3x3 grid: stable bump, peak 113 Hz nearest 100 Hz, 21 neurons above half-peak.
format: ringc.spec
version: 1
name: icub_neck_yaw_calibrated
description: The iCub neck-yaw ring (icub_neck_yaw.yaml) with g_sin fitted by `ringc calibrate`.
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
    cue:
      synapse: AMPA
      cam_slots: 2
      peak_rate: 200.0 Hz
      width: 0.3490658503988659 rad
      duration: 1.0 s
    chips: null
    biases: {}
