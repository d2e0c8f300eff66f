"""Protocols run on a compiled network: tracking, (later) drift, translation, sweeps."""
