"""Independent runs in worker processes (standard library pool), results in task order."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed


def map_tasks(
    fn: Callable,
    tasks: Sequence[tuple],
    jobs: int,
    on_done: Callable[[object], None] | None = None,
    cost: Sequence[float] | None = None,
) -> list:
    """``[fn(*task) for task in tasks]``, on ``jobs`` worker processes when jobs > 1.

    Args:
        fn: a module-level (picklable) function.
        tasks: argument tuples.
        jobs: worker processes (1 = in this process, in order).
        on_done: called with each result as it arrives (e.g. to print a log line).
        cost: an estimate of each task's cost (any unit): the workers take the costliest
            first (longest first, so that no long task starts last while the other worker
            idles); the results stay in task order.
    """
    results: list = [None] * len(tasks)
    if jobs > 1 and len(tasks) > 1:
        order = range(len(tasks))
        if cost is not None:
            order = sorted(order, key=lambda k: -cost[k])  # stable: ties keep task order
        with ProcessPoolExecutor(max_workers=min(jobs, len(tasks))) as pool:
            futs = {pool.submit(fn, *tasks[k]): k for k in order}
            for fut in as_completed(futs):
                results[futs[fut]] = fut.result()
                if on_done is not None:
                    on_done(results[futs[fut]])
    else:
        for k, task in enumerate(tasks):
            results[k] = fn(*task)
            if on_done is not None:
                on_done(results[k])
    return results


def call_task(fn: Callable, args: tuple) -> object:
    """``fn(*args)``: the function of :func:`map_tasks` when each task names its own
    function, ``(fn, args)`` (tasks of several kinds in one pool)."""
    return fn(*args)
