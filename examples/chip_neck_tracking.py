"""A tuned chip spec on held-out emulated chips, as a user would run it: probe each chip, choose
the ring's neurons by the probe, calibrate speed(k), then track neck trajectories with and
without re-anchoring. Prints one JSON line per chip (README, "Tracking on the chip").

    python examples/chip_neck_tracking.py [--spec specs/dynapse1_neck_tuned.yaml] [--chips 1,2,3,4,5]
                                          [--trajectories 0,1,2] [-o DIR]

About 1 min per chip on 2 cores. The CLI steps it stands for, per chip S:
    ringc probe SPEC --mismatch-seed S --cores all --dc 2,80 -o DIR/S/probe
    ringc compile SPEC --target dynapse1 --profile DIR/S/probe/probe.json -o DIR/S/chip
    ringc calibrate --placement DIR/S/chip/placement.json --mismatch-seed S --repetitions 1
    ringc run --target dynapse1 --placement ... --velocity v.csv --truth t.csv [--reanchor 2]"""
from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ringc.backends.dynapse1.experiments.protocols import ChipSession
from ringc.backends.dynapse1.experiments.runs import calibrate
from ringc.backends.dynapse1.experiments.tune import PROBE_DC, track_errors, trajectories
from ringc.backends.dynapse1.hardware.placement_file import load_placement


def seeds(text: str) -> list[int]:
    return [int(x) for x in text.split(",")]


def chip_row(spec: str, chip: int, folder: Path, trajectory_seeds: list[int]) -> dict:
    probe_dir, chip_dir = folder / str(chip) / "probe", folder / str(chip) / "chip"
    dc = ",".join(str(x) for x in PROBE_DC)
    subprocess.run(["ringc", "probe", spec, "--mismatch-seed", str(chip), "--cores", "all", "--dc", dc,
                    "-o", str(probe_dir)], check=True, capture_output=True)
    subprocess.run(["ringc", "compile", spec, "--target", "dynapse1", "--profile", str(probe_dir / "probe.json"),
                    "-o", str(chip_dir)], check=True, capture_output=True)
    session = ChipSession(load_placement(chip_dir / "placement.json"), mismatch_seed=chip)
    placement, sweep = calibrate(session, repetitions=1)
    session = ChipSession(placement, mismatch_seed=chip)
    row = {"chip": chip, "speed_deg_s_by_k": {str(x["k"]): round(x["mean_deg_s"], 1) for x in sweep["per_k"]},
           "weighted_r2": round(sweep["weighted_fit"]["r_squared"], 3)}
    for regime in ("limited", "wide"):
        for reanchor_s in (None, 2.0):
            errors = [track_errors(session, traj, seed=chip, reanchor_s=reanchor_s)
                      for traj in trajectories(trajectory_seeds, regime)]
            maes, still = [e["mae_deg"] for e in errors], [e["still_mae_deg"] for e in errors]
            key = regime + ("" if reanchor_s is None else "_reanchored_2s")
            row[key] = {"mae_deg": round(float(np.mean(maes)), 1), "never_moving_mae_deg": round(float(np.mean(still)), 1)}
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", default="specs/dynapse1_neck_tuned.yaml")
    parser.add_argument("--chips", type=seeds, default=[1, 2, 3, 4, 5], help="held-out mismatch seeds")
    parser.add_argument("--trajectories", type=seeds, default=[0, 1, 2], help="held-out trajectory seeds")
    parser.add_argument("-o", "--output", type=Path, help="keep the probes and placements here")
    args = parser.parse_args()
    folder = args.output or Path(tempfile.mkdtemp(prefix="ringc-chip-tracking-"))
    for chip in args.chips:
        print(json.dumps(chip_row(args.spec, chip, folder, args.trajectories)), flush=True)


if __name__ == "__main__":
    main()
