"""The DYNAP-SE1 target: a chip placement (placement.json, report, cAER files), checked
against the board's tables and run on the emulator. `--target` is `dynapse1` (the bundled
board) or a board .yaml file."""
from __future__ import annotations

from ..target import Target
from .hardware.board import is_board_file


class Dynapse1Target(Target):
    name = "dynapse1"
    description = "DYNAP-SE1: a chip placement, its design-rule report and cAER files; runs on the emulator"
    options_field = "dynapse1"
    emulated = True

    def accepts(self, selector: str) -> bool:
        return selector == self.name or is_board_file(selector)

    def board(self, selector: str):
        from .hardware.board import load_board

        return load_board(selector)

    def pipeline(self, spec, selector):
        from .compile import dynapse1_passes

        return dynapse1_passes(self.options(spec), self.board(selector))

    def product_types(self):
        from .products import Coarsening, Quantisation

        return (Coarsening, Quantisation)

    def compile(self, spec, spec_path, selector, profile=None, profile_seed=None, **options):
        """profile: a `ringc probe` profile ((chip, core, neuron) -> rate) to choose neurons by,
        measured on the chip of mismatch seed profile_seed."""
        from .compile import compile_placement

        return compile_placement(spec, self.board(selector), [str(spec_path) if spec_path else f"<spec {spec.name}>"],
                                 profile=profile, profile_seed=profile_seed)

    def emit(self, spec, spec_path, selector, out_dir, profile=None, profile_seed=None):
        from .emit import emit_placement
        from .report import build_report

        compiled = self.compile(spec, spec_path, selector, profile=profile, profile_seed=profile_seed)
        report = build_report(compiled.placement, compiled.violations)
        paths = emit_placement(compiled, out_dir, report)
        for s in compiled.selection:
            def cv(x):
                return "-" if x is None else f"{x:.3f}"

            print(f"profile: ring {s['ring']}: rate CV of the chosen neurons {cv(s['rate_cv'])} (in id order: "
                  f"{cv(s['rate_cv_id_order'])}), populations' summed rates CV {cv(s['population_sum_cv'])}, "
                  f"median {s['median_rate_hz']:.1f} Hz, {s['silent']} silent"
                  + (f", {s['unmeasured']} not in the profile" if s["unmeasured"] else ""))
        return paths, print_report(compiled.placement, compiled.violations, "text", report)

    def check_file(self, path, fmt: str) -> int:
        """`ringc check placement.json`: the design-rule check of a placement file."""
        from .compile import check_placement
        from .hardware.placement_file import load_placement

        placement = load_placement(path)
        return print_report(placement, check_placement(placement), fmt)

    def check(self, spec, spec_path, selector, fmt):
        compiled = self.compile(spec, spec_path, selector)
        return print_report(compiled.placement, compiled.violations, fmt)


def print_report(placement, violations, fmt: str, report: dict | None = None) -> int:
    """The resource report on stdout; exit status 0 if it fits, 1 if not."""
    from .report import build_report, report_json, report_text

    report = report or build_report(placement, violations)
    print(report_json(report) if fmt == "json" else report_text(report), end="")
    return 0 if report["fits"] else 1
