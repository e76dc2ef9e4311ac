"""Drive data the design needs and the module sets do not all carry, with their sources.

Reflected rotor inertia J = N^2 J_m (N the gear ratio, J_m the motor's rotor inertia):

* IMPROV (CoBRA/Timor JSON): the module data give ``gearRatio`` and ``motorInertia``; the
  importer writes N^2 J_m as the joint's ``rotor_inertia`` (Pinocchio armature): PB21/PB23
  160^2 x 5.23e-5 = 1.339 kg.m^2, 100^2 x 1.7e-5 = 0.17 kg.m^2 (checked by
  tests/test_sampled_drives.py against /work/shared/external/timor).
* HEBI X-series: hebi_description gives the housing's inertia only (no rotor). The gear
  ratios are HEBI's own figures, from the constants of HEBI's Gazebo simulator
  (:data:`HEBI_SOURCE`): X5-1 and X8-3 272.22, X5-4 and X8-9 762.22, X5-9 1742.22,
  X8-16 1462.222. HEBI publishes no motor rotor inertia that could be found (its
  documentation pages and repositories were searched: docs.hebi.us hardware pages,
  hebi_description, hebi-hrdf, the Gazebo plugin); J_m is therefore a range,
  :data:`HEBI_MOTOR_INERTIA`, ASSUMED (not from a datasheet): 3e-8 to 3e-6 kg.m^2
  (0.3 to 30 g.cm^2), two decades bracketing small brushless motors of the torque constant
  HEBI's simulator uses (6.26 mN.m/A X5, 9.32 mN.m/A X8). The same simulator's speed
  constants (1530 / 1360 rpm/V) and its 48 V bus are quoted in :data:`HEBI_MOTOR` for the
  record; the design does not use them.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from modarm.sampled.design import JointDrive
from modarm.sampled.inertia import InertiaBound, local_inertia
from modarm.sampled.local_loop import DriveTiming, SampledDesignError

HEBI_SOURCE = (
    "HebiRobotics/HEBI-ROS-DEPRECATED@3ff9322fe55de0d52998c8b0dd9bd6853c873110, "
    "hebiros_gazebo_plugin/sim/joint.cpp (GEAR_RATIO_X5_1 ... GEAR_RATIO_X8_16, "
    "getVelocityFF / getEffortFF)"
)
"""Where the HEBI gear ratios and motor constants come from (HEBI's own simulator)."""

HEBI_GEAR_RATIO: dict[str, float] = {
    "X5-1": 272.22,
    "X5-4": 762.22,
    "X5-9": 1742.22,
    "X8-3": 272.22,
    "X8-9": 762.22,
    "X8-16": 1462.222,
}
"""N of each X-series actuator (:data:`HEBI_SOURCE`)."""

HEBI_MOTOR: dict[str, dict[str, float]] = {
    "X5": {"speed_constant_rpm_per_V": 1530.0, "torque_constant_N_m_per_A": 6.26e-3},
    "X8": {"speed_constant_rpm_per_V": 1360.0, "torque_constant_N_m_per_A": 9.32e-3},
}
"""Motor constants of HEBI's simulator (:data:`HEBI_SOURCE`), for the record."""

HEBI_MOTOR_INERTIA: tuple[float, float] = (3e-8, 3e-6)
"""J_m range [kg.m^2], ASSUMED (module docstring): HEBI publishes no rotor inertia."""


def hebi_reflected_inertia(module: str, motor_inertia: float) -> float:
    """N^2 J_m [kg.m^2] of a HEBI X-series actuator module (``X5-1`` ... ``X8-16``).

    Raises:
        SampledDesignError: not an X-series actuator (the message lists them), or
            ``motor_inertia`` < 0.
    """
    if module not in HEBI_GEAR_RATIO:
        raise SampledDesignError("module", module, ", ".join(HEBI_GEAR_RATIO))
    if not (math.isfinite(motor_inertia) and motor_inertia >= 0.0):
        raise SampledDesignError("motor_inertia", motor_inertia, "J_m >= 0 [kg.m^2]")
    return HEBI_GEAR_RATIO[module] ** 2 * motor_inertia


def with_hebi_rotors(robot, motor_inertia: float):
    """A copy of a HEBI kit robot whose actuator joints carry N^2 J_m as armature (the
    model, the plant and nothing else changed; every other joint keeps its armature).

    Raises:
        SampledDesignError: no joint of the robot belongs to an X-series actuator module.
    """
    from modarm.plant.plant import Plant

    model = robot.model.copy()
    found = 0
    for inst in robot.instances:
        if inst.module not in HEBI_GEAR_RATIO:
            continue
        for joint in getattr(inst, "joints", ()):
            jid = model.getJointId(joint)
            if jid >= model.njoints:
                continue
            model.armature[model.joints[jid].idx_v] = hebi_reflected_inertia(
                inst.module, motor_inertia
            )
            found += 1
    if not found:
        raise SampledDesignError(
            "robot", robot.name, "a HEBI kit (joints of modules " + ", ".join(HEBI_GEAR_RATIO) + ")"
        )
    return dataclasses.replace(robot, model=model, plant=Plant(model, name=robot.plant.name))


def timing_of(profile, period: float | None = None) -> DriveTiming:
    """The drive's timing under an actuator profile (any object with the fields of
    :class:`~modarm.actuation.profile.ActuatorProfile`): its control period (or ``period``),
    its delay, its torque lag and how it measures the velocity."""
    t = profile.control_period if period is None else period
    if t is None:
        raise SampledDesignError(
            "control_period", None, "a profile with a control period (the design is for a drive)"
        )
    diff = getattr(profile.velocity, "value", profile.velocity) == "difference"
    return DriveTiming(
        period=float(t),
        delay=bool(profile.computation_delay),
        torque_lag=float(profile.torque_lag),
        velocity_filter=float(profile.velocity_filter) if diff else None,
    )


def joint_drives(
    model,
    effort_limits: object,
    timing: DriveTiming,
    bound: InertiaBound = InertiaBound.SEGMENT,
) -> tuple[JointDrive, ...]:
    """Each joint's local data: m_i from its own module data (:func:`local_inertia`), its
    effort limit [N.m] (+inf when the data give none), its viscous friction b_i [N.m.s/rad]
    (the model's ``damping``, the module data the plant applies) and the drive's timing."""
    m = local_inertia(model, bound)
    lim = np.broadcast_to(np.asarray(effort_limits, dtype=float), m.shape)
    lim = np.where(np.isfinite(lim) & (lim > 0.0), lim, math.inf)
    b = np.asarray(model.damping, dtype=float).reshape(-1)
    return tuple(
        JointDrive(float(mi), float(li), timing, float(bi))
        for mi, li, bi in zip(m, lim, b, strict=True)
    )
