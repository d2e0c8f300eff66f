"""Issue 33, findings 10 and 11 ("output paths that never destroy"): ringc writes regular files. An
atomic write renames a temporary file over its target, so a device, FIFO, socket or symlink where
a file goes was replaced (as root, `--angle-out /dev/null` replaced /dev/null), and two outputs on
one path left only the last. Now such a target is refused before any work and again at commit,
before the first rename; names taken from input files cannot leave the output folder."""
from __future__ import annotations

import os
import socket
import stat
from pathlib import Path

import pytest
from helpers import RING40_SPEC
from test_bad_input_corpus import Case, run_case, verdict

from ringc import fileio
from ringc.errors import InputError, OutputError


def _char_device(path: Path) -> Path:
    """A stand-in for /dev/null in a temporary folder (same major/minor numbers: writes to it vanish)."""
    try:
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("mknod needs root")
    return path


def _socket(path: Path) -> Path:
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(path))
    server.close()
    return path


def _special(kind: str, folder: Path) -> Path:
    """A path of `kind` in `folder`; a symlink points at a file outside it, which must stay unchanged."""
    path = folder / "target"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "char device":
        _char_device(path)
    elif kind == "socket":
        _socket(path)
    elif kind == "symlink":
        (folder / "elsewhere.txt").write_text("keep me\n")
        path.symlink_to(folder / "elsewhere.txt")
    return path


def _unchanged(kind: str, path: Path) -> bool:
    mode = os.lstat(path).st_mode
    return {"fifo": stat.S_ISFIFO, "char device": stat.S_ISCHR, "socket": stat.S_ISSOCK,
            "symlink": stat.S_ISLNK}[kind](mode) and (kind != "symlink" or path.read_text() == "keep me\n")


KINDS = ("fifo", "char device", "socket", "symlink")


@pytest.mark.parametrize("kind", KINDS)
def test_a_special_file_is_refused_before_any_work(kind, tmp_path):
    path = _special(kind, tmp_path)
    with pytest.raises(OutputError, match=f"{path}: expected a regular file to write"):
        fileio.check_output_file(path)
    assert _unchanged(kind, path)


@pytest.mark.parametrize("kind", KINDS)
def test_a_special_file_that_appears_during_the_command_is_refused_at_commit(kind, tmp_path):
    """The check before the first rename: the write was staged while the path was free."""
    final = tmp_path / "target"
    other = tmp_path / "other.txt"
    with pytest.raises(OutputError, match="ringc never replaces one"):
        with fileio.transaction():
            fileio.write_text(other, "first output\n")
            fileio.write_text(final, "angles\n")
            _special(kind, tmp_path)
    assert _unchanged(kind, final)
    assert not other.exists()                                      # all or nothing
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["target"] + (["elsewhere.txt"] if kind == "symlink"
                                                                               else []))


@pytest.mark.parametrize("kind", KINDS)
def test_a_write_outside_a_transaction_never_replaces_a_special_file(kind, tmp_path):
    path = _special(kind, tmp_path)
    with pytest.raises(OutputError, match="expected a regular file to write"):
        fileio.write_text(path, "x\n")
    assert _unchanged(kind, path)


def test_an_output_folder_that_is_a_fifo_is_named_so(tmp_path):
    os.mkfifo(tmp_path / "out")
    with pytest.raises(OutputError, match=r"expected an output folder \(it is a FIFO"):
        fileio.check_output_dir(tmp_path / "out")


def test_two_outputs_on_one_path_are_refused_naming_both(tmp_path):
    """`--stats x --angle-out x`: the second write replaced the first."""
    with pytest.raises(OutputError, match=r"two outputs of this command go to this one file \(--angle-out and --stats\)"):
        with fileio.transaction():
            fileio.write_text(tmp_path / "x", "angles\n", what="--angle-out")
            fileio.write_json(tmp_path / "sub" / ".." / "x", {"mae": 1}, what="--stats")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(OutputError, match="--stats and --angle-out name one file"):
        fileio.check_distinct_outputs({"--stats": tmp_path / "x", "--angle-out": f"{tmp_path}/./x", "--plot": None})
    fileio.check_distinct_outputs({"--stats": tmp_path / "x", "--angle-out": tmp_path / "y", "--out": "-"})


def test_stream_targets_are_recognised_and_regular_files_are_not(tmp_path):
    """What `ringc live` may write as a stream instead of replacing: '-', a FIFO, a character device."""
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "file").write_text("x")
    assert fileio.is_stream_target("-") and fileio.is_stream_target(tmp_path / "fifo")
    assert fileio.is_stream_target(_char_device(tmp_path / "null"))
    assert not fileio.is_stream_target(tmp_path / "file") and not fileio.is_stream_target(tmp_path / "missing")


@pytest.mark.parametrize("name", ["", ".", "..", "../../ESCAPED", "/etc/passwd", "a/b", "a\\b", "tab\there", "nl\n"])
def test_a_name_from_an_input_cannot_leave_the_output_folder(name, tmp_path):
    with pytest.raises(InputError, match=r"placement.json: rings\[0\].name: expected a plain file name"):
        fileio.output_name(tmp_path, name, "placement.json: rings[0].name")


def test_a_plain_name_is_joined_to_the_folder(tmp_path):
    assert fileio.output_name(tmp_path, "neck_yaw.csv", "joint name") == tmp_path / "neck_yaw.csv"


# --- through the CLI ----------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
def test_compile_into_a_folder_where_a_report_is_a_special_file_writes_nothing(kind, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    target = _special(kind, out)
    target.rename(out / "report.txt")
    case = Case(f"compile over a {kind}", ["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", "{tmp}/out"],
                where="report.txt: expected a regular file")
    outcome = run_case(case, tmp_path, capsys)
    assert verdict(case, outcome) == "clear", outcome
    assert _unchanged(kind, out / "report.txt")
    assert not (out / "placement.json").exists()


@pytest.mark.parametrize("kind", KINDS)
def test_init_onto_a_special_file_is_refused_before_any_work(kind, tmp_path, capsys):
    target = _special(kind, tmp_path)
    target = target.rename(tmp_path / "mine.yaml")
    case = Case(f"init onto a {kind}", ["init", "mine", "-o", str(target), "--force"],
                where=f"{target}: expected a regular file")
    outcome = run_case(case, tmp_path, capsys)
    assert verdict(case, outcome) == "clear", outcome
    assert _unchanged(kind, target)
