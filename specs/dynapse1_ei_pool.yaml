# The paper group's DYNAP-SE1 wiring (layout ei_pool) with biases ringc derives from the weights and
# time constants below (specs/dynapse1_paper_chip.yaml is the same wiring with the group's own biases,
# which the emulator cannot hold a bump with: README, DYNAP-SE1 emulator). The ring they ran on a
# real chip (github BernardMaacaron/JointAttractorNets, root Int_Dynapse_RA_Velocity.ipynb, set-up
# cell; read for facts, no code copied), thinned so that its ideal-LIF twin moves. Weights, drive and
# the NMDA time constant: a random search of 17 candidates on tuning chip (mismatch seed) 100, 4 cued
# populations, k = 0, 2, 4, 6, 8; the pattern from its Brian2 twin (README: held-out chips 1-5).
# On a chip, choose its neurons by a probe first (the ring's DC is below threshold, so probe at a DC):
#     ringc probe specs/dynapse1_ei_pool.yaml --mismatch-seed S --cores all --dc 2,80 -o probe/
#     ringc compile specs/dynapse1_ei_pool.yaml --target dynapse1 --profile probe/probe.json -o chip/
#     ringc check specs/dynapse1_ei_pool.yaml --target dynapse1
#     ringc run specs/dynapse1_ei_pool.yaml --target dynapse1 --protocol velocity-sweep -o out/
# Their chip moved the bump at 1.98, 4.89, 8.36, 13.0, 14.1, 15.0, 11.8, 26.3 deg/s for k = 1..8
# (notebook, mean over 10 cued populations); see README (DYNAP-SE1 emulator) for what the emulator does.
format: ringc.spec
version: 1
name: dynapse1_ei_pool
description: The paper group's DYNAP-SE1 layout (10 x 4 excitatory ring, pool of 4) with biases ringc derives.

ring:
  neurons: 40             # 10 populations x 4
  neuron:
    tau_m: 20 ms          # IF_TAU1_N derives from it (and the Brian2 twin runs it)
    tau_syn: 10 ms
    refractory: 2 ms

cue:
  angle: 0 deg

simulation:
  dt: 0.1 ms
  duration: 12 s
  seed: 1

targets:
  dynapse1:
    populations: 10
    neurons_per_population: 4
    layout: ei_pool
    drive: 0.9                  # below threshold (1): alone a neuron is silent, the bump is held by excitation
    weights:                    # one CAM entry's pulse, threshold units (biases derive from these)
      AMPA: 0.3
      NMDA: 0.04
      GABA_B: 0.043
    synapse_tau:
      AMPA: 10 ms
      NMDA: 30 ms
      GABA_B: 100 ms
    recurrent:                  # CAM entries per pre neuron, by population offset (both sides)
      0: {AMPA: 1}              # every other neuron of the own population (the group's)
      1: {NMDA: 2}              # p-1, p+1 (the group's)
      5: {GABA_B: 2}            # p+5 (the group's); their NMDA to p+-2 and GABA_B to p+-4 are left
                                # out: with them the Brian2 twin of this ring never moves (README)
    pool:
      neurons: 4                # the group's: chip 0 core 2, neurons 4-7
      from_ring: {NMDA: 1}      # every ring neuron -> each pool neuron
      to_ring: {GABA_B: 1}      # each pool neuron -> every ring neuron
    velocity:
      pattern: neighbour        # NMDA from the population behind: k = 1 one-to-one ... 4 all-to-all, 8 twice
      max_connections: 8        # 23 recurrent + 1 cue + 8 velocity = 32 CAM entries per ring neuron
      synapse: NMDA
    cue:
      synapse: AMPA
      cam_slots: 1              # one spike generator per population, AMPA x1
      peak_rate: 500 Hz         # their cue: an offline LIF relay at ~500 Hz for ~0.72 s, one population
      width: 10 deg             # one population (neighbours 36 deg away get < 1 %)
      duration: 0.72 s
