# A 120 x 1 ring on one DYNAP-SE1 core with per-neuron offset trims: `ringc trim` fills each ring
# neuron's 12 trim slots with GABA_A entries from tonic neurons of two spare cores (about 100 Hz and
# 25 Hz), as many as the chip's own measurements say (experiments/offsets.py). The paper's gains; velocity connections
# within 30 deg of each neuron at 0.1 of the recurrent unit weight (issue 28: the mapping whose
# mismatch-free speed(k) is a line at neck speeds).
#     ringc trim specs/dynapse1_ring120_trim.yaml --mismatch-seed S -o trim/
format: ringc.spec
version: 1
name: dynapse1_ring120_trim
description: Unbounded ring on DYNAP-SE1, 120 populations x 1 neuron, the paper's gains, 12 trim slots per neuron.

ring:
  neurons: 120
  neuron:
    tau_m: 10 ms
    tau_syn: 10 ms
    refractory: 2 ms
    drive: 2.5            # g_inh + g_cos = -0.60 < 0: every recurrent weight inhibits, drive must reach threshold

kernel:
  g_inh: -16.46           # paper
  g_cos: 15.86            # paper
  g_sin: 0.13             # paper

cue:
  angle: 90 deg
  duration: 100 ms

simulation:
  dt: 0.1 ms
  duration: 6 s
  seed: 1

targets:
  dynapse1:
    populations: 120
    neurons_per_population: 1
    excitatory_synapse: AMPA
    inhibitory_synapse: GABA_B
    layout: sign                # W < 0 everywhere: 43 inhibitory entries per neuron, the farthest neurons
    velocity:
      max_connections: 8
      synapse: NMDA
      reach: 30 deg             # connections only from neurons within 30 deg (the adjacent flank)
      weight: 0.1               # of the recurrent unit weight: about 20 deg/s per connection
    cue:
      synapse: AMPA
      cam_slots: 1
      peak_rate: 200 Hz
      width: 20 deg
      duration: 1 s
    trim:
      cam_slots: 12             # 64 = 43 kernel + 8 velocity + 1 cue + 12 trim
      synapse: GABA_A           # the DPI's shunting input; nothing else on the ring uses it (the spec model checks)
      weight: 0.0015            # one entry from a 100 Hz tonic neuron: a few pA, a few % of the ring's DC
      tau: 50 ms
    chips: [0]
