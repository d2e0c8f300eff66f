"""Fixtures: the bundled specs, loaded once.

`ringc experiment` compiles the study's networks with Cython where it can (RINGC_STUDY_CODEGEN,
default auto); the suite runs them with numpy (a first Cython build takes about a minute), and
tests/experiments/test_codegen.py checks that Cython gives the same results."""
from __future__ import annotations

import os

import pytest

os.environ.setdefault("RINGC_STUDY_CODEGEN", "numpy")
from helpers import NECK_SPEC, PAPER_SPEC


@pytest.fixture(scope="session")
def paper_spec():
    from ringc.spec import load_spec

    return load_spec(PAPER_SPEC)


@pytest.fixture(scope="session")
def neck_spec():
    from ringc.spec import load_spec

    return load_spec(NECK_SPEC)


@pytest.fixture(scope="session")
def ring40_spec():
    from helpers import RING40_SPEC

    from ringc.spec import load_spec

    return load_spec(RING40_SPEC)


@pytest.fixture
def samna(monkeypatch):
    """The strict samna stand-in (tests/samna_standin) importable as `samna`, dropped again after."""
    import sys

    from helpers import STANDIN

    def drop():
        for name in [m for m in sys.modules if m == "samna" or m.startswith("samna.")]:
            sys.modules.pop(name, None)

    monkeypatch.syspath_prepend(str(STANDIN))
    drop()
    import samna as standin

    yield standin
    drop()
