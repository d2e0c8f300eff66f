"""Tracking errors, bump velocity and bump health (ring-models section 6)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ir.lower import wrap_angle


def angular_error(decoded_rad, truth_rad) -> np.ndarray:
    """e(t) = wrap(theta_hat - theta) into (-pi, pi]; NaN where nothing was decoded."""
    return wrap_angle(np.asarray(decoded_rad) - np.asarray(truth_rad))


@dataclass(frozen=True)
class ErrorSummary:
    mae_rad: float
    rmse_rad: float
    max_rad: float
    decoded_fraction: float  # share of samples with a decoded angle (bump alive)
    still_mae_rad: float | None = None   # the MAE of an estimate held at the start angle, same samples

    def as_degrees(self) -> dict:
        out = {"mae_deg": float(np.degrees(self.mae_rad)), "rmse_deg": float(np.degrees(self.rmse_rad)),
               "max_deg": float(np.degrees(self.max_rad)), "decoded_fraction": self.decoded_fraction}
        if self.still_mae_rad is not None:
            out["still_mae_deg"] = float(np.degrees(self.still_mae_rad))
        return out


def error_summary(decoded_rad, truth_rad, held_rad: float | None = None) -> ErrorSummary:
    """MAE, RMSE and max |e| over samples where the bump was decoded; with held_rad (the cue
    angle) also the MAE of a bump that never moves from it, over the same samples: the baseline
    an estimate must beat to say anything about the joint."""
    err = np.abs(angular_error(decoded_rad, truth_rad))
    ok = np.isfinite(err)
    if not ok.any():
        return ErrorSummary(np.nan, np.nan, np.nan, 0.0)
    e = err[ok]
    still = None if held_rad is None else \
        float(np.abs(angular_error(np.full(int(ok.sum()), held_rad), np.asarray(truth_rad)[ok])).mean())
    return ErrorSummary(float(e.mean()), float(np.sqrt((e ** 2).mean())), float(e.max()), float(ok.mean()), still)


STILL_WARNING_FLOOR_DEG = 1.0   # an estimate this close needs no baseline (a joint that never moves)


def still_warning(errors: dict) -> str | None:
    """A warning when a run's MAE is not below the MAE of a bump that never moves (errors: as_degrees()),
    unless the MAE is within STILL_WARNING_FLOOR_DEG anyway."""
    still = errors.get("still_mae_deg")
    if still is None or errors["mae_deg"] < still or errors["mae_deg"] <= STILL_WARNING_FLOOR_DEG:
        return None
    return (f"warning: the estimate (MAE {errors['mae_deg']:.1f} deg) is no better than a bump that never moves "
            f"from the cue (MAE {still:.1f} deg): this run says nothing about the joint")


@dataclass(frozen=True)
class LineFit:
    slope: float
    intercept: float
    r_squared: float


def line_fit(x, y, weights=None) -> LineFit:
    """(Weighted) least-squares line y = slope x + intercept with its (weighted) R^2."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    w = np.ones_like(x) if weights is None else np.asarray(weights, float)
    W = w.sum()
    mx, my = (w * x).sum() / W, (w * y).sum() / W
    sxx = (w * (x - mx) ** 2).sum()
    slope = (w * (x - mx) * (y - my)).sum() / sxx
    intercept = my - slope * mx
    residual = (w * (y - slope * x - intercept) ** 2).sum()
    total = (w * (y - my) ** 2).sum()
    return LineFit(float(slope), float(intercept), float(1.0 - residual / total) if total > 0 else 1.0)


def bump_velocity(time_s, angle_rad, t_start_s: float, t_stop_s: float) -> LineFit:
    """Bump angular velocity (rad/s) from a line fit to the unwrapped decoded angle."""
    t, a = np.asarray(time_s), np.asarray(angle_rad)
    keep = (t >= t_start_s) & (t <= t_stop_s) & np.isfinite(a)
    if keep.sum() < 3:
        from ..errors import BackendError

        raise BackendError(f"the bump died: fewer than 3 decoded samples in [{t_start_s:g}, {t_stop_s:g}] s of a cued "
                           "run. The ring cannot hold a bump with these settings (every recurrent weight inhibits: "
                           "the constant drive must reach threshold); raise ring.neuron.drive or weaken kernel.g_inh, "
                           "and look at `ringc run SPEC --plot` first")
    return line_fit(t[keep], np.unwrap(a[keep]))


def firing_rates_hz(spike_times_s, spike_indices, n: int, t_start_s: float, t_stop_s: float) -> np.ndarray:
    t = np.asarray(spike_times_s)
    keep = (t >= t_start_s) & (t < t_stop_s)
    return np.bincount(np.asarray(spike_indices)[keep], minlength=n) / (t_stop_s - t_start_s)


def bump_profile_hz(spike_times_s, spike_indices, preferred_angle_rad, trace_time_s, trace_angle_rad,
                    t_start_s: float, t_stop_s: float, window_s: float) -> np.ndarray:
    """Rate (Hz) of the neuron at each offset k = 0..N-1 positions from the decoded bump centre.

    Each spike is placed by its neuron's offset from the PVA angle of the window it
    is centred on (the PVA sample window_s/2 later), so a moving bump keeps its true peak rate (time-averaged per-neuron
    rates would smear it along its path). Windows with no decoded angle are skipped."""
    n = len(preferred_angle_rad)
    t = np.asarray(spike_times_s)
    keep = (t >= t_start_s) & (t < t_stop_s)
    k = np.clip(np.searchsorted(trace_time_s, t[keep] + window_s / 2, side="left"), 0, len(trace_time_s) - 1)
    centre = np.asarray(trace_angle_rad)[k]
    ok = np.isfinite(centre)
    spacing = 2 * np.pi / n
    offset = np.round((np.asarray(preferred_angle_rad)[np.asarray(spike_indices)[keep][ok]] - centre[ok]) / spacing)
    counts = np.bincount(np.mod(offset.astype(int), n), minlength=n)
    return counts / (t_stop_s - t_start_s)


@dataclass(frozen=True)
class BumpHealth:
    peak_rate_hz: float
    mean_rate_in_bump_hz: float  # mean over neurons above half the peak rate
    width_neurons: int           # neurons above half the peak rate


def bump_health(rates_hz: np.ndarray) -> BumpHealth:
    peak = float(rates_hz.max()) if rates_hz.size else 0.0
    if peak <= 0:
        return BumpHealth(0.0, 0.0, 0)
    inside = rates_hz >= peak / 2
    return BumpHealth(peak, float(rates_hz[inside].mean()), int(inside.sum()))
