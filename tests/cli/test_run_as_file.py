"""Issue 33, finding 9: `python ringc/cli.py --help` from outside the checkout was an ImportError
traceback ("attempted relative import with no known parent package"). The command line is a
package since 0.2.0: `python ringc/cli` (its folder, run as a script) and `python -m ringc.cli`
both work from another folder, the first as the package's module, the second with only ringc
installed."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import ringc.cli

CLI = Path(ringc.cli.__file__).resolve().parent      # ringc/cli: python runs its __main__.py


def _run(tmp_path, *argv) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *argv], capture_output=True, text=True, timeout=60, cwd=tmp_path)


def test_the_cli_file_run_from_another_folder_is_the_ringc_command(tmp_path):
    done = _run(tmp_path, str(CLI), "--help")
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    assert done.stdout.startswith("usage: ringc ")


def test_the_cli_file_keeps_the_commands_exit_code(tmp_path):
    done = _run(tmp_path, str(CLI), "check", "missing.yaml")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "missing.yaml: expected a spec file" in done.stderr


def test_python_m_ringc_cli_from_another_folder(tmp_path):
    done = _run(tmp_path, "-m", "ringc.cli", "--help")
    assert done.returncode == 0 and done.stdout.startswith("usage: ringc "), done.stderr
