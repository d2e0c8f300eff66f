"""`ringc import-biases FILE`: bias files users already have -> the `targets.dynapse1.biases`
section of a ringc spec (per role: ring, unstable, inhibitory; NAME: [coarse, fine]).

Formats (docs/samna.md for the sources):
- dynapse1utils JSON: {"parameters": [{"chip", "core", "parameter_name", "coarse_value", "fine_value"}]};
- dynapse1utils text: one `C{chip}c{core}:(NAME,coarse,fine)` per line;
- CortexControl (a Python file): `...get_bias_groups()[CORE].set_bias("NAME", fine, coarse)` per
  line, CORE the global core 0-15 (chip = CORE // 4), fine BEFORE coarse.
Coarse values are taken in samna's convention (7 = the largest current), as dynapse1utils'
`load_ctxctl_biases` takes CortexControl's; `coarse="caer"` reads them as cAER's (0 = largest).
Every value is range-checked as the design-rule check does (a known name, coarse 0-7, fine 0-255);
every problem is located (FILE:LINE)."""
from __future__ import annotations

import json
import re
from pathlib import Path

from ...errors import DataFileError, Problem
from .hardware.board import BIAS_NAMES

ROLES = ("ring", "unstable", "inhibitory")
TEXT_LINE = re.compile(r"^\s*C(\d+)c(\d+)\s*:\s*\(\s*([A-Za-z0-9_]+)\s*,\s*(-?\d+)\s*,\s*(-?\d+)\s*\)\s*$")
CTX_LINE = re.compile(r"get_bias_groups\(\)\s*\[\s*(\d+)\s*\]\s*\.set_bias\(\s*[\"']([A-Za-z0-9_]+)[\"']\s*,"
                      r"\s*(-?\d+)\s*,\s*(-?\d+)\s*\)")
MAX_BYTES = 4 * 2**20


def _problem(path, line, message) -> Problem:
    return Problem(str(path), line, None, "", message)


def _rows_json(path, text):
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataFileError([_problem(path, exc.lineno, f"invalid JSON: {exc.msg}")]) from None
    rows = data.get("parameters") if isinstance(data, dict) else None
    if not isinstance(rows, list):
        raise DataFileError([_problem(path, 1, 'expected {"parameters": [...]} (dynapse1utils\' JSON)')])
    out = []
    for i, row in enumerate(rows):
        keys = ("chip", "core", "parameter_name", "coarse_value", "fine_value")
        if not isinstance(row, dict) or any(k not in row for k in keys):
            raise DataFileError([_problem(path, None, f"parameters[{i}]: expected the keys {', '.join(keys)}")])
        values = [row[k] for k in keys]
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in values[:2] + values[3:]):
            raise DataFileError([_problem(path, None, f"parameters[{i}]: expected integer chip, core, coarse_value "
                                          f"and fine_value (got {values})")])
        out.append((f"parameters[{i}]", None, values[0], values[1], str(values[2]), values[3], values[4]))
    return out


def _rows_lines(path, text, pattern, order):
    out = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        match = pattern.search(line)
        if not match:
            if order == "ctx" and ("import" in line or "model" in line and "set_bias" not in line):
                continue                          # CortexControl's two header lines
            raise DataFileError([_problem(path, number, "expected `C{chip}c{core}:(NAME,coarse,fine)`" if order == "txt"
                                          else "expected `...get_bias_groups()[CORE].set_bias(\"NAME\", fine, coarse)`")])
        groups = match.groups()
        if order == "txt":
            chip, core, name, coarse, fine = groups
            out.append((None, number, int(chip), int(core), name, int(coarse), int(fine)))
        else:
            index, name, fine, coarse = groups
            out.append((None, number, int(index) // 4, int(index) % 4, name, int(coarse), int(fine)))
    return out


def read_bias_file(path: str | Path, coarse: str = "samna") -> dict[tuple[int, int], dict[str, list[int]]]:
    """{(chip, core): {NAME: [coarse, fine]}} (samna's coarse convention), every value checked."""
    from ...fileio import read_input_text

    path = Path(path)
    text = read_input_text(path, MAX_BYTES, "a bias file", DataFileError)
    if path.suffix == ".json" or text.lstrip().startswith("{"):
        rows = _rows_json(path, text)
    elif "set_bias" in text:
        rows = _rows_lines(path, text, CTX_LINE, "ctx")
    else:
        rows = _rows_lines(path, text, TEXT_LINE, "txt")
    problems, cores = [], {}
    for where, line, chip, core, name, c, f in rows:
        label = f"{where}: " if where else ""
        if coarse == "caer":
            c = 7 - c
        if name not in BIAS_NAMES:
            import difflib

            close = difflib.get_close_matches(name, BIAS_NAMES, n=1)
            problems.append(_problem(path, line, f"{label}unknown bias {name!r}" + (f"; did you mean {close[0]!r}?"
                                                                                    if close else "")))
        elif not (0 <= chip <= 15 and 0 <= core <= 3):
            problems.append(_problem(path, line, f"{label}expected chip 0-15 and core 0-3 (got chip {chip}, core {core})"))
        elif not (0 <= c <= 7 and 0 <= f <= 255):
            problems.append(_problem(path, line, f"{label}{name}: expected coarse 0-7 and fine 0-255 (got coarse {c}, "
                                                 f"fine {f})"))
        elif name in cores.get((chip, core), {}):
            problems.append(_problem(path, line, f"{label}{name} of C{chip}c{core} is set twice"))
        else:
            cores.setdefault((chip, core), {})[name] = [c, f]
    if problems:
        raise DataFileError(problems)
    if not cores:
        raise DataFileError([_problem(path, None, "expected at least one bias (the file holds none)")])
    return cores


def parse_core(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"C(\d+)c(\d+)", text.strip())
    if not match:
        raise ValueError(f"expected a core as C{{chip}}c{{core}}, e.g. C0c1 (got {text!r})")
    return int(match.group(1)), int(match.group(2))


def spec_section(cores: dict, roles: dict[str, tuple[int, int]], origin: str) -> str:
    """The YAML of targets.dynapse1.biases for the roles' cores (roles: role -> (chip, core));
    every bias of the core, sorted by name."""
    import yaml

    missing = [f"C{c}c{k}" for c, k in roles.values() if (c, k) not in cores]
    if missing:
        found = ", ".join(f"C{c}c{k}" for c, k in sorted(cores))
        raise DataFileError([_problem(origin, None, f"no biases for {', '.join(missing)} in the file (it sets {found})")])
    section = {"targets": {"dynapse1": {"biases": {role: {name: list(v) for name, v in sorted(cores[where].items())}
                                                   for role, where in roles.items()}}}}
    header = (f"# targets.dynapse1.biases imported by `ringc import-biases {origin}`: "
              + ", ".join(f"{role} from C{c}c{k}" for role, (c, k) in roles.items())
              + ".\n# Paste under your spec's targets.dynapse1 (coarse in samna's convention, 7 = the largest current).\n")
    return header + yaml.safe_dump(section, sort_keys=False, default_flow_style=None)
