"""`ringc import-biases FILE`: bias files users already have (and every bias file ringc writes) ->
the `targets.dynapse1.biases` section of a ringc spec (per role: ring, unstable, inhibitory;
NAME: [coarse, fine]).

Formats (docs/samna.md for the sources):
- dynapse1utils JSON: {"parameters": [{"chip", "core", "parameter_name", "coarse_value", "fine_value"}]}
  (ringc's samna/biases.json);
- dynapse1utils text: one `C{chip}c{core}:(NAME,coarse,fine)` per line (ringc's samna/biases.samna.txt);
- cAER netparser: one `U{chip}-C{core}-NAME-coarse-fine-true|false` per line, coarse in cAER's
  convention (0 = the largest current; ringc's biases.caer.txt, caer.py);
- CortexControl (a Python file): `...get_bias_groups()[CORE].set_bias("NAME", fine, coarse)` per
  line after its two header lines, CORE the global core (chip = CORE // 4), fine BEFORE coarse.
Coarse values are taken in each format's own convention: samna's (7 = the largest current) for the
dynapse1utils and CortexControl files, as dynapse1utils' `load_ctxctl_biases` takes CortexControl's;
cAER's for netparser files; `coarse="samna"` / `"caer"` overrides it. Every value is range-checked
as the design-rule check does (a known name, coarse 0-7, fine 0-255, a chip and core of the board);
every problem is located (FILE:LINE); a line that is none of these is an error, not skipped."""
from __future__ import annotations

import re
from pathlib import Path

from ...errors import DataFileError, Problem
from .hardware.board import BIAS_NAMES

ROLES = ("ring", "unstable", "inhibitory")
NUMBER = r"\s*(-?\d+)\s*"
TEXT_LINE = re.compile(rf"^\s*C(\d+)c(\d+)\s*:\s*\(\s*([A-Za-z0-9_]+)\s*,{NUMBER},{NUMBER}\)\s*$")
NETPARSER_LINE = re.compile(r"^\s*U(\d+)-C(\d+)-([A-Za-z0-9_]+)-(-?\d+)-(-?\d+)-(true|false)\s*$")
CTX_LINE = re.compile(rf"^\s*[A-Za-z_][A-Za-z0-9_.]*\.get_bias_groups\(\)\s*\[\s*(\d+)\s*\]\s*\.set_bias\(\s*"
                      rf"[\"']([A-Za-z0-9_]+)[\"']\s*,{NUMBER},{NUMBER}\)\s*;?\s*$")
CTX_HEADER = (re.compile(r"^\s*import\s+CtxDynapse\s*$"), re.compile(r"^\s*[A-Za-z_]\w*\s*=\s*CtxDynapse\.model\s*$"))
EXPECTED = {"txt": "expected `C{chip}c{core}:(NAME,coarse,fine)`",
            "netparser": "expected `U{chip}-C{core}-NAME-coarse-fine-true|false` (cAER netparser)",
            "ctx": "expected `...get_bias_groups()[CORE].set_bias(\"NAME\", fine, coarse)`"}
CONVENTION = {"json": "samna", "txt": "samna", "ctx": "samna", "netparser": "caer"}
MAX_BYTES = 4 * 2**20
MAX_DIGITS = 3          # every id and value of a bias file has at most 3 digits (coarse 0-7, fine 0-255, core 0-15)


def _problem(path, line, message) -> Problem:
    return Problem(str(path), line, None, "", message)


def _rows_json(path, text):
    from ...readers import loads_json

    data = loads_json(text, str(path), "dynapse1utils' JSON bias file", DataFileError)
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
                                          f"and fine_value (got {str(values)[:200]})")])
        out.append((f"parameters[{i}]", None, values[0], values[1], str(values[2])[:100], values[3], values[4]))
    return out


def _numbers(path, number, texts) -> list[int]:
    """The integers of one line, each of at most MAX_DIGITS digits (a longer one is refused before int())."""
    long = [t for t in texts if len(t.lstrip("-")) > MAX_DIGITS]
    if long:
        raise DataFileError([_problem(path, number, f"expected numbers of at most {MAX_DIGITS} digits (got one of "
                                                    f"{len(long[0].lstrip('-'))} digits)")])
    return [int(t) for t in texts]


def _rows_lines(path, text, kind):
    """(where, line, chip, core, name, coarse, fine) of each line; blank lines and `#` comments skipped,
    CortexControl's two header lines too; anything else is a located error."""
    pattern = {"txt": TEXT_LINE, "netparser": NETPARSER_LINE, "ctx": CTX_LINE}[kind]
    out = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if kind == "ctx" and any(h.match(line) for h in CTX_HEADER):
            continue
        match = pattern.match(line)
        if not match:
            raise DataFileError([_problem(path, number, f"{EXPECTED[kind]} (got {line.strip()[:80]!r})")])
        groups = match.groups()
        if kind == "ctx":
            index, name, fine, coarse = groups
            index, fine, coarse = _numbers(path, number, [index, fine, coarse])
            out.append((None, number, ("global", index), None, name, coarse, fine))
        else:
            chip, core, name, coarse, fine = groups[:5]
            chip, core, coarse, fine = _numbers(path, number, [chip, core, coarse, fine])
            out.append((None, number, chip, core, name, coarse, fine))
    return out


def file_kind(path: Path, text: str) -> str:
    """json, ctx, netparser or txt: by the suffix and the first line that says."""
    if path.suffix == ".json" or text.lstrip().startswith("{"):
        return "json"
    if "set_bias" in text:
        return "ctx"
    first = next((line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")), "")
    return "netparser" if re.match(r"^\s*U\d+-C\d+-", first) else "txt"


def _board_problem(board, chip, core) -> str | None:
    """Why (chip, core) is not a core of the board (or a CortexControl global core), or None."""
    per_chip, chips = board.cores_per_chip, board.chip_ids
    if isinstance(chip, tuple):
        index = chip[1]
        if not 0 <= index < per_chip * len(chips):
            return (f"expected a global core 0-{per_chip * len(chips) - 1} ({len(chips)} chips x {per_chip} cores of the "
                    f"{board.name} board) (got {index})")
        return None
    if chip not in chips or not 0 <= core < per_chip:
        return (f"expected chip {min(chips)}-{max(chips)} and core 0-{per_chip - 1} of the {board.name} board "
                f"(got chip {chip}, core {core})")
    return None


def read_bias_file(path: str | Path, coarse: str | None = None, board=None) -> dict[tuple[int, int], dict[str, list[int]]]:
    """{(chip, core): {NAME: [coarse, fine]}} (samna's coarse convention), every value checked against
    the board (default: ringc's bundled DYNAP-SE1 board). coarse: the file's convention, None for the
    format's own (CONVENTION)."""
    from ...fileio import read_input_text
    from .hardware.board import load_board

    board = board or load_board()
    path = Path(path)
    text = read_input_text(path, MAX_BYTES, "a bias file", DataFileError)
    kind = file_kind(path, text)
    rows = _rows_json(path, text) if kind == "json" else _rows_lines(path, text, kind)
    convention = coarse or CONVENTION[kind]
    problems, cores = [], {}
    for where, line, chip, core, name, c, f in rows:
        label = f"{where}: " if where else ""
        in_file = f"coarse {c} ({convention}'s convention)" if convention == "caer" else f"coarse {c}"
        if convention == "caer" and 0 <= c <= 7:
            c = 7 - c
        outside = _board_problem(board, chip, core)
        if isinstance(chip, tuple) and outside is None:
            chip, core = divmod(chip[1], board.cores_per_chip)
            chip = board.chip_ids[chip]
        if name not in BIAS_NAMES:
            import difflib

            close = difflib.get_close_matches(name, BIAS_NAMES, n=1)
            problems.append(_problem(path, line, f"{label}unknown bias {name!r}" + (f"; did you mean {close[0]!r}?"
                                                                                    if close else "")))
        elif outside:
            problems.append(_problem(path, line, f"{label}{outside}"))
        elif not (0 <= c <= 7 and 0 <= f <= 255):
            problems.append(_problem(path, line, f"{label}{name}: expected coarse 0-7 and fine 0-255 (got {in_file}, "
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
    match = re.fullmatch(r"C(\d{1,3})c(\d{1,3})", text.strip())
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
