"""Where trials run: one ``concurrent.futures.Executor`` seam.

``local`` (the default) is a process pool with one worker per core and BLAS pinned
to one thread per worker; ``dask`` is a Dask cluster's executor (an address, or a
local cluster started for the run). :func:`run_tasks` keeps a bounded number of
tasks in flight and survives a worker that dies: the pool is rebuilt and the tasks
that were in flight are rerun one at a time, which finds the one that kills its
worker; finished work is never lost.

Stopping: under :func:`stop_on_signals`, SIGTERM and Ctrl-C only set a flag, which
:func:`run_tasks` checks at least every :data:`POLL_S` and answers by raising
:class:`StopRequested` at that safe point (never inside a lock or a half-written
file). Leaving :func:`make_executor` by any exception stops the local workers with
SIGTERM, so each writes its trial's status and closes its log, and kills those
that have not exited after :data:`STOP_TIMEOUT_S`. Workers ignore Ctrl-C
themselves: it reaches the whole process group, and the parent stops them.
"""

import multiprocessing
import multiprocessing.connection
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from harness import KERNEL_ENV

#: Environment that keeps each worker's numerical libraries on one thread.
SINGLE_THREAD_ENV = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                      "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS")}


#: How often a waiting run checks whether it was asked to stop [s].
POLL_S = 0.2
#: How long stopped workers get to write their trials' statuses before SIGKILL [s].
STOP_TIMEOUT_S = 30.0


class WorkerCrashed(Exception):
    """A task's worker process died while it ran alone."""


class StopRequested(Exception):
    """SIGTERM or Ctrl-C asked the run to stop; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(f"stopped by {signal.Signals(signum).name}")
        self.signum = signum


@contextmanager
def stop_on_signals():
    """Turn SIGTERM and SIGINT (Ctrl-C) into a request to stop: yields a
    ``threading.Event`` that :func:`run_tasks` watches (its ``signum`` attribute
    says which signal came first). The previous handlers come back afterwards."""
    event = threading.Event()
    event.signum = None

    def handler(signum, frame):  # noqa: ARG001
        if event.signum is None:
            event.signum = signum
        event.set()

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield event
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def _ignore_ctrl_c() -> None:
    """Initializer of a local worker: Ctrl-C is the parent's to act on."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_workers(pool: ProcessPoolExecutor, timeout_s: float = STOP_TIMEOUT_S) -> None:
    """SIGTERM every worker of ``pool`` until it exits, once a second (the first ends
    its trial with a status and its log's footer, and a worker ignores the next ones
    until that is written; one that is idle then exits), and SIGKILL any still
    alive after ``timeout_s``."""
    pending = {p.sentinel: p for p in list(pool._processes.values())  # no public accessor
               if p.exitcode is None}
    deadline = time.monotonic() + timeout_s
    while pending and time.monotonic() < deadline:
        for process in pending.values():
            process.terminate()
        for sentinel in multiprocessing.connection.wait(
                list(pending), timeout=min(1.0, max(deadline - time.monotonic(), 0.0))):
            pending.pop(sentinel)
    for process in pending.values():
        process.kill()


def default_jobs() -> int:
    """One worker per core."""
    return os.cpu_count() or 1


@contextmanager
def make_executor(kind: str = "local", jobs: int | None = None, address: str | None = None):
    """Yield a factory of executors (a rebuilt pool after a crash comes from it)."""
    jobs = jobs or default_jobs()
    if kind == "local":
        for key, value in SINGLE_THREAD_ENV.items():
            os.environ.setdefault(key, value)  # inherited by the spawned workers
        context = multiprocessing.get_context("spawn")
        pools: list[ProcessPoolExecutor] = []

        def factory() -> Executor:
            pools.append(ProcessPoolExecutor(max_workers=jobs, mp_context=context,
                                             initializer=_ignore_ctrl_c))
            return pools[-1]

        try:
            yield factory, jobs
        except BaseException:
            for pool in pools:
                _stop_workers(pool)
            raise
        finally:
            for pool in pools:
                pool.shutdown(wait=False, cancel_futures=True)
    elif kind == "dask":
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise RuntimeError("the dask executor needs: pip install 'tmh[dask]'") from None
        cluster = None
        if address is None:
            cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                   dashboard_address=None, env={
                                       **SINGLE_THREAD_ENV,
                                       **{k: os.environ.get(k, v)  # the pin, or one's own
                                          for k, v in KERNEL_ENV.items()}})
        client = Client(address or cluster)
        try:
            yield (lambda: client.get_executor()), jobs
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    else:
        raise ValueError(f"unknown executor {kind!r}; available: local, dask")


@dataclass
class _Task:
    key: Any
    args: tuple
    suspect: bool = False  # was in flight when a worker died: rerun alone


def run_tasks(
    factory: Callable[[], Executor],
    fn: Callable[..., Any],
    tasks: Iterator[tuple[Any, tuple] | None],
    in_flight: int,
    stop: threading.Event | None = None,
) -> Iterator[tuple[Any, Any]]:
    """Run ``fn(*args)`` for each ``(key, args)``; yield ``(key, result)`` as each ends.

    ``tasks`` may be a generator that produces new tasks as results come back: it
    is asked for more whenever fewer than ``in_flight`` are running, and yields None
    when it has nothing to give until a result arrives. A result is the return
    value, or the exception the task raised. When a worker dies, every task then in
    flight is rerun alone on a new pool, so the one that kills its worker is found
    (its result is a :class:`WorkerCrashed`) and the others finish normally.

    With ``stop`` (see :func:`stop_on_signals`), raises :class:`StopRequested` once
    it is set, within :data:`POLL_S`.
    """
    executor = factory()
    running: dict[Future, _Task] = {}
    pending: list[_Task] = []
    exhausted = False

    def fill() -> None:
        nonlocal exhausted
        while len(running) < in_flight and not any(t.suspect for t in running.values()):
            if pending:
                if pending[0].suspect and running:
                    return  # a suspect runs alone: wait for the pool to drain
                task = pending.pop(0)
            elif exhausted:
                return
            else:
                try:
                    item = next(tasks)
                except StopIteration:
                    exhausted = True
                    return
                if item is None:  # nothing until a result comes back
                    return
                task = _Task(*item)
            running[executor.submit(fn, *task.args)] = task

    while True:
        if stop is not None and stop.is_set():
            raise StopRequested(stop.signum)
        fill()
        if not running:
            return
        done, _ = wait(list(running), timeout=None if stop is None else POLL_S,
                       return_when=FIRST_COMPLETED)
        broken = False
        for future in done:
            task = running.pop(future)
            try:
                result = future.result()
            except BrokenProcessPool:
                broken = True
                if task.suspect:  # it ran alone: it is the one that kills its worker
                    yield task.key, WorkerCrashed(f"the worker running {task.key} died")
                else:
                    task.suspect = True
                    pending.insert(0, task)
                continue
            except (KeyboardInterrupt, SystemExit) as error:  # a signal stopped its worker
                signum = stop.signum if stop is not None and stop.is_set() else (
                    signal.SIGINT if isinstance(error, KeyboardInterrupt) else signal.SIGTERM)
                raise StopRequested(signum) from error
            except Exception as error:  # the task's own failure is its result
                result = error
            yield task.key, result
        if broken:  # every future of a broken pool fails: rerun them alone on a new pool
            for task in running.values():
                task.suspect = True
                pending.insert(0, task)
            running.clear()
            executor = factory()
