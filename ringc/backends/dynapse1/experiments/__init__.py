"""The paper's hardware protocols and chip tracking, run on the DYNAP-SE1 emulator from a
placement: protocols (drift, translation, velocity sweep, acceleration; ChipSession), runs
(the CLI's chip runs, calibration, tracking), encoding (the host's k(t)), tune (`ringc tune`)."""
