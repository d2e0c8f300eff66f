"""Cython for the study's networks: the same results as numpy (a file of its own: its first
Cython build takes about a minute, which pytest-xdist can then run beside the other files)."""
from __future__ import annotations

import json

import pytest

from ringc.experiments import study, trials


@pytest.mark.long
def test_the_study_compiled_with_cython_gives_the_numpy_results():
    """`ringc experiment` runs its networks with Cython where it compiles (about 5x faster on
    the study's batches); every number of the result is the numpy run's."""
    from ringc.results import public

    if not trials.resolved_codegen("auto") == "cython":
        pytest.skip("Cython cannot build extensions here")
    runs = {}
    for codegen in ("numpy", "cython"):
        with trials.study_codegen(codegen):
            runs[codegen] = public(study.neck(trials=2, duration_s=2.0, workers=1, source="numpy"))
    as_text = {c: json.dumps(r, sort_keys=True) for c, r in runs.items()}     # NaN == NaN as text
    assert as_text["cython"] == as_text["numpy"] and runs["numpy"]["regimes"]["limited"]["bounded"]["n"] == 2

