"""ringc: a declarative compiler for spiking ring attractors that estimate a joint angle.

    import ringc
    model = ringc.compile("specs/paper_ring120.yaml", target="brian2")
    result = model.run(2.0, velocity=1.0)      # seconds, rad/s
    trace = ringc.decode(result)               # PVA angle trace

Heavy dependencies (Brian2) are imported only when a target needs them."""
from __future__ import annotations

from pathlib import Path

__version__ = "0.1.0"


def _as_spec(spec_or_path):
    from .spec import Spec, load_spec

    if isinstance(spec_or_path, Spec):
        return spec_or_path, None
    return load_spec(spec_or_path), Path(spec_or_path)


def build_ir(spec, target: str = "brian2"):
    """Lower a Spec and run the target's passes (verify() after each).

    brian2: kernels, boundary. dynapse1 (or a board .yaml): coarsen, kernels,
    boundary, quantize, with the CAM budget of that board."""
    from .backends import target_kind
    from .ir import lower
    from .passes import run_passes

    if target_kind(target) == "dynapse1":
        from .backends.dynapse1 import load_board
        from .backends.dynapse1.compile import dynapse1_passes

        return run_passes(lower(spec), dynapse1_passes(spec.targets.dynapse1, load_board(target)))
    return run_passes(lower(spec))


def compile(spec_or_path, target: str = "brian2", **options):  # noqa: A001  (the verb users expect)
    """Compile a spec (a Spec or a path to YAML) for a target.

    target="brian2" returns a Brian2Model: `.network` (brian2.Network), `.handles`,
    `.run(duration_s, velocity=None|float|array)`. Options override the spec's
    `targets.brian2` section (device=..., codegen=...).
    target="dynapse1" (or a board .yaml path) returns a Compiled placement:
    `.placement` (the placement.json dict), `.violations`, `.fits`."""
    spec, spec_path = _as_spec(spec_or_path)
    return compile_loaded(spec, spec_path, target, **options)


def compile_loaded(spec, spec_path, target: str = "brian2", **options):
    """compile() for a Spec already loaded from spec_path (CSV inputs resolve beside it)."""
    from .backends import target_kind, target_module

    backend = target_module(target)
    if target_kind(target) == "dynapse1":
        board = backend.load_board(target)
        return backend.compile_placement(spec, board, [str(spec_path) if spec_path else f"<spec {spec.name}>"])
    from . import cost
    from .trajectories.signals import velocity_signal

    ir = build_ir(spec)
    cost.check(cost.velocity_samples(spec.simulation.duration))
    velocity = velocity_signal(spec, spec_path)
    settings = spec.targets.brian2.model_copy(update=options)
    return backend.Brian2Model(ir, velocity, device=settings.device, codegen=settings.codegen)


def decode(result):
    """PVA angle trace of a RunResult (see ringc.analysis.pva)."""
    from .analysis.pva import decode_result

    return decode_result(result)


__all__ = ["compile", "decode", "build_ir", "__version__"]
