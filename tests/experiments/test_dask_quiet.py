"""Issue 33, finding 9: Dask's "Sending large graph" and "Port 8787 is already in use" warnings
leaked into `ringc experiment neck3 --scheduler local`. A tiny job on a LocalCluster, submitted the
way the study submits (distributed.dask_map), with port 8787 taken and Dask's large-graph threshold
lowered so one small task crosses it: stderr has no Dask warning."""
from __future__ import annotations

import os
import socket
import subprocess
import sys

import pytest

pytest.importorskip("distributed")

JOB = """
import sys
from ringc.parallel.distributed import dask_map

def total(values):
    return sum(values)

print(list(dask_map(total, [list(range(20000)), [1, 2]], "local", 1)), flush=True)
print("ringc's own line", file=sys.stderr)
"""


@pytest.fixture
def port_8787_taken():
    """Port 8787 in use, as on a machine with a Dask dashboard already open (taken already: fine too)."""
    held = socket.socket()
    try:
        held.bind(("127.0.0.1", 8787))
        held.listen(1)
    except OSError:
        pass                          # someone else holds it: the condition of the test holds
    yield
    held.close()


@pytest.mark.long
def test_a_dask_run_prints_no_dask_warnings(port_8787_taken, tmp_path):
    env = {**os.environ, "DASK_DISTRIBUTED__ADMIN__LARGE_GRAPH_WARNING_THRESHOLD": "1kB"}
    done = subprocess.run([sys.executable, "-c", JOB], capture_output=True, text=True, timeout=120, env=env,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"[{sum(range(20000))}, 3]"
    assert "ringc's own line" in done.stderr
    for noise in ("Sending large graph", "is already in use", "UserWarning", "distributed."):
        assert noise not in done.stderr, done.stderr
