"""Do two versions of ringc write the same bytes? Runs `ringc demo`, a Brian2 compile, a DYNAP-SE1 chip
compile, an emulated chip run (alone and beside its Brian2 twin) and a short study with this tree
and with another git revision (checked out in a temporary worktree), then compares every file they
wrote and everything they printed (stdout and stderr), byte for byte, after replacing each tree's
own path and version banner (see `normalised`).

Why: a change that only moves code (issue 32's layout work) must not change any output. Run it
before a refactor lands:

    python scripts/outputs_unchanged.py --base 8216c0b

Exit 0 when every file matches, 1 when one differs or is missing (each is named), 2 on bad input.
Both trees run with this interpreter and its installed dependencies; only `ringc` itself differs.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

# (folder name, ringc arguments): each writes into OUT/<folder name>
RUNS: tuple[tuple[str, list[str]], ...] = (
    ("demo", ["demo"]),
    ("brian2", ["compile", "paper_ring120", "--target", "brian2"]),
    ("chip", ["compile", "dynapse1_ring40", "--target", "dynapse1"]),
    ("chip-run", ["run", "dynapse1_ring40", "--target", "dynapse1", "--protocol", "drift", "--duration", "0.5"]),
    ("chip-twin", ["run", "dynapse1_ring40", "--target", "dynapse1", "--protocol", "drift", "--duration", "0.5",
                   "--compare"]),
    ("study", ["experiment", "ring360", "--trials", "2", "--duration", "0.3", "--workers", "1"]),
)


def run_all(tree: Path, out: Path) -> None:
    """Every RUNS entry with `tree`'s ringc (PYTHONPATH first), in a scratch working directory."""
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    for name, argv in RUNS:
        cmd = [sys.executable, "-c", "import sys; from ringc.cli import main; sys.exit(main())", *argv, "-o", name]
        done = subprocess.run(cmd, cwd=out, env=env, capture_output=True, text=True)
        (out / f"{name}.stdout").write_text(done.stdout)
        (out / f"{name}.stderr").write_text(done.stderr)
        if done.returncode != 0:
            raise SystemExit(f"{tree}: ringc {' '.join(argv)} exited {done.returncode}:\n{done.stderr[-2000:]}")


def tree_version(tree: Path) -> str:
    """`__version__` as the tree's ringc/__init__.py writes it."""
    match = re.search(r'^__version__ = "([^"]+)"', (tree / "ringc" / "__init__.py").read_text(), re.M)
    return match.group(1)


def normalised(data: bytes, tree: Path) -> bytes:
    """The bytes with the two things that differ by design replaced: the tree's absolute path (the
    bundled specs live inside it, and generated modules name their spec's path) and the
    'ringc X.Y.Z' banner a generated module carries (the version moves with the changelog)."""
    data = data.replace(str(tree).encode(), b"<tree>")
    return data.replace(f"ringc {tree_version(tree)}".encode(), b"ringc <version>")


def differences(a: Path, tree_a: Path, b: Path, tree_b: Path) -> list[str]:
    """Relative paths that are in one folder and not the other, or whose normalised bytes differ."""
    files_a = {p.relative_to(a) for p in a.rglob("*") if p.is_file()}
    files_b = {p.relative_to(b) for p in b.rglob("*") if p.is_file()}
    out = [f"only in base: {p}" for p in sorted(files_a - files_b)]
    out += [f"only in this tree: {p}" for p in sorted(files_b - files_a)]
    out += [f"differs: {p}" for p in sorted(files_a & files_b)
            if normalised((a / p).read_bytes(), tree_a) != normalised((b / p).read_bytes(), tree_b)]
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base", required=True, help="git revision to compare against (e.g. a commit before a refactor)")
    parser.add_argument("--allow", action="append", default=[], metavar="PATH",
                        help="an output (relative path, e.g. chip/samna/load_on_board.py) expected to differ; "
                             "listed as allowed, not a failure")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="ringc-outputs-") as tmp:
        tmp = Path(tmp)
        base_tree = tmp / "base-tree"
        made = subprocess.run(["git", "-C", str(HERE), "worktree", "add", "--detach", str(base_tree), args.base],
                              capture_output=True, text=True)
        if made.returncode != 0:
            print(f"error: cannot check out {args.base!r}: {made.stderr.strip()}", file=sys.stderr)
            return 2
        try:
            for label, tree in (("base", base_tree), ("this tree", HERE)):
                print(f"running {label} ({tree})", flush=True)
                (tmp / label).mkdir()
                run_all(tree, tmp / label)
            diffs = differences(tmp / "base", base_tree, tmp / "this tree", HERE)
        finally:
            subprocess.run(["git", "-C", str(HERE), "worktree", "remove", "--force", str(base_tree)], capture_output=True)
        count = sum(1 for p in (tmp / "base").rglob("*") if p.is_file())
    allowed = [d for d in diffs if d.startswith("differs: ") and d.removeprefix("differs: ") in args.allow]
    failures = [d for d in diffs if d not in allowed]
    for line in allowed:
        print(f"{line} (allowed by --allow)")
    if failures:
        print("\n".join(failures))
        return 1
    print(f"identical: {count - len(allowed)} of {count} files ({', '.join(name for name, _ in RUNS)} and their "
          f"printed output){f'; {len(allowed)} allowed to differ' if allowed else ''}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
