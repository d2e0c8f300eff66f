# Tuned by `ringc tune specs/dynapse1_ring40.yaml --target dynapse1` in 7.6 min.
# Searched (populations x neurons, velocity.reach, velocity.weight, velocity.max_connections);
# each candidate compiled, calibrated (speed(k), k = -K..K, 3 cued populations) on mismatch seed(s) [100],
# then tracked neck trajectories (limited, seeds [1000, 1001], 12 s) with the dithering host; MAE in deg:
#   10x4 reach sin weight 1 K 8: 90.27
#   10x4 reach 36deg weight 1 K 8: 71.18
#   120x1 reach 30deg weight 1 K 8: 118.05
#   60x2 reach 30deg weight 1 K 8: 94.25
#   10x4 reach 36deg weight 0.5 K 12: 48.73
#   120x1 reach 30deg weight 0.5 K 12: 126.83
#   60x2 reach 30deg weight 0.5 K 12: 87.01
#   10x4 reach 36deg weight 0.5 K 8: 51.96
#   120x1 reach 30deg weight 0.5 K 8: 115.12
#   60x2 reach 30deg weight 0.5 K 8: 84.40
#   10x4 reach 36deg weight 1 K 12: 54.38
#   120x1 reach 30deg weight 1 K 12: 94.64
#   60x2 reach 30deg weight 1 K 12: 88.66
# Best: 10x4 reach 36deg weight 0.5 K 12.
# Held out (limited, trajectory seeds [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]): MAE per chip seed 1: 35.8, seed 2: 130.4, seed 3: 38.6, seed 4: 37.2, seed 5: 72.3 deg
# Held out (wide, trajectory seeds [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]): MAE per chip seed 1: 60.3, seed 2: 110.0, seed 3: 47.4, seed 4: 50.8, seed 5: 77.7 deg
# Shipped copy: name and description set by hand; the held-out lines come from chip_tune.report_held_out run
# after the search (ringc tune now runs it itself unless --no-report); everything else as ringc tune wrote it.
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
    kernel_split: sign
    velocity:
      max_connections: 12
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
