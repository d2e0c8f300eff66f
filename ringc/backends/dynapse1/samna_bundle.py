"""DIR/samna/: what a samna user needs beside placement.json to program a board.

- README.md: what each file is, the commands, the samna version the loader was written against,
  the weight biases at the top of their range, what a velocity change costs, what was checked;
- biases.json and biases.samna.txt: each used core's 25 biases in the two formats INI's
  dynapse1utils reads (`set_parameters_in_json_file`: {"parameters": [{"chip", "core",
  "parameter_name", "coarse_value", "fine_value"}]}; `set_parameters_in_txt_file`: one
  `C{chip}c{core}:(NAME,coarse,fine)` per line), samna's coarse convention (7 = the largest
  current), as placement.json holds them. The name says the convention: DIR/biases.caer.txt holds
  the same biases in cAER's (0 = the largest);
- load_on_board.py: samna_loader.py verbatim (it reads ../placement.json)."""
from __future__ import annotations

import json
from pathlib import Path

from ...fileio import make_dir, remove_output, write_text
from .hardware.placement import Placement

LOADER = Path(__file__).with_name("samna_loader.py")
SAMNA_TXT = "biases.samna.txt"
SAMNA_JSON = "biases.json"
CAER_TXT = "biases.caer.txt"          # beside placement.json (emit.py)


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


def top_weight_biases(placement: Placement) -> list[tuple[int, int, str]]:
    """(chip, core, name) of the weight biases at the top of their range (the loader's top_weights)."""
    board = placement.board
    top = (len(board.coarse_max_current_A) - 1, board.fine_steps - 1)
    names = sorted(set(board.weight_bias.values()))
    return [(c["chip"], c["core"], name) for c in sorted(placement.cores, key=lambda c: (c["chip"], c["core"]))
            for name in names if tuple(c["biases"][name]) == top]


def _weights_section(placement: Placement) -> str:
    found = top_weight_biases(placement)
    board = placement.board
    top = f"coarse {len(board.coarse_max_current_A) - 1}, fine {board.fine_steps - 1}"
    if not found:
        return f"No weight bias (PS_WEIGHT_*) is at the top of its range ({top}).\n"
    rows = "".join(f"| C{chip}c{core} | {name} |\n" for chip, core, name in found)
    return (f"These weight biases are at the top of their range ({top}); `load_on_board.py` prints them too:\n\n"
            "| core | bias |\n| --- | --- |\n" + rows + "\n"
            "That is by design: ringc puts a synapse type's weight current (PS_WEIGHT_*) at its largest and sets its gain\n"
            "(NPDPI*_THR_*) so that one spike adds the weight the spec asks for (ringc/backends/dynapse1/biases.py). So\n"
            "these biases have no headroom: on a chip whose synapses come out weaker than the model, raise the gain bias\n"
            "or the CAM multiplicity, not the weight.\n")


def _velocity_section(placement: Placement) -> str:
    connections = placement.velocity.get("connections", []) if isinstance(placement.velocity, dict) else []
    k_max = max((c["rank"] for c in connections), default=0)
    slots = len({(tuple(c["neuron"]), c["cam_slot"]) for c in connections})
    return (f"The velocity input is {len(connections)} connections in {slots} CAM slots held free on the ring's neurons\n"
            f"(K = {k_max}: at signed "
            "k, the connections of direction sign(k) and rank <= |k| are written into their slots). samna's documented API has\n"
            "no call that writes single CAM entries (`Dynapse1Model`: `apply_configuration` writes the whole board;\n"
            "`apply_configuration_by_chip` / `_by_core` are for a network on one chip or core only; samna's \"Classes and\n"
            "methods\" page, docs/samna.md in ringc). So each k change (`set_velocity`, or `ringc live --board samna` at\n"
            "every change of k, at most every 50 ms) costs one `apply_configuration` of the whole configuration (every\n"
            "placed neuron's CAM and SRAM) plus one `update_parameter_group` per used core. The biases travel inside the\n"
            "configuration (its cores' parameter groups), so between the apply and the parameter groups the cores hold\n"
            "the placement's biases, never samna's defaults. How long an apply takes on a board was not measured.\n")


FILES = (
    ("load_on_board.py", "programs the first board samna finds from `../placement.json` (CAM, SRAM, biases, the cue on "
                         "the FPGA), runs the paper's translation protocol and writes `recording.csv`; needs samna only"),
    (SAMNA_JSON, "each used core's 25 biases for dynapse1utils' `set_parameters_in_json_file`; samna's coarse "
                 "convention (7 = the largest current)"),
    (SAMNA_TXT, "the same for `set_parameters_in_txt_file`, one `C{chip}c{core}:(NAME,coarse,fine)` per line; samna's "
                "coarse convention (7 = the largest current)"),
    ("../placement.json", "the placement: every table the loader writes (ringc's docs/DESIGN.md)"),
    (f"../{CAER_TXT}", "the same biases for cAER's netparser (`U0-C0-NAME-coarse-fine-true`); cAER's coarse convention "
                       "(0 = the largest current: 7 - samna's)"),
    ("../network.txt", "the connections for cAER's netparser (absent when netparser cannot express the placement)"),
)


def _files_table() -> str:
    return "| file | what it is |\n| --- | --- |\n" + "".join(f"| `{name}` | {what} |\n" for name, what in FILES)


def bundle_readme(placement: Placement) -> str:
    """DIR/samna/README.md: what a board user reads first."""
    rings = ", ".join(r["name"] for r in placement.rings) if placement.rings else "the placement"
    cores = ", ".join(f"C{c['chip']}c{c['core']}" for c in sorted(placement.cores, key=lambda c: (c["chip"], c["core"])))
    return f"""# Programming a DYNAP-SE1 board with samna

Written by `ringc compile --target dynapse1` for {rings}: {len(placement.neurons)} neurons on {cores}.

{_files_table()}
`ringc import-biases FILE` reads each of the three bias files (the netparser file's coarse values are converted).

## Run it

```bash
pip install samna==0.17               # SynSense's samna; PyPI's wheels are stubs that fetch it from SynSense's index
python load_on_board.py --help
python load_on_board.py --check       # samna, the placement and the output path; builds the configuration, opens no board
python load_on_board.py               # 12 s: cue 0-1 s, k = 0 to 2 s, k = +K to 9 s, k = 0 to 12 s -> recording.csv
ringc decode --placement ../placement.json --events recording.csv -o decoded/
```

Exit 0 done, 1 no board or nothing recorded, 2 samna not importable or a bad placement / output path. The first
line of `recording.csv` is `# ringc-recording: {{"protocol": "translation", "duration_s": 12.0, "k": K,
"mismatch_seed": null, "source": "board", "placement": "../placement.json"}}`, so `ringc decode` knows what
was recorded; then `chip_id [index],core_id [index],neuron_id [index],timestamp [us]`.

## samna version

The loader was written against samna 0.17, the version INI's dynap-se1 library pins ("Install Samna version
0.17", 0.17.4 on macOS), with `samna.dynapse1`'s class, field and method names as INI's dynapse1utils and
netgen use them. It reads `samna.__version__` (as SynSense's Rockpool does to tell a usable samna from a stub)
and warns when its major.minor is not 0.17. Before it programs the board it reads back every CAM, SRAM and
bias field it wrote into the configuration and stops if one did not take.

## Weight biases at the top of their range

{_weights_section(placement)}
## What a velocity change costs

{_velocity_section(placement)}
## What was checked, and what was not

Checked, by ringc's tests, against `tests/samna_standin`: a stand-in for samna written from samna's documentation
and INI's scripts (docs/samna.md lists the sources), as strict as samna's C++ bindings where they are known to be
(no field but the documented ones, a synapse-type enum that is not an int, a parameter map handed out as a copy).
For every bundled chip spec the tables the loader writes equal a re-derivation from placement.json, routed by the
chip's rules they give exactly its connections, the biases are held at every applied configuration, and the cue
plays the placement's schedule.

Never checked on a board, nor against a samna binary (none can be installed where ringc is tested): the default
values of unwritten entries, whether an apply disturbs a running FPGA stimulus or a held bump, how long an apply
takes, and samna versions other than 0.17.
"""


def emit_samna_bundle(placement: Placement, out_dir: str | Path) -> list[Path]:
    out = Path(out_dir)
    make_dir(out)
    remove_output(out / "biases.txt")              # an older ringc's name for biases.samna.txt
    return [write_text(out / "README.md", bundle_readme(placement)),
            write_text(out / SAMNA_JSON, biases_json(placement)),
            write_text(out / SAMNA_TXT, biases_txt(placement)),
            write_text(out / "load_on_board.py", LOADER.read_text(encoding="utf-8"))]
