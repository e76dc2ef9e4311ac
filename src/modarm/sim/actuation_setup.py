"""From a profile to what the simulation core runs: the packed layer and the settings."""

from __future__ import annotations

from dataclasses import replace

from modarm.actuation.errors import ActuationConfigError
from modarm.actuation.joints import joint_actuators
from modarm.actuation.layout import C_CLAG, ActuatorPack
from modarm.actuation.pack import pack
from modarm.actuation.profile import ActuatorProfile


def actuation_setup(
    profile: ActuatorProfile | None, plant: object, config: object, q0: object, qd0: object
) -> tuple[object, ActuatorPack | None, dict | None]:
    """(config, pack, record) for a run of ``plant`` under ``profile``.

    The ideal profile (or None) changes nothing: (config, None, None). A profile with a
    control period runs the core in SAMPLED mode at that period.

    Raises:
        ActuationConfigError: the control period is not a multiple of the step, the
            joints' data are out of range, or a continuous torque lag with the stiff
            integrator.
    """
    if profile is None or profile.is_ideal:
        return config, None, None
    from modarm.sim.config import ControlMode, Integrator

    if profile.control_period is not None:
        profile.substeps(config.step)  # a named error before the config's own check
        config = replace(config, mode=ControlMode.SAMPLED, control_period=profile.control_period)
    joints = joint_actuators(plant)
    act = pack(profile, joints, config.step, config.n_steps, q0, qd0, config.seed)
    if act.C[C_CLAG] and config.integrator is Integrator.STIFF:
        raise ActuationConfigError(
            "integrator",
            config.integrator.value,
            "rk4 with a continuous torque lag (the stiff integrator's implicit part takes the "
            "torque to be the command; --integrator rk4), or a control period for the lag",
        )
    return config, act, {"profile": profile.to_dict(), "joints": joints.to_dict()}
