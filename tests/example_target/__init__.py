"""A minimal third target, to show what adding one takes: this folder plus one
`register()` line (in a real backend: one line in ringc/backends/__init__.py).
It writes the IR after the generic passes as JSON; its options (`targets.irjson.indent`)
are its own model, checked when a spec is read."""
from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field

from ringc.backends.target import Target
from ringc.fileio import write_text
from ringc.ir import to_json
from ringc.passes import GENERIC_PIPELINE


class IrJsonOptions(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    indent: int = Field(1, ge=0, le=8, description="JSON indentation")


class IrJsonTarget(Target):
    name = "irjson"
    description = "the IR as JSON (an example target)"
    options_field = "irjson"
    options_model = IrJsonOptions

    def pipeline(self, spec, selector):
        return GENERIC_PIPELINE

    def compile(self, spec, spec_path, selector, **options):
        return self.build_ir(spec, selector)

    def emit(self, spec, spec_path, selector, out_dir):
        return [write_text(Path(out_dir) / f"{spec.name}.ir.json", to_json(self.build_ir(spec, selector),
                                                                               indent=self.options(spec).indent))], 0

    def check(self, spec, spec_path, selector, fmt):
        ir = self.build_ir(spec, selector)
        print(f"{spec_path}: ok for irjson ({len(ir.rings)} ring(s), {sum(r.size for r in ir.rings)} neurons)")
        return 0
