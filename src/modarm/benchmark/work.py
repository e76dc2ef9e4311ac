"""The two tasks a worker runs for a suite: plan a run, and run a cell.

Both compose the run with :func:`modarm.sim.composition.compose_run`, the composition of
``modarm simulate`` (the engine writes none of its own): :func:`plan_task` composes the
first cell of a plan with the step planner and every other cell of that plan with the
plan it made, schedules each cell's events (:func:`check_cell`) and returns the plan and
the cells that cannot run; :func:`run_task` runs a cell and measures it
(:func:`modarm.benchmark.metrics.cell_metrics`, and the suite's measures,
:mod:`modarm.benchmark.measures`).

Each cell is composed once on the worker that checks it: the plan task keeps the
compositions it checked (at most :data:`CHECKED_CAPACITY` per process, the oldest dropped
first) and the run task of that cell takes its own from there when it runs on the same
worker with the same step and integrator, else composes the cell again. A composition is
run once and nothing runs it before (the plan task only composes and schedules), so both
give the same run: the controller, the case and the configuration are the ones
``modarm simulate`` builds, and the first cell's controller is, as in ``modarm simulate``,
the one the step planner evaluated.
Neither task raises for a problem of the run itself: it is the task's result
(:class:`TaskOutcome` with its error), so a bad cell never stops a suite.
"""

from __future__ import annotations

import os
import socket
import threading
import time
import traceback
from collections import OrderedDict
from dataclasses import dataclass, field

from modarm.benchmark.cells import Cell
from modarm.benchmark.context import context_of, worker_robot
from modarm.benchmark.metrics import cell_metrics

_TRACEBACK_LINES = 12

CHECKED_CAPACITY = 256
"""Compositions a worker process keeps between the plan tasks that check them and the run
tasks that run them (the oldest is dropped first)."""

_CHECKED: OrderedDict[tuple[str, str], object] = OrderedDict()
"""(context digest, cell key) -> the cell's checked :class:`~modarm.sim.composition.
ComposedRun`, per process (its task threads share it under :data:`_CHECKED_LOCK`)."""
_CHECKED_LOCK = threading.Lock()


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


def check_cell(robot, cell: Cell, stem: str, plan, composed=None):
    """Compose ``cell`` with ``plan`` (unless ``composed``, its composition, is given) and
    schedule its events, as ``modarm simulate`` does before it runs (nothing runs); returns
    the composition.

    Raises:
        ModarmError: the cell cannot run (a bad combination, an event it cannot apply).
    """
    from modarm.sim.composition import compose_run
    from modarm.sim.events import schedule

    if composed is None:
        composed = compose_run(robot, cell.options, source=stem, plan=plan)
    schedule(  # a bad event is named here, before any cell runs
        cell.options.events,
        robot.plant,
        composed.config.step,
        composed.config.n_steps,
        tool_frame=robot.tool_frame,
        allow_overload=cell.options.allow_overload,
    )
    return composed


def keep_checked(digest: str, key: str, composed) -> None:
    """Keep the checked composition of cell ``key`` for its run task (:data:`_CHECKED`)."""
    with _CHECKED_LOCK:
        _CHECKED[(digest, key)] = composed
        _CHECKED.move_to_end((digest, key))
        while len(_CHECKED) > CHECKED_CAPACITY:
            _CHECKED.popitem(last=False)


def take_checked(digest: str, key: str, plan):
    """The checked composition of cell ``key``, removed from :data:`_CHECKED`, if this
    process holds one made with the step and integrator of ``plan``; else None."""
    with _CHECKED_LOCK:
        composed = _CHECKED.pop((digest, key), None)
    if composed is None:
        return None
    same = (composed.plan.step, composed.plan.integrator) == (plan.step, plan.integrator)
    return composed if same else None


def checked_keys() -> list[tuple[str, str]]:
    """(context digest, cell key) of the compositions this process holds, oldest first."""
    with _CHECKED_LOCK:
        return list(_CHECKED)


def plan_task(digest: str, cell: Cell, others: tuple[Cell, ...] = ()) -> TaskOutcome:
    """Compose ``cell`` with the step planner (nothing runs), then check it and ``others``
    (the cells that share its plan key) with that plan (:func:`check_cell`; ``cell`` with
    the composition just made) and keep each checked composition (:func:`keep_checked`);
    the outcome's value is a :class:`CheckedPlan`."""
    from modarm.errors import ModarmError
    from modarm.sim.composition import compose_run

    started, c0, w0 = _now(), time.process_time(), time.perf_counter()
    try:
        sources = context_of(digest).sources
        robot = worker_robot(digest, cell.assembly)
        first = compose_run(robot, cell.options, source=sources[cell.assembly].stem)
        plan = first.plan
        problems = []
        for c in (cell, *others):
            try:
                composed = check_cell(
                    worker_robot(digest, c.assembly),
                    c,
                    sources[c.assembly].stem,
                    plan,
                    composed=first if c is cell else None,
                )
            except ModarmError as err:
                problems.append((c.key, str(err)))
            else:
                keep_checked(digest, c.key, composed)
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
    """Run ``cell`` composed with ``plan`` (its checked composition when this process holds
    it, :func:`take_checked`; else composed here) and measure it; the value is the metrics
    dict (with ``step``, ``integrator`` and the plan's warnings)."""
    from modarm.sim.composition import compose_run

    started, c0 = _now(), time.process_time()
    t: dict = {}
    try:
        w = time.perf_counter()
        composed = take_checked(digest, cell.key, plan)
        if composed is None:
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
