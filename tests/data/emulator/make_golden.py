"""Regenerate behaviour_reference.json: the emulator's behaviour on the fixed cases of
tests/behaviour_runs.py over REFERENCE_SEEDS noise seeds (the statistical golden test,
tests/emulator/test_emulator_behaviour.py). Run only when the model itself changes on purpose:
    python tests/data/emulator/make_golden.py"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from behaviour_runs import CASES, case_statistics  # noqa: E402

REFERENCE_SEEDS = range(12)

if __name__ == "__main__":
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    out = {"made_by": "tests/data/emulator/make_golden.py", "commit": commit, "noise_seeds": list(REFERENCE_SEEDS),
           "cases": {name: {stat: {"values": values} for stat, values in case_statistics(name, REFERENCE_SEEDS).items()}
                     for name in CASES}}
    path = Path(__file__).with_name("behaviour_reference.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    for name, stats in out["cases"].items():
        print(name, {s: round(sum(v["values"]) / len(v["values"]), 3) for s, v in stats.items()})
