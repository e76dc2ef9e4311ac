"""The distributed sweep engine (Dask ``distributed``).

Runs execute on Dask workers: a :class:`distributed.LocalCluster` of worker
processes on this machine by default, or an existing cluster given by its
scheduler address. The client submits every run that the store does not hold
yet and writes each result as its future completes (``as_completed``), so the
database has exactly one writer and a result is on disk as soon as it exists.

Guarantees:

- a run whose work function raises is recorded as ``failed`` with its error text
  (:func:`execute_run` catches it on the worker) and the sweep goes on;
- a killed worker loses only its in-flight run: the scheduler reassigns it to
  another worker (up to ``distributed.scheduler.allowed-failures`` times, after
  which the run is recorded as ``failed`` with the ``KilledWorker`` error);
- nothing is recorded twice: the run key is the primary key and a ``done`` row is
  never overwritten (:meth:`ResultStore.record`);
- a re-run of the same sweep submits only what is missing (and, on request,
  what failed).

The work function is injected: any picklable callable ``work(task: RunTask) ->
RunMetrics`` (a module-level function or a :func:`functools.partial` of one).
"""

from __future__ import annotations

import asyncio
import os
import socket
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from modarm.sweep.runs import RunMetrics, RunResult, RunTask
from modarm.sweep.store import ResultStore, RunStatus
from modarm.util.clock import utc_now

WorkFunction = Callable[[RunTask], RunMetrics]
OnRecord = Callable[[RunTask, RunResult, int], None]

_TRACEBACK_LINES = 12


def execute_run(work: WorkFunction, task: RunTask) -> RunResult:
    """Run ``work(task)`` on a worker and package the outcome (never raises for run errors).

    Any ``Exception`` of the work function is caught on purpose: it is the run's
    result (status FAILED, error = type, message and traceback tail), not a
    failure of the sweep.
    """
    started = utc_now()
    t0 = time.perf_counter()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        metrics = work(task)
    except Exception as err:  # noqa: BLE001 - a failing run is recorded, see docstring
        tail = "".join(traceback.format_exception(err)).strip().splitlines()[-_TRACEBACK_LINES:]
        return RunResult(
            key=task.key,
            status=RunStatus.FAILED,
            metrics=None,
            error=f"{type(err).__name__}: {err}\n" + "\n".join(tail),
            wall_time=time.perf_counter() - t0,
            started_at=started,
            finished_at=utc_now(),
            worker=worker,
        )
    if not isinstance(metrics, RunMetrics):
        return RunResult(
            key=task.key,
            status=RunStatus.FAILED,
            metrics=None,
            error=f"TypeError: work function returned {type(metrics).__name__}, not RunMetrics",
            wall_time=time.perf_counter() - t0,
            started_at=started,
            finished_at=utc_now(),
            worker=worker,
        )
    return RunResult(
        key=task.key,
        status=RunStatus.DONE,
        metrics=metrics,
        error=None,
        wall_time=time.perf_counter() - t0,
        started_at=started,
        finished_at=utc_now(),
        worker=worker,
    )


@dataclass(frozen=True)
class SweepOutcome:
    """Counts of one engine call.

    Attributes:
        total: distinct runs asked for.
        skipped: runs already in the store (not submitted).
        recorded: rows written by this call.
        done, failed: of the rows written, how many per status.
    """

    total: int
    skipped: int
    recorded: int
    done: int
    failed: int


def run_sweep(
    tasks: Sequence[RunTask],
    work: WorkFunction,
    store: ResultStore,
    client: object,
    *,
    retry_failed: bool = False,
    on_record: OnRecord | None = None,
) -> SweepOutcome:
    """Submit the runs the store lacks and record each result as it completes.

    Args:
        tasks: runs of the sweep (duplicates by key are run once).
        work: picklable work function, ``work(task) -> RunMetrics``.
        store: results database (this client is its only writer).
        client: a ``distributed.Client`` (see :func:`modarm.benchmark.cluster.connect`).
        retry_failed: also resubmit runs recorded as ``failed``.
        on_record: called after each row is written with (task, result, rows written so far).
    """
    from distributed import as_completed

    unique = {t.key: t for t in tasks}
    statuses = store.statuses(unique)
    todo = [
        t
        for k, t in unique.items()
        if k not in statuses or (retry_failed and statuses[k] is RunStatus.FAILED)
    ]
    futures = {
        client.submit(execute_run, work, t, key=f"modarm-run-{t.key}", pure=False): t for t in todo
    }
    recorded = done = failed = 0
    for future in as_completed(futures):
        task = futures[future]
        if future.status == "finished":
            result = future.result()
        else:  # the run never returned: KilledWorker, cancelled, unpicklable result ...
            try:
                err = future.exception()
            except (Exception, asyncio.CancelledError) as exc:  # a cancelled future raises here
                err = exc
            result = RunResult(
                key=task.key,
                status=RunStatus.FAILED,
                metrics=None,
                error=f"{type(err).__name__}: {err}",
                wall_time=0.0,
                started_at=utc_now(),
                finished_at=utc_now(),
                worker=None,
            )
        future.release()
        if store.record(task, result):
            recorded += 1
            done += result.status is RunStatus.DONE
            failed += result.status is RunStatus.FAILED
            if on_record is not None:
                on_record(task, result, recorded)
    return SweepOutcome(
        total=len(unique),
        skipped=len(unique) - len(todo),
        recorded=recorded,
        done=done,
        failed=failed,
    )
