"""``modarm simulate FILE``: one closed-loop run of an assembly, saved as .npz + .json."""

from __future__ import annotations

import argparse

from modarm.actuation import options as actuation_options
from modarm.commands._options import add_duration_and_step
from modarm.commands._robot import add_robot_arguments, load_robot_argument
from modarm.control import GainSet
from modarm.control.spline import Interpolation
from modarm.control.trajectories import ReferenceKind
from modarm.errors import ModarmError
from modarm.sim import Backend, ControlMode
from modarm.sim.composition import RunOptions, compose_run, controller_option
from modarm.sim.config import DEFAULT_RECORD_RATE, DEFAULT_STATE_RECORD_RATE, Integrator
from modarm.sim.step_plan import WALL_BUDGET_S

NAME = "simulate"
HELP = "simulate an assembly in closed loop (fuzzy controller or a baseline)"
EXAMPLES = (
    "modarm simulate paper_a",
    "modarm simulate paper_b --duration 10 --controller pd --gains fair -o pd_run",
    "modarm simulate assemblies/arm6_anthropomorphic.yaml --robust --profile hebi",
    "modarm simulate paper_a --mode sampled --control-period 1e-4 --duration 5",
    "modarm simulate example:ur5 --task circle:radius=0.05 --integrator stiff",
)


def _enum_names(e) -> list[str]:
    return [m.value for m in e]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_robot_arguments(parser)  # file, --modules, --package-dir, --xacro-arg
    _controller_options(parser)
    _step_options(parser)
    _reference_options(parser)
    _loop_options(parser)
    _law_options(parser)
    parser.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    actuation_options.add_arguments(parser)  # --profile and its fields
    parser.add_argument(
        "-o", "--out", default="run", metavar="STEM", help="output stem (writes .npz and .json)"
    )


def _controller_options(parser: argparse.ArgumentParser) -> None:
    """--controller, --gains, --param."""
    parser.add_argument(
        "--controller",
        default="fuzzy",
        metavar="NAME",
        help="a built-in (fuzzy, pd, pid, ct), an installed plugin (entry-point group "
        "modarm.controllers), FILE.py:Class or module:Class",
    )
    parser.add_argument(
        "--gains",
        choices=_enum_names(GainSet),
        default="paper",
        help="the built-in baselines' default gains: paper K = [4, 10] or fair (~254, 135)",
    )
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a parameter of the controller's constructor (repeatable); comma-separated "
        "values are per joint, e.g. --param kp=300,200 --param kd=40,30; "
        "ct: --param mass_scale=1.2 (its model's masses x 1.2)",
    )


def _step_options(parser: argparse.ArgumentParser) -> None:
    """--duration, --step, --integrator, --budget."""
    add_duration_and_step(
        parser,
        "integration step [s], or auto (the default): chosen from the robot's stability "
        "estimate (modarm.sim.step_plan)",
    )
    parser.set_defaults(duration=None)  # 20 s, or the span of a --trajectory FILE
    for action in parser._actions:  # noqa: SLF001 - the help of the shared option
        if action.dest == "duration":
            action.help = "run time [s] (default: 20, or the end of a --trajectory FILE or "
            "a --task path)"
    parser.add_argument(
        "--integrator",
        choices=_enum_names(Integrator),
        default="auto",
        help="rk4: classic Runge-Kutta 4; stiff: a two-stage Rosenbrock method (second "
        "order, L-stable), the high-gain part implicit; auto: chosen from the stability "
        "estimate",
    )
    parser.add_argument(
        "--budget",
        type=float,
        default=WALL_BUDGET_S,
        metavar="S",
        help="warn before the run when its estimated wall time exceeds this [s]",
    )


def _reference_options(parser: argparse.ArgumentParser) -> None:
    """--trajectory, --task, --event, --allow-overload, --interpolation, --q0."""
    parser.add_argument(
        "--trajectory",
        type=trajectory_argument,
        default=None,
        metavar="{" + ",".join(_enum_names(ReferenceKind)) + "} or FILE",
        help="reference: a named one (if not given: paper_a/paper_b for those files, else "
        "default), or a file of joint samples (.csv: time and one column per joint; .npz: t, "
        "q), interpolated by --interpolation (modarm.tasks.joint_file)",
    )
    parser.add_argument(
        "--task",
        default=None,
        metavar="SPEC",
        help="a task-space reference for the tool frame, solved by inverse kinematics: "
        "circle[:radius=0.1,duration=8,plane=xy,turns=1,dt=0.02,orient=0|1], "
        "line[:dx=0.1,dy=0,dz=0,duration=4,...] or a waypoint file (.csv: t,x,y,z[,qw,qx,qy,"
        "qz]) (modarm.tasks.spec); starts at --q0 or the default start",
    )
    parser.add_argument(
        "--event",
        action="append",
        default=[],
        metavar="SPEC",
        help="a run event, repeatable; the plant changes, the controller is not told: "
        "payload:t=5,mass=2[,com=x:y:z][,inertia=ixx:iyy:izz][,frame=NAME], "
        "wrench:t=5,duration=0.1,force=fx,fy,fz[,torque=tx,ty,tz][,link=NAME|frame=NAME]"
        "[,axes=world|local] or "
        "friction:t=4[,joint=NAME][,damping=B][,coulomb=C] (modarm.tasks.events)",
    )
    parser.add_argument(
        "--allow-overload",
        action="store_true",
        help="run a payload above the arm's rating (warned) instead of refusing it",
    )
    parser.add_argument(
        "--interpolation",
        choices=_enum_names(Interpolation),
        default=None,
        help="how a --trajectory FILE or a --task path is interpolated: cubic (C2 spline, "
        "the default) or quintic (C4)",
    )
    parser.add_argument(
        "--q0",
        type=_q0_value,
        nargs="+",
        default=None,
        metavar="Q",
        help="initial joint positions q(0) [rad], one per joint, or 'reference': at rest on "
        "the reference's start (default: the reference's start, offset as the case defines)",
    )


def _q0_value(text: str) -> float | str:
    """One ``--q0`` value: a number, or the word ``reference``."""
    from modarm.sim.experiments import ON_REFERENCE

    if text == ON_REFERENCE:
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"'{text}' is neither a number [rad] nor '{ON_REFERENCE}'"
        ) from None


def _q0_option(values: list | None) -> tuple[float, ...] | str | None:
    """``--q0`` as RunOptions takes it: numbers, or ``reference`` given alone."""
    from modarm.errors import OptionError
    from modarm.sim.experiments import ON_REFERENCE

    if values is None or ON_REFERENCE not in values:
        return None if values is None else tuple(values)
    if len(values) != 1:
        raise OptionError("--q0", values, f"allowed: numbers, or '{ON_REFERENCE}' alone")
    return ON_REFERENCE


def _loop_options(parser: argparse.ArgumentParser) -> None:
    """--mode, --control-period, --backend, --record-rate, --quiet."""
    parser.add_argument(
        "--mode",
        choices=_enum_names(ControlMode),
        default="continuous",
        help="continuous: the law at every integrator stage; sampled: the law at every "
        "--control-period, its torque held in between (zero-order hold)",
    )
    parser.add_argument(
        "--control-period",
        type=float,
        default=None,
        metavar="T_S",
        help="control period [s]: needs --mode sampled, or a --profile other than ideal (the "
        "drives' period)",
    )
    parser.add_argument(
        "--backend",
        choices=_enum_names(Backend),
        default=Backend.FAST.value,
        help="fast: compiled with numba; reference: the same loop in plain Python (~100x slower)",
    )
    parser.add_argument(
        "--record-rate",
        type=float,
        default=DEFAULT_RECORD_RATE,
        metavar="HZ",
        help="rate at which q, qd, tau and the reference are saved [Hz] (z at "
        f"{DEFAULT_STATE_RECORD_RATE:g} Hz); the metrics use every step regardless",
    )
    parser.add_argument(
        "-q", "--quiet", action="store_true", help="no progress bar (also off when not a terminal)"
    )


def _law_options(parser: argparse.ArgumentParser) -> None:
    """The fuzzy law's --robust, --k, --rho."""
    parser.add_argument(
        "--robust",
        action="store_true",
        help="enable the robust modification (g_hat >= g_min, theta_p dead zone)",
    )
    parser.add_argument(
        "--k",
        type=float,
        nargs=2,
        default=None,
        metavar=("K1", "K2"),
        help="K_i = [k1, k2] of eq. (30) (default: the paper's 4 10)",
    )
    parser.add_argument(
        "--rho",
        type=float,
        default=None,
        help="attenuation level rho of eq. (30) (default: the paper's 0.05)",
    )


DEFAULT_DURATION = 20.0
"""[s] of a run without --duration (and without a reference file)."""


def trajectory_argument(value: str) -> ReferenceKind | str:
    """``--trajectory``: a :class:`ReferenceKind` name, or a path ending in .csv / .npz."""
    from modarm.tasks.joint_file import SUFFIXES

    names = _enum_names(ReferenceKind)
    if value in names:
        return ReferenceKind(value)
    if value.lower().endswith(SUFFIXES):
        return value
    raise argparse.ArgumentTypeError(
        f"{value!r} is neither a named reference ({', '.join(names)}) nor a reference file "
        f"({' or '.join(SUFFIXES)})"
    )


def _interpolation(args: argparse.Namespace) -> Interpolation:
    return Interpolation(args.interpolation or Interpolation.CUBIC.value)


def check_needs(args: argparse.Namespace) -> None:
    """Refuse an option that would be ignored, naming the option it needs.

    Raises:
        OptionNeedsError: ``--control-period`` without ``--mode sampled`` under the ideal
            profile, ``--interpolation`` without a --trajectory FILE or a --task,
            ``--allow-overload`` without a payload ``--event``.
    """
    from modarm.errors import OptionNeedsError

    sampled = args.mode == ControlMode.SAMPLED.value
    if (
        args.control_period is not None
        and not sampled
        and actuation_options.profile_from_args(args).is_ideal
    ):
        raise OptionNeedsError(
            "--control-period",
            args.control_period,
            "--mode sampled (or a --profile other than ideal, whose drive period it sets)",
        )
    if (
        args.interpolation is not None
        and args.task is None
        and not isinstance(args.trajectory, str)
    ):
        raise OptionNeedsError("--interpolation", args.interpolation, "--trajectory FILE or --task")
    if args.allow_overload and not any(e.strip().startswith("payload") for e in args.event):
        raise OptionNeedsError("--allow-overload", True, "a payload --event")


def _check_numbers(args: argparse.Namespace, n: int) -> None:
    """Finite numbers, and a run whose record fits in memory (before anything runs)."""
    from modarm.util import validate

    validate.finite("--control-period", args.control_period, positive=True)
    q0 = _q0_option(args.q0)
    validate.finite_vector("--q0", None if isinstance(q0, str) else q0, n)
    validate.finite_vector("--k", args.k, 2)
    validate.finite("--rho", args.rho, positive=True)
    validate.finite("--record-rate", args.record_rate, positive=True)
    if args.duration is None:  # the end of a reference file or task: checked when composed
        return
    validate.finite("--duration", args.duration, positive=True)
    if args.step is not None:  # auto: checked once the step is chosen
        validate.run_size(args.duration, args.step, n)  # finite, < 2^53 steps


def options_from_args(args: argparse.Namespace) -> RunOptions:
    """The run's options as the command line gives them."""
    from modarm.control import registry
    from modarm.tasks.events import parse_event

    named = args.trajectory if isinstance(args.trajectory, ReferenceKind) else None
    ref_file = args.trajectory if isinstance(args.trajectory, str) else None
    return RunOptions(
        controller=controller_option(args.controller),
        controller_params=tuple(registry.parse_params(args.param).items()),
        gains=GainSet(args.gains),
        duration=args.duration,
        step=args.step,
        integrator=Integrator(args.integrator),
        budget=args.budget,
        trajectory=named,
        reference_file=ref_file,
        task=args.task,
        interpolation=_interpolation(args),
        q0=_q0_option(args.q0),
        mode=ControlMode(args.mode),
        control_period=args.control_period,
        backend=Backend(args.backend),
        record_rate=args.record_rate,
        seed=args.seed,
        robust=args.robust,
        k=tuple(args.k) if args.k else None,
        rho=args.rho,
        profile=actuation_options.profile_from_args(args),
        progress=False if args.quiet else None,
        events=tuple(parse_event(text) for text in args.event),
        allow_overload=args.allow_overload,
    )


def run(args: argparse.Namespace) -> int:
    check_needs(args)
    robot = load_robot_argument(args)
    if args.task is not None and args.trajectory is not None:
        raise ModarmError("give either --trajectory or --task, not both (each is a reference)")
    if args.duration is None and not (isinstance(args.trajectory, str) or args.task):
        args.duration = DEFAULT_DURATION
    _check_numbers(args, robot.plant.n)
    options = options_from_args(args)
    # the step (and integrator) from the stability estimate; a reference file or a
    # task-space path is composed into the case (sim.composition.reference_case)
    composed = compose_run(robot, options, source=args.file, announce=print)
    args.duration = composed.config.duration
    res, err = composed.run()
    if res is None:
        raise ModarmError(f"{args.file}: {err}")
    plan, choice = composed.plan, composed.choice
    ee = res.record.get("task_space", {}).get("closed_loop")
    npz, js = res.save(args.out)
    how = f"h = {plan.step:g} s, {plan.integrator.value}"
    desc = composed.controller.describe()
    print(f"{robot.name}: {choice.label}: {desc}, {args.duration:g} s at {how}")
    if err:
        print(f"DIVERGED: {err}")
    print(summary(res.metrics(), robot.plant.joint_names, args.duration))
    for ev in res.record.get("events", []):
        what = {k: v for k, v in ev.items() if k not in ("kind", "time", "step", "rating")}
        print(f"  event {ev['kind']} at t = {ev['applied_time']:g} s (step {ev['step']}): {what}")
    if ee is not None:
        at = ee["at_waypoints_max_m"]
        print(
            f"  end effector '{ee['frame']}': max |p - p_r| = {ee['max_m']:.4g} m, rms "
            f"{ee['rms_m']:.4g} m over the record"
            + (f"; at the waypoints max {at:.4g} m ({ee['waypoints_compared']})" if at else "")
        )
    print(f"wrote {npz} and {js}")
    return 1 if err else 0


def summary(metrics: dict, joint_names: list[str], duration: float) -> str:
    """The printed table: per joint max |e| and RMS e over the error window [rad], |e| at
    the check times [rad], the peak |tau_cmd| of the controller's command with its time,
    the peak |tau_cmd| after the initial transient (over the error window) and the peak
    |tau| the drives apply [N.m] (equal under the ideal profile); names the window and
    says when it was adapted; flags every joint whose command exceeded its effort limit
    (under any profile: ``ideal`` applies the command unsaturated)."""
    lo, hi = metrics["window"]
    lines = [f"error window [{lo:g}, {hi:g}] s ({metrics.get('window_steps', 0)} steps)"]
    if duration < 20.0:
        lines[0] += f": adapted to the {duration:g} s run (the paper's window is [5, 20] s)"
    at = metrics.get("abs_e_at", {})
    applied = metrics.get("peak_tau_applied", metrics["peak_tau"])
    when = metrics.get("peak_tau_time")
    settled = metrics.get("peak_tau_settled")
    head = f"  {'joint':<16} {'max|e| [rad]':>13} {'rms e [rad]':>12}"
    head += f" {'peak|tau_cmd| [N.m]':>20} {'peak|tau| applied [N.m]':>24}"
    head += f" {'peak|tau_cmd| at t [s]':>22} {'peak|tau_cmd| after ' + f'{lo:g}' + ' s [N.m]':>30}"
    head += "".join(f" {'|e|@' + k + 's [rad]':>15}" for k in at)
    lines.append(head)
    nan = float("nan")
    for j, name in enumerate(joint_names):
        mx = metrics["max_abs_e"][j] if metrics["max_abs_e"] else nan
        rms = metrics["rms_e"][j] if metrics["rms_e"] else nan
        row = f"  {name:<16} {mx:13.4g} {rms:12.4g}"
        row += f" {metrics['peak_tau'][j]:20.4g} {applied[j]:24.4g}"
        row += f" {when[j] if when else nan:22.4g} {settled[j] if settled else nan:30.4g}"
        row += "".join(f" {v[j]:15.4g}" for v in at.values())
        lines.append(row)
    limits = metrics.get("effort_limit") or []
    over = metrics.get("over_limit_time") or []
    for j, name in enumerate(joint_names):
        if j < len(over) and over[j] > 0 and limits[j] is not None:
            lines.append(
                f"  EFFORT LIMIT: joint {name}: |tau_cmd| above its {limits[j]:g} N.m limit "
                f"for {over[j]:.4g} s (peak {metrics['peak_tau'][j]:.4g} N.m at t = "
                f"{when[j]:.4g} s)"
            )
    return "\n".join(lines)
