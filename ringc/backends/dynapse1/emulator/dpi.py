"""The DPI soma's rate of change in log space, as one pure expression (Chicca et al. 2014;
kernel.py's module docstring): used by the compiled step loop on numbers (kernel.py jits it)
and by the probe's noise-free rate estimate on NumPy arrays (probe.py), so both integrate
the same equation. No Numba import here: `ringc check` uses the estimate."""


def soma_log_rate(im, tau, itau, gain_ratio, iin, ishunt, ia):
    """d ln(Imem)/dt: tau (1 + Ig/Imem) dImem/dt = (Ig/Itau)(Iin + Ia - Ishunt) - Ig - (1 + (Ishunt - Ia)/Itau) Imem,
    Ig = gain_ratio Itau; ishunt includes the adaptation, ia is the positive feedback."""
    ig = gain_ratio * itau
    drift = gain_ratio * (iin + ia - ishunt) - ig - (1.0 + (ishunt - ia) / itau) * im
    return drift / (tau * (im + ig))
