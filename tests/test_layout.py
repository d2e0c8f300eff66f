"""The package's layout stays a stack of layers (docs/DESIGN.md, "Layers"): no import cycle between
the top-level folders of ringc/, no circle of files importing each other, no module over 500
lines without a reason in its docstring, no function over 80 lines. Every import counts: at module
level, inside a function, under TYPE_CHECKING.

One import is allowed to climb: the spec's models ask the target registry for the options model
of each target (`ringc.spec.models` -> `ringc.backends`), so a target registered later brings its
own `targets:` section without the spec naming it. DESIGN.md names it; ALLOWED_UPWARD holds it."""
from __future__ import annotations

import ast
import importlib
from pathlib import Path

import networkx as nx
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ringc"
ALLOWED_UPWARD = {("ringc.spec.models", "ringc.backends")}
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80
LENGTH_REASON = "Length (over 500 lines):"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imported(module: str, node: ast.Import | ast.ImportFrom) -> list[str]:
    """The ringc modules an import statement loads: `from .x import y` is module x.y when y is a
    module, else x (an __init__ re-export counts as x)."""
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        base = node.module or ""
        if node.level:
            package = module if MODULES[module].name == "__init__.py" else module.rpartition(".")[0]
            parts = package.split(".")[:len(package.split(".")) - node.level + 1]
            base = ".".join(parts + ([base] if base else []))
        names = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base for alias in node.names]
    found = []
    for name in names:
        while name and name not in MODULES:
            name = name.rpartition(".")[0]
        if name and name != module:
            found.append(name)
    return found


def import_graph() -> nx.DiGraph:
    """module -> module it imports, for every import statement anywhere in ringc/."""
    graph = nx.DiGraph()
    graph.add_nodes_from(MODULES)
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _imported(module, node):
                    if (module, target) not in ALLOWED_UPWARD:
                        graph.add_edge(module, target)
    return graph


def _folder(module: str) -> str | None:
    """The top-level folder of ringc/ a module lives in (None: a module directly in ringc/)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 2 or (len(parts) == 2 and (PACKAGE / parts[1]).is_dir()) else None


def _cycles(graph: nx.DiGraph) -> list[list[str]]:
    return [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]


def _edges_within(graph: nx.DiGraph, members) -> list[str]:
    return [f"{a} -> {b}" for a, b in graph.edges if a in members and b in members]


def test_the_top_level_folders_import_each_other_in_one_direction_only():
    graph = import_graph()
    folders = nx.DiGraph()
    for a, b in graph.edges:
        fa, fb = _folder(a), _folder(b)
        if fa and fb and fa != fb:
            folders.add_edge(fa, fb, example=f"{a} -> {b}")
    cycles = _cycles(folders)
    assert not cycles, "import cycles between folders of ringc/: " + "; ".join(
        f"{c}: " + ", ".join(folders.edges[a, b]["example"] for a, b in folders.edges if a in c and b in c)
        for c in cycles)


LAYERS = (("cli",), ("experiments",), ("backends",), ("analysis", "trajectories", "passes"), ("ir",), ("spec",),
          ("parallel", "emulator"))
"""ringc/'s top-level folders from the top down (docs/DESIGN.md, "Layers"): a folder imports only its
own layer's and the ones below."""


def test_every_folder_imports_only_its_layer_and_below():
    layer = {folder: depth for depth, folders in enumerate(LAYERS) for folder in folders}
    graph = import_graph()
    folders = {f for f in map(_folder, MODULES) if f}
    assert folders == set(layer), f"folders not in LAYERS (or gone): {sorted(folders ^ set(layer))}"
    upward = sorted({f"{a} -> {b}" for a, b in graph.edges
                     if _folder(a) and _folder(b) and layer[_folder(a)] > layer[_folder(b)]})
    assert not upward, f"imports that climb a layer: {upward}"


def test_no_circle_of_files_imports_itself():
    graph = import_graph()
    circles = _cycles(graph)
    assert not circles, "files that import each other (in a circle): " + "; ".join(
        ", ".join(_edges_within(graph, c)) for c in circles)


def test_the_one_allowed_upward_import_is_still_there():
    """If the spec stops asking the registry, the allowance (and DESIGN.md's note) must go."""
    raw = nx.DiGraph()
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                raw.add_edges_from((module, target) for target in _imported(module, node))
    for edge in ALLOWED_UPWARD:
        assert raw.has_edge(*edge), f"{edge} no longer imported: remove it from ALLOWED_UPWARD and docs/DESIGN.md"
    assert "ringc.spec.models" in (PACKAGE.parent / "docs" / "DESIGN.md").read_text()


def test_a_cycle_would_be_found():
    """The checks see an import inside a function (the form every cycle so far took)."""
    graph = nx.DiGraph([("ringc.a", "ringc.b")])
    tree = ast.parse("def f():\n    from .study import x\n")
    [node] = [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert _imported("ringc.experiments.calibration", node) == ["ringc.experiments.study"]
    graph.add_edge("ringc.b", "ringc.a")
    assert _cycles(graph) == [["ringc.a", "ringc.b"]]


def test_no_module_over_500_lines_without_a_reason():
    long = {module: path.read_text().count("\n") for module, path in MODULES.items()
            if path.read_text().count("\n") > MAX_MODULE_LINES}
    unexplained = [f"{module} ({lines} lines)" for module, lines in long.items()
                   if LENGTH_REASON not in (ast.get_docstring(ast.parse(MODULES[module].read_text())) or "")]
    assert not unexplained, (f"modules over {MAX_MODULE_LINES} lines whose docstring gives no "
                             f"'{LENGTH_REASON} ...' reason: {', '.join(unexplained)}")


def test_no_function_over_80_lines():
    long = [f"{module}.{node.name} ({node.end_lineno - node.lineno + 1} lines)"
            for module, path in MODULES.items() for node in ast.walk(ast.parse(path.read_text()))
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines: {', '.join(long)}"


def test_the_emulators_old_import_path_names_the_new_one():
    with pytest.raises(ImportError, match=r"ringc\.backends\.dynapse1\.emulator"):
        importlib.import_module("ringc.emulator")
    with pytest.raises(ImportError, match=r"moved to ringc\.backends\.dynapse1\.emulator"):
        importlib.import_module("ringc.emulator.chip")


OLD_NAMES = {   # 0.1.0 module -> names that moved out of it in 0.2.0 (each must still import from there)
    "ringc.guard": ["raise_if_signalled", "signal_received", "worker_init", "end_pool", "EXIT_OK"],
    "ringc.experiments.study": ["run_trials", "run_batch", "batches", "resolved_codegen", "study_codegen", "pool_map"],
    "ringc.backends.dynapse1.experiments.board_decode": ["read_recording", "write_events_csv", "recording_metadata"],
    "ringc.backends.dynapse1.experiments.live": ["bounded_lines", "udp_lines", "LineParser"],
    "ringc.backends.dynapse1.hardware.unknowns": ["with_values", "field_value", "unknowns_lines"],
    "ringc.experiments.tracking": ["Truth", "read_truth", "cue_truth_warning"],
    "ringc.cli": ["main", "build_parser", "cmd_schema", "cmd_run", "EXIT_BAD_INPUT", "TRIM_RATE_HZ", "_mismatch_seed"],
}


@pytest.mark.parametrize("module", sorted(OLD_NAMES))
def test_names_that_moved_still_import_from_their_old_module(module):
    old = importlib.import_module(module)
    for name in OLD_NAMES[module]:
        assert getattr(old, name) is not None, f"{module}.{name}"


@pytest.mark.parametrize("old, new, name", [("ringc.experiments.distributed", "ringc.parallel.distributed", "scheduler"),
                                            ("ringc.experiments.results", "ringc.results", "public")])
def test_modules_that_moved_keep_their_old_path_and_say_the_new_one(old, new, name):
    import sys

    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=new.replace(".", r"\.")):
        module = importlib.import_module(old)
    assert getattr(module, name) is getattr(importlib.import_module(new), name)
