"""The specs shipped inside the package (`ringc/data/specs`), reachable by name
from any command that takes a spec: `ringc check paper_ring120` works from a wheel
install, where the repository's specs/ folder is not on disk."""
from __future__ import annotations

import re
from importlib import resources
from pathlib import Path


def _folder():
    return resources.files("ringc.data.specs")


def bundled_names() -> list[str]:
    return sorted(p.name[:-5] for p in _folder().iterdir() if p.name.endswith(".yaml"))


def bundled_path(name: str) -> Path:
    return Path(str(_folder().joinpath(f"{name}.yaml")))


def resolve_spec_path(path: str | Path) -> Path:
    """A path that exists is itself; otherwise a bare bundled name (with or without .yaml)."""
    path = Path(path)
    if path.exists() or len(path.parts) != 1:
        return path
    stem = path.name[:-5] if path.name.endswith(".yaml") else path.name
    return bundled_path(stem) if stem in bundled_names() else path


def description(name: str) -> str:
    """The spec's `description` (plain YAML: listing need not validate every spec)."""
    import yaml

    data = yaml.safe_load(bundled_path(name).read_text(encoding="utf-8"))
    return " ".join(str(data.get("description", "")).split()) if isinstance(data, dict) else ""


def starter_text(name: str, source: Path) -> str:
    """A commented spec to start from: the source spec's text (comments and all) under a new name."""
    text = source.read_text(encoding="utf-8")
    header = (f"# {name}: a ring attractor spec, started from {source.name} by `ringc init`.\n"
              "# Every field is optional except `name`; what you leave out takes the paper's value.\n"
              "# Check it with `ringc check FILE`; `ringc schema` lists every field.\n")
    text = re.sub(r"^name:.*$", f"name: {name}", text, count=1, flags=re.M)
    return header + text
