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
        from .model import Brian2Model

        ir = self.build_ir(spec, selector)
        cost.check(cost.velocity_samples(spec.simulation.duration))
        settings = self.options(spec).model_copy(update=options)
        return Brian2Model(ir, joint_velocities(spec, spec_path), device=settings.device, codegen=settings.codegen)

    def emit(self, spec, spec_path, selector, out_dir):
        from ...errors import Problem, SpecError
        from .emit import emit_module, module_name_problem

        problem = module_name_problem(spec.name)
        if problem:
            raise SpecError([Problem(str(spec_path), None, None, "name", problem)])
        options = self.options(spec)
        paths = emit_module(self.build_ir(spec, selector), joint_velocities(spec, spec_path), out_dir,
                            spec_origin=str(spec_path), device=options.device, codegen=options.codegen)
        return paths, 0

    def check(self, spec, spec_path, selector, fmt):
        joints = [{"name": j.name, "neurons": j.ring.neurons,
                   "joint_limits": "unbounded" if j.joint_limits is None else "bounded"} for j in spec.joint_specs()]
        if fmt == "json":
            record = {"spec": str(spec_path), "name": spec.name, "valid": True, "target": self.name}
            record.update(joints[0] if not spec.joints else {"joints": joints})
            print(json.dumps(record, indent=2))
        else:
            rings = ", ".join(f"{j['name']}: {j['neurons']} neurons, {j['joint_limits']}" for j in joints)
            print(f"{spec_path}: ok ({rings})")
        return 0


def joint_velocities(spec, spec_path):
    """Each joint's velocity input (its spec's velocity section), by ring name."""
    from ...trajectories.signals import velocity_signal

    return {joint.name: velocity_signal(joint, spec_path) for joint in spec.joint_specs()}
