"""`ringc live` under hostile or careless input (issue 33, findings 6, 10, 12, 17): it says where the
cue is and that velocity waits for it; every wait has an end; it runs only a calibration that can
track; its outputs never replace a device, FIFO, symlink or each other. Each case goes through the
CLI (in process, or as a subprocess where a closed stdout or a signal is the point)."""
from __future__ import annotations

import io
import json
import os
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import RING40_SPEC, ROOT

from ringc.cli import main

sys.path.append(str(Path(__file__).resolve().parents[1] / "cli"))        # the CLI corpus harness
from test_bad_input_corpus import Case, run_case, verdict  # noqa: E402

TABLE = {str(k): 250.0 * k for k in range(-8, 9)}      # a linear speed(k): the loop's mechanics, not a calibration


@pytest.fixture(scope="module")
def document():
    from ringc.backends.dynapse1 import compile_placement, load_board
    from ringc.spec import load_spec

    placement = compile_placement(load_spec(RING40_SPEC), load_board()).placement
    return placement.with_velocity(deg_per_s_per_connection=250.0, speed_table_deg_s=TABLE).document_copy()


@pytest.fixture()
def placement_path(document, tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(document))
    return path


def _variant(document: dict, change) -> str:
    edited = json.loads(json.dumps(document))
    change(edited)
    return json.dumps(edited)


def _table(table: dict):
    return lambda d: d["velocity"].update(speed_table_deg_s=table)


def _no_ring(d: dict) -> None:
    for record in d["neurons"]:
        record["ring"] = "another_ring"


def _live(argv: list[str], stdin: str, monkeypatch, capsys) -> tuple[int, str, str]:
    monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
    code = main(["live", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _answers(text: str) -> np.ndarray:
    """The (time, angle) rows of live's output."""
    lines = text.strip().splitlines()
    assert lines[0] == "time [s],angle [deg]", lines[:2]
    return np.array([[float(x) for x in line.split(",")] for line in lines[1:]])


def _ring_distance_deg(a, b) -> np.ndarray:
    return np.abs((np.asarray(a) - b + 180.0) % 360.0 - 180.0)


# --- 1. the cue -----------------------------------------------------------------------------------

def test_live_says_where_the_cue_is_and_that_velocity_waits_for_it(placement_path, monkeypatch, capsys):
    """A user sent velocities from t = 0 and saw nothing move for a second: now stderr says why
    before the first answer, and --help says it too."""
    code, out, err = _live(["--placement", str(placement_path)], "0,500\n0.2,500\n", monkeypatch, capsys)
    assert code == 0, err
    assert "cue: population 2 at 72 deg and 3 at 108 deg, centred at 90 deg, from 0 to 1 s" in err
    assert "velocity lines less than 1 s after the first line's time are answered but not applied" in err
    assert "2 velocity lines with a non-zero velocity came within the cue's 1 s and were not applied" in err
    with pytest.raises(SystemExit):
        main(["live", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--cue-angle" in text and "held at the cue" in text


def test_cue_angle_moves_where_the_ring_starts(placement_path, monkeypatch, capsys):
    """--cue-angle -90 cues population 7 (252 deg): the answers sit there, not at the placement's 90 deg."""
    code, out, err = _live(["--placement", str(placement_path), "--cue-angle", "-90"], "0,0\n0.6,0\n0.9,0\n",
                           monkeypatch, capsys)
    assert code == 0, err
    assert "centred at -90 deg" in err and "(--cue-angle)" in err
    angles = _answers(out)[1:, 1]
    assert np.all(_ring_distance_deg(angles, -90.0) < 30), angles
    with pytest.raises(SystemExit) as exit_info:
        main(["live", "--placement", str(placement_path), "--cue-angle", "1000"])
    assert exit_info.value.code == 2 and "from -360 to 360" in capsys.readouterr().err


def test_velocity_inside_the_cue_is_not_applied(document):
    """The ring is held at the cue: a velocity line at 0.9 s (inside the 1 s cue) must not drive
    k at the first decision (t = 1 s) when the lines after the cue say 0."""
    from ringc.backends.dynapse1 import load_board
    from ringc.backends.dynapse1.experiments.live import run_live
    from ringc.backends.dynapse1.experiments.protocols import ChipSession
    from ringc.backends.dynapse1.hardware.placement import Placement

    session = ChipSession(Placement(document, load_board()), mismatch_seed=1)
    decided = []

    class Board:                   # records the k of every host decision (the chip is not the point here)
        time_s = 0.0

        def advance_to(self, time_s, k):
            decided.append(k)
            self.time_s = time_s
            return np.zeros(0), np.zeros(0, np.int64)

    run_live(session, ["0,0", "0.9,2000", "1.3,0"], "<test>", lambda line: None, board=Board())
    assert set(decided) == {0}, decided


# --- 2. waits with an end -------------------------------------------------------------------------

def _waits(doc: str) -> list[tuple[Case, str]]:
    p = {"p.json": doc}
    argv = ["live", "--placement", "{tmp}/p.json", "--angle-out", "{tmp}/a.csv"]
    return [(Case("a jump to 1e9 s", argv, p, "<stdin>:2: expected a time at most 10 s after line 1's 0 s"),
             "0,10\n1e9,20\n"),
            (Case("time backwards", argv, p, "<stdin>:3: expected a time after line 2's 0.2 s (got 0.1 s)"),
             "0,1\n0.2,1\n0.1,1\n"),
            (Case("time repeated", argv, p, "<stdin>:4: expected a time after line 3's 0.2 s (got 0.2 s)"),
             "time [s],velocity [deg/s]\n0,1\n0.2,1\n0.2,1\n"),
            (Case("a gap beyond --max-gap", [*argv, "--max-gap", "0.5"], p, "<stdin>:2: expected a time at most 0.5 s"),
             "0,1\n0.6,1\n"),
            (Case("NaN velocity", argv, p, "<stdin>:2: expected finite numbers"), "0,1\n0.1,nan\n"),
            (Case("infinite time", argv, p, "<stdin>:1: expected finite numbers"), "inf,1\n"),
            (Case("absurd velocity", argv, p, "<stdin>:2: expected |velocity| <= 10000 deg/s"), "0,1\n0.1,50000\n"),
            (Case("absurd after conversion", argv, p, "<stdin>:2: expected |velocity| <= 10000 deg/s"),
             "time [s],velocity [rad/s]\n0,200\n"),
            (Case("unknown velocity unit", argv, p, "<stdin>:1: expected a header 'time [s],velocity [deg/s]'"),
             "time [s],velocity [mdeg/s]\n0,1\n"),
            (Case("a length, not a velocity", argv, p, "<stdin>:1: expected a header"), "time [s],position [m]\n0,1\n"),
            (Case("header without units", argv, p, "<stdin>:1: expected a header"), "time,velocity\n0,1\n"),
            (Case("time in hours", argv, p, "<stdin>:1: expected a header"), "time [h],velocity [deg/s]\n0,1\n"),
            (Case("a line without end", argv, p, "<stdin>:1: expected a line of at most 4096 characters"),
             "0" * 100_000),
            (Case("--max-gap 0", [*argv, "--max-gap", "0"], p, "--max-gap"), "0,1\n"),
            (Case("--max-gap nan", [*argv, "--max-gap", "nan"], p, "--max-gap"), "0,1\n")]


def _run_cases(cases: list[tuple[Case, str]], tmp_path: Path, monkeypatch, capsys) -> list[str]:
    failures = []
    for i, (case, stdin) in enumerate(cases):
        monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
        outcome = run_case(case, tmp_path / f"case{i}", capsys)
        result = verdict(case, outcome)
        if result != "clear":
            failures.append(f"{case.name}: {result}: exit {outcome['code']}, new {sorted(outcome['new_files'])}, "
                            f"{outcome['err'].strip()[-300:]}")
    return failures


def test_every_bad_timestamp_velocity_or_unit_is_refused_by_line(document, tmp_path, monkeypatch, capsys):
    failures = _run_cases(_waits(json.dumps(document)), tmp_path, monkeypatch, capsys)
    assert not failures, "\n".join(failures)


def test_a_rad_per_s_header_is_converted(placement_path, monkeypatch, capsys):
    """5 rad/s is 286 deg/s: over 0.5 s after the cue the bump travels far (it moved ~2 deg when
    the column was read as deg/s)."""
    lines = "time [s],velocity [rad/s]\n" + "".join(f"{t:.2f},{0 if t < 1 else 5}\n" for t in np.arange(0, 1.55, 0.05))
    code, out, err = _live(["--placement", str(placement_path), "--mismatch-seed", "1"], lines, monkeypatch, capsys)
    assert code == 0, err
    rows = _answers(out)
    moved = np.degrees(np.ptp(np.unwrap(np.radians(rows[rows[:, 0] >= 0.95, 1]))))
    assert moved > 40, rows


@pytest.mark.long
def test_a_silent_input_ends_and_an_error_says_where_the_stream_stopped(placement_path, monkeypatch, capsys):
    """A sender that stays connected but sends nothing: the run ends --max-gap + 2 s after its last
    line (it waited forever). A bad line after good ones on a stream says how far the answers went."""
    read, write = os.pipe()
    os.write(write, b"0,0\n")
    monkeypatch.setattr(sys, "stdin", os.fdopen(read, "r"))
    sender = os.fdopen(write, "w")
    hang_up = threading.Timer(10, sender.close)        # the sender leaves at last (the loop must not need it)
    hang_up.start()
    start = time.monotonic()
    try:
        code = main(["live", "--placement", str(placement_path), "--max-gap", "0.5"])
    finally:
        hang_up.cancel()
        sender.close()
    captured = capsys.readouterr()
    assert code == 0 and time.monotonic() - start < 8, captured.err
    assert "no input line for 2.5 s: the input is taken as ended" in captured.err
    assert len(_answers(captured.out)) == 1

    def paced():
        yield from ("0,0", "0.1,0")
        time.sleep(0.3)                 # the first two are answered before the bad line arrives
        yield "0.05,0"

    monkeypatch.setattr("ringc.backends.dynapse1.experiments.live_input.bounded_lines", lambda stream: paced())
    code, out, err = _live(["--placement", str(placement_path)], "", monkeypatch, capsys)
    assert code == 2 and len(_answers(out)) == 2
    assert "<stdin>:3: expected a time after line 2's 0.1 s" in err
    assert "2 samples were answered before it stopped, the last line 2 (t = 0.1 s)" in err


def test_a_signal_a_finalizer_dropped_still_stops_the_loop(document):
    """Python drops a KeyboardInterrupt raised inside a finalizer; the guard remembers it and the
    loop's checkpoint (raise_if_signalled, every chunk) stops within one chunk, not at the input's end."""
    import ringc.signals as signals
    from ringc.backends.dynapse1 import load_board
    from ringc.backends.dynapse1.experiments.live import run_live
    from ringc.backends.dynapse1.experiments.protocols import ChipSession
    from ringc.backends.dynapse1.hardware.placement import Placement
    from ringc.errors import Interrupted

    session = ChipSession(Placement(document, load_board()), mismatch_seed=1)

    def lines():
        yield "0,0"
        time.sleep(0.2)
        signals._signalled = "SIGTERM"       # what raise_terminated records before its exception is dropped
        time.sleep(30)
        yield "30,0"

    start = time.monotonic()
    try:
        with pytest.raises(Interrupted):
            run_live(session, lines(), "<test>", lambda line: None)
    finally:
        signals._signalled = None
    assert time.monotonic() - start < 5


# --- 3. only what can track -----------------------------------------------------------------------

def test_calibrations_that_cannot_track_are_refused_naming_the_placement(document, tmp_path, monkeypatch, capsys):
    """Each of these ran (exit 0) and answered a bump that could not follow the joint, or NaN."""
    cases = []
    for name, change, where in [
            ("all zero", _table({str(k): 0.0 for k in range(-8, 9)}), "no k moves the bump"),
            ("k = 0 only", _table({"0": 0.0}), "only k = 0 is listed"),
            ("reversed in sign", _table({str(k): -250.0 * k for k in range(-8, 9)}), "reversed in sign"),
            ("one direction dead", _table({str(k): 250.0 * max(k, 0) for k in range(-8, 9)}),
             "no k moves the bump towards negative angles"),
            ("k up to 999 on 8 slots", _table({str(k): 250.0 * k for k in range(-999, 1000)}), ("-8..8", "-8 to 8")),
            ("not finite", _table({**TABLE, "3": float("nan")}), ("speed_table_deg_s", "expected a finite number")),
            ("a ring without neurons", _no_ring, "to name a ring of this placement")]:
        cases.append((Case(name, ["live", "--placement", "{tmp}/p.json"], {"p.json": _variant(document, change)},
                           where), "0,1\n"))
    failures = _run_cases(cases, tmp_path, monkeypatch, capsys)
    assert not failures, "\n".join(failures)
    for name, change, message in [("rev", _table({str(k): -250.0 * k for k in range(-8, 9)}), "reversed in sign"),
                                  ("zero", _table({"0": 0.0, "1": 0.0, "-1": 0.0}), "no k moves the bump"),
                                  ("empty", _no_ring, "to name a ring of this placement")]:
        path = tmp_path / f"{name}.json"
        path.write_text(_variant(document, change))
        monkeypatch.setattr(sys, "stdin", io.StringIO("0,1\n"))
        assert main(["live", "--placement", str(path)]) == 2
        err = capsys.readouterr().err
        assert f"{path}: " in err and message in err and ("velocity.speed_table_deg_s" in err or "neurons" in err), err


def _ringc(argv: list[str], **kwargs) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "ringc.cli", *argv], cwd=ROOT, stderr=subprocess.PIPE, text=True,
                            **kwargs)


def test_a_closed_or_broken_stdout_is_not_success(placement_path):
    """`ringc live ... >&-` answered nothing and exited 0; a reader that leaves (`| head -2`) is
    exit 1 with one line that says where the stream stopped."""
    closed = subprocess.run(f"{sys.executable} -m ringc.cli live --placement {placement_path} >&-", shell=True,
                            cwd=ROOT, input="0,0\n", capture_output=True, text=True, timeout=60)
    assert closed.returncode == 2 and "stdout is closed" in closed.stderr, closed.stderr
    lines = "".join(f"{i * 0.01:.2f},0\n" for i in range(300))
    process = _ringc(["live", "--placement", str(placement_path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    threading.Thread(target=lambda: (process.stdin.write(lines), process.stdin.close()), daemon=True).start()
    process.stdout.readline()
    process.stdout.readline()
    process.stdout.close()                # the reader leaves after two lines
    err = process.stderr.read()
    assert process.wait(timeout=30) == 1, err
    assert "broken pipe" in err and "Traceback" not in err and "Exception ignored" not in err, err
    assert len([line for line in err.splitlines() if "broken pipe" in line]) == 1


# --- 4. outputs -----------------------------------------------------------------------------------

def test_two_outputs_on_one_path_a_symlink_or_a_folder_are_refused(document, tmp_path, monkeypatch, capsys):
    doc = json.dumps(document)
    p = {"p.json": doc}
    base = ["live", "--placement", "{tmp}/p.json"]
    cases = [(Case("--stats and --angle-out on one path", [*base, "--stats", "{tmp}/x.csv", "--angle-out", "{tmp}/x.csv"],
                   p, "--angle-out and --stats name one file"), "0,0\n"),
             (Case("one path, two spellings", [*base, "--stats", "{tmp}/x", "--angle-out", "{tmp}/./x"], p,
                   "name one file"), "0,0\n"),
             (Case("--angle-out over the placement", [*base, "--angle-out", "{tmp}/p.json"], p, "name one file"), "0,0\n"),
             (Case("--stats over the placement", [*base, "--stats", "{tmp}/p.json"], p, "name one file"), "0,0\n"),
             (Case("--stats - with --angle-out -", [*base, "--stats", "-"], p, "--stats -"), "0,0\n"),
             (Case("--angle-out a folder", [*base, "--angle-out", "{tmp}"], p, "folder"), "0,0\n")]
    failures = _run_cases(cases, tmp_path, monkeypatch, capsys)
    assert not failures, "\n".join(failures)
    (tmp_path / "target.csv").write_text("keep me\n")
    link = tmp_path / "link.csv"
    link.symlink_to(tmp_path / "target.csv")
    (tmp_path / "p.json").write_text(doc)
    for option in ("--angle-out", "--stats"):
        monkeypatch.setattr(sys, "stdin", io.StringIO("0,0\n"))
        assert main(["live", "--placement", str(tmp_path / "p.json"), option, str(link)]) == 2
        assert "symbolic link" in capsys.readouterr().err
        assert link.is_symlink() and (tmp_path / "target.csv").read_text() == "keep me\n"


def _reader(path: Path) -> tuple[int, list[bytes]]:
    """A reader on a FIFO (opened first, without blocking) and what it receives, on a thread."""
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    got: list[bytes] = []

    def drain():
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                chunk = os.read(fd, 65536)
            except BlockingIOError:
                time.sleep(0.01)
                continue
            if chunk:
                got.append(chunk)
            elif got:
                return                  # the writer closed
            else:
                time.sleep(0.01)

    thread = threading.Thread(target=drain, daemon=True)
    thread.start()
    return fd, got, thread


def test_a_fifo_is_written_as_a_stream_never_replaced(placement_path, tmp_path, monkeypatch, capsys):
    angles, stats = tmp_path / "angles.fifo", tmp_path / "stats.fifo"
    os.mkfifo(angles)
    os.mkfifo(stats)
    readers = [_reader(angles), _reader(stats)]
    code, out, err = _live(["--placement", str(placement_path), "--angle-out", str(angles), "--stats", str(stats)],
                           "0,0\n0.1,0\n", monkeypatch, capsys)
    for fd, _, thread in readers:
        thread.join(timeout=10)
        os.close(fd)
    assert code == 0, err
    assert stat.S_ISFIFO(os.lstat(angles).st_mode) and stat.S_ISFIFO(os.lstat(stats).st_mode)
    assert len(_answers(b"".join(readers[0][1]).decode())) == 2
    assert json.loads(b"".join(readers[1][1]))["samples"] == 2
    assert f"streamed 3 lines to {angles}" in err
    os.unlink(stats)
    os.mkfifo(stats)                     # no reader: refused at once, not a wait without end
    start = time.monotonic()
    code, out, err = _live(["--placement", str(placement_path), "--angle-out", str(stats)], "0,0\n", monkeypatch,
                           capsys)
    assert code == 2 and "a FIFO that no process reads" in err and time.monotonic() - start < 10
    assert stat.S_ISFIFO(os.lstat(stats).st_mode)


def test_a_character_device_is_written_not_replaced(placement_path, tmp_path, monkeypatch, capsys):
    """A null device of our own (mknod, root only): the run's answers go into it and it stays a
    device (the system's /dev/null was replaced by a regular file)."""
    device = tmp_path / "null"
    try:
        os.mknod(device, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("mknod needs root")
    code, out, err = _live(["--placement", str(placement_path), "--angle-out", str(device), "--stats", str(device)],
                           "0,0\n", monkeypatch, capsys)
    assert code == 2 and "name one file" in err              # one path, two outputs, even for a device
    code, out, err = _live(["--placement", str(placement_path), "--angle-out", str(device)], "0,0\n", monkeypatch,
                           capsys)
    assert code == 0, err
    assert stat.S_ISCHR(os.lstat(device).st_mode) and f"streamed 2 lines to {device}" in err


def test_stats_to_udp_is_sent_not_written_as_a_local_file(placement_path, tmp_path, monkeypatch, capsys):
    """`--stats udp://HOST:PORT` was a Path: it created a folder ./udp: and a file in it."""
    import socket

    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    receiver.bind(("127.0.0.1", 0))
    receiver.settimeout(5)
    port = receiver.getsockname()[1]
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "stdin", io.StringIO("0,0\n1.5,10\n"))
    try:
        code = main(["live", "--placement", str(placement_path), "--angle-out", str(tmp_path / "a.csv"),
                     "--stats", f"udp://127.0.0.1:{port}"])
        summary = json.loads(receiver.recv(65536).decode())
    finally:
        receiver.close()
    capsys.readouterr()
    assert code == 0 and not (tmp_path / "udp:").exists()
    assert summary["samples"] == 2, summary
