"""The user guide stays true to the code (issue 32): the spec and command line references are
generated and fail here when stale; the changelog's newest version is the package's and the one
`ringc --version` prints; every link in README.md and docs/ points at a file in the repository."""
from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import ringc

ROOT = Path(__file__).resolve().parents[1]


def _make_reference():
    spec = importlib.util.spec_from_file_location("make_reference", ROOT / "scripts" / "make_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_generated_references_are_not_stale():
    for path, text in _make_reference().outputs().items():
        assert path.read_text(encoding="utf-8") == text, (
            f"{path.relative_to(ROOT)} is stale: run python scripts/make_reference.py")


def test_the_cli_reference_has_every_command_and_option():
    from ringc.cli import build_parser

    text = (ROOT / "docs" / "cli-reference.md").read_text(encoding="utf-8")
    subparsers = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, sub in subparsers.choices.items():
        assert f"## ringc {name}\n" in text
        for action in sub._actions:
            for flag in action.option_strings:
                if action.help != "==SUPPRESS==" and flag not in ("-h", "--help"):
                    assert f"`{flag}`" in text, f"ringc {name} {flag} is missing from the CLI reference"


def test_the_changelog_names_this_version():
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    versions = re.findall(r"^## \[(\d+\.\d+\.\d+)\]", changelog, re.M)
    assert versions and versions[0] == ringc.__version__, "the newest CHANGELOG.md version is not ringc.__version__"
    assert tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"] == ringc.__version__
    done = subprocess.run([sys.executable, "-m", "ringc.cli", "--version"], capture_output=True, text=True, timeout=60)
    assert done.stdout.strip() == f"ringc {ringc.__version__}"


def test_every_link_in_the_guide_is_in_the_repository():
    for page in [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for link in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")):
            assert (page.parent / link).exists(), f"{page.relative_to(ROOT)} links to {link}, which is not there"
