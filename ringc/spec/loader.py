"""Load a spec from YAML with every error located as FILE:LINE:COL.

PyYAML's composer gives nodes with marks; we build plain Python data from the
node tree while recording where each value sits, validate with pydantic, and
map every pydantic error location back to a line and column. All errors are
collected; unknown keys get a did-you-mean from the JSON Schema."""
from __future__ import annotations

import difflib
import functools
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from ..errors import Problem, SpecError, expected_message
from .models import Spec

Location = tuple[int, int]  # 1-based line, column
PathKey = tuple[Any, ...]


class _Positions:
    """Where each value (and each mapping key) of the document sits."""

    def __init__(self) -> None:
        self.value: dict[PathKey, Location] = {}
        self.key: dict[PathKey, Location] = {}


def _mark(node: yaml.Node) -> Location:
    return node.start_mark.line + 1, node.start_mark.column + 1


# A spec is a few hundred values. These limits refuse YAML bombs (billion laughs:
# aliases of aliases that expand exponentially), recursive aliases and deep nesting
# at once, with a located message, instead of hanging or overflowing the stack.
MAX_SPEC_BYTES = 4 * 2**20
MAX_VALUES = 200_000       # values after expanding aliases (a 1e6-sample velocity list is a CSV's job)
MAX_DEPTH = 32


def _check_expanded_size(root: yaml.Node, file: str) -> None:
    """Values after expanding aliases, counted on the node graph (each node once, so a
    billion-laughs bomb is measured in microseconds, not expanded); cycles and depth
    are refused by the same walk."""
    sizes: dict[int, int] = {}
    on_path: set[int] = set()

    def size(node: yaml.Node, depth: int) -> int:
        if id(node) in sizes:
            return sizes[id(node)]
        if isinstance(node, yaml.ScalarNode):
            return 1
        line, col = _mark(node)
        if id(node) in on_path:
            raise SpecError([Problem(file, line, col, "", "a YAML alias refers to a node that contains it "
                                     "(recursive aliases are refused)")])
        if depth > MAX_DEPTH:
            raise SpecError([Problem(file, line, col, "", f"expected at most {MAX_DEPTH} levels of nesting")])
        on_path.add(id(node))
        children = [c for pair in node.value for c in pair] if isinstance(node, yaml.MappingNode) else node.value
        total = 1 + sum(size(child, depth + 1) for child in children)
        on_path.discard(id(node))
        if total > MAX_VALUES:
            raise SpecError([Problem(file, line, col, "", f"expected at most {MAX_VALUES} values after "
                                     "expanding YAML aliases (a YAML bomb?); put long signals in a CSV file")])
        sizes[id(node)] = total
        return total

    size(root, 0)


def _build(node: yaml.Node, path: PathKey, pos: _Positions, problems: list[Problem], file: str) -> Any:
    """Plain data from the node tree (already checked by _check_expanded_size)."""
    pos.value[path] = _mark(node)
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for key_node, value_node in _merged(node, file):
            if not isinstance(key_node, yaml.ScalarNode):
                line, col = _mark(key_node)
                problems.append(Problem(file, line, col, _dotted(path), "expected a plain key (got a mapping or list)"))
                continue
            key = _scalar(key_node)
            if key in out:
                line, col = _mark(key_node)
                problems.append(Problem(file, line, col, _dotted(path + (key,)),
                                        f"duplicate key {key!r} (first at line {pos.key[path + (key,)][0]})"))
                continue
            pos.key[path + (key,)] = _mark(key_node)
            out[key] = _build(value_node, path + (key,), pos, problems, file)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(item, path + (i,), pos, problems, file) for i, item in enumerate(node.value)]
    return _scalar(node)


MERGE_TAG = "tag:yaml.org,2002:merge"


def _merged(node: yaml.MappingNode, file: str) -> list[tuple[yaml.Node, yaml.Node]]:
    """The mapping's (key, value) pairs with YAML 1.1 merge keys (`<<: *defaults`, or a list of
    aliases) expanded: the merged mappings' pairs first, the mapping's own keys after (and over
    them), each value keeping its own place in the file for located errors."""
    merged, own = [], []
    for key_node, value_node in node.value:
        if key_node.tag == MERGE_TAG:
            sources = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
            for source in sources:
                if not isinstance(source, yaml.MappingNode):
                    line, col = _mark(source)
                    raise SpecError([Problem(file, line, col, "", "expected a mapping (or a list of mappings) "
                                             "after the merge key <<")])
                merged += _merged(source, file)
        else:
            own.append((key_node, value_node))
    names = {_scalar(k) for k, _ in own if isinstance(k, yaml.ScalarNode)}
    kept, seen = [], set()
    for key_node, value_node in merged:          # an earlier merge source wins over a later one (YAML 1.1)
        key = _scalar(key_node) if isinstance(key_node, yaml.ScalarNode) else id(key_node)
        if key not in names and key not in seen:
            seen.add(key)
            kept.append((key_node, value_node))
    return kept + own


def _scalar(node: yaml.ScalarNode) -> Any:
    loader = yaml.SafeLoader("")
    return loader.construct_object(node)


def _dotted(path: PathKey) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


@functools.cache
def _schema(model: type[BaseModel]) -> dict:
    return model.model_json_schema()


def _resolve(schema: dict, node: dict) -> dict:
    while "$ref" in node:
        node = schema["$defs"][node["$ref"].split("/")[-1]]
    return node


def _known_keys(model: type[BaseModel], loc: PathKey) -> list[str]:
    """Keys allowed by the schema at the mapping `loc` points into (tags of
    discriminated unions in `loc` select the variant)."""
    schema = _schema(model)
    node = _resolve(schema, schema)
    for part in loc:
        variants = [_resolve(schema, v) for v in node.get("anyOf", node.get("oneOf", []))]
        if variants:
            mapping = node.get("discriminator", {}).get("mapping", {})
            if part in mapping:
                node = _resolve(schema, {"$ref": mapping[part]})
                continue
            node = next((v for v in variants if "properties" in v), node)
        props = node.get("properties", {})
        if part not in props:
            return []
        node = _resolve(schema, props[part])
    variants = [_resolve(schema, v) for v in node.get("anyOf", [])]
    node = next((v for v in variants if "properties" in v), node)
    return list(node.get("properties", {}))


def _data_path(loc: PathKey, data: Any) -> PathKey:
    """Drop pydantic's union tags from `loc`, keeping only steps present in `data`."""
    out: list[Any] = []
    for part in loc:
        if isinstance(data, dict) and part in data:
            data = data[part]
            out.append(part)
        elif isinstance(data, list) and isinstance(part, int) and 0 <= part < len(data):
            data = data[part]
            out.append(part)
    return tuple(out)


_BOUNDS = {"greater_than": "greater than", "greater_than_equal": "at least",
           "less_than": "less than", "less_than_equal": "at most"}


def _value_at(data: Any, path: PathKey) -> Any:
    for part in path:
        data = data[part]
    return data


def _bound_in_users_unit(kind: str, ctx: dict, raw: str) -> str | None:
    """`expected at most 360 deg (got '1000 deg')`: a quantity's limit is stored in SI;
    say it in the unit the user wrote."""
    from .units import _QUANTITY, UNITS, dimension_of

    match = _QUANTITY.match(raw)
    limit = next((v for k, v in ctx.items() if k in ("gt", "ge", "lt", "le")), None)
    if not match or limit is None:
        return None
    unit = match.group(2)
    dimension = dimension_of(unit)
    if dimension is None:
        return None
    return f"expected {_BOUNDS[kind]} {float(limit) / UNITS[dimension][unit]:.6g} {unit} (got {raw!r})"


def _problem(err: dict, data: Any, pos: _Positions, file: str, model: type[BaseModel]) -> Problem:
    loc = tuple(err["loc"])
    path = _data_path(loc, data)
    kind = err["type"]
    if kind == "extra_forbidden":
        key = loc[-1]
        parent = _data_path(loc[:-1], data)
        known = _known_keys(model, tuple(loc[:-1]))
        close = difflib.get_close_matches(str(key), known, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else (f"; allowed: {', '.join(known)}" if known else "")
        line, col = pos.key.get(parent + (key,), pos.value.get(parent, (None, None)))
        return Problem(file, line, col, _dotted(parent + (key,)), f"unknown key {key!r}{hint}")
    line, col = pos.value.get(path, (None, None))
    message = err["msg"]
    if kind == "union_tag_invalid":
        ctx = err["ctx"]
        key = ctx["discriminator"].strip("'")
        line, col = pos.value.get(path + (key,), (line, col))
        return Problem(file, line, col, _dotted(path + (key,)),
                       f"expected one of {ctx['expected_tags']} (got {ctx['tag']!r})")
    if kind == "missing":
        line, col = pos.value.get(path, (None, None))
        field = loc[-1]
        return Problem(file, line, col, _dotted(path + (field,)), "expected a value (missing required key)")
    if message.startswith("Value error, "):
        message = message[len("Value error, "):]
    raw = _value_at(data, path)
    if kind in _BOUNDS and isinstance(raw, str):
        message = _bound_in_users_unit(kind, err.get("ctx", {}), raw) or message
    message = expected_message(message)
    if "(got" not in message and "input" in err and not isinstance(err["input"], (dict, list)):
        message += f" (got {err['input']!r})"
    return Problem(file, line, col, _dotted(path), message)


def parse_spec_text(text: str, file: str = "<string>") -> Spec:
    """Validate YAML text; raise SpecError with every problem found."""
    spec, pos = parse_model_text(text, file, Spec)
    _cross_check(spec, pos, file)
    return spec


def _located(pos: _Positions, file: str, path: PathKey, message: str) -> Problem:
    """At the value, or (a default the file does not write) at the nearest section it does."""
    for cut in range(len(path), -1, -1):
        if path[:cut] in pos.value:
            line, col = pos.value[path[:cut]]
            return Problem(file, line, col, _dotted(path), message)
    return Problem(file, None, None, _dotted(path), message)


def _cross_check(spec: Spec, pos: _Positions, file: str) -> None:
    """Errors across fields raise SpecError; warnings go to warnings.warn (SpecWarning)."""
    import warnings

    from ..errors import SpecWarning
    from .checks import findings

    errors, cautions = findings(spec)
    if errors:
        raise SpecError(sorted((_located(pos, file, f.path, f.message) for f in errors),
                               key=lambda p: (p.line or 0, p.column or 0)))
    for finding in cautions:
        problem = _located(pos, file, finding.path, f"warning: {finding.message}")
        warnings.warn(SpecWarning(str(problem)), stacklevel=2)


# ringc's other files, met where a spec was expected: what each is and where it goes instead
OTHER_FORMATS = {
    "ringc.dynapse1.placement": "a DYNAP-SE1 placement (`ringc compile --target dynapse1` writes it); "
                                "`ringc run`, `calibrate` and `probe` take it as `--placement FILE`",
    "ringc.target.dynapse1": "a DYNAP-SE1 board file; give it as `--target FILE`",
    "ringc.dynapse1.probe": "a chip probe (`ringc probe`); give it to `ringc compile --profile FILE`",
    "ringc.dynapse1.report": "a placement's resource report; the placement beside it is placement.json",
    "ringc.ir": "the IR of a spec (`ringc ir --json`); give the spec it came from",
}


def _other_format(data: dict, pos: _Positions, file: str) -> Problem | None:
    """A ringc file of another kind (a placement.json given as the spec, say): one error naming it,
    not a schema error for each of its keys."""
    kind = data.get("format")
    if isinstance(kind, str) and kind in OTHER_FORMATS:
        line, col = pos.value.get(("format",), (None, None))
        return Problem(file, line, col, "format", f"expected a spec (format ringc.spec), got {OTHER_FORMATS[kind]}")
    return None


def parse_model_text(text: str, file: str, model: type[BaseModel], error=SpecError,
                     what: str = "at least 'name'") -> tuple[Any, _Positions]:
    """Validate YAML text against any strict pydantic model (specs, board files);
    raise `error` with every problem located as FILE:LINE:COL."""
    from ..fileio import line_of_item

    crowded = line_of_item(text, b",\n", MAX_VALUES)      # no more values than commas + lines (before aliases)
    if crowded is not None:
        raise error([Problem(file, crowded, None, "", f"expected at most {MAX_VALUES} values (line {crowded} "
                             "passes that many); put long signals in a CSV file")])
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (None, None)
        raise error([Problem(file, line, col, "", f"invalid YAML: {exc.problem or exc}")]) from None
    except yaml.YAMLError as exc:
        raise error([Problem(file, None, None, "", f"invalid YAML: {exc}")]) from None
    except RecursionError:
        raise error([Problem(file, None, None, "", f"expected at most {MAX_DEPTH} levels of nesting "
                                                   "(the YAML is nested too deeply to read)")]) from None
    if root is None:
        raise error([Problem(file, 1, 1, "", f"expected a YAML mapping with {what} (got an empty file)")])
    _check_expanded_size(root, file)
    problems: list[Problem] = []
    pos = _Positions()
    data = _build(root, (), pos, problems, file)
    if not isinstance(data, dict):
        line, col = _mark(root)
        raise error([Problem(file, line, col, "", f"expected a YAML mapping at the top (got {type(data).__name__})")])
    if model is Spec and (other := _other_format(data, pos, file)) is not None:
        raise error([other])
    if model is Spec:       # top-level `x-...` keys hold YAML anchors for merge keys (as docker-compose's)
        data = {key: value for key, value in data.items() if not (isinstance(key, str) and key.startswith("x-"))}
    try:
        value = model.model_validate(data)
    except ValidationError as exc:
        problems += [_problem(e, data, pos, file, model) for e in exc.errors(include_url=False)]
        value = None
    if problems:
        problems.sort(key=lambda p: (p.line or 0, p.column or 0))
        raise error(problems)
    return value, pos


def load_spec(path: str | Path) -> Spec:
    """Read and validate a spec file (and any CSV it names; see velocity.py)."""
    from ..fileio import read_input_text
    from .bundled import bundled_names, resolve_spec_path

    path = resolve_spec_path(path)
    if not path.exists():
        raise SpecError([Problem(str(path), None, None, "", "expected a spec file (no such file; bundled specs, "
                                 f"usable by name: {', '.join(bundled_names())}; `ringc init NAME` writes a new one)")])
    text = read_input_text(path, MAX_SPEC_BYTES, "a spec file", SpecError)
    spec, pos = parse_model_text(text, str(path), Spec)
    _cross_check(spec, pos, str(path))
    _check_velocity_file(spec, path, pos)
    return spec


def _check_velocity_file(spec: Spec, spec_path: Path, pos: _Positions) -> None:
    """Every CSV velocity input (the spec's, and each joint's own) must exist and parse; report it
    at the spec's line."""
    from .csvfile import read_signal

    inputs = [(("velocity",), spec.velocity)]
    inputs += [(("joints", i, "velocity"), j.velocity) for i, j in enumerate(spec.joints or ())
               if "velocity" in j.model_fields_set]
    for where, v in inputs:
        if getattr(v, "kind", None) != "csv":
            continue
        csv_path = spec_path.parent / v.file
        line, col = pos.value.get(where + ("file",), (None, None))
        if not csv_path.is_file():
            raise SpecError([Problem(str(spec_path), line, col, _dotted(where + ("file",)),
                                     f"expected an existing CSV file (got {v.file!r}, looked for {csv_path})")])
        read_signal(csv_path, v.time_column, v.velocity_column, "angular velocity")
