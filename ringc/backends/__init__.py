"""Target registry: name -> module path and the spec's option section.

Modules are imported only when a target is used (Brian2 is slow to import)."""
from __future__ import annotations

import importlib

from ..errors import InputError

TARGETS = {
    "brian2": "ringc.backends.brian2",
}


def target_module(name: str):
    if name not in TARGETS:
        raise InputError(f"unknown target {name!r}; expected one of: {', '.join(TARGETS)}")
    return importlib.import_module(TARGETS[name])
