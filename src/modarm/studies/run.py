"""One run of a case under a profile, as the robustness study needs it.

The step and the integrator of a run come from the robot's stability estimate
(:func:`modarm.sim.step_plan.plan_run`, as ``modarm simulate`` and ``modarm sweep`` do by
default): RK4 at the accuracy step when it is stable there, else a divisor of it or the
stiff integrator; with a control period (the profile's), a step that divides the period
and keeps the plant under a held torque accurate (``step_plan.PLANT_ACCURACY``).
"""

from __future__ import annotations

from modarm.actuation.profile import ActuatorProfile
from modarm.errors import SimulationDivergedError
from modarm.sim.step_plan import plan_actuated


def run_actuated(
    case,
    controller,
    profile: ActuatorProfile,
    *,
    duration: float,
    plan=None,
    seed: int = 0,
):
    """Simulate ``controller`` on ``case`` under ``profile``, compiled, every step recorded.

    Args:
        plan: the run's :class:`~modarm.sim.step_plan.StepPlan` (None:
            :func:`~modarm.sim.step_plan.plan_actuated`).

    Returns:
        (result, None, plan), or (the partial result, the divergence message, plan).
    """
    from modarm.sim import Backend, SimulationConfig, simulate

    if plan is None:
        plan = plan_actuated(case.robot.plant, controller, profile, duration)
    cfg = SimulationConfig(
        duration=duration,
        step=plan.step,
        integrator=plan.integrator,
        backend=Backend.FAST,
        record_rate=None,
        state_record_rate=10.0,
        progress=False,
        seed=seed,
    )
    try:
        res = simulate(
            case.robot.plant,
            controller,
            case.q0,
            case.qd0,
            cfg,
            robot=case.robot,
            actuation=profile,
        )
    except SimulationDivergedError as err:
        return getattr(err, "partial", None), str(err), plan
    return res, None, plan
