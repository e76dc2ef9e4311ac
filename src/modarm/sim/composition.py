"""One run of a robot as ``modarm simulate`` composes it: case, controller, step plan,
configuration; then the run. The command line and the studio both call this.

:func:`compose_run` builds the inspectable :class:`ComposedRun` (nothing has run yet):

1. the case (:func:`reference_case`: the reference by name, the paper's for the paper
   assemblies, a file of joint samples or a task-space path solved by IK; ``q0``);
2. the controller (:func:`~modarm.sim.experiments.build_controller`, the gains of
   eq. (30) and the robust modification from :class:`RunOptions`);
3. the step and integrator (:func:`~modarm.sim.step_plan.plan_actuated`: the stability
   estimate, the profile's control period);
4. the :class:`~modarm.sim.SimulationConfig`, checked to fit in memory.

:meth:`ComposedRun.run` simulates it (:func:`~modarm.sim.experiments.run_case`) and
returns ``(result, None)`` or ``(partial result, divergence message)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from modarm.actuation.profile import ActuatorProfile, get_profile
from modarm.control import ControllerParams, GainSet, RobustModification
from modarm.control.spline import Interpolation
from modarm.control.trajectories import ReferenceKind
from modarm.errors import ModarmError
from modarm.sim.config import (
    DEFAULT_RECORD_RATE,
    Backend,
    ControlMode,
    Integrator,
    SimulationConfig,
)
from modarm.sim.experiments import (
    ON_REFERENCE,
    Case,
    ControllerChoice,
    ControllerKind,
    build_controller,
    controller_kind,
    robot_case,
    run_case,
)
from modarm.sim.step_plan import WALL_BUDGET_S, StepPlan, plan_actuated


@dataclass(frozen=True)
class RunOptions:
    """What a run takes besides the robot; the defaults are ``modarm simulate``'s.

    Attributes:
        controller: the fuzzy controller of the paper, a built-in baseline, or the name of
            any other controller (:func:`controller_option`, :mod:`modarm.control.registry`:
            an installed plugin, ``FILE.py:Class``, ``module:Class``).
        controller_params: keyword parameters of its constructor ((name, value) pairs,
            ``--param``; per-joint values as tuples).
        gains: the built-in baselines' gain set (ignored for the fuzzy controller and
            controllers by name).
        duration: simulated time [s] (None: the end of ``reference_file`` or ``task``).
        step: integration step h [s] (None: planned from the stability estimate).
        integrator: RK4, STIFF or AUTO (from the estimate).
        budget: wall-time budget [s] the plan warns beyond.
        trajectory: the reference (None: the paper's for paper_a / paper_b, else default).
        reference_file: a file of joint samples instead (``.csv`` / ``.npz``,
            :mod:`modarm.tasks.joint_file`; ``--trajectory FILE``).
        task: a task-space path instead (:mod:`modarm.tasks.spec`, solved by IK; ``--task``).
        interpolation: how ``reference_file`` / ``task`` samples are interpolated.
        q0: (n,) start positions [rad], or ``"reference"``
            (:data:`~modarm.sim.experiments.ON_REFERENCE`: at rest on y_r(0)); None: the
            case's.
        mode: continuous or sampled control.
        control_period: the sampled mode's period [s].
        backend: compiled (FAST) or plain Python (REFERENCE).
        record_rate: [Hz] rate q, qd, tau and the reference are kept at.
        seed: seed of the sensor noise.
        robust: the robust modification (:meth:`RobustModification.recommended`).
        k: K_i = (k1, k2) of eq. (30) (None: the paper's).
        rho: attenuation level rho of eq. (30) (None: the paper's).
        profile: the actuator / sensor profile (None: ``ideal``).
        progress: the progress bar (None: when stderr is a terminal).
        events: run events (:mod:`modarm.tasks.events`: payload, wrench pulse, friction
            change) applied during the run.
        allow_overload: run on when an event overloads a drive (else refused).
        settle: the errors are measured on t >= settle [s] (None: the settling rule of
            :func:`modarm.results.result.error_window`).
        max_error: the divergence bound on |q_i - y_ir| [rad] (None: the config's, 2 pi).
    """

    controller: ControllerKind | str = ControllerKind.FUZZY
    controller_params: tuple = ()
    gains: GainSet = GainSet.PAPER
    duration: float | None = 20.0
    step: float | None = None
    integrator: Integrator = Integrator.AUTO
    budget: float = WALL_BUDGET_S
    trajectory: ReferenceKind | None = None
    reference_file: str | None = None
    task: str | None = None
    interpolation: Interpolation = Interpolation.CUBIC
    q0: tuple[float, ...] | str | None = None
    mode: ControlMode = ControlMode.CONTINUOUS
    control_period: float | None = None
    backend: Backend = Backend.FAST
    record_rate: float | None = DEFAULT_RECORD_RATE
    seed: int = 0
    robust: bool = False
    k: tuple[float, float] | None = None
    rho: float | None = None
    profile: ActuatorProfile | None = None
    progress: bool | None = None
    events: tuple = ()
    allow_overload: bool = False
    settle: float | None = None
    max_error: float | None = None

    @property
    def choice(self) -> ControllerChoice:
        """The controller, its parameters and, for a built-in baseline, its gain set."""
        baseline = (
            isinstance(self.controller, ControllerKind)
            and self.controller is not ControllerKind.FUZZY
        )
        own = tuple(self.controller_params)
        return ControllerChoice(self.controller, self.gains if baseline else None, own)

    def params(self) -> ControllerParams:
        """The controller parameters: the paper's, with ``k``, ``rho`` and ``robust``."""
        gains = {"k": tuple(self.k)} if self.k else {}
        gains |= {"rho": self.rho} if self.rho is not None else {}
        robust = RobustModification.recommended() if self.robust else RobustModification()
        return ControllerParams(robust=robust, **gains)


def controller_option(name: str) -> ControllerKind | str:
    """``--controller NAME``: a built-in's :class:`~modarm.control.ControllerKind`, or the
    name itself once it resolves (:func:`modarm.control.registry.resolve`).

    Raises:
        UnknownControllerError: a name that resolves to nothing (says where it looked).
    """
    from modarm.control import registry

    kind = controller_kind(name)
    if not isinstance(kind, ControllerKind):
        registry.resolve(name)  # a named error now, before anything runs
    return kind


def file_case(robot, path, options: RunOptions) -> Case:
    """The case of a reference file: checked before anything runs; starts on the
    reference at rest (q(0) = y_r(0), or ``options.q0``)."""
    import numpy as np

    from modarm.tasks.joint_file import load_joint_reference

    ref = load_joint_reference(
        path, robot.plant, interpolation=options.interpolation, duration=options.duration
    )
    on_ref = options.q0 is None or options.q0 == ON_REFERENCE
    q0 = ref.evaluate(0.0)[0] if on_ref else np.array(options.q0, dtype=float)
    return Case(robot.name, robot, ref, q0, np.zeros(robot.plant.n))


def task_case(robot, spec: str, options: RunOptions, announce=None):
    """The case of a task-space path ``spec``: the IK's joint reference (checked before
    anything runs), starting at rest at ``options.q0`` or the default start; and the IK
    solution (:class:`~modarm.tasks.ik.IKSolution`).

    Raises:
        TaskSpaceError: a spec, path or IK that fails (named), or a duration past the
            path's end.
    """
    import numpy as np

    from modarm.errors import TaskSpaceError
    from modarm.plant.joint_limits import joint_limits
    from modarm.sim.experiments import default_case
    from modarm.tasks.ik import IKOptions, solve_path
    from modarm.tasks.spec import build_path, parse_task

    if options.q0 is None or options.q0 == ON_REFERENCE:  # the default reference's start
        q0 = default_case(robot).reference.evaluate(0.0)[0]
    else:
        q0 = np.array(options.q0, dtype=float)
    path = build_path(parse_task(spec), robot.model, robot.tool_frame, q0)
    lim = joint_limits(robot.plant)
    sol = solve_path(
        robot.model,
        path,
        q0,
        frame=robot.tool_frame,
        joint_names=list(robot.plant.joint_names),
        velocity_limits=lim.velocity,
        options=IKOptions(interpolation=options.interpolation),
    )
    end = sol.reference.span[1]
    if options.duration is not None and options.duration > end * (1 + 1e-12):
        raise TaskSpaceError(
            f"the path ends at {end:g} s but the run lasts {options.duration:g} s; give a "
            f"duration <= {end:g} s"
        )
    if announce is not None:
        announce(
            f"--task {spec}: {len(path.waypoints)} waypoints solved by IK for "
            f"'{sol.frame}' (max |p - p_k| = {sol.position_error.max():.2g} m)"
        )
    return Case(robot.name, robot, sol.reference, q0, np.zeros(robot.plant.n)), sol


def reference_case(robot, options: RunOptions, *, source=None, announce=None):
    """The case ``options`` name (a reference by name, a file or a task), the options with
    the duration they imply, and the IK solution of a task (else None).

    Raises:
        ModarmError: more than one reference given, or no duration for a named one;
            the file's / task's own named errors.
    """
    import dataclasses

    given = [
        name
        for name, value in (
            ("a named reference", options.trajectory),
            ("a reference file", options.reference_file),
            ("a task", options.task),
        )
        if value is not None
    ]
    if len(given) > 1:
        raise ModarmError(f"give one reference, not {' and '.join(given)}")
    sol = None
    if options.reference_file is not None:
        case = file_case(robot, options.reference_file, options)
        what = f"{options.reference_file}: duration {{:g}} s (the end of the file)"
    elif options.task is not None:
        case, sol = task_case(robot, options.task, options, announce)
        what = f"--task {options.task}: duration {{:g}} s (the end of the path)"
    else:
        if options.duration is None:
            raise ModarmError("a run with a named reference needs a duration")
        case = robot_case(robot, options.trajectory, options.duration, options.q0, source=source)
        return case, options, None
    if options.duration is None:
        end = float(case.reference.span[1])
        options = dataclasses.replace(options, duration=end)
        if announce is not None:
            announce(what.format(end))
    return case, options, sol


@dataclass(frozen=True, eq=False)
class ComposedRun:
    """A run ready to go: every choice made, nothing simulated yet.

    Attributes:
        case: robot, reference and initial state.
        choice: the controller's kind and gain set (its label).
        params: the controller parameters.
        controller: the controller built from them.
        profile: the actuator / sensor profile.
        plan: the step and integrator, with the bound they came from.
        config: the simulation settings.
        events, allow_overload: as :class:`RunOptions`.
        task: the IK solution of a task-space run (None otherwise): the run's record then
            holds ``task_space`` (the IK and the closed loop's end-effector error).
    """

    case: Case
    choice: ControllerChoice
    params: ControllerParams
    controller: object
    profile: ActuatorProfile
    plan: StepPlan
    config: SimulationConfig
    events: tuple = ()
    allow_overload: bool = False
    task: object = None

    def run(self):
        """Simulate: ``(result, None)`` or ``(partial result or None, divergence message)``;
        the result's record holds the step plan."""
        res, err = run_case(
            self.case,
            self.choice,
            self.config,
            self.params,
            controller=self.controller,
            actuation=self.profile,
            events=self.events,
            allow_overload=self.allow_overload,
        )
        if res is not None:
            res.record["step_plan"] = self.plan.to_dict()
            if self.task is not None:
                from modarm.tasks.ik import end_effector_error

                ee = end_effector_error(self.case.robot.model, self.task, res.t, res.q)
                res.record["task_space"] = {"ik": self.task.to_dict(), "closed_loop": ee}
        return res, err


def run_config(options: RunOptions, plan: StepPlan) -> SimulationConfig:
    """The :class:`SimulationConfig` of ``options`` at the step and integrator of
    ``plan`` (the divergence bound and the error window from ``max_error`` and ``settle``
    [s] when they are set)."""
    extra = {} if options.max_error is None else {"max_error": options.max_error}
    if options.settle is not None:
        extra["error_window"] = (options.settle, math.inf)
    return SimulationConfig(
        duration=options.duration,
        step=plan.step,
        integrator=plan.integrator,
        mode=options.mode,
        control_period=options.control_period,
        backend=options.backend,
        record_rate=options.record_rate,
        seed=options.seed,
        progress=options.progress,
        **extra,
    )


def compose_run(
    robot,
    options: RunOptions,
    *,
    source: str | None = None,
    announce=None,
    case: Case | None = None,
    plan: StepPlan | None = None,
) -> ComposedRun:
    """The run of ``robot`` with ``options`` (see the module docstring).

    Args:
        case: a case made elsewhere (its reference and start), instead of
            :func:`reference_case` of ``options``.
        source: what names the robot in messages and picks the paper reference
            (``paper_a`` / ``paper_b`` file stems); default the robot's name.
        announce: called with the plan's summary and warnings (None: nothing printed).
        plan: the step plan of this very run, made before (the benchmark plans each
            distinct run of a suite once, :func:`modarm.benchmark.engine.plan_cells`);
            None: planned here.

    Raises:
        TrajectoryError, ControllerConfigError, ActuationConfigError, ResourceLimitError:
            a choice that cannot run, named.
    """
    from modarm.util import validate

    sol = None
    if case is None:
        case, options, sol = reference_case(robot, options, source=source, announce=announce)
    elif options.duration is None:
        raise ModarmError("a run with a case of its own needs a duration")
    choice = options.choice
    params = options.params()
    profile = options.profile if options.profile is not None else get_profile("ideal")
    ctrl = build_controller(choice, case, params, drive=profile)
    sampled = options.mode is ControlMode.SAMPLED
    if plan is None:
        plan = plan_actuated(
            robot.plant,
            ctrl,
            profile,
            options.duration,
            control_period=options.control_period if sampled else None,
            announce=announce,
            step=options.step,
            integrator=options.integrator,
            budget=options.budget,
        )
    cfg = run_config(options, plan)
    validate.check_run_fits(cfg.duration, cfg.step, robot.plant.n, record_every=cfg.record_steps)
    return ComposedRun(
        case,
        choice,
        params,
        ctrl,
        profile,
        plan,
        cfg,
        events=tuple(options.events),
        allow_overload=options.allow_overload,
        task=sol,
    )
