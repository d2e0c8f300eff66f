"""Results are plain dicts; entries whose key starts with `_` hold in-memory objects
(runs, traces, placements) for figures and are never written. `public()` is the one
place that drops them."""
from __future__ import annotations


def public(value):
    """`value` without its `_` entries, at every depth (dicts inside lists included)."""
    if isinstance(value, dict):
        return {k: public(v) for k, v in value.items() if not str(k).startswith("_")}
    if isinstance(value, list):
        return [public(v) for v in value]
    return value
