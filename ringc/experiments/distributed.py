"""Where the study's tasks run: forked worker processes on this machine (the default), a Dask
LocalCluster (`--scheduler local`), or an existing Dask cluster (`--scheduler tcp://HOST:PORT`,
whose workers have ringc installed). A task is one batch of trials (one Brian2 network) or one
calibration; results come back in task order, so every scheduler gives the same numbers."""
from __future__ import annotations

import contextvars
from contextlib import contextmanager

from ..errors import InputError

CONNECT_TIMEOUT_S = 10.0      # how long to try reaching a scheduler before saying it cannot be reached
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
    """Run the study's tasks on `address` (None: forked processes) inside this block."""
    return bound(SCHEDULER, address)


def check_address(address: str) -> str:
    """`local` or tcp://HOST:PORT (argparse type)."""
    if address == "local" or (address.startswith("tcp://") and address[6:].rpartition(":")[2].isdigit()):
        return address
    raise ValueError(f"expected 'local' or tcp://HOST:PORT (got {address!r})")


def _import_brian2(dask_worker=None) -> None:
    """Brian2 installs its Ctrl-C handler when imported, which only the main thread may do;
    Dask runs tasks in other threads, so each worker imports it first, on its main thread."""
    import brian2  # noqa: F401


def _client(address: str, workers: int):
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("--scheduler needs Dask: pip install 'ringc[dask]'") from None
    cluster = None
    if address == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise InputError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    client.run(_import_brian2)
    return client, cluster


def dask_map(func, items: list, address: str, workers: int):
    """map(func, items) as Dask tasks, in order; on an early stop the tasks are cancelled."""
    client, cluster = _client(address, workers)
    futures = []
    try:
        futures = client.map(func, items, pure=False)
        for future in futures:
            yield future.result()
    finally:
        if futures:
            client.cancel(futures)
        client.close()
        if cluster is not None:
            cluster.close()
