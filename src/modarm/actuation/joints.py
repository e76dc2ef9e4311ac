"""Per-joint actuator data from the module data (through the plant's Pinocchio model).

A robot whose data give no effort limit for a joint (limit 0, missing or infinite)
has "no limit given" for it (:mod:`modarm.plant.joint_limits`): the joint is never
saturated, its limit is +inf here. It is never read as a zero torque limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from modarm.actuation.errors import ActuationConfigError


@dataclass(frozen=True, eq=False)
class JointActuators:
    """The drive data of every joint, shapes (n,).

    Attributes:
        names: joint names.
        effort_limit: tau_max [N.m] (+inf = no limit given).
        velocity_limit: qd_max [rad/s], the drive's no-load speed (+inf = none given).
        gear_ratio: N (motor turns per joint turn; 1 when not given).
        rotor_inertia: reflected rotor inertia N^2 J_m [kg.m^2]; already part of the
            plant's M through ``model.armature`` (reported, not added again).
        viscous, coulomb: joint friction [N.m.s/rad], [N.m]; applied by the plant
            (reported, not added again).
    """

    names: tuple[str, ...]
    effort_limit: np.ndarray
    velocity_limit: np.ndarray
    gear_ratio: np.ndarray
    rotor_inertia: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.names)
        for field in (
            "effort_limit",
            "velocity_limit",
            "gear_ratio",
            "rotor_inertia",
            "viscous",
            "coulomb",
        ):
            arr = np.asarray(getattr(self, field), dtype=float).reshape(-1)
            if arr.shape != (n,):
                raise ActuationConfigError(field, arr.shape, f"one value per joint, shape ({n},)")
            object.__setattr__(self, field, arr)
        checks = (
            ("effort_limit", "> 0 [N.m], or +inf (no limit)", False),
            ("velocity_limit", "> 0 [rad/s], or +inf (no limit)", False),
            ("gear_ratio", "a finite number > 0", True),
        )
        for field, allowed, finite in checks:
            arr = getattr(self, field)
            bad = ~(arr > 0.0) | (~np.isfinite(arr) if finite else False)
            if np.any(bad):
                j = int(np.argmax(bad))
                raise ActuationConfigError(field, float(arr[j]), allowed, joint=self.names[j])

    @property
    def n(self) -> int:
        return len(self.names)

    def with_effort_limit(self, limit: object) -> JointActuators:
        """The same data with the effort limits replaced (a scalar or (n,)) [N.m].

        Raises:
            ActuationConfigError: a limit <= 0 (use +inf for "no limit").
        """
        lim = np.broadcast_to(np.asarray(limit, dtype=float), (self.n,)).copy()
        return JointActuators(
            self.names,
            lim,
            self.velocity_limit,
            self.gear_ratio,
            self.rotor_inertia,
            self.viscous,
            self.coulomb,
        )

    def to_dict(self) -> dict:
        def lst(a: np.ndarray) -> list:
            return [None if not math.isfinite(v) else float(v) for v in a]

        return {
            "joints": list(self.names),
            "effort_limit": lst(self.effort_limit),
            "velocity_limit": lst(self.velocity_limit),
            "gear_ratio": lst(self.gear_ratio),
            "rotor_inertia": lst(self.rotor_inertia),
            "viscous": lst(self.viscous),
            "coulomb": lst(self.coulomb),
        }


def joint_actuators(plant: object) -> JointActuators:
    """The drive data of ``plant``'s joints from its model (the assembled module data).

    Effort and velocity limits as :func:`modarm.plant.joint_limits.joint_limits` reads them
    (0, negative or missing: no limit given, +inf). Gear ratio from
    ``model.rotorGearRatio`` (1 when 0 or missing), rotor inertia from ``model.armature``.
    """
    from modarm.plant.joint_limits import joint_limits

    model = plant.model
    n = int(model.nv)
    names = tuple(plant.joint_names)
    lim = joint_limits(plant, report=False)
    gear = np.array(getattr(model, "rotorGearRatio", np.ones(n)), dtype=float).reshape(-1)
    if gear.shape != (n,):
        gear = np.ones(n)
    gear = np.where(np.isfinite(gear) & (gear > 0.0), gear, 1.0)
    return JointActuators(
        names,
        np.array(lim.effort, dtype=float),
        np.array(lim.velocity, dtype=float),
        gear,
        np.array(model.armature, dtype=float).reshape(-1),
        np.array(model.damping, dtype=float).reshape(-1),
        np.array(model.friction, dtype=float).reshape(-1),
    )
