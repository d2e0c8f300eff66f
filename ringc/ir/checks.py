"""Checks shared by the IR's classes: arrays are stored as read-only copies so a
pass cannot change an array another IR still holds; shapes and finiteness are
checked where each object is made (a failure is a bug in ringc: IRError)."""
from __future__ import annotations

import types

import numpy as np

from ..errors import IRError


def frozen_array(value, dtype=None) -> np.ndarray:
    """A read-only array; an array that is already read-only (and of the dtype) is kept, not copied."""
    arr = np.asarray(value, dtype=dtype)
    if arr.flags.writeable or (dtype is not None and arr.dtype != np.dtype(dtype)):
        arr = np.array(arr, dtype=dtype, copy=True)
        arr.flags.writeable = False
    return arr


def frozen_mapping(value: dict) -> types.MappingProxyType:
    """A read-only view of a copy of a JSON-like dict (lists become tuples)."""
    def freeze(v):
        if isinstance(v, dict):
            return types.MappingProxyType({k: freeze(x) for k, x in v.items()})
        if isinstance(v, (list, tuple)):
            return tuple(freeze(x) for x in v)
        return v
    return freeze(dict(value))


def thawed(value):
    """The JSON-like form of a frozen value: mappings become dicts, tuples lists."""
    if isinstance(value, (dict, types.MappingProxyType)):
        return {k: thawed(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [thawed(v) for v in value]
    return value


def set_frozen(obj, name: str, value) -> None:
    """Store a normalised value on a frozen dataclass from its __post_init__."""
    object.__setattr__(obj, name, value)


def check_vector(owner: str, name: str, arr: np.ndarray, size: int, kinds: str = "fb") -> None:
    if arr.shape != (size,):
        raise IRError(f"{owner}.{name}: expected shape ({size},), got {arr.shape}")
    check_values(owner, name, arr, kinds)


def check_matrix(owner: str, name: str, arr: np.ndarray, shape: tuple[int, int], kinds: str = "f") -> None:
    if arr.shape != shape:
        raise IRError(f"{owner}: {name} must have shape [post, pre] = {shape}, got {arr.shape}")
    check_values(owner, name, arr, kinds)


def check_values(owner: str, name: str, arr: np.ndarray, kinds: str) -> None:
    """kinds: the numpy dtype kinds allowed ('f' float, 'b' bool, 'i'/'u' integers)."""
    if arr.dtype.kind not in kinds:
        raise IRError(f"{owner}.{name}: expected dtype kind in {kinds!r}, got {arr.dtype}")
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise IRError(f"{owner}.{name}: contains non-finite values")
    if arr.dtype.kind in "iu" and np.any(arr < 0):
        raise IRError(f"{owner}.{name}: must be non-negative integers")
