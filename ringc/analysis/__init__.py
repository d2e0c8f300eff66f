"""Decoding (PVA) and metrics."""
from .metrics import angular_error, bump_health, bump_profile_hz, bump_velocity, error_summary, firing_rates_hz, line_fit
from .pva import AngleTrace, decode_result, pva

__all__ = ["AngleTrace", "pva", "decode_result", "angular_error", "error_summary", "bump_velocity",
           "line_fit", "firing_rates_hz", "bump_health", "bump_profile_hz"]
