# Three bounded rings, one per iCub 2.x neck joint, in one network (and on one DYNAP-SE1 board).
# Limits: icub-models URDFs, all head-V2 robots: neck_pitch [-40, +22] deg, neck_roll [-20, +20] deg,
# neck_yaw [-50, +50] deg (ring-models 5.1; icub-models-generator ICUB_2-5_BB_joint_parameters.csv agrees).
# The sections at the top level are every joint's defaults; a joint sets only what differs.
format: ringc.spec
version: 1
name: icub_neck3
description: Bounded rings for the iCub 2.x neck (pitch, roll, yaw), the paper's gains, one network.

ring:
  neurons: 120            # paper: N = 120 per ring
  neuron:
    tau_m: 10 ms          # ring-models 4.1 (verified set)
    tau_syn: 10 ms
    refractory: 2 ms
    threshold: 1.0
    reset: 0.0
    drive: 2.5            # supra-threshold: every recurrent weight inhibits (g_inh + g_cos < 0)
    noise_sigma: 0.0
    initial_v: reset

kernel:
  g_inh: -16.46           # paper
  g_cos: 15.86            # paper
  g_sin: 0.13             # paper
  normalisation: 1/N
  charge_per_spike: 20 ms # ring-models 4.1

cue:
  angle: 0 deg            # every joint at zero
  start: 0 ms
  duration: 100 ms        # paper
  amplitude: 3.0
  width: 3 deg

readout:
  pva_window: 50 ms
  step: 10 ms

simulation:
  dt: 0.1 ms
  duration: 3 s
  seed: 1

joints:
  - name: neck_pitch
    joint_limits:
      lower: -40 deg      # icub-models URDF neck_pitch [-40, +22] deg
      upper: 22 deg
      attenuation: {ramp_width: 5 deg, zero_inside: 0 deg}   # as icub_neck_yaw (README, bounded ring)
      out_of_range: {drive_offset: -1.6, margin: 32 deg}
    velocity: {kind: constant, value: 20 deg/s}    # a push toward the upper limit
  - name: neck_roll
    joint_limits:
      lower: -20 deg      # icub-models URDF neck_roll [-20, +20] deg: narrower than the bump (~100 deg)
      upper: 20 deg
      attenuation: {ramp_width: 5 deg, zero_inside: 0 deg}
      out_of_range: {drive_offset: -1.6, margin: 32 deg}
    velocity: {kind: constant, value: -10 deg/s}
  - name: neck_yaw
    joint_limits:
      lower: -50 deg      # icub-models URDF neck_yaw [-50, +50] deg
      upper: 50 deg
      attenuation: {ramp_width: 5 deg, zero_inside: 0 deg}
      out_of_range: {drive_offset: -1.6, margin: 32 deg}
    velocity: {kind: constant, value: 60 deg/s}    # inside the Gazebo neck limit of 100 deg/s

targets:
  brian2:
    device: runtime
    codegen: numpy
