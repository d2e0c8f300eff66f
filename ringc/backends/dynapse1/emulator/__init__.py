"""DYNAP-SE1 emulator: runs a placement file (not the IR) as the chip would.

router.py: the exact digital layer (SRAM, tags, CAM match); params.py: biases
through the coarse/fine table, frozen mismatch; kernel.py: the analog DPI
neurons and synapses per 0.1 ms step; inputs.py: FPGA trains, k(t) schedule;
chip.py: the host loop; probe.py: each neuron's rate alone (chip bring-up).

The names below load on first use, so a command that only needs the bias model
(`ringc check` prints the mismatch's rate CV) does not import Numba."""
from importlib import import_module

_WHERE = {"Chip": ".chip", "ChipRun": ".chip", "HostSchedule": ".inputs", "Train": ".inputs", "cue_trains": ".inputs"}

__all__ = list(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(import_module(_WHERE[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
