"""`ringc compile --target dynapse1 -o DIR`: every file of a placement.

placement.json (DESIGN.md), report.txt / report.json, the same network as cAER netparser
files (network.txt, biases.caer.txt), and samna/ (a README, biases in dynapse1utils' formats and a loader that
programs a board from placement.json, samna_bundle.py). Each file is written
atomically, and all of them are written even when the placement does not fit,
so the report can be read; network.txt is not written (and an old one removed)
when netparser cannot express the placement (DRC204)."""
from __future__ import annotations

from pathlib import Path

from ...fileio import make_dir, remove_output, write_text
from .caer import biases_text, connections_text, netparser_problem
from .compile import Compiled
from .report import build_report, report_json, report_text
from .samna_bundle import CAER_TXT, emit_samna_bundle


def emit_placement(compiled: Compiled, out_dir: str | Path, report: dict | None = None) -> list[Path]:
    """report: the resource report if the caller already built it (it is not built twice)."""
    out = Path(out_dir)
    make_dir(out)
    report = report or build_report(compiled.placement, compiled.violations)
    paths = [
        compiled.placement.write(out / "placement.json"),
        write_text(out / "report.txt", report_text(report)),
        write_text(out / "report.json", report_json(report)),
        write_text(out / CAER_TXT, biases_text(compiled.placement)),      # cAER coarse (0 = largest): the name says so
    ]
    remove_output(out / "biases.txt")              # an older ringc's name (cAER coarse), stale beside biases.caer.txt
    if netparser_problem(compiled.placement):      # DRC204 in the report says why
        remove_output(out / "network.txt")
    else:
        paths.insert(3, write_text(out / "network.txt", connections_text(compiled.placement)))
    return paths + emit_samna_bundle(compiled.placement, out / "samna")
