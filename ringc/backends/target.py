"""The Target interface: what every backend declares and does.

A target has a name (what `--target` says), a description, the spec section of its
options (`spec.targets.<options_field>`), which `--target` values it accepts (its
name; DYNAP-SE1 also takes a board .yaml file), its pass pipeline, and how it
compiles (for Python), emits files, checks (the `ringc check` report) and whether
it runs placements on an emulator. The CLI and `ringc.compile` ask the registry
(backends/__init__.py) for a Target and never name one (after brian2's `Device`
and xdsl's target registry)."""
from __future__ import annotations

from pathlib import Path

from ..ir import IR
from ..passes import Pass, run_passes


class Target:
    name: str = ""
    description: str = ""
    options_field: str | None = None     # spec.targets.<field>, or None for a target without options
    options_model: type | None = None    # a pydantic model of that section (targets added by register())
    emulated: bool = False               # True: runs placements on an emulator (run --placement, tune, ...)

    def accepts(self, selector: str) -> bool:
        """Does `--target selector` mean this target?"""
        return selector == self.name

    def options(self, spec):
        """This target's section of spec.targets (its defaults where the spec has none)."""
        if not self.options_field:
            return None
        found = getattr(spec.targets, self.options_field, None)
        if found is None and self.options_model is not None:
            return self.options_model()
        return found

    def pipeline(self, spec, selector: str) -> tuple[Pass, ...]:
        raise NotImplementedError

    def product_types(self) -> tuple[type, ...]:
        """The IR products (ir/products.Product) this target's own passes add, so an IR read
        from JSON gets them back typed."""
        return ()

    def build_ir(self, spec, selector: str, after=None) -> IR:
        """Lower the spec and run this target's pipeline; `after(name, ir)` sees each pass's output."""
        from ..ir import lower

        return run_passes(lower(spec), self.pipeline(spec, selector), after)

    def compile(self, spec, spec_path: Path | None, selector: str, **options):
        """The compiled object for Python users (a model to run, a placement...)."""
        raise NotImplementedError

    def emit(self, spec, spec_path: Path | None, selector: str, out_dir: Path) -> tuple[list[Path], int]:
        """Write the target's files into out_dir: (paths, exit status: 0, or 1 if the design does not fit)."""
        raise NotImplementedError

    def check(self, spec, spec_path: Path | None, selector: str, fmt: str) -> int:
        """Print what `ringc check SPEC --target ...` reports; the exit status."""
        raise NotImplementedError
