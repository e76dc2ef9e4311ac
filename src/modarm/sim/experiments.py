"""Ready-made experiments: the paper's section IV cases and controller comparisons.

* :func:`paper_case` ("paper_a" / "paper_b"): the assembly, the paper's reference and
  q(0) = [2, 2], qd(0) = 0.
* :func:`default_case`: any robot with :func:`~modarm.control.trajectories.default_reference`
  and q(0) = y_r(0) + 0.1 rad (clipped to the limits), qd(0) = 0.
* :func:`robot_case`: the case ``modarm simulate`` runs (a named reference on any robot).
* :func:`build_controller` / :data:`COMPARISON`: the fuzzy controller and the four
  baselines (PD and computed torque, each with the paper's and the fair gains),
  all from the same :class:`~modarm.control.ControllerParams`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modarm.control import (
    ComputedTorqueController,
    Controller,
    ControllerKind,
    ControllerParams,
    DecentralizedController,
    GainSet,
    PDController,
    PIDController,
    baseline_gains,
    pid_integral_gain,
    registry,
)
from modarm.control.trajectories import (
    QuinticPointToPoint,
    ReferenceKind,
    Trajectory,
    default_reference,
    paper_reference_a,
    paper_reference_b,
)
from modarm.errors import ControllerConfigError, SimulationDivergedError, TrajectoryError
from modarm.plant.joint_limits import joint_limits
from modarm.results.result import SimulationResult
from modarm.sim.config import SimulationConfig
from modarm.sim.simulate import simulate
from modarm.util.paths import ASSEMBLIES_DIR

PAPER_Q0 = (2.0, 2.0)
"""q(0) of section IV [rad]."""


@dataclass(frozen=True)
class ControllerChoice:
    """One controller of a comparison.

    Attributes:
        kind: a built-in :class:`~modarm.control.ControllerKind`, or the name of any other
            controller (:mod:`modarm.control.registry`: an installed plugin,
            ``FILE.py:Class``, ``module:Class``).
        gains: for the built-in baselines, the gain set their defaults come from (None:
            the paper's).
        params: keyword parameters of the controller's constructor, as (name, value)
            pairs (``--param``; per-joint values as tuples); they override the gain set.
    """

    kind: ControllerKind | str
    gains: GainSet | None = None
    params: tuple[tuple[str, object], ...] = ()

    @property
    def label(self) -> str:
        """``fuzzy``, ``pd_fair``, ``pid_paper[ki=2]``, ``my_laws.py:PID[kp=300,200]``."""
        base = self.kind.value if isinstance(self.kind, ControllerKind) else str(self.kind)
        if self.gains is not None:
            base = f"{base}_{self.gains.value}"
        if self.params:
            base += "[" + " ".join(f"{k}={_text(v)}" for k, v in self.params) + "]"
        return base


def controller_kind(name: str) -> ControllerKind | str:
    """A controller's name as a :class:`ControllerChoice` takes it: a built-in's
    :class:`~modarm.control.ControllerKind` (``fuzzy``, ``pd``, ``pid``, ``ct``), else the
    name itself (resolved when the controller is built, :mod:`modarm.control.registry`)."""
    kinds = {k.value: k for k in ControllerKind}
    return kinds.get(name, name)


def _text(v: object) -> str:
    if isinstance(v, tuple | list):
        return ",".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


COMPARISON: tuple[ControllerChoice, ...] = (
    ControllerChoice(ControllerKind.FUZZY),
    ControllerChoice(ControllerKind.PD, GainSet.PAPER),
    ControllerChoice(ControllerKind.PD, GainSet.FAIR),
    ControllerChoice(ControllerKind.CT, GainSet.PAPER),
    ControllerChoice(ControllerKind.CT, GainSet.FAIR),
)
"""The fuzzy controller and the four baselines, in table order."""


@dataclass(frozen=True, eq=False)
class Case:
    """A robot, a reference and an initial state."""

    name: str
    robot: object
    reference: Trajectory
    q0: np.ndarray
    qd0: np.ndarray


PAPER_CONFIGS = ("paper_a", "paper_b")
"""The paper's two section IV configurations (``assemblies/<name>.yaml``)."""

ON_REFERENCE = "reference"
"""A ``q0`` that starts the run at rest on the reference, q(0) = y_r(0) (``--q0 reference``)."""


def paper_case(name: str) -> Case:
    """Section IV configuration ``name`` (one of :data:`PAPER_CONFIGS`)."""
    from modarm.assembly.robot import load_robot

    refs = {"paper_a": paper_reference_a, "paper_b": paper_reference_b}
    if name not in refs:
        raise ControllerConfigError(
            f"unknown paper configuration '{name}'; valid: {', '.join(sorted(refs))}"
        )
    robot = load_robot(ASSEMBLIES_DIR / f"{name}.yaml")
    return Case(name, robot, refs[name](), np.array(PAPER_Q0), np.zeros(2))


def default_case(robot, name: str | None = None, offset: float = 0.1) -> Case:
    """Any robot on its default reference, starting ``offset`` [rad] off it."""
    plant = robot.plant
    lim = joint_limits(plant)  # "no limit given" read as such, reported once per joint
    ref = default_reference(lim.lower, lim.upper)
    q0 = np.clip(ref.evaluate(0.0)[0] + offset, lim.lower, lim.upper)
    return Case(name or robot.name, robot, ref, q0, np.zeros(plant.n))


def robot_case(
    robot,
    reference: ReferenceKind | None = None,
    duration: float = 20.0,
    q0: object | None = None,
    *,
    source: str | None = None,
) -> Case:
    """The case of ``modarm simulate``: ``robot`` on the named ``reference``.

    None: the paper's reference for the paper assemblies (a robot whose source file is
    ``paper_a`` / ``paper_b``), else :func:`default_case`. PAPER_A / PAPER_B: the paper's
    reference and q(0) = [2, 2] (2 joints only). QUINTIC: rest to rest in half the run
    (at least 0.1 s) from the default reference's start half-way to its upper envelope
    (inside the joint limits). ``q0`` [rad] (n,) replaces q(0); :data:`ON_REFERENCE`
    starts on the reference, q(0) = y_r(0). ``source`` names the robot in error messages
    (default: its name).

    Raises:
        TrajectoryError: a paper reference on a robot without 2 joints, or a q0 of the wrong
            length.
    """
    case = default_case(robot)
    what = source or robot.name
    n = robot.plant.n
    stem = Path(source).stem if source else None
    if reference is None and stem in PAPER_CONFIGS:
        reference = ReferenceKind(stem)
    if reference in (ReferenceKind.PAPER_A, ReferenceKind.PAPER_B):
        if n != 2:
            raise TrajectoryError(f"{what}: the paper references need 2 joints, not {n}")
        ref = paper_reference_a() if reference is ReferenceKind.PAPER_A else paper_reference_b()
        case = Case(case.name, robot, ref, np.array(PAPER_Q0), np.zeros(2))
    elif reference is ReferenceKind.QUINTIC:
        y0 = case.reference.evaluate(0.0)[0]
        y1 = 0.5 * (y0 + case.reference.bounds()[1])
        ref = QuinticPointToPoint(y0, y1, max(duration / 2, 0.1))
        case = Case(case.name, robot, ref, case.q0, case.qd0)
    if isinstance(q0, str):
        if q0 != ON_REFERENCE:
            raise TrajectoryError(f"q0 '{q0}' is neither {n} numbers nor '{ON_REFERENCE}'")
        start = np.array(case.reference.evaluate(0.0)[0], dtype=float)
        case = Case(case.name, robot, case.reference, start, case.qd0)
    elif q0 is not None:
        if len(q0) != n:
            raise TrajectoryError(f"--q0 needs {n} values for {what}, got {len(q0)}")
        case = Case(case.name, robot, case.reference, np.array(q0, dtype=float), case.qd0)
    return case


def build_controller(
    choice: ControllerChoice, case: Case, params: ControllerParams | None = None, drive=None
) -> Controller:
    """The controller ``choice`` for ``case`` (no per-assembly tuning: same params);
    ``drive``: the run's actuator profile (:func:`make_controller`)."""
    return make_controller(choice, case.reference, case.robot.plant, params, drive=drive)


def make_controller(
    choice: ControllerChoice,
    reference: Trajectory,
    plant,
    params: ControllerParams | None = None,
    *,
    drive=None,
) -> Controller:
    """The controller ``choice`` tracking ``reference`` on ``plant`` (computed torque uses
    its model); ``params`` default to the paper's, the baselines' gains are
    :func:`~modarm.control.baseline_gains` of ``choice.gains`` (the paper's when None); a
    named controller whose constructor takes ``drive`` gets the run's actuator profile
    (:func:`modarm.control.registry.build`)."""
    prm = params if params is not None else ControllerParams()
    own = dict(choice.params)
    if not isinstance(choice.kind, ControllerKind):
        source = registry.resolve(choice.kind)
        return registry.build(source.cls, reference, plant, own, drive=drive)
    if choice.kind is ControllerKind.FUZZY:
        if own:
            raise ControllerConfigError(
                "the fuzzy controller takes no --param; its parameters are ControllerParams "
                "(modarm simulate: --k, --rho, --robust)"
            )
        return DecentralizedController(reference, prm)
    kp, kd = baseline_gains(choice.gains or GainSet.PAPER, prm)
    defaults: dict[str, object] = {"kp": kp, "kd": kd, "label": choice.label}
    if choice.kind is ControllerKind.PD:
        cls = PDController
    elif choice.kind is ControllerKind.PID:
        cls = PIDController
        defaults["ki"] = pid_integral_gain(kp, kd)
    elif choice.kind is ControllerKind.CT:
        cls = ComputedTorqueController
    else:
        raise ControllerConfigError(
            f"unknown controller kind {choice.kind!r}; valid: "
            + ", ".join(k.value for k in ControllerKind)
        )
    return registry.build(cls, reference, plant, {**defaults, **own})


def run_case(
    case: Case,
    choice: ControllerChoice,
    config: SimulationConfig,
    params: ControllerParams | None = None,
    *,
    controller: Controller | None = None,
    **options,
) -> tuple[SimulationResult | None, str | None]:
    """Run one controller on one case; returns (result, None) or (partial, error text).

    ``controller`` (built by :func:`build_controller` from ``choice``) is used when given,
    so the caller can inspect it afterwards; otherwise one is built here. ``options`` go
    to :func:`~modarm.sim.simulate` (``actuation``: the actuator / sensor profile).
    """
    ctrl = controller if controller is not None else build_controller(choice, case, params)
    try:
        res = simulate(
            case.robot.plant,
            ctrl,
            case.q0,
            case.qd0,
            config,
            robot=case.robot,
            extra={"case": case.name, "label": choice.label},
            **options,
        )
    except SimulationDivergedError as err:
        return getattr(err, "partial", None), str(err)
    return res, None
