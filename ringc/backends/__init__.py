"""Target registry: name -> module path and the spec's option section.

Modules are imported only when a target is used (Brian2 is slow to import)."""
from __future__ import annotations

import importlib

from ..errors import InputError

TARGETS = {
    "brian2": "ringc.backends.brian2",
    "dynapse1": "ringc.backends.dynapse1",
}
BOARD_FILE_TARGET = "dynapse1"
"""A `--target PATH.yaml` is a user's own DYNAP-SE1 board description."""


def is_board_file(name: str) -> bool:
    return str(name).endswith((".yaml", ".yml"))


def target_kind(name: str) -> str:
    """The registered target a --target value selects (a board file selects dynapse1)."""
    if is_board_file(name):
        return BOARD_FILE_TARGET
    if name not in TARGETS:
        raise InputError(f"unknown target {name!r}; expected one of: {', '.join(TARGETS)}, or a board .yaml file")
    return name


def target_module(name: str):
    return importlib.import_module(TARGETS[target_kind(name)])
