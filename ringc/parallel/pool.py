"""`pool_map`: map a function over items on forked worker processes, or as Dask tasks inside
`distributed.scheduler(address)`, in order; a dead worker or a signal ends every worker at once
and says which one died and how."""
from __future__ import annotations

import os
import signal
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context

from ..signals import raise_if_signalled, worker_init


def end_pool(pool) -> None:
    """Stop a ProcessPoolExecutor now: cancel what is queued, kill what runs."""
    processes = list(getattr(pool, "_processes", {}) .values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


def pool_map(func, items: list, workers: int | None = None):
    """`map(func, items)` over forked worker processes (each builds its own Brian2
    network), or Dask tasks inside distributed.scheduler(address), in order. If the
    caller stops early (Ctrl-C, SIGTERM, an error) the workers are ended at once (the
    Dask tasks cancelled), none is left running."""
    from .distributed import SCHEDULER, dask_map

    workers = workers or os.cpu_count() or 1
    if SCHEDULER.get() is not None:
        yield from dask_map(func, items, SCHEDULER.get(), workers)
        return
    if workers == 1 or len(items) <= 1:
        yield from map(func, items)
        return
    pool = ProcessPoolExecutor(max_workers=min(workers, len(items)), mp_context=get_context("fork"),
                               initializer=worker_init)
    processes, futures, done = [], [], 0
    try:
        for item in items:
            futures.append(pool.submit(func, item))
            processes = processes or list(getattr(pool, "_processes", {}).values())   # all forked at the first
        for future in futures:
            yield _result_unless_signalled(future)
            done += 1
    except BrokenProcessPool as exc:
        pool.shutdown(wait=True)             # every worker reaped: their exit codes are final
        raise _lost_worker(processes, len(items), done) from exc
    except BaseException:
        end_pool(pool)
        raise
    finally:
        pool.shutdown()


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:                      # a real-time signal has no name in the enum
        return f"signal {number}"


def _lost_worker(processes, total: int, done: int):
    """What a dead worker means for the user: which one, how it died, what to do. When one worker
    dies the pool sends SIGTERM to the others, so the one that died is the one that did not get
    SIGTERM (SIGKILL: the out-of-memory killer or a user; another signal: a crash in native code)."""
    from ..errors import WorkerLost

    ended = [(process.pid, process.exitcode) for process in processes if process.exitcode not in (None, 0)]
    first = [(pid, code) for pid, code in ended if code != -signal.SIGTERM] or ended
    where = f"after {done} of {total} batches of trials had finished; nothing was written"
    if not first:
        return WorkerLost(f"a worker process ended abruptly {where}")
    pid, code = first[0]
    if code == -signal.SIGKILL:
        return WorkerLost(f"worker process {pid} died (SIGKILL: killed from outside ringc, often by the system's "
                          f"out-of-memory killer) {where}. Run the same command again (every trial is seeded, so the "
                          "results are the same); if memory ran out, give `ringc experiment` fewer --workers or a "
                          "shorter --duration")
    how = _signal_name(-code) if code < 0 else f"exit code {code}"
    return WorkerLost(f"worker process {pid} died ({how}) {where}. A crash like this in a worker (Brian2's compiled "
                      "code, NumPy) will likely repeat: run again with --debug and report it with the command")


def _result_unless_signalled(future, poll_s: float = 0.5):
    """future.result(), looking every poll_s for a signal whose exception a finalizer dropped:
    a wait on a worker is where a run of minutes would otherwise carry on after Ctrl-C."""
    while True:
        try:
            return future.result(timeout=poll_s)
        except FutureTimeout:
            if future.done():               # the job's own TimeoutError, not the poll's
                raise
            raise_if_signalled()
