"""Interrupted, failed and concurrent commands leave earlier results intact: real
processes and real signals (SIGINT as Ctrl-C sends it, SIGTERM as a scheduler does)."""
from __future__ import annotations

import errno
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import NECK_SPEC, PAPER_SPEC, RING40_SPEC

RINGC = [sys.executable, "-m", "ringc.cli"]


def _digest(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir()) if p.is_file()}


def _temporaries(folder: Path) -> list[str]:
    return [p.name for p in folder.rglob("*") if p.name.endswith(".tmp")]


def _children(pid: int) -> set[int]:
    """The forked ringc workers of pid (their command line is the parent's), not a compiler the
    parent runs while it builds Cython on a cold cache."""
    out = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                command = (entry / "cmdline").read_bytes()
            except OSError:
                continue
            if int(fields[1]) == pid and b"ringc.cli" in command:
                out.add(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(RINGC + args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(proc: subprocess.Popen, seconds: float, condition=lambda: False) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end and proc.poll() is None and not condition():
        time.sleep(0.1)


@pytest.mark.long
@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_run_keeps_the_earlier_results(tmp_path, signum, code):
    out = tmp_path / "out"
    done = subprocess.run(RINGC + ["run", str(PAPER_SPEC), "--duration", "0.3", "-o", str(out)], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    before = _digest(out)
    proc = _start(["run", str(PAPER_SPEC), "--duration", "60", "-o", str(out)], tmp_path)
    _wait_for(proc, 6.0)                  # Brian2 is importing or simulating by now
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert "Traceback" not in err and "nothing was written" in err
    assert _digest(out) == before and not _temporaries(tmp_path)


class _SignalsWhenCollected:
    """A finalizer that receives the signal: Python prints "Exception ignored in ..." and drops the
    KeyboardInterrupt / TerminateRequest, as it does when Ctrl-C lands in any library's __del__."""

    def __init__(self, signum):
        self.signum = signum

    def __del__(self):
        os.kill(os.getpid(), self.signum)          # the handler runs here, inside the finalizer


@pytest.mark.filterwarnings("error::pytest.PytestUnraisableExceptionWarning")   # no "Exception ignored" traceback
@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_python_drops_in_a_finalizer_still_writes_nothing(tmp_path, signum, code):
    from ringc.fileio import write_text
    from ringc.guard import guarded
    from ringc.progress import Progress

    steps = []

    def command(args) -> int:
        write_text(tmp_path / "result.txt", "a result")
        _SignalsWhenCollected(signum)          # collected at once: the signal arrives in __del__
        steps.append("ran on")                 # the command itself never saw the signal
        return 0

    previous = signal.getsignal(signum)
    assert guarded(command, None) == code
    assert steps == ["ran on"] and not (tmp_path / "result.txt").exists() and not _temporaries(tmp_path)
    assert signal.getsignal(signum) is previous
    Progress("after the command").show(0.5)    # the next library call is not interrupted by it


def _sleep_then_return(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


@pytest.mark.filterwarnings("error::pytest.PytestUnraisableExceptionWarning")
def test_a_dropped_signal_ends_the_wait_on_workers_at_once(tmp_path):
    """The wait on a worker is where a dropped Ctrl-C would let a study run for minutes more."""
    from ringc.guard import guarded
    from ringc.parallel.pool import pool_map

    def command(args) -> int:
        _SignalsWhenCollected(signal.SIGINT)
        list(pool_map(_sleep_then_return, [20.0, 20.0], workers=2))
        return 0

    start = time.monotonic()
    assert guarded(command, None) == 130
    assert time.monotonic() - start < 10.0


def _raises_timeout(_item) -> None:
    raise TimeoutError("the job's own timeout")


def test_a_jobs_own_timeout_error_is_raised_not_taken_for_the_poll():
    from ringc.parallel.pool import pool_map

    start = time.monotonic()
    with pytest.raises(TimeoutError, match="the job's own timeout"):
        list(pool_map(_raises_timeout, [1, 2], workers=2))
    assert time.monotonic() - start < 10.0


def test_a_ctrl_c_the_caller_ignores_stays_ignored():
    """`trap '' INT` (or `cmd &` in a script): the command inherits SIGINT ignored and keeps it so."""
    from ringc.guard import guarded

    def command(args) -> int:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.1)
        return 0

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        assert guarded(command, None) == 0 and signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)


def _experiment_with_two_workers(tmp_path: Path) -> tuple[subprocess.Popen, set[int]]:
    """A study of a few minutes into tmp_path/study, once both its worker processes run."""
    proc = _start(["experiment", "neck", "--trials", "2", "--duration", "30", "--workers", "2", "--source", "numpy",
                   "-o", str(tmp_path / "study")], tmp_path)
    workers: set[int] = set()

    def two_workers() -> bool:
        workers.update(_children(proc.pid))
        return len(workers) >= 2

    _wait_for(proc, 30.0, two_workers)
    assert len(workers) >= 2, "the experiment never started its workers"
    return proc, workers


@pytest.mark.long
def test_sigterm_ends_every_experiment_worker(tmp_path):
    proc, workers = _experiment_with_two_workers(tmp_path)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    time.sleep(0.5)
    assert not [pid for pid in workers if _alive(pid)]
    assert not (tmp_path / "study").exists() and "Traceback" not in err


@pytest.mark.long
@pytest.mark.parametrize("pick", [min, max], ids=["first worker", "second worker"])
def test_a_worker_killed_mid_run_is_named_and_nothing_is_written(tmp_path, pick):
    """SIGKILL of one worker (as the out-of-memory killer does): exit 1 with that worker's pid and
    how it died (the pool sends the others SIGTERM), not "a bug in ringc"; no partial study."""
    proc, workers = _experiment_with_two_workers(tmp_path)
    victim = pick(workers)
    os.kill(victim, signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert f"error [RINGC-E302]: worker process {victim} died (SIGKILL" in err and "nothing was written" in err
    assert "Traceback" not in err and "bug in ringc" not in err
    time.sleep(0.5)
    assert not [pid for pid in workers if _alive(pid)] and not (tmp_path / "study").exists()


@pytest.mark.long
def test_sigterm_during_chip_calibration_leaves_the_placement_as_it_was(tmp_path):
    chip = tmp_path / "chip"
    assert subprocess.run(RINGC + ["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(chip)],
                          capture_output=True).returncode == 0
    before = _digest(chip)
    proc = _start(["calibrate", "--placement", str(chip / "placement.json"), "--repetitions", "3"], tmp_path)
    _wait_for(proc, 5.0)
    proc.send_signal(signal.SIGTERM)
    sent = time.monotonic()
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert time.monotonic() - sent < 1.5, err      # issue 33: within a second (a batch of 25 runs took seconds)
    assert _digest(chip) == before and not _temporaries(tmp_path)


@pytest.mark.long
def test_two_compiles_into_one_folder_leave_one_consistent_set(tmp_path):
    out = tmp_path / "chip"
    for _ in range(3):
        procs = [_start(["compile", str(spec), "--target", "dynapse1", "-o", str(out)], tmp_path)
                 for spec in (RING40_SPEC, Path(str(RING40_SPEC).replace("dynapse1_ring40", "dynapse1_neck_tuned")))]
        for proc in procs:
            _, err = proc.communicate(timeout=120)
            assert proc.returncode == 0, err
        placement = json.loads((out / "placement.json").read_text())
        report = json.loads((out / "report.json").read_text())
        names = {placement["spec"], report["spec"], (out / "report.txt").read_text().split("spec ")[1].split()[0]}
        assert len(names) == 1, names
        assert not _temporaries(out)


def _fail_on_the_nth_fsync(monkeypatch, n: int, code: int) -> None:
    """The n-th file ringc writes fails as a full or broken disk would."""
    import ringc.fileio

    real, calls = ringc.fileio.os.fsync, {"n": 0}

    def failing_fsync(fd):
        calls["n"] += 1
        if calls["n"] == n:
            raise OSError(code, os.strerror(code))
        return real(fd)

    monkeypatch.setattr(ringc.fileio.os, "fsync", failing_fsync)


def test_a_write_failure_leaves_nothing_partial(tmp_path, monkeypatch, capsys):
    """A full disk (ENOSPC on the third file) cannot be mounted here; os.fsync fails instead."""
    from ringc.cli import main

    _fail_on_the_nth_fsync(monkeypatch, 3, errno.ENOSPC)
    out = tmp_path / "a" / "chip"
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(out)]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()              # folders it created are gone too


def test_a_failure_after_some_outputs_keeps_the_old_set(tmp_path, monkeypatch, capsys):
    """All or nothing: the earlier folder's files stay byte for byte when the new set fails."""
    from ringc.cli import main

    out = tmp_path / "chip"
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(out)]) == 0
    before = _digest(out)
    _fail_on_the_nth_fsync(monkeypatch, 4, errno.EIO)
    assert main(["compile", str(NECK_SPEC), "--target", "dynapse1", "-o", str(out)]) == 2
    capsys.readouterr()
    assert _digest(out) == before and not _temporaries(out)


def test_a_calibration_that_measured_nothing_refuses_to_write(tmp_path, monkeypatch, capsys):
    import ringc.backends.dynapse1.experiments.runs as chip_runs
    from ringc.cli import main

    chip = tmp_path / "chip"
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(chip)]) == 0
    before = _digest(chip)
    monkeypatch.setattr(chip_runs, "sweep_measure", lambda session, ks, *a: (
        {k: [float("nan")] for k in ks}, {k: [{"population": 0, "lost_at_s": 1.05}] for k in ks}))
    capsys.readouterr()
    assert main(["calibrate", "--placement", str(chip / "placement.json"), "--repetitions", "1"]) == 1
    err = capsys.readouterr().err
    assert "measured no bump speed (17 of 17 runs lost the bump after the cue" in err and "nan" not in err
    assert _digest(chip) == before


def test_an_internal_error_says_it_is_a_bug_and_exits_3(monkeypatch, capsys):
    import ringc.cli.spec_commands as spec_commands
    from ringc.cli import main

    monkeypatch.setattr(spec_commands, "cmd_schema", lambda args: {}["boom"])    # the parser takes the handler then
    assert main(["schema"]) == 3
    err = capsys.readouterr().err
    assert "bug in ringc" in err and "KeyError" in err and "--debug" in err and "Traceback" not in err
    with pytest.raises(KeyError):
        main(["--debug", "schema"])


@pytest.mark.long
def test_signals_at_random_points_of_compile_leave_a_complete_old_set_or_a_complete_new_one(tmp_path):
    """Whenever SIGINT/SIGTERM lands (import, placement, writing), the folder holds one whole set."""
    import random

    out = tmp_path / "chip"
    assert subprocess.run(RINGC + ["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(out)],
                          capture_output=True).returncode == 0
    old = _digest(out)
    rng = random.Random(7)
    for _ in range(5):
        proc = _start(["compile", str(NECK_SPEC), "--target", "dynapse1", "-o", str(out)], tmp_path)
        time.sleep(rng.uniform(0.2, 2.0))
        proc.send_signal(rng.choice([signal.SIGINT, signal.SIGTERM]))
        _, err = proc.communicate(timeout=60)
        # 130/143 from ringc's guard; or death by SIGINT, which CPython chooses itself (exit_sigint) when a
        # KeyboardInterrupt passed through an import it ran: a shell reports that as 130 too
        assert proc.returncode in (0, 130, 143, -signal.SIGINT), err
        assert "Traceback" not in err
        now = _digest(out)
        spec_names = {json.loads((out / "placement.json").read_text())["spec"],
                      json.loads((out / "report.json").read_text())["spec"]}
        assert len(spec_names) == 1 and (now == old or spec_names == {"icub_neck_yaw"})
        assert not _temporaries(out)
        old = now


def test_a_sigterm_inside_a_librarys_except_exception_still_ends_the_command():
    """CI saw a `run` ignore SIGTERM: it landed while matplotlib imported inside its own
    `try: ... except Exception`, which swallowed the exception the handler raised."""
    from ringc.guard import guarded

    def command(args):
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.5)
        except Exception:           # a library's blanket handler
            pass
        time.sleep(5)               # the run goes on: it must not get here
        return 0

    start = time.monotonic()
    assert guarded(command, None) == 143 and time.monotonic() - start < 2


def test_a_signal_the_moment_a_temporary_file_is_created_leaves_no_file(tmp_path, monkeypatch):
    """CI caught `.placement.json.XXXX.tmp` left by a SIGINT that landed just after mkstemp made the
    file and before write_bytes had its name: the signal is now held until the name is kept."""
    import tempfile

    from ringc import fileio

    made = tempfile.mkstemp

    def mkstemp_then_signal(*args, **kwargs):
        created = made(*args, **kwargs)
        os.kill(os.getpid(), signal.SIGINT)     # Python's handler raises KeyboardInterrupt at the next chance
        return created

    from ringc import signals

    monkeypatch.setattr(fileio.tempfile, "mkstemp", mkstemp_then_signal)
    previous = signal.signal(signal.SIGINT, signals.raise_interrupt)       # the guard's handler, as in a command
    try:
        with pytest.raises(KeyboardInterrupt):
            with fileio.transaction():
                fileio.write_bytes(tmp_path / "out" / "placement.json", b"{}")
    finally:
        signal.signal(signal.SIGINT, previous)
        signals.reset()
    assert not list(tmp_path.rglob("*")), list(tmp_path.rglob("*"))
