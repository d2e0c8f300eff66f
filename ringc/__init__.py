"""ringc: a declarative compiler for spiking ring attractors that estimate a joint angle.

    import ringc
    model = ringc.compile("specs/paper_ring120.yaml")   # default target: Brian2
    result = model.run(2.0, velocity=1.0)      # seconds, rad/s
    trace = ringc.decode(result)               # PVA angle trace

Heavy dependencies (Brian2) are imported only when a target needs them."""
from __future__ import annotations

from pathlib import Path

__version__ = "0.2.0"


def _as_spec(spec_or_path):
    from .spec import Spec, load_spec

    if isinstance(spec_or_path, Spec):
        return spec_or_path, None
    return load_spec(spec_or_path), Path(spec_or_path)


def build_ir(spec, target: str | None = None, after=None):
    """Lower a Spec and run the target's pass pipeline (verify() after each);
    `after(pass_name, ir)` sees the IR after each pass. The default target's pipeline
    is kernels, boundary; DYNAP-SE1's (or a board .yaml's) is coarsen, kernels,
    boundary, quantize with the CAM budget of that board."""
    from .backends import get_target

    selected = get_target(target)
    return selected.build_ir(spec, target or selected.name, after)


def compile(spec_or_path, target: str | None = None, **options):  # noqa: A001  (the verb users expect)
    """Compile a spec (a Spec or a path to YAML) for a target (default: Brian2).

    Brian2 returns a Brian2Model: `.network` (brian2.Network), `.handles`,
    `.run(duration_s, velocity=None|float|array)`. Options override the spec's
    `targets.brian2` section (device=..., codegen=...).
    DYNAP-SE1 (its name, or a board .yaml path) returns a Compiled placement:
    `.placement` (a Placement: `.document` is placement.json, `.neurons`, `.write(path)`...),
    `.violations`, `.fits`."""
    spec, spec_path = _as_spec(spec_or_path)
    return compile_loaded(spec, spec_path, target, **options)


def compile_loaded(spec, spec_path, target: str | None = None, **options):
    """compile() for a Spec already loaded from spec_path (CSV inputs resolve beside it)."""
    from .backends import get_target

    selected = get_target(target)
    return selected.compile(spec, spec_path, target or selected.name, **options)


def decode(result):
    """PVA angle trace of a RunResult (see ringc.analysis.pva); of a dict ring name -> RunResult
    (Brian2Model.run_all), one trace per ring."""
    from .analysis.pva import decode_result

    if isinstance(result, dict):
        return {name: decode_result(r) for name, r in result.items()}
    return decode_result(result)


__all__ = ["compile", "decode", "build_ir", "__version__"]
