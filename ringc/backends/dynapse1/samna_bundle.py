"""DIR/samna/: what a samna user needs beside placement.json to program a board.

- biases.json and biases.txt: each used core's 25 biases in the two formats INI's dynapse1utils
  reads (`set_parameters_in_json_file`: {"parameters": [{"chip", "core", "parameter_name",
  "coarse_value", "fine_value"}]}; `set_parameters_in_txt_file`: one `C{chip}c{core}:(NAME,coarse,fine)`
  per line), samna's coarse convention (7 = the largest current), as placement.json holds them;
- load_on_board.py: samna_loader.py verbatim (it reads ../placement.json)."""
from __future__ import annotations

import json
from pathlib import Path

from ...fileio import make_dir, write_text
from .hardware.placement import Placement

LOADER = Path(__file__).with_name("samna_loader.py")


def bias_rows(placement: Placement) -> list[tuple[int, int, str, int, int]]:
    """(chip, core, name, coarse, fine) of every used core, names in order."""
    return [(c["chip"], c["core"], name, int(coarse), int(fine))
            for c in sorted(placement.cores, key=lambda c: (c["chip"], c["core"]))
            for name, (coarse, fine) in sorted(c["biases"].items())]


def biases_json(placement: Placement) -> str:
    rows = [{"chip": chip, "core": core, "parameter_name": name, "coarse_value": coarse, "fine_value": fine}
            for chip, core, name, coarse, fine in bias_rows(placement)]
    return json.dumps({"parameters": rows}, indent=4) + "\n"


def biases_txt(placement: Placement) -> str:
    return "".join(f"C{chip}c{core}:({name},{coarse},{fine})\n" for chip, core, name, coarse, fine in bias_rows(placement))


def emit_samna_bundle(placement: Placement, out_dir: str | Path) -> list[Path]:
    out = Path(out_dir)
    make_dir(out)
    return [write_text(out / "biases.json", biases_json(placement)),
            write_text(out / "biases.txt", biases_txt(placement)),
            write_text(out / "load_on_board.py", LOADER.read_text(encoding="utf-8"))]
