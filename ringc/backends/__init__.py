"""The target registry: the one place that names targets.

A target is a class implementing backends/target.py's Target, in its own folder;
registering it is one line here ("name": "module:Class"). Modules are imported only
when their target is used (Brian2 is slow to import). `register()` adds one at run
time (tests, plugins)."""
from __future__ import annotations

import importlib

from ..errors import InputError
from .target import Target

TARGETS: dict[str, str] = {
    "brian2": "ringc.backends.brian2.target:Brian2Target",
    "dynapse1": "ringc.backends.dynapse1.target:Dynapse1Target",
}
DEFAULT_TARGET = "brian2"          # what `--target` means when not given
EMULATED_TARGET = "dynapse1"       # the default of commands that need an emulated chip (tune, calibrate --placement)
_loaded: dict[str, Target] = {}


def register(name: str, location: str) -> None:
    """Add a target: location is "package.module:ClassName"."""
    TARGETS[name] = location
    _loaded.pop(name, None)


def _load(name: str) -> Target:
    if name not in _loaded:
        module, _, cls = TARGETS[name].partition(":")
        _loaded[name] = getattr(importlib.import_module(module), cls)()
    return _loaded[name]


def get_target(selector: str | None = None) -> Target:
    """The Target a `--target` value selects: a registered name, or what a target accepts (a board file)."""
    selector = DEFAULT_TARGET if selector is None else str(selector)
    if selector in TARGETS:
        return _load(selector)
    for name in TARGETS:
        target = _load(name)
        if target.accepts(selector):
            return target
    raise InputError(f"unknown target {selector!r}; expected one of: {', '.join(TARGETS)}, or a board .yaml file")


def target_names() -> list[str]:
    return list(TARGETS)


def options_models(exclude: set[str] = frozenset()) -> dict[str, type]:
    """spec.targets section -> options model, for every registered target that declares one
    (sections in `exclude`, the spec's own fields, left out)."""
    out = {}
    for name in TARGETS:
        target = _load(name)
        if target.options_field and target.options_model is not None and target.options_field not in exclude:
            out[target.options_field] = target.options_model
    return out


def product_types() -> tuple[type, ...]:
    """Every registered target's IR products (for reading an IR back from JSON)."""
    return tuple(kind for name in TARGETS for kind in _load(name).product_types())


__all__ = ["Target", "TARGETS", "DEFAULT_TARGET", "EMULATED_TARGET", "register", "get_target", "target_names",
           "options_models", "product_types"]
