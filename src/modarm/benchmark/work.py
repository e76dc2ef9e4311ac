"""The two tasks a worker runs for a suite: plan a run, and run a cell.

Both compose the run with :func:`modarm.sim.composition.compose_run`, the composition of
``modarm simulate`` (the engine writes none of its own): :func:`plan_task` composes it
with the step planner and checks every cell of that plan with it (:func:`check_cell`),
returning the plan and the cells that cannot run; :func:`run_task` composes the cell with
that plan, runs it and measures it (:func:`modarm.benchmark.metrics.cell_metrics`, and
the suite's measures, :mod:`modarm.benchmark.measures`).
Neither raises for a problem of the run itself: it is the task's result
(:class:`TaskOutcome` with its error), so a bad cell never stops a suite.
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from dataclasses import dataclass, field

from modarm.benchmark.cells import Cell
from modarm.benchmark.context import context_of, worker_robot
from modarm.benchmark.metrics import cell_metrics

_TRACEBACK_LINES = 12


def worker_name() -> str:
    """``host:pid`` of this process."""
    return f"{socket.gethostname()}:{os.getpid()}"


def error_text(err: BaseException) -> str:
    """Type, message and the traceback's last lines."""
    tail = "".join(traceback.format_exception(err)).strip().splitlines()[-_TRACEBACK_LINES:]
    return f"{type(err).__name__}: {err}\n" + "\n".join(tail)


@dataclass(frozen=True)
class TaskOutcome:
    """What a task returned.

    Attributes:
        key: the cell's key (a plan task: the plan key).
        ok: it produced its result (a diverged run is ok: its metrics say so).
        value: the plan (plan task) or the metrics dict (run task); None when not ok.
        error: the exception text when not ok; ``error_type`` its class name.
        timings: [s] ``compose``, ``run`` (the core's own simulate), ``measure``, and the
            process CPU time ``cpu`` of the whole task.
        worker: ``host:pid``. started_at, finished_at: UTC ISO 8601.
    """

    key: str
    ok: bool
    value: object = None
    error: str | None = None
    error_type: str | None = None
    timings: dict = field(default_factory=dict)
    worker: str = ""
    started_at: str = ""
    finished_at: str = ""


def _now() -> str:
    from modarm.util.clock import utc_now

    return utc_now()


@dataclass(frozen=True)
class CheckedPlan:
    """What a plan task returns: the plan, and the cells of that plan that cannot run.

    Attributes:
        plan: the :class:`~modarm.sim.step_plan.StepPlan`.
        problems: (cell key, error text) of each cell whose run cannot be composed with
            the plan or whose events cannot be scheduled.
    """

    plan: object
    problems: tuple[tuple[str, str], ...] = ()


def check_cell(robot, cell: Cell, stem: str, plan) -> None:
    """Compose ``cell`` with ``plan`` and schedule its events, as ``modarm simulate`` does
    before it runs (nothing runs).

    Raises:
        ModarmError: the cell cannot run (a bad combination, an event it cannot apply).
    """
    from modarm.sim.composition import compose_run
    from modarm.sim.events import schedule

    composed = compose_run(robot, cell.options, source=stem, plan=plan)
    schedule(  # a bad event is named here, before any cell runs
        cell.options.events,
        robot.plant,
        composed.config.step,
        composed.config.n_steps,
        tool_frame=robot.tool_frame,
        allow_overload=cell.options.allow_overload,
    )


def plan_task(digest: str, cell: Cell, others: tuple[Cell, ...] = ()) -> TaskOutcome:
    """Compose ``cell`` with the step planner (nothing runs), then check it and ``others``
    (the cells that share its plan key) with that plan (:func:`check_cell`); the
    outcome's value is a :class:`CheckedPlan`."""
    from modarm.errors import ModarmError
    from modarm.sim.composition import compose_run

    started, c0, w0 = _now(), time.process_time(), time.perf_counter()
    try:
        sources = context_of(digest).sources
        robot = worker_robot(digest, cell.assembly)
        plan = compose_run(robot, cell.options, source=sources[cell.assembly].stem).plan
        problems = []
        for c in (cell, *others):
            try:
                check_cell(worker_robot(digest, c.assembly), c, sources[c.assembly].stem, plan)
            except ModarmError as err:
                problems.append((c.key, str(err)))
    except Exception as err:  # noqa: BLE001 - the task's result, see the module docstring
        return TaskOutcome(
            cell.plan_key,
            False,
            None,
            error_text(err),
            type(err).__name__,
            {"cpu": time.process_time() - c0, "plan": time.perf_counter() - w0},
            worker_name(),
            started,
            _now(),
        )
    t = {"cpu": time.process_time() - c0, "plan": time.perf_counter() - w0}
    value = CheckedPlan(plan, tuple(problems))
    return TaskOutcome(cell.plan_key, True, value, None, None, t, worker_name(), started, _now())


def run_task(digest: str, cell: Cell, plan) -> TaskOutcome:
    """Compose ``cell`` with ``plan``, run it and measure it; the value is the metrics dict
    (with ``step``, ``integrator`` and the plan's warnings)."""
    from modarm.sim.composition import compose_run

    started, c0 = _now(), time.process_time()
    t: dict = {}
    try:
        w = time.perf_counter()
        robot = worker_robot(digest, cell.assembly)
        stem = context_of(digest).sources[cell.assembly].stem
        composed = compose_run(robot, cell.options, source=stem, plan=plan)
        t["compose"] = time.perf_counter() - w
        w = time.perf_counter()
        res, err = composed.run()
        t["run"] = time.perf_counter() - w
        w = time.perf_counter()
        metrics = cell_metrics(res, err)
        metrics["step"] = float(composed.plan.step)
        metrics["integrator"] = composed.plan.integrator.value
        metrics["plan_warnings"] = list(composed.plan.warnings)
        metrics["controller_label"] = composed.choice.label
        if cell.measures:
            from modarm.benchmark.measures import measure

            metrics |= measure(cell.measures, composed, res, err)
        t["measure"] = time.perf_counter() - w
    except Exception as err:  # noqa: BLE001 - the task's result, see the module docstring
        t["cpu"] = time.process_time() - c0
        return TaskOutcome(
            cell.key,
            False,
            None,
            error_text(err),
            type(err).__name__,
            t,
            worker_name(),
            started,
            _now(),
        )
    t["cpu"] = time.process_time() - c0
    return TaskOutcome(cell.key, True, metrics, None, None, t, worker_name(), started, _now())
