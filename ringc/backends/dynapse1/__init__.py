"""DYNAP-SE1 target: IR -> placement (place, route), design-rule check, report, files.
The hardware description (board, routing rule, placement model and file) is in hardware/."""
from .compile import Compiled, check_placement, compile_placement
from .hardware.board import Board, load_board
from .hardware.placement import Placement

__all__ = ["Board", "load_board", "Placement", "Compiled", "check_placement", "compile_placement"]
