"""A minimal third target, to show what adding one takes: this folder plus one
`register()` line (in a real backend: one line in ringc/backends/__init__.py).
It writes the IR after the generic passes as JSON."""
from __future__ import annotations

from pathlib import Path

from ringc.backends.target import Target
from ringc.fileio import write_text
from ringc.ir import to_json
from ringc.passes import GENERIC_PIPELINE


class IrJsonTarget(Target):
    name = "irjson"
    description = "the IR as JSON (an example target)"

    def pipeline(self, spec, selector):
        return GENERIC_PIPELINE

    def compile(self, spec, spec_path, selector, **options):
        return self.build_ir(spec, selector)

    def emit(self, spec, spec_path, selector, out_dir):
        return [write_text(Path(out_dir) / f"{spec.name}.ir.json", to_json(self.build_ir(spec, selector), indent=1))], 0

    def check(self, spec, spec_path, selector, fmt):
        ir = self.build_ir(spec, selector)
        print(f"{spec_path}: ok for irjson ({len(ir.rings)} ring(s), {sum(r.size for r in ir.rings)} neurons)")
        return 0
