"""Brian2 target: IR -> brian2.Network in memory, or an importable module."""
from .emit import emit_module
from .model import Brian2Model, RunResult

__all__ = ["Brian2Model", "RunResult", "emit_module"]
