"""Specs ringc writes for people (`calibrate`, `tune`): a header saying how they were made, a
name of their own (so their outputs do not collide with the origin's), values in the units a
spec author writes (ms, deg, deg/s)."""
from __future__ import annotations

import yaml

from .units import readable_document


def derived_name(name: str, suffix: str, limit: int = 64) -> str:
    """origin_suffix, unless the origin already ends so (calibrating a calibrated spec again)."""
    return name if name.endswith(f"_{suffix}") else f"{name[:limit - len(suffix) - 1]}_{suffix}"


def derived_spec_yaml(spec, suffix: str, header_lines: list[str]) -> str:
    """The spec as YAML under its derived name, the header lines (comments) first."""
    document = readable_document(spec.model_dump(mode="json"))
    document["name"] = derived_name(spec.name, suffix)
    return "\n".join(header_lines) + "\n" + yaml.safe_dump(document, sort_keys=False)
