"""DYNAP-SE1 target: IR -> placement (place, route), design-rule check, report, files."""
from .board import Board, load_board
from .compile import Compiled, check_placement, compile_placement

__all__ = ["Board", "load_board", "Compiled", "check_placement", "compile_placement"]
