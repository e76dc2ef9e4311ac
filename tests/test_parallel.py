"""modarm.util.parallel.map_tasks: results in task order whatever the submission order."""

from __future__ import annotations

import operator

from modarm.util.parallel import call_task, map_tasks


def test_results_keep_task_order_when_the_costliest_go_first():
    tasks = [(k, 2) for k in range(7)]
    cost = [0.5, 9.0, 1.0, 9.0, 3.0, 0.0, 2.0]
    expected = [k * k for k in range(7)]
    seen: list[int] = []
    assert map_tasks(operator.pow, tasks, 2, on_done=seen.append, cost=cost) == expected
    assert sorted(seen) == sorted(expected)
    assert map_tasks(operator.pow, tasks, 1, cost=cost) == expected


def test_tasks_of_several_functions_in_one_pool():
    """call_task runs each (fn, args) task: two functions, in worker processes and in order."""
    tasks = [(operator.add, (1, 2)), (operator.mul, (3, 4)), (operator.pow, (2, 10))]
    for jobs in (2, 1):
        assert map_tasks(call_task, tasks, jobs) == [3, 12, 1024]
