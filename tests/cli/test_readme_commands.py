"""README.md is the front page (issue 32): at most 200 lines, and every command in it does what it
says as printed. Each `ringc ...` line of its bash blocks must parse; the fast ones run in order in
one folder (later ones use the files earlier ones wrote), the slow ones (minutes: a chip's
characterization, a study) are parsed only; the board script runs without samna and must say so
in one line; the Python block runs as printed."""
from __future__ import annotations

import contextlib
import io
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from ringc.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
MAX_LINES = 200
SLOW = {"characterize", "trim", "calibrate", "experiment", "report", "decode", "live", "tune", "fit-board"}
"""Commands that take minutes or need what only a board or a slow command makes (a recording, a
calibrated placement, a study): parsed, not run."""


def _blocks(language: str) -> list[list[str]]:
    lines = README.read_text(encoding="utf-8").splitlines()
    blocks, inside = [], None
    for line in lines:
        if inside is None and line.strip() == f"```{language}":
            inside = []
        elif inside is not None and line.startswith("```"):
            blocks.append(inside)
            inside = None
        elif inside is not None:
            inside.append(line)
    return blocks


def readme_commands() -> list[tuple[list[str], str | None]]:
    """(argv, stdin file or None) of every command line in the README's bash blocks, comments cut,
    in order; the install lines (python3 -m venv ...) are CI's own commands and left out."""
    out = []
    for block in _blocks("bash"):
        for line in block:
            words = shlex.split(line, comments=True)
            if not words or words[0] == "python3":
                continue
            stdin = None
            if "<" in words:
                at = words.index("<")
                words, stdin = words[:at], words[at + 1]
            out.append((words, stdin))
    return out


def test_the_readme_is_a_front_page():
    lines = README.read_text(encoding="utf-8").count("\n")
    assert lines <= MAX_LINES, f"README.md has {lines} lines; the front page keeps to {MAX_LINES} (the rest: docs/)"


def test_every_ringc_command_in_the_readme_parses():
    commands = [argv for argv, _ in readme_commands() if argv[0] == "ringc"]
    assert len(commands) >= 15, "the tour lost its commands"
    for argv in commands:
        try:
            build_parser().parse_args(argv[1:])
        except SystemExit as exc:
            pytest.fail(f"README: `{shlex.join(argv)}` does not parse (exit {exc.code})")


def _ringc(argv: list[str]) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue() + err.getvalue()


@pytest.mark.long
def test_the_fast_readme_commands_run_as_printed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ran = []
    for argv, stdin in readme_commands():
        if argv[0] == "ringc" and argv[1] not in SLOW:
            if stdin is not None:
                monkeypatch.setattr(sys, "stdin", io.StringIO(Path(stdin).read_text(encoding="utf-8")))
            code, printed = _ringc(argv[1:])
            assert code == 0, f"README: `{shlex.join(argv)}` exited {code}:\n{printed[-2000:]}"
            ran.append(argv[1])
        elif argv[:2] == ["python", "chip/samna/load_on_board.py"]:
            done = subprocess.run([sys.executable, argv[1]], capture_output=True, text=True, timeout=60)
            assert done.returncode == 2 and "samna" in done.stderr and "Traceback" not in done.stderr, done.stderr
            assert len(done.stderr.strip().splitlines()) == 1
            ran.append("load_on_board.py")
    assert {"init", "check", "compile", "run", "probe", "trajectory", "load_on_board.py"} <= set(ran)
    assert (tmp_path / "build" / "paper_ring120.py").exists() and (tmp_path / "chip" / "placement.json").exists()


@pytest.mark.long
def test_the_readme_python_block_runs_as_printed(monkeypatch):
    monkeypatch.chdir(ROOT)                       # its spec path is the repository's specs/
    [block] = _blocks("python")
    scope: dict = {}
    exec(compile("\n".join(block), "README.md", "exec"), scope)
    assert len(scope["trace"].angle_rad) > 0
