"""Fit `kernel.charge_scaling.exponent` (kappa x (N / 120)^exponent) so that N = 60 tracks as well
as N = 120, on trajectories the study's evaluation never uses:

- ringc's protocol: the wide-regime neck trajectories of seeds 100-109 (the evaluation: 0-19);
- the paper's protocol in form: its wide sweeps at 50 and 55 deg/s (the evaluation: 60 deg/s; the
  calibration's held-out check: 45 deg/s).

For every exponent, each N is calibrated on its own first (g_sin, velocity map, out-of-range
margin: what `ringc experiment size --calibrate-each` does), then runs both. Prints the MAE of
each N and the N = 60 / N = 120 ratio per protocol (the paper form's MAE: the mean over its two
speeds); the exponent with the lowest worse ratio wins.

    python examples/charge_scaling_fit.py [--exponents 0 0.25 0.5 0.75] [--spec icub_neck_yaw]

About 1.5 minutes per exponent on 2 cores."""
from __future__ import annotations

import argparse
import time

from ringc.experiments.study import NECK_SPEC, sample_mean_sd, sized_specs
from ringc.experiments.trials import Trial, paper_trajectory, run_trials
from ringc.spec import load_spec
from ringc.spec.bundled import resolve_spec_path
from ringc.spec.models import ChargeScaling
from ringc.trajectories.neck import neck_trajectory

SIZES = (60, 120)
TUNING_SEEDS = range(100, 110)
TUNING_SPEEDS_DEG_S = (50.0, 55.0)
DURATION_S = 12.0


def with_exponent(spec, exponent: float):
    scaling = None if exponent == 0 else ChargeScaling(reference_neurons=120, exponent=exponent)
    return spec.model_copy(update={"kernel": spec.kernel.model_copy(update={"charge_scaling": scaling})})


def ratios(base, exponent: float) -> dict:
    """MAE per N and protocol on the tuning trajectories, each N calibrated first."""
    specs, _ = sized_specs(with_exponent(base, exponent), SIZES, calibrate_each=True)
    tracks = [neck_trajectory("wide", DURATION_S, seed) for seed in TUNING_SEEDS]
    jobs = [Trial(specs[n], t) for n in SIZES for t in tracks]
    jobs += [Trial(specs[n], paper_trajectory(specs[n], "wide", speed_deg_s=speed), paper_samples=True)
             for n in SIZES for speed in TUNING_SPEEDS_DEG_S]
    results = run_trials(jobs, label=f"exponent {exponent:g}")
    out = {}
    for i, n in enumerate(SIZES):
        ringc = [r["mae_deg"] for r in results[i * len(tracks):(i + 1) * len(tracks)]]
        first = len(SIZES) * len(tracks) + i * len(TUNING_SPEEDS_DEG_S)
        paper = [sample_mean_sd(r["_samples"][1])["mean"] for r in results[first:first + len(TUNING_SPEEDS_DEG_S)]]
        out[n] = {"ringc": sum(ringc) / len(ringc), "paper": sum(paper) / len(paper)}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--exponents", type=float, nargs="+", default=[0.0, 0.25, 0.5, 0.75])
    parser.add_argument("--spec", default=NECK_SPEC.removesuffix(".yaml"))
    args = parser.parse_args()
    base = load_spec(resolve_spec_path(args.spec))        # a bundled spec's name or a path
    print(f"tuning trajectories: ringc protocol seeds {TUNING_SEEDS.start}-{TUNING_SEEDS.stop - 1} (wide, "
          f"{DURATION_S:g} s), paper-form wide sweeps at {' and '.join(f'{v:g}' for v in TUNING_SPEEDS_DEG_S)} "
          f"deg/s; N = {SIZES}")
    best = None
    for exponent in args.exponents:
        start = time.perf_counter()
        mae = ratios(base, exponent)
        ratio = {p: mae[60][p] / mae[120][p] for p in ("ringc", "paper")}
        worse = max(ratio.values())
        print(f"exponent {exponent:g}: ringc protocol N60 {mae[60]['ringc']:.2f} / N120 {mae[120]['ringc']:.2f} = "
              f"{ratio['ringc']:.2f}; paper form N60 {mae[60]['paper']:.2f} / N120 {mae[120]['paper']:.2f} = "
              f"{ratio['paper']:.2f} ({time.perf_counter() - start:.0f} s)", flush=True)
        if best is None or worse < best[1]:
            best = (exponent, worse)
    print(f"best: exponent {best[0]:g} (worse ratio {best[1]:.2f})")


if __name__ == "__main__":
    main()
