"""DYNAP-SE1 emulator: runs a placement file (not the IR) as the chip would.

router.py: the exact digital layer (SRAM, tags, CAM match); params.py: biases
through the coarse/fine table, frozen mismatch; kernel.py: the analog DPI
neurons and synapses per 0.1 ms step; inputs.py: FPGA trains, k(t) schedule;
chip.py: the host loop."""
from .chip import Chip, ChipRun
from .inputs import HostSchedule, Train, cue_trains

__all__ = ["Chip", "ChipRun", "HostSchedule", "Train", "cue_trains"]
