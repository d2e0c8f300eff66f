"""Atomic output: write to a temporary name beside the target, then rename, so
no output file is ever left half-written."""
from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np


def write_bytes(path: str | Path, data: bytes) -> Path:
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
    return path


def write_text(path: str | Path, text: str) -> Path:
    return write_bytes(path, text.encode("utf-8"))


def strict_json_value(value):
    """NaN and inf become null: JSON has no such numbers, and other tools' parsers reject them."""
    if isinstance(value, float):
        return value if np.isfinite(value) else None
    if isinstance(value, np.generic):
        return strict_json_value(value.item())
    if isinstance(value, dict):
        return {k: strict_json_value(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json_value(v) for v in value]
    return value


def write_json(path: str | Path, data) -> Path:
    return write_text(path, json.dumps(strict_json_value(data), indent=2, allow_nan=False) + "\n")


def write_npz(path: str | Path, **arrays: np.ndarray) -> Path:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return write_bytes(path, buffer.getvalue())
