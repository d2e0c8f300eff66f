# Tuned by `ringc tune --target dynapse1` in two rounds from specs/dynapse1_ei_pool.yaml (8.2 + 7.6 min,
# this machine, 2 cores): the second round started from the first's winner. Each round searched
# the NMDA and GABA_B weights, the ring's DC and the NMDA time constant one axis at a time; every
# candidate's ring neurons were chosen by a probe of all cores at IF_DC_P (2, 80) of each chip;
# each candidate was calibrated (speed(k), k = -8..8, 3 cued populations) on tuning chips 100 and
# 101 and tracked limited neck trajectories 1000-1001 (12 s) with the dithering host. MAE in deg:
# round 1:
#   NMDA 0.04 GABA_B 0.043 drive 0.9 tau_NMDA 30 ms: 55.58
#   NMDA 0.03 GABA_B 0.043 drive 0.9 tau_NMDA 30 ms: 52.62
#   NMDA 0.05 GABA_B 0.043 drive 0.9 tau_NMDA 30 ms: 69.07
#   NMDA 0.04 GABA_B 0.0301 drive 0.9 tau_NMDA 30 ms: 57.94
#   NMDA 0.04 GABA_B 0.0602 drive 0.9 tau_NMDA 30 ms: 53.03
#   NMDA 0.04 GABA_B 0.043 drive 0.81 tau_NMDA 30 ms: 52.73
#   NMDA 0.04 GABA_B 0.043 drive 0.945 tau_NMDA 30 ms: 66.87
#   NMDA 0.04 GABA_B 0.043 drive 0.9 tau_NMDA 18 ms: 41.26
#   NMDA 0.04 GABA_B 0.043 drive 0.9 tau_NMDA 48 ms: 71.34
# round 2 (from round 1's best):
#   NMDA 0.04 GABA_B 0.043 drive 0.9 tau_NMDA 18 ms: 41.26
#   NMDA 0.03 GABA_B 0.043 drive 0.9 tau_NMDA 18 ms: 61.65
#   NMDA 0.05 GABA_B 0.043 drive 0.9 tau_NMDA 18 ms: 51.66
#   NMDA 0.04 GABA_B 0.0301 drive 0.9 tau_NMDA 18 ms: 59.21
#   NMDA 0.04 GABA_B 0.0602 drive 0.9 tau_NMDA 18 ms: 39.73
#   NMDA 0.04 GABA_B 0.043 drive 0.81 tau_NMDA 18 ms: 67.03
#   NMDA 0.04 GABA_B 0.043 drive 0.945 tau_NMDA 18 ms: 47.23
#   NMDA 0.04 GABA_B 0.043 drive 0.9 tau_NMDA 10.8 ms: 64.69
#   NMDA 0.04 GABA_B 0.043 drive 0.9 tau_NMDA 28.8 ms: 52.83
# Best: NMDA 0.04, GABA_B 0.0602, drive 0.9, tau_NMDA 18 ms (39.7 deg on the tuning set; the best
# kernel mapping `ringc tune specs/dynapse1_ring40.yaml` finds on the same chips and trajectories:
# 60 x 2, reach 30 deg, weight 0.5, K 8 at 76.7 deg; README, Tracking on the chip).
# Held out (chips 1-5, each calibrated on its own seed; trajectory seeds 0-9, 12 s), MAE per chip:
#   limited 128.0, 46.9, 108.1, 47.2, 74.1 deg; wide 113.0, 48.5, 103.8, 48.8, 71.6 deg.
# On a chip, choose the ring's neurons first, as the search did:
#     ringc probe specs/dynapse1_neck_tuned.yaml --mismatch-seed S --cores all --dc 2,80 -o probe/
#     ringc compile specs/dynapse1_neck_tuned.yaml --target dynapse1 --profile probe/probe.json -o chip/
# Shipped copy: name, description and this header set by hand; everything else as ringc tune wrote it
# (the NMDA time constant rounded to 18 ms).
format: ringc.spec
version: 1
name: dynapse1_neck_tuned
description: The paper group's DYNAP-SE1 layout (ei_pool, 10 x 4 ring, pool of 4), weights,
  DC and NMDA time constant chosen by ringc tune on chips 100-101.
ring:
  neurons: 40
  neuron:
    tau_m: 0.02 s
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
  angle: 0.0 rad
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
  duration: 12.0 s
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
    layout: ei_pool
    recurrent:
      '0':
        AMPA: 1
      '1':
        NMDA: 2
      '5':
        GABA_B: 2
    weights:
      AMPA: 0.3
      NMDA: 0.04
      GABA_B: 0.0602
    synapse_tau:
      AMPA: 0.01 s
      NMDA: 0.018 s
      GABA_B: 0.1 s
    drive: 0.9
    pool:
      neurons: 4
      from_ring:
        NMDA: 1
      to_ring:
        GABA_B: 1
      drive: 0.0
    velocity:
      max_connections: 8
      synapse: NMDA
      weight: 1.0
      reach: null
      pattern: neighbour
    cue:
      synapse: AMPA
      cam_slots: 1
      peak_rate: 500.0 Hz
      width: 0.17453292519943295 rad
      duration: 0.72 s
    chips: null
    biases: {}
joints: null
