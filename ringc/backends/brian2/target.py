"""The Brian2 target: the spec's ring as an explicit brian2.Network (in memory) or a module."""
from __future__ import annotations

import json

from ...passes import GENERIC_PIPELINE
from ..target import Target


class Brian2Target(Target):
    name = "brian2"
    description = "Brian2: an in-memory brian2.Network (ringc.compile) or a stand-alone module (ringc compile)"
    options_field = "brian2"

    def pipeline(self, spec, selector):
        return GENERIC_PIPELINE

    def compile(self, spec, spec_path, selector, **options):
        from ... import cost
        from ...trajectories.signals import velocity_signal
        from .model import Brian2Model

        ir = self.build_ir(spec, selector)
        cost.check(cost.velocity_samples(spec.simulation.duration))
        settings = self.options(spec).model_copy(update=options)
        return Brian2Model(ir, velocity_signal(spec, spec_path), device=settings.device, codegen=settings.codegen)

    def emit(self, spec, spec_path, selector, out_dir):
        from ...trajectories.signals import velocity_signal
        from .emit import emit_module

        options = self.options(spec)
        paths = emit_module(self.build_ir(spec, selector), velocity_signal(spec, spec_path), out_dir,
                            spec_origin=str(spec_path), device=options.device, codegen=options.codegen)
        return paths, 0

    def check(self, spec, spec_path, selector, fmt):
        limits = "unbounded" if spec.joint_limits is None else "bounded"
        if fmt == "json":
            print(json.dumps({"spec": str(spec_path), "name": spec.name, "valid": True, "target": self.name,
                              "neurons": spec.ring.neurons, "joint_limits": limits}, indent=2))
        else:
            print(f"{spec_path}: ok ({spec.name}: {spec.ring.neurons} neurons, {limits})")
        return 0
