# The paper group's own DYNAP-SE1 network, as a ringc spec (layout ei_pool): the ring they ran on a
# real chip (github BernardMaacaron/JointAttractorNets, root Int_Dynapse_RA_Velocity.ipynb, set-up
# cell; read for facts, no code copied), with their biases verbatim (root params_all_cores.py @ 1b4a5d93,
# gen_param_group_c1 for the ring core, gen_param_group_c2 for the pool core; "l.A/B" = lines of the
# coarse and fine values; IF_TAU1_N as the notebook sets it before its velocity runs).
#     ringc check specs/dynapse1_paper_chip.yaml --target dynapse1
#     ringc run specs/dynapse1_paper_chip.yaml --target dynapse1 --protocol velocity-sweep -o out/
# Their chip moved the bump at 1.98, 4.89, 8.36, 13.0, 14.1, 15.0, 11.8, 26.3 deg/s for k = 1..8
# (notebook, mean over 10 cued populations); see README (DYNAP-SE1 emulator) for what the emulator does.
format: ringc.spec
version: 1
name: dynapse1_paper_chip
description: The paper group's DYNAP-SE1 ring (10 x 4 excitatory, a pool of 4 inhibitory) with their biases.

ring:
  neurons: 40             # 10 populations x 4
  neuron:
    tau_m: 20 ms          # the Brian2 view only: on the chip every bias below is the group's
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
    drive: 0.0                  # IF_DC_P (0, 0) on both cores: excitation sustains the bump
    recurrent:                  # CAM entries per pre neuron, by population offset (both sides)
      0: {AMPA: 1}              # every other neuron of the own population
      1: {NMDA: 2}              # populations p-1, p+1 (the notebook adds them twice)
      2: {NMDA: 1}              # p-2, p+2
      4: {GABA_B: 2}            # the notebook's -6..-4 and 4..6 alias on a ring of 10:
      5: {GABA_B: 2}            # p+4, p+5, p+6 get two entries per pre neuron each
    pool:
      neurons: 4                # chip 0 core 2, neurons 4-7
      from_ring: {NMDA: 1}      # every ring neuron -> each pool neuron
      to_ring: {GABA_B: 1}      # each pool neuron -> every ring neuron
    velocity:
      pattern: neighbour        # NMDA from the population behind: k = 1 one-to-one ... 4 all-to-all, 8 twice
      max_connections: 8        # 56 + 8 = 64 CAM entries, the chip's limit
      synapse: NMDA
    cue:
      synapse: AMPA
      cam_slots: 1              # one spike generator per population, AMPA x1
      peak_rate: 500 Hz         # their cue: an offline LIF relay at ~500 Hz for ~0.72 s, one population
      width: 10 deg             # one population (neighbours 36 deg away get < 1 %)
      duration: 0.72 s
    biases:
      ring:                     # gen_param_group_c1
        IF_THR_N: [1, 50]             # l.318/319
        IF_RFR_N: [4, 128]            # l.322/323
        IF_TAU1_N: [4, 50]            # l.326/327
        IF_TAU2_N: [7, 255]           # l.329/330
        IF_DC_P: [0, 0]               # l.332/333
        NPDPIE_TAU_F_P: [4, 100]      # l.335/336
        NPDPIE_THR_F_P: [3, 160]      # l.338/339
        PS_WEIGHT_EXC_F_N: [6, 200]   # l.341/342
        NPDPIE_TAU_S_P: [4, 150]      # l.344/345
        NPDPIE_THR_S_P: [5, 80]       # l.347/348
        PS_WEIGHT_EXC_S_N: [6, 50]    # l.350/351
        IF_NMDA_N: [0, 0]             # l.353/354
        NPDPII_TAU_F_P: [7, 255]      # l.356/357
        NPDPII_THR_F_P: [3, 80]       # l.359/360
        PS_WEIGHT_INH_F_N: [0, 0]     # l.362/363
        NPDPII_TAU_S_P: [5, 37]       # l.365/366
        NPDPII_THR_S_P: [3, 80]       # l.368/369
        PS_WEIGHT_INH_S_N: [5, 41]    # l.371/372
        IF_AHTAU_N: [7, 255]          # l.374/375
        IF_AHTHR_N: [0, 0]            # l.377/378
        IF_AHW_P: [0, 0]              # l.380/381
        IF_CASC_N: [0, 0]             # l.383/384
        PULSE_PWLK_P: [2, 106]        # l.386/387
        R2R_P: [3, 85]                # l.389/390
        IF_BUF_P: [3, 80]             # l.392/393
      inhibitory:               # gen_param_group_c2
        IF_THR_N: [1, 50]             # l.418/419
        IF_RFR_N: [4, 128]            # l.422/423
        IF_TAU1_N: [4, 200]           # l.426/427
        IF_TAU2_N: [7, 255]           # l.435/436
        IF_DC_P: [0, 0]               # l.438/439
        NPDPIE_TAU_F_P: [7, 255]      # l.441/442
        NPDPIE_THR_F_P: [4, 80]       # l.444/445
        PS_WEIGHT_EXC_F_N: [0, 0]     # l.447/448
        NPDPIE_TAU_S_P: [4, 80]       # l.461/462
        NPDPIE_THR_S_P: [6, 80]       # l.464/465
        PS_WEIGHT_EXC_S_N: [6, 120]   # l.467/468
        IF_NMDA_N: [0, 0]             # l.470/471
        NPDPII_TAU_F_P: [7, 255]      # l.473/474
        NPDPII_THR_F_P: [5, 80]       # l.480/481
        PS_WEIGHT_INH_F_N: [6, 50]    # l.486/487
        NPDPII_TAU_S_P: [4, 80]       # l.489/490
        NPDPII_THR_S_P: [4, 80]       # l.492/493
        PS_WEIGHT_INH_S_N: [4, 80]    # l.495/496
        IF_AHTAU_N: [7, 255]          # l.498/499
        IF_AHTHR_N: [0, 0]            # l.501/502
        IF_AHW_P: [0, 0]              # l.504/505
        IF_CASC_N: [0, 0]             # l.507/508
        PULSE_PWLK_P: [4, 106]        # l.510/511
        R2R_P: [3, 85]                # l.513/514
        IF_BUF_P: [3, 80]             # l.516/517
