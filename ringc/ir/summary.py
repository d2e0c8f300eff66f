"""Readable summary of an IR for `ringc ir`: nodes, edges, matrix statistics."""
from __future__ import annotations

import math

import numpy as np

from .network import IR
from .serialize import graph_form

MATRICES = ("W_sym", "W_asym_pos", "W_asym_neg", "count_exc", "count_inh")
THRESHOLD_UNITS = ("amplitude", "current")
"""Fields in threshold units (1 = the spike threshold above reset): the IR's currents, on every
target (DYNAP-SE1 lowers them to bias currents and FPGA rates later, see the placement)."""


def _fmt(value) -> str:
    if isinstance(value, np.ndarray):
        if value.dtype == bool:
            return f"bool[{value.size}] ({int(value.sum())} true)"
        return f"array{list(value.shape)} min {value.min():.4g} max {value.max():.4g}"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _unit(key: str) -> str:
    return " (threshold units)" if key in THRESHOLD_UNITS else ""


def _matrix_stats(w: np.ndarray) -> str:
    return (f"[{w.shape[0]} post x {w.shape[1]} pre] min {w.min():+.4f} max {w.max():+.4f} "
            f"mean {w.mean():+.4f}, {100 * (w < 0).mean():.1f}% negative, {100 * (w > 0).mean():.1f}% positive")


def summary_lines(ir: IR) -> list[str]:
    form = graph_form(ir)
    g = form["graph"]
    lines = [f"IR {g['name']} ({g['format']} v{g['version']}): dt {g['dt_s'] * 1e3:g} ms, "
             f"duration {g['duration_s']:g} s, seed {g['seed']}",
             f"nodes ({len(form['nodes'])}):"]
    for data in form["nodes"]:
        lines.append(f"  {data['id']} [{data['kind']}]")
        for key, value in data.items():
            if key in ("id", "kind"):
                continue
            if key.endswith("_rad") and isinstance(value, float):     # the name's unit, degrees beside it
                value = f"{value:.6g} ({math.degrees(value):.4g} deg)"
            elif key.endswith("_rad") and isinstance(value, list) and all(isinstance(v, float) for v in value):
                value = f"{[round(v, 6) for v in value]} ({', '.join(f'{math.degrees(v):.4g}' for v in value)} deg)"
            lines.append(f"      {key}: {_fmt(value)}{_unit(key)}")
    lines.append(f"edges ({len(form['edges'])}):")
    for data in form["edges"]:
        lines.append(f"  {data['source']} -> {data['target']} [{data['kind']}]")
        for key, value in data.items():
            if key in ("source", "target", "kind"):
                continue
            if key in MATRICES:
                text = _matrix_stats(value)
            elif key == "projections":
                text = "; ".join(f"{name} {int(c.sum())} entries (max {int(c.sum(axis=1).max()) if c.size else 0} "
                                 f"per post)" for name, c in value.items()) or "none"
            elif key == "velocity_connections":
                text = f"{len(value)} ranked connections (post, direction, rank, pre)"
            elif key == "kernel_quantization":
                text = (f"correlation {value['correlation']:.4f}, relative RMS error "
                        f"{100 * value['relative_rms_error']:.1f}%, counts exc {value['exc_counts']} "
                        f"inh {value['inh_counts']}")
            else:
                text = _fmt(value) + _unit(key)
            lines.append(f"      {key}: {text}")
    return lines
