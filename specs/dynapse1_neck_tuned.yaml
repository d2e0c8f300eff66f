# Tuned by `ringc tune specs/dynapse1_ring40.yaml --target dynapse1` in 4.1 min.
# Searched (populations x neurons, velocity.reach, velocity.weight, velocity.max_connections);
# each candidate compiled, calibrated (speed(k), k = -K..K, 3 cued populations) on mismatch seed(s) [100],
# then tracked neck trajectories (limited, seeds [1000, 1001], 12 s) with the dithering host; MAE in deg:
#   10x4 reach sin weight 1 K 8: 71.31
#   10x4 reach 36deg weight 1 K 8: 55.81
#   120x1 reach 30deg weight 1 K 8: 116.18
#   60x2 reach 30deg weight 1 K 8: 87.11
#   10x4 reach 36deg weight 0.5 K 12: 55.94
#   120x1 reach 30deg weight 0.5 K 12: 126.85
#   60x2 reach 30deg weight 0.5 K 12: 101.70
#   10x4 reach 36deg weight 0.5 K 8: 52.57
#   120x1 reach 30deg weight 0.5 K 8: 94.55
#   60x2 reach 30deg weight 0.5 K 8: 81.05
#   10x4 reach 36deg weight 1 K 12: 59.82
#   120x1 reach 30deg weight 1 K 12: 106.10
#   60x2 reach 30deg weight 1 K 12: 93.21
# Best: 10x4 reach 36deg weight 0.5 K 8.
# Held out (limited, trajectory seeds [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]): MAE per chip seed 1: 34.0, seed 2: 122.7, seed 3: 37.7, seed 4: 36.1, seed 5: 78.1 deg
# Held out (wide, trajectory seeds [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]): MAE per chip seed 1: 55.9, seed 2: 109.1, seed 3: 49.8, seed 4: 45.1, seed 5: 82.1 deg
# Shipped copy: name and description set by hand; everything else as ringc tune wrote it.
format: ringc.spec
version: 1
name: dynapse1_neck_tuned
description: The paper's gains on DYNAP-SE1, mapping chosen by ringc tune (unbounded ring cued at 90 deg).
  gains.
ring:
  neurons: 40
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
  g_sin: 0.13
  normalisation: 1/N
  charge_per_spike: 0.02 s
  velocity_map: null
joint_limits: null
cue:
  angle: 1.5707963267948966 rad
  start: 0.0 s
  duration: 0.1 s
  amplitude: 3.0
  width: 0.05235987755982989 rad
velocity:
  kind: none
readout:
  pva_window: 0.05 s
  step: 0.01 s
simulation:
  dt: 0.0001 s
  duration: 6.0 s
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
      weight: 0.5
      reach: 0.6283185307179586 rad
    cue:
      synapse: AMPA
      cam_slots: 2
      peak_rate: 200.0 Hz
      width: 0.3490658503988659 rad
      duration: 1.0 s
    chips:
    - 0
    biases: {}
