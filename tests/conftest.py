"""Fixtures: the bundled specs, loaded once."""
from __future__ import annotations

import pytest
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
