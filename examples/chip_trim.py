"""A chip spec compiled for each chip from that chip's own measurements, beside the same spec compiled
blind: compile -> characterize -> trim (neurons, operating point and, where the spec holds trim slots,
per-neuron offsets) -> calibrate speed(k) -> track.
Prints one JSON line per chip (README, "Trimming a chip on itself") and a table at the end.

    python examples/chip_trim.py [--spec specs/dynapse1_ring40.yaml] [--chips 1,2,3,4,5]
                                 [--trajectories 0,1,...,9] [--target BOARD.yaml] [--repetitions 1]

Per chip: the untrimmed placement (the spec as compiled) and the trimmed one are each calibrated on
the chip (speed(k), k = -K..K, 10 cued populations x --repetitions), checked against trim.ACCEPTANCE,
then track held-out neck trajectories (limited and wide regime, 12 s, the dithering host) beside
the never-moving bump on the same samples. The CLI steps it stands for:
    ringc characterize SPEC --mismatch-seed S -o DIR/S       # characterization.json
    ringc trim SPEC --mismatch-seed S --characterization DIR/S/characterization.json -o DIR/S --keep-failed
    ringc run SPEC --target dynapse1 --placement DIR/S/placement.json --velocity v.csv --truth t.csv
About 1.5 min per chip on 2 cores (10 trajectories)."""
from __future__ import annotations

import argparse
import json

import numpy as np

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments import characterize as ch
from ringc.backends.dynapse1.experiments import offsets, trim
from ringc.backends.dynapse1.experiments.host import EmulatorHost
from ringc.backends.dynapse1.experiments.protocols import ChipSession
from ringc.backends.dynapse1.experiments.runs import calibrate
from ringc.backends.dynapse1.experiments.tune import track_errors, trajectories
from ringc.errors import NothingMeasured
from ringc.spec import load_spec


def seeds(text: str) -> list[int]:
    return [int(x) for x in text.split(",")]


def measured(placement, chip: int, repetitions: int, trajs: dict) -> dict:
    """speed(k), the acceptance checks and tracking of one placement on chip `chip`."""
    try:
        calibrated, sweep = calibrate(ChipSession(placement, chip), repetitions=repetitions)
    except NothingMeasured as exc:
        return {"measured": False, "why": str(exc).splitlines()[0]}
    checks = trim.acceptance(sweep)
    session = ChipSession(calibrated, chip)
    row = {"measured": True, "speed_deg_s_by_k": {str(r["k"]): round(r["mean_deg_s"], 1) for r in sweep["per_k"]},
           "checks_failed": [c["check"] for c in trim.failed(checks)],
           "still_deg_s": next(c["measured"] for c in checks if c["check"] == "still at k = 0"),
           "weighted_r2": next(c["measured"] for c in checks if c["check"].startswith("weighted line"))}
    for regime, regime_trajs in trajs.items():
        errors = [track_errors(session, t, seed=1000 + i) for i, t in enumerate(regime_trajs)]
        row[regime] = {"mae_deg": round(float(np.mean([e["mae_deg"] for e in errors])), 1),
                       "never_moving_mae_deg": round(float(np.mean([e["still_mae_deg"] for e in errors])), 1)}
    return row


def chip_row(spec, board, chip: int, repetitions: int, trajs: dict) -> dict:
    plain = compile_placement(spec, board).placement
    document = ch.characterize(EmulatorHost(board, chip), plain)
    truth = ch.emulator_truth(document, plain, chip)
    chosen = compile_placement(spec, board, profile=trim.excitability_profile(document)).placement
    row = {"chip": chip, "rheobase_r": _rounded(truth["rheobase_correlation"]),
           "efficacy_r": {s: _rounded(r) for s, r in truth["efficacy_correlation"].items()},
           "untrimmed": measured(plain, chip, repetitions, trajs)}
    try:
        point = trim.set_operating_point(chosen, document)
    except ValueError as exc:           # no operating point to set from this chip's measurements
        return {**row, "chosen_dc_cv": None, "trimmed": {"measured": False, "why": str(exc)}}
    trimmed = point.placement
    if trimmed.rings[0].get("trim_cam_slots"):        # the spec holds trim slots: the per-neuron offsets too
        try:
            result = offsets.offset_trim(EmulatorHost(board, chip, first_trial=100), trimmed, document,
                                         trim.TRIM_RATE_HZ)
        except ValueError as exc:       # no spare core for the sources, or no trim step measured
            return {**row, "chosen_dc_cv": _rounded(point.chosen_dc_cv), "trimmed": {"measured": False, "why": str(exc)}}
        trimmed = result.placement
        row["offsets"] = {"before_cv": _rounded(result.rounds[0]["population_cv_beyond_noise"]),
                          "after_cv": _rounded(result.rounds[-1]["population_cv_beyond_noise"]),
                          "uncorrected": result.uncorrected}
    return {**row, "chosen_dc_cv": _rounded(point.chosen_dc_cv), "trimmed": measured(trimmed, chip, repetitions, trajs)}


def _rounded(x):
    return None if x is None else round(x, 3)


def table(rows: list[dict]) -> list[str]:
    def cell(side: dict, regime: str) -> str:
        if not side["measured"]:
            return "nothing measured"
        r = side[regime]
        return f"{r['mae_deg']:.1f} (still {r['never_moving_mae_deg']:.1f})"

    lines = ["| chip | rheobase r | | still at k=0 | R^2 | checks failed | MAE limited (never-moving) | MAE wide |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in rows:
        for name in ("untrimmed", "trimmed"):
            side = row[name]
            lines.append(f"| {row['chip']} | {row['rheobase_r']} | {name} | {side.get('still_deg_s', '-')} | "
                         f"{side.get('weighted_r2', '-')} | {len(side.get('checks_failed', [])) if side['measured'] else '-'}"
                         f" | {cell(side, 'limited')} | {cell(side, 'wide')} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", default="specs/dynapse1_ring40.yaml")
    parser.add_argument("--target", default="dynapse1", help="dynapse1 or a board .yaml file")
    parser.add_argument("--chips", type=seeds, default=[1, 2, 3, 4, 5], help="mismatch seeds")
    parser.add_argument("--trajectories", type=seeds, default=list(range(10)), help="held-out trajectory seeds")
    parser.add_argument("--repetitions", type=int, default=1)
    args = parser.parse_args()
    spec, board = load_spec(args.spec), load_board(args.target)
    trajs = {regime: trajectories(args.trajectories, regime) for regime in ("limited", "wide")}
    rows = []
    for chip in args.chips:
        rows.append(chip_row(spec, board, chip, args.repetitions, trajs))
        print(json.dumps(rows[-1]), flush=True)
    print("\n".join(table(rows)))


if __name__ == "__main__":
    main()
