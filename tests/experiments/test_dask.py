"""The study on a real Dask cluster: a `dask scheduler` and a `dask worker` on 127.0.0.1, and
`ringc experiment ... --scheduler tcp://...` gives the local run's results."""
from __future__ import annotations

import json
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from ringc.cli import main

pytest.importorskip("distributed")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    from distributed import Client

    dask = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path_factory.mktemp("dask")
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=open(logs / "scheduler.log", "w"), stderr=subprocess.STDOUT),
             ]
    try:
        procs.append(subprocess.Popen([dask, "worker", address, "--nworkers", "2", "--nthreads", "1",
                                       "--no-dashboard"], stdout=open(logs / "worker.log", "w"),
                                      stderr=subprocess.STDOUT))
        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=2)       # a dask worker's graceful close takes about 8 s: not tested here
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=30)


@pytest.mark.long
def test_an_experiment_on_a_dask_cluster_equals_the_local_run(cluster, tmp_path, capsys):
    args = ["experiment", "neck", "--trials", "2", "--duration", "1.5", "--source", "numpy"]
    assert main(args + ["--workers", "1", "-o", str(tmp_path / "local")]) == 0
    assert main(args + ["--workers", "2", "--scheduler", cluster, "-o", str(tmp_path / "dask")]) == 0
    local = json.loads((tmp_path / "local" / "neck.json").read_text())
    remote = json.loads((tmp_path / "dask" / "neck.json").read_text())
    assert remote == local and local["regimes"]["wide"]["bounded"]["n"] == 2


def test_an_unreachable_scheduler_is_a_clear_error(capsys, monkeypatch):
    from ringc.parallel import distributed

    monkeypatch.setattr(distributed, "CONNECT_TIMEOUT_S", 1.0)
    port = _free_port()
    assert main(["experiment", "ring360", "--trials", "1", "--duration", "0.3", "--scheduler",
                 f"tcp://127.0.0.1:{port}"]) == 2
    assert f"cannot reach a Dask scheduler at tcp://127.0.0.1:{port}: Connection refused" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_code:       # argparse: a usage error
        main(["experiment", "ring360", "--scheduler", "http://x"])
    assert exit_code.value.code == 2 and "expected 'local' or tcp://HOST:PORT" in capsys.readouterr().err


@pytest.mark.long
def test_the_tune_search_as_dask_tasks_scores_as_the_loop(monkeypatch):
    """`ringc tune --scheduler`: every candidate a task; the scores equal the in-process loop's."""
    from helpers import RING40_SPEC

    from ringc.backends.dynapse1 import load_board
    from ringc.backends.dynapse1.experiments import tune as chip_tune
    from ringc.parallel.distributed import scheduler
    from ringc.spec import load_spec

    monkeypatch.setattr(chip_tune, "TUNE_TRAJECTORY_SEEDS", (1000,))
    monkeypatch.setattr(chip_tune, "TUNE_MISMATCH_SEEDS", (100,))
    spec, board = load_spec(RING40_SPEC), load_board()
    pool = [chip_tune.Candidate(10, 4, 36.0, 0.1, 4)]
    loop = chip_tune.search(spec, board, 1e9, log=lambda _: None, pool=pool, trajectory_s=2.0)
    with scheduler("local"):
        tasks = chip_tune.search(spec, board, 0.0, log=lambda _: None, pool=pool, trajectory_s=2.0)
    assert [t["mean_mae_deg"] for t in tasks["tried"]] == [t["mean_mae_deg"] for t in loop["tried"]]


SILENT_SERVER = """
import socket, sys
s = socket.socket(); s.bind(("127.0.0.1", 0)); s.listen(8)
print(s.getsockname()[1], flush=True)
held = []
while True:
    held.append(s.accept()[0])          # accepts, never answers
"""
HTTP_SERVER = """
import http.server, sys
server = http.server.HTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
print(server.server_address[1], flush=True)
server.serve_forever()
"""


@pytest.mark.long
@pytest.mark.parametrize("server", [SILENT_SERVER, HTTP_SERVER], ids=["silent socket", "http server"])
def test_a_peer_that_is_not_a_dask_scheduler_is_refused_within_15_s(server, tmp_path, capsys, monkeypatch):
    """Issue 22: these waited 90-300 s without a word. The deadline (CONNECT_TIMEOUT_S, 8 s by
    default: 12-14 s in all, measured) is shortened here to keep the suite short; it holds the same."""
    import time

    from ringc.parallel import distributed

    monkeypatch.setattr(distributed, "CONNECT_TIMEOUT_S", 2.0)
    proc = subprocess.Popen([sys.executable, "-c", server], stdout=subprocess.PIPE, text=True)
    try:
        port = int(proc.stdout.readline())
        start = time.monotonic()
        assert main(["experiment", "neck", "--trials", "2", "--duration", "2", "--source", "numpy", "--scheduler",
                     f"tcp://127.0.0.1:{port}", "-o", str(tmp_path / "s")]) == 2
        assert time.monotonic() - start < 2.0 + 1.0 + 4.0          # the deadline, its grace, start-up
        assert f"cannot reach a Dask scheduler at tcp://127.0.0.1:{port}" in capsys.readouterr().err
        assert not (tmp_path / "s").exists()
    finally:
        proc.kill()
        proc.wait()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:\u00b2", "tcp://127.0.0.1:1/x:2", "tcp://127.0.0.1:" + "9" * 40,
                                     "tcp://127.0.0.1:0", "tcp://127.0.0.1:99999", "udp://127.0.0.1:80"])
def test_a_malformed_scheduler_address_is_refused_before_any_work(capsys, address):
    with pytest.raises(SystemExit) as exit_:
        main(["experiment", "neck", "--scheduler", address])
    assert exit_.value.code == 2
    assert "expected 'local' or tcp://HOST:PORT with a port 1-65535" in capsys.readouterr().err
