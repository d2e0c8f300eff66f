# The paper's DYNAP-SE1 mapping: 10 populations x 4 neurons (Ferrari et al.,
# "Mapping the algorithm to DYNAP-SE"). The same kernel gains as the Brian2
# ring; the chip realises them as numbers of identical synapses.
#     ringc check specs/dynapse1_ring40.yaml --target dynapse1
#     ringc compile specs/dynapse1_ring40.yaml --target dynapse1 -o out/
format: ringc.spec
version: 1
name: dynapse1_ring40
description: Unbounded ring on DYNAP-SE1, 10 populations x 4 neurons, the paper's gains.

ring:
  neurons: 40             # the Brian2 view of the same ring (10 x 4 = 40 neurons)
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
  duration: 100 ms        # Brian2 cue; the chip's cue is targets.dynapse1.cue

simulation:
  dt: 0.1 ms
  duration: 6 s
  seed: 1

targets:
  dynapse1:
    populations: 10             # paper: ten populations ...
    neurons_per_population: 4   # ... of four neurons
    excitatory_synapse: AMPA    # fast excitatory
    inhibitory_synapse: GABA_B  # subtractive inhibition, the chip's analogue of a negative weight
    layout: sign          # W < 0 everywhere here, so every recurrent synapse is inhibitory
    velocity:
      max_connections: 8        # CAM slots per neuron held for direction-selective connections
      synapse: NMDA             # its own weight bias (PS_WEIGHT_EXC_S_N); IF_NMDA_N 0: no gating
      weight: 1.0               # one connection = one recurrent unit weight (the emulator's sweep measures deg/s)
    cue:
      synapse: AMPA
      cam_slots: 2              # each neuron listens twice to its population's spike generator
      peak_rate: 200 Hz
      width: 20 deg             # Gaussian over populations (36 deg apart)
      duration: 1 s             # paper: 1 s cue
    chips: [0]                  # the paper used one chip
