# DYNAP-SE1 board description for ringc (format ringc.target.dynapse1, version 1).
#
# Every number here is a chip fact with its source in the ringc docs
# (../shared/reference/dynapse1-facts.md, section in brackets). Copy this file
# and edit it to describe your own board, e.g. a single chip:
#     ringc check spec.yaml --target my_board.yaml
format: ringc.target.dynapse1
version: 1
name: dynapse1

# Chips on the 2x2 board. Chip id bit0 = x, bit1 = y, so U0 = NW, U1 = NE,
# U2 = SW, U3 = SE [1.3]. SRAM hop fields are derived from these positions:
# sx = 1 (west) when x decreases, sy = 1 (south) when y increases.
chips:
  - {id: 0, x: 0, y: 0}
  - {id: 1, x: 1, y: 0}
  - {id: 2, x: 0, y: 1}
  - {id: 3, x: 1, y: 1}
cores_per_chip: 4            # [1.1] libcaer DYNAPSE_CONFIG_NUMCORES
neurons_per_core: 256        # [1.1] 16 x 16
cam_per_neuron: 64           # [1.1] fan-in words (camId 6 bits)
sram_per_neuron: 4           # [1.1] fan-out words (sramId 2 bits)
usable_sram_per_neuron: 3    # [1.1] SRAM 0 kept to monitor spikes over USB (libcaer, cAER, CortexControl)
reserved_sram: [0]           # the SRAM ids not available to the network
tag_bits: 10                 # [1.4] tag = virtual_core * 256 + neuron
max_hops: 3                  # [1.3] dx, dy are 2-bit fields

# Hardware synapse type codes [1.2] (libcaer S_INH/F_INH/S_EXC/F_EXC, samna Dynapse1SynType).
synapse_types: {GABA_B: 0, GABA_A: 1, NMDA: 2, AMPA: 3}

# Left chips [0, 2] to right chips [1, 3]: netgen warns that on-chip routes
# across the board's columns "will make chips die" [1.5]. ringc warns.
hazardous_column_crossing: true

fpga:
  spike_generators: 1024     # [1.1] FPGA spike generator ids 0..1023, tag = id
  clock_hz: 90000000         # [1.6] 90 MHz
  isi_base: 900              # [1.6] one ISI tick = isi_base / 90 us = 10 us
  isi_max_ticks: 65534       # [1.6] 16-bit ISI; samna asserts isi < 65535 (longer gaps need dummy events)
  max_stimulus_events: 32766 # [1.6] MAX_FPGA_LEN 32767; samna asserts fewer than that
  poisson_max_rate_hz: 4300  # [1.6] libcaer Poisson generator range

# Coarse/fine -> current [2.2]. Convention: samna / Rockpool (coarse 7 is the
# LARGEST current); I = coarse_max_current[coarse] * fine / 255. cAER/libcaer
# number coarse values the other way round (0 = max); ringc converts when it
# writes a cAER bias file (coarse_caer = 7 - coarse). Absolute values are rough:
# Rockpool calls its factors "neither experimental nor theoretical".
coarse_max_current_A: [1.5e-11, 1.05e-10, 8.2e-10, 6.5e-09, 5.0e-08, 4.0e-07, 3.2e-06, 2.4e-05]
fine_steps: 256
coarse_convention: samna_7_is_max

# The 25 biases of a core [2.1], as [coarse, fine]. These defaults are the
# samna example set "clean" with the AMPA path on (PARAMS-INI): weights and DC
# input are off until a role below switches them on.
default_biases:
  IF_AHTAU_N: [4, 80]
  IF_AHTHR_N: [0, 0]
  IF_AHW_P: [0, 0]
  IF_BUF_P: [3, 80]
  IF_CASC_N: [0, 0]
  IF_DC_P: [0, 0]
  IF_NMDA_N: [0, 0]
  IF_RFR_N: [4, 128]
  IF_TAU1_N: [4, 80]
  IF_TAU2_N: [7, 255]
  IF_THR_N: [5, 80]
  NPDPIE_TAU_F_P: [4, 80]
  NPDPIE_TAU_S_P: [4, 80]
  NPDPIE_THR_F_P: [4, 80]
  NPDPIE_THR_S_P: [4, 80]
  NPDPII_TAU_F_P: [4, 80]
  NPDPII_TAU_S_P: [4, 80]
  NPDPII_THR_F_P: [4, 80]
  NPDPII_THR_S_P: [4, 80]
  PS_WEIGHT_EXC_F_N: [0, 0]
  PS_WEIGHT_EXC_S_N: [0, 0]
  PS_WEIGHT_INH_F_N: [0, 0]
  PS_WEIGHT_INH_S_N: [0, 0]
  PULSE_PWLK_P: [4, 106]
  R2R_P: [3, 85]

# Current level per bias [3.1]: every bias generator output is High or Low
# (cAER bias lines end in true/false). Stock cAER/libcaer sets put the leak
# biases in Low; ringc does the same. A Low bias gives low_current_factor
# times the table's current: Rockpool's SE1 model scales IF_TAU1_N by 1e-4,
# the only published figure (rough, like the table itself).
low_current_biases: [IF_TAU1_N, IF_AHTAU_N]
low_current_factor: 1.0e-4

# Which weight bias scales each synapse type [2.1].
weight_bias:
  AMPA: PS_WEIGHT_EXC_F_N
  NMDA: PS_WEIGHT_EXC_S_N
  GABA_A: PS_WEIGHT_INH_F_N
  GABA_B: PS_WEIGHT_INH_S_N

# Analog constants fixed by the layout (no bias sets them), per chip, for the
# emulator and for deriving biases from a spec [3.1-3.3]: Rockpool's SE1
# layout (capacitances in units of Co = 0.5 pF, Io 0.5 pA), kappa and Ut as in
# teili/DSIM. tau = C Ut / (kappa I_tau); pulse and refractory times t = Von C / I.
layout:
  kappa: 0.705                          # (kappa_n 0.75 + kappa_p 0.66) / 2
  thermal_voltage_V: 0.025
  dark_current_A: 5.0e-13               # Io
  on_voltage_V: 0.7                     # Von
  membrane_capacitance_F: 3.0e-12
  refractory_capacitance_F: 1.5e-12
  pulse_capacitance_F: 5.0e-13
  ahp_capacitance_F: 4.0e-11
  synapse_capacitance_F: {AMPA: 2.45e-11, NMDA: 2.5e-11, GABA_A: 2.45e-11, GABA_B: 2.5e-11}
  spike_threshold_A: 1.0e-9             # Ispkthr (Rockpool SE1 uses 1 uA, DSIM 2 nA: rough)
  reset_current_A: 5.0e-13              # Ireset ~ Io
  feedback_gain_A: 1.0e-10              # positive feedback Ifb = gain / (1 + exp(-(Imem - th) / norm))
  feedback_threshold_A: 8.0e-10
  feedback_norm_A: 5.0e-11
  pulse_width_s: 1.0e-5                 # the pulse ringc asks PULSE_PWLK_P for (Rockpool: 10 us)
  membrane_noise_A: 1.0e-10             # analog noise on Imem (stationary SD); an emulator choice, no datasheet figure
  membrane_gain_ratio: 4.0              # Igain / Itau ringc asks for (DSIM alpha = 4)
  synapse_gain_ratio: 4.0

# Frozen device mismatch of the emulator: every current of a neuron (and of
# each of its four synapse types) is scaled by max(0.1, 1 + cv N(0, 1)),
# drawn once per physical neuron of the board from the mismatch seed
# (teili and Rockpool use cv 0.2).
mismatch_cv: 0.2
