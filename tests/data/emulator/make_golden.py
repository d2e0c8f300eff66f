"""Regenerate golden_spikes.npz: the emulator's spikes on three fixed runs (see
tests/emulator/test_emulator_golden.py). Run only when the model itself changes on purpose:
    python tests/data/emulator/make_golden.py"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from golden_runs import golden_runs  # noqa: E402

if __name__ == "__main__":
    out = {name: events for name, events in golden_runs()}
    np.savez_compressed(Path(__file__).with_name("golden_spikes.npz"), **out)
    print({k: len(v) for k, v in out.items()})
