"""The step loop gives exactly the spikes it gave before it was restructured for speed
(issue 19): the same equations in the same floating-point order, the same noise draws.
golden_spikes.npz was written by the loop of commit 7a894a4 (tests/data/emulator/make_golden.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from golden_runs import golden_runs

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "emulator" / "golden_spikes.npz"


@pytest.fixture(scope="module")
def golden():
    with np.load(GOLDEN) as data:
        return {name: data[name] for name in data.files}


def test_every_fixed_run_gives_exactly_the_stored_spikes(golden):
    runs = dict(golden_runs())
    assert set(runs) == set(golden)
    for name, events in runs.items():
        assert events.shape[1] > 500, name            # each run is active enough to mean something
        assert np.array_equal(events, golden[name]), f"{name}: {events.shape[1]} spikes vs {golden[name].shape[1]}"
