"""Commands that read or write specs: check, schema, ir, specs, init."""
from __future__ import annotations

import sys
from pathlib import Path

from ..guard import EXIT_OK
from .options import _command, raise_input


def cmd_schema(args) -> int:
    import json

    from ..spec.models import Spec

    print(json.dumps(Spec.model_json_schema(), indent=2))
    return EXIT_OK


def cmd_check(args) -> int:
    from ..backends import EMULATED_TARGET, get_target
    from ..spec import load_spec

    if args.spec.suffix == ".json":                      # a placement file: re-run its design-rule check
        if args.target is not None:
            raise_input(f"--target {args.target}: {args.spec} is checked against the board in its own `target` "
                        "section (the one it was compiled for); drop --target, or check the spec on another board")
        return get_target(EMULATED_TARGET).check_file(args.spec, args.format)
    spec = load_spec(args.spec)
    target = get_target(args.target)
    status = target.check(spec, args.spec, args.target or target.name, args.format)
    if args.format == "text" and target.emulated and args.target:
        from ..backends.dynapse1 import load_board
        from ..backends.dynapse1.hardware.board import is_board_file
        from ..backends.dynapse1.hardware.unknowns import unknowns_lines

        if is_board_file(args.target):          # a user's board file: which of its numbers are known
            print("\n".join(unknowns_lines(load_board(args.target))))
    note = _defaults_note(spec) if args.format == "text" else None
    if note:
        print(note, file=sys.stderr)
    return status


def _defaults_note(spec) -> str | None:
    """`name: mine` alone is valid and silently becomes the paper's ring: say so
    (pydantic records which sections the file gave: `model_fields_set`)."""
    sections = [k for k in type(spec).model_fields if k not in ("format", "version", "name", "description")]
    missing = [k for k in sections if k not in spec.model_fields_set]
    if len(missing) <= len(sections) // 2:
        return None
    return (f"note: {len(missing)} of {len(sections)} sections take their defaults, the paper's ring "
            f"({', '.join(missing)}); `ringc init NAME` writes a spec with every value spelled out")


def cmd_ir(args) -> int:
    from .. import build_ir
    from ..ir import to_json
    from ..ir.summary import summary_lines
    from ..spec import load_spec

    def show(ir) -> str:
        return to_json(ir, indent=1) if args.json else "\n".join(summary_lines(ir))

    seen = []

    def after(name, ir):
        seen.append(name)
        if args.print_after in (name, "all"):
            print(f"// IR after {name}" if args.json else f"=== IR after {name} ===")
            print(show(ir))

    ir = build_ir(load_spec(args.spec), args.target, after=after if args.print_after else None)
    if not args.print_after:
        print(show(ir))
    elif args.print_after != "all" and args.print_after not in seen:
        raise_input(f"--print-after: expected a pass of this target's pipeline ({', '.join(seen)}) or all "
                    f"(got {args.print_after!r})")
    return EXIT_OK


def cmd_specs(args) -> int:
    from ..spec.bundled import bundled_names, description

    names = bundled_names()
    width = max(map(len, names))
    for name in names:
        print(f"{name:<{width}}  {description(name)}")
    print(f"(use a name wherever a spec path goes, e.g. `ringc check {names[0]}`; `ringc init NAME --from "
          f"{names[0]}` copies one to edit)", file=sys.stderr)
    return EXIT_OK


def cmd_init(args) -> int:
    import re

    from ..fileio import write_text
    from ..spec import load_spec
    from ..spec.bundled import resolve_spec_path, starter_text
    from ..spec.loader import parse_spec_text

    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", args.name):
        raise_input(f"NAME: expected an identifier (letters, digits, _; not starting with a digit) (got {args.name!r})")
    source = resolve_spec_path(args.source)
    load_spec(source)                                   # the template itself must be valid
    out = args.output
    if out.suffix not in (".yaml", ".yml"):
        raise_input(f"{out}: expected a .yaml file (a spec is YAML; got {out.suffix or 'no suffix'!r})")
    if out.exists() and not args.force:
        raise_input(f"{out}: exists; give --force to overwrite it, or -o another file")
    text = starter_text(args.name, source)
    if parse_spec_text(text, str(out)).name != args.name:      # a flow-style source: its name is not on a line of its own
        import yaml

        from ..spec.units import readable_document

        document = readable_document(load_spec(source).model_dump(mode="json", exclude_defaults=True))
        text = (f"# {args.name}: a ring attractor spec, started from {source.name} by `ringc init` (rewritten from "
                "its flow-style YAML).\n" + yaml.safe_dump({**document, "name": args.name}, sort_keys=False))
    parse_spec_text(text, str(out))                     # and so must what we write
    print(f"wrote {write_text(out, text)} (from {source.name}); check it with `ringc check {out}`")
    return EXIT_OK


def add_check(sub) -> None:
    p = _command(sub, "check", help="validate a spec; with --target dynapse1, place it and print the resource "
                       "report (exit 1 if it does not fit); a placement.json is re-checked")
    p.add_argument("spec", type=Path, help="spec YAML, or a placement.json to re-run the design-rule check on")
    p.add_argument("--target", help="brian2 (default: schema check only), dynapse1, or a board .yaml file")
    p.add_argument("--format", choices=("text", "json"), default="text", help="report format (default text)")
    p.set_defaults(func=cmd_check)


def add_schema(sub) -> None:
    p = _command(sub, "schema", help="print the spec's JSON Schema (for editor completion)", costly=False)
    p.set_defaults(func=cmd_schema)


def add_ir(sub) -> None:
    p = _command(sub, "ir", help="print the IR after all passes: summary or exact JSON")
    p.add_argument("spec", type=Path)
    p.add_argument("--json", action="store_true", help="print the IR as JSON (round-trips exactly)")
    p.add_argument("--print-after", metavar="PASS", help="print the IR after this pass (lower, kernels, ...) or "
                   "after every pass (all), instead of the final IR only")
    p.add_argument("--target", help="whose passes to run: brian2 (default), dynapse1 (adds coarsen and "
                   "quantize) or a board .yaml file")
    p.set_defaults(func=cmd_ir)


def add_specs(sub) -> None:
    p = _command(sub, "specs", help="list the bundled specs (usable by name wherever a spec path goes)", costly=False)
    p.set_defaults(func=cmd_specs)


def add_init(sub) -> None:
    p = _command(sub, "init", help="write a commented starter spec NAME.yaml, copied from a bundled spec", costly=False)
    p.add_argument("name", help="the new spec's name (an identifier; names generated files)")
    p.add_argument("--from", dest="source", type=Path, default=Path("paper_ring120"),
                   help="spec to start from: a bundled name (`ringc specs`) or a file (default paper_ring120)")
    p.add_argument("-o", "--output", type=Path, help="file to write (default NAME.yaml)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=cmd_init)
