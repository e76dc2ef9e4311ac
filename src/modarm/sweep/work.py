"""Work functions of a sweep: one closed-loop run of one assembly -> :class:`RunMetrics`.

Every work function takes a :class:`RunTask`, rebuilds the robot from its spec
YAML through the normal interface checks (:func:`modarm.assembly.robot.build_robot`),
tracks :func:`modarm.control.trajectories.default_reference` (a sum of sines that
stays inside the joint limits, ``margin`` of each range kept free) and starts
on the reference, q(0) = y_r(0), with qd(0) = 0.

- :func:`control_work` (the sweep's default): the project's controllers and
  simulator, :func:`modarm.sim.simulate`: RK4 at ``dt``, or with ``dt`` = None the step
  and integrator (RK4 or the stiff Rosenbrock method) of :func:`modarm.sim.step_plan.plan_run`,
  chosen per run from the closed loop's stability estimate; both are recorded in the
  metrics (``step``, ``integrator``). ``FUZZY`` (stored as "paper") is the
  unmodified decentralized adaptive fuzzy controller (eq. 14, 26-29) with the
  paper's parameters (:class:`modarm.control.ControllerParams` defaults), the
  same on every assembly; ``PD`` and ``CT`` are the baselines with
  the "fair" gains (the fuzzy law's linear part, :attr:`GainSet.FAIR`). All three
  run on the compiled loop (``Backend.FAST``), metrics computed at every step.
- :func:`reference_work`: the same run on the plain-Python path of the core (no compile
  in a fresh worker process); the engine tests use it with the PD controller.

Metrics are taken on t >= ``settle_time``: max and RMS over joints and time of
|q - y_r| [rad]; peak |u| over the whole run [N.m]; ``diverged`` when the loop
left the bounds (|e| > ``diverge_threshold``, non-finite values) before the end.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from modarm.plant.plant import Plant
from modarm.sweep.runs import ControllerKind, RunMetrics, RunParams, RunTask

METRIC_SAMPLE_PERIOD = 1e-3  # [s] state samples kept for the metrics


def task_robot(task: RunTask):
    """The :class:`modarm.assembly.robot.Robot` of the task's assembly (all assembly checks run),
    built from the module library that travels with the task (else the worker's default one)."""
    from modarm.assembly.robot import build_robot
    from modarm.assembly.spec import parse_assembly

    library = task.library.library() if task.library is not None else None
    spec = parse_assembly(task.spec_yaml, source=f"<sweep {task.assembly}>")
    return build_robot(spec, library)


def task_reference(plant: Plant, params: RunParams):
    """The joint-limit-respecting reference for ``plant`` under ``params``."""
    from modarm.control.trajectories import default_reference

    return default_reference(
        plant.lower_limits, plant.upper_limits, amplitude=params.amplitude, margin=params.margin
    )


def run_options(params: RunParams, backend=None):
    """The :class:`~modarm.sim.composition.RunOptions` of a sweep run: the controller of
    ``params`` with the parameters every assembly shares, the paper's
    (:class:`~modarm.control.ControllerParams` defaults) and, for the baselines, the fair
    gains (:attr:`~modarm.control.GainSet.FAIR`); any other controller by its name
    (:mod:`modarm.control.registry`) with ``params.controller_params``. RK4 at ``params.dt``,
    or with ``dt`` = None the planned step and integrator; the metrics on t >=
    ``params.settle_time``; ``backend`` (None: compiled)."""
    from modarm.control import GainSet
    from modarm.sim import Backend
    from modarm.sim.composition import RunOptions
    from modarm.sim.config import Integrator

    return RunOptions(
        controller=params.controller,
        controller_params=tuple(params.controller_params),
        gains=GainSet.FAIR,
        duration=params.duration,
        step=params.dt,
        integrator=Integrator.AUTO if params.dt is None else Integrator.RK4,
        backend=Backend.FAST if backend is None else backend,
        record_rate=1.0 / METRIC_SAMPLE_PERIOD,
        progress=False,
        settle=params.settle_time,
        max_error=params.diverge_threshold,
    )


def make_controller(kind: ControllerKind | str, reference, plant: Plant, params: tuple = ()):
    """The controller of ``kind`` a sweep runs (:func:`run_options`) tracking ``reference``
    on ``plant``, with the constructor parameters ``params`` ((name, value) pairs)."""
    from modarm.sim.experiments import make_controller as experiment_controller

    options = run_options(RunParams(controller=kind, controller_params=tuple(params)))
    return experiment_controller(options.choice, reference, plant, options.params())


def control_work(task: RunTask, backend=None) -> RunMetrics:
    """Work function: the project's controller of ``task.params.controller`` on the assembly
    (:func:`run_options`), composed as ``modarm simulate`` composes a run
    (:func:`modarm.sim.composition.compose_run`), from q(0) = y_r(0) at rest.

    Args:
        task: the run.
        backend: a :class:`modarm.sim.Backend`; None = :func:`default_backend`.

    A diverged run (:class:`SimulationDivergedError`) is a result, not a failure:
    its metrics come from the partial run and ``diverged`` is True.
    """
    from modarm.sim.composition import compose_run
    from modarm.sim.experiments import Case

    options = run_options(task.params, backend)
    robot = task_robot(task)
    reference = task_reference(robot.plant, task.params)
    q0 = reference.evaluate(0.0)[0]
    case = Case(robot.name, robot, reference, q0, np.zeros(robot.plant.n))
    composed = compose_run(robot, options, case=case)
    res, err = composed.run()
    step, integrator = composed.plan.step, composed.plan.integrator.value
    if res is None or not res.t.size:  # diverged before its first sample
        return RunMetrics(
            max_error=math.nan,
            rms_error=math.nan,
            peak_torque=math.nan,
            diverged=True,
            steps=0,
            sim_time=0.0,
            backend=options.backend.value,
            step=step,
            integrator=integrator,
        )
    m = run_metrics(res.metrics(), res.t, err is not None, options.backend.value)
    return replace(m, step=float(step), integrator=integrator)


def reference_work(task: RunTask) -> RunMetrics:
    """Work function: :func:`control_work` on the plain-Python path of the same core
    (``Backend.REFERENCE``): a fresh worker process runs it without a numba compile or a
    cache load (the engine tests use it with the PD controller)."""
    from modarm.sim import Backend

    return control_work(task, backend=Backend.REFERENCE)


def run_metrics(metrics: dict, t: np.ndarray, diverged: bool, backend: str) -> RunMetrics:
    """RunMetrics from a run's full-rate metrics (:meth:`SimulationResult.metrics`): max and
    RMS over joints and the window's steps of |q - y_r| [rad], peak |u| [N.m]."""
    mx, rms = metrics["max_abs_e"], metrics["rms_e"]
    finite_peak = [v for v in metrics["peak_tau"] if math.isfinite(v)]
    return RunMetrics(
        max_error=float(max(mx)) if mx else math.nan,
        rms_error=float(math.sqrt(np.mean(np.square(rms)))) if rms else math.nan,
        peak_torque=float(max(finite_peak)) if finite_peak else math.nan,
        diverged=bool(diverged),
        steps=int(t.size),
        sim_time=float(t[-1]) if t.size else 0.0,
        backend=backend,
    )
