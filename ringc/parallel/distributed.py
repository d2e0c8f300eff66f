"""Where the study's tasks run: forked worker processes on this machine (the default), a Dask
LocalCluster (`--scheduler local`), or an existing Dask cluster (`--scheduler tcp://HOST:PORT`,
whose workers have ringc installed). A task is one batch of trials (one Brian2 network) or one
calibration; results come back in task order, so every scheduler gives the same numbers."""
from __future__ import annotations

import contextvars
import logging
import warnings
from contextlib import contextmanager

from ..errors import InputError

CONNECT_TIMEOUT_S = 8.0       # how long to try reaching a scheduler before saying it cannot be reached
SCHEDULER: contextvars.ContextVar[str | None] = contextvars.ContextVar("ringc_scheduler", default=None)


@contextmanager
def bound(variable: contextvars.ContextVar, value):
    """`variable` set to `value` inside this block (a study's run setting: scheduler, codegen)."""
    token = variable.set(value)
    try:
        yield
    finally:
        variable.reset(token)


def scheduler(address: str | None):
    """Run the study's tasks on `address` (None: forked processes) inside this block. A remote
    scheduler is reached (and has a worker) before any work, or the block is refused."""
    if address is not None and address != "local":
        client, _ = _client(address, 1)
        client.close()
    return bound(SCHEDULER, address)


def check_address(address: str) -> str:
    """`local` or tcp://HOST:PORT, HOST a name or IPv4 address, PORT 1-65535 (argparse type)."""
    import re

    if address == "local":
        return address
    match = re.fullmatch(r"tcp://([A-Za-z0-9.-]+):([0-9]{1,5})", address)     # ASCII digits only (not "²")
    labels_ok = match and all(1 <= len(label) <= 63 for label in match.group(1).split("."))
    if match and labels_ok and 1 <= int(match.group(2)) <= 65535:
        return address
    raise ValueError(f"expected 'local' or tcp://HOST:PORT with a port 1-65535 (got {address!r})")


WORKER_WAIT_S = 12.0          # how long to wait for a first worker, or for one to come back


def _import_brian2(dask_worker=None) -> None:
    """Brian2 installs its Ctrl-C handler when imported, which only the main thread may do;
    Dask runs tasks in other threads, so each worker imports it first, on its main thread."""
    import brian2  # noqa: F401


LIBRARY_NOISE = (r"Sending large graph", r"Port \d+ is already in use")
"""Dask's UserWarnings that say nothing to a ringc user and used to reach its output: a batch of
trials is a "large graph" by Dask's measure (10 MB) and is meant to be, and the LocalCluster's
HTTP server moves off a taken port 8787 (ringc never shows a dashboard)."""


@contextmanager
def quiet_library():
    """Dask's LIBRARY_NOISE warnings dropped (before Brian2, which routes warnings into its log,
    sees them) and Dask's "distributed" logger below ERROR silenced, inside this block only;
    ringc's own messages are untouched. Kept around Dask's synchronous calls (cluster start,
    submit, shutdown), never across a yield, so the filters are restored in the order set."""
    loggers = [logging.getLogger("distributed")]
    levels = [logger.level for logger in loggers]
    with warnings.catch_warnings():
        for message in LIBRARY_NOISE:
            warnings.filterwarnings("ignore", message=message, category=UserWarning)
        for logger in loggers:
            logger.setLevel(max(logger.getEffectiveLevel(), logging.ERROR))
        try:
            yield
        finally:
            for logger, level in zip(loggers, levels):
                logger.setLevel(level)


def _client(address: str, workers: int):
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("--scheduler needs Dask: pip install 'ringc[dask]'") from None
    cluster = None
    with quiet_library():
        if address == "local":
            # Dask's scheduler serves HTTP even without a dashboard, on 8787 unless told: a free port
            # (":0"), and the dashboard itself off (scheduler_kwargs override LocalCluster's own).
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                                   scheduler_kwargs={"dashboard": False})
            client = Client(cluster)
        else:
            client = _connect(Client, address)
            _wait_for_workers(client, address)
        client.run(_import_brian2)
    return client, cluster


def _connect(Client, address: str):  # noqa: N803 (the class)
    """Client(address) within CONNECT_TIMEOUT_S whatever the peer does: a refused port, a socket
    that accepts and stays silent, another service (a daemon thread holds the attempt, so a peer
    that never answers cannot keep ringc from exiting)."""
    import socket
    import threading

    host, _, port = address.removeprefix("tcp://").rpartition(":")
    try:
        socket.create_connection((host, int(port)), timeout=min(3.0, CONNECT_TIMEOUT_S)).close()
    except (OSError, UnicodeError) as exc:
        why = getattr(exc, "strerror", None) or exc
        raise InputError(f"cannot reach a Dask scheduler at {address}: {why} (is `dask scheduler` "
                         "running there?)") from None
    outcome: dict = {}

    def attempt():
        try:
            outcome["client"] = Client(address, timeout=CONNECT_TIMEOUT_S)
        except BaseException as exc:       # noqa: BLE001 (reported below, in the main thread)
            outcome["error"] = exc

    thread = threading.Thread(target=attempt, name="dask-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT_S + 1.0)
    if "client" in outcome:
        return outcome["client"]
    why = outcome.get("error")
    raise InputError(f"cannot reach a Dask scheduler at {address} within {CONNECT_TIMEOUT_S:g} s"
                     + (f" ({type(why).__name__}: {why})" if why is not None else
                        " (something answers the port but not as a Dask scheduler)")) from None


def _wait_for_workers(client, address: str) -> None:
    import sys

    if client.scheduler_info().get("workers"):
        return
    print(f"waiting up to {WORKER_WAIT_S:g} s for a Dask worker at {address} (start one: dask worker {address})",
          file=sys.stderr, flush=True)
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except (TimeoutError, OSError):
        client.close()
        raise InputError(f"the Dask scheduler at {address} has no worker after {WORKER_WAIT_S:g} s: start one "
                         f"(`dask worker {address}`) with ringc installed") from None


def _result(client, future, address: str, unfinished: int):
    """future.result(), unless every worker has left for WORKER_WAIT_S (Dask would wait for
    one forever): then a BackendError saying what was lost."""
    import time

    from ..errors import BackendError
    from ..signals import raise_if_signalled

    alone_since = None
    while True:
        try:
            return future.result(timeout=2.0)
        except TimeoutError:
            if future.done():              # the task's own TimeoutError, not the poll's
                raise
            raise_if_signalled()           # a Ctrl-C a finalizer dropped ends the wait too
            if client.scheduler_info().get("workers"):
                alone_since = None
                continue
            alone_since = alone_since or time.monotonic()
            if time.monotonic() - alone_since > WORKER_WAIT_S:
                raise BackendError(f"every Dask worker at {address} left; {unfinished} task(s) unfinished "
                                   "(nothing was written): start a worker and run again") from None


def dask_map(func, items: list, address: str, workers: int):
    """map(func, items) as Dask tasks, in order; on an early stop the tasks are cancelled."""
    client, cluster = _client(address, workers)
    futures = []
    try:
        with quiet_library():
            futures = client.map(func, items, pure=False)
        for index, future in enumerate(futures):
            yield _result(client, future, address, len(futures) - index)
    finally:
        with quiet_library():
            if futures:
                client.cancel(futures)
            client.close()
            if cluster is not None:
                cluster.close()
