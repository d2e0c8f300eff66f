"""The placement as cAER netparser files, for labs that program the board with
cAER / CortexControl (format: cAER modules/netparser/README, facts 4.3).

- connections: `U<chip>-C<core>-N<neuron>-<type>-<cam_slots>->U<chip>-C<core>-N<neuron>`,
  type 0 GABA_B, 1 GABA_A, 2 NMDA, 3 AMPA; source chip U04 = FPGA input, whose
  C/N give the tag written into the CAM.
- biases: `U<chip>-C<core>-<NAME>-<coarse>-<fine>-<true|false>` (the last field:
  High current level, from the board's `low_current_biases`). netparser numbers
  coarse values the other way round from samna (0 = largest), so coarse is
  written as 7 - coarse. Velocity connections are not in the file: the host adds
  them at run time (placement.json `velocity`)."""
from __future__ import annotations

from .hardware.placement import Placement


def _address(chip: int, core: int, neuron: int) -> str:
    return f"U{chip:02d}-C{core:02d}-N{neuron:03d}"


def netparser_problem(placement: Placement) -> str | None:
    """Why network.txt cannot describe this placement, or None.

    cAER's netparser writes each source's SRAM with virtual core = the source's physical
    core (modules/netparser: the tag is core*256 + neuron). A placement that spreads a
    ring over chips gives some neurons another virtual core so that tags do not clash;
    netparser would program other tags than placement.json and the CAMs would clash."""
    moved = sum(1 for r in placement.neurons for s in r["sram"] if s["virtual_core"] != r["core"])
    if not moved:
        return None
    return (f"{moved} SRAM entries use a virtual core other than the neuron's physical core (the ring spans "
            "chips); cAER's netparser always uses the physical core, so network.txt would program other tags. "
            "Program the board from placement.json (its CAM and SRAM tables), or keep the ring on one chip "
            "(targets.dynapse1.chips: [0])")


def connections_text(placement: Placement) -> str:
    board = placement.board
    lines = []
    for c in placement.connections:
        if isinstance(c["pre"], str):
            tag = int(c["pre"].split(":")[1])
            pre = _address(4, tag // 256, tag % 256)
        else:
            pre = _address(*c["pre"])
        lines.append(f"{pre}-{board.synapse_types[c['syn']]}-{c['count']:02d}->{_address(*c['post'])}")
    return "\n".join(lines) + "\n"


def biases_text(placement: Placement) -> str:
    board = placement.board
    top = len(board.coarse_max_current_A) - 1
    lines = [f"U{c['chip']}-C{c['core']}-{name}-{top - coarse}-{fine}-{str(board.high_current(name)).lower()}"
             for c in placement.cores for name, (coarse, fine) in sorted(c["biases"].items())]
    return "\n".join(lines) + "\n"
