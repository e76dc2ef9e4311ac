"""A short description of a built robot: DOF, mass, joint axes, reach."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from modarm.assembly.robot import Robot


@dataclass(frozen=True)
class RobotSummary:
    """Summary of a robot.

    Attributes:
        name: robot name.
        dof: number of actuated joints.
        total_mass: sum of link masses [kg].
        joint_names: actuated joints in q order.
        joint_axes: each joint axis in the world frame at q = 0, (n, 3).
        reach: largest distance from the first joint's origin to the tool frame over
            sampled configurations within the joint limits [m].
        tool_frame: end-effector frame name.
        limits: one row per joint (see :class:`JointLimits`).
    """

    name: str
    dof: int
    total_mass: float
    joint_names: tuple[str, ...]
    joint_axes: np.ndarray
    reach: float
    tool_frame: str
    limits: tuple[JointLimits, ...] = ()

    def lines(self) -> list[str]:
        """Human-readable summary lines."""
        out = [
            f"robot       {self.name}",
            f"DOF         {self.dof}",
            f"total mass  {self.total_mass:.3f} kg",
            f"reach       {self.reach:.3f} m (from joint 1 to '{self.tool_frame}')",
            "joint axes (world, q = 0):",
        ]
        for name, axis in zip(self.joint_names, self.joint_axes, strict=True):
            out.append(f"  {name:<16s} [{axis[0]:+.3f} {axis[1]:+.3f} {axis[2]:+.3f}]")
        if self.limits:
            out.append("joint limits:")
            out.append(
                f"  {'joint':<16s} {'type':<11s}{'lower':>10s} {'upper':>10s} "
                f"{'velocity':>10s} {'effort':>10s} {'armature':>10s}"
            )
            out.extend(row.line() for row in self.limits)
        return out


@dataclass(frozen=True)
class JointLimits:
    """Limits of one joint, as the plant has them.

    Attributes:
        name: joint name.
        prismatic: True for a prismatic joint ([m], [m/s], [N]), else revolute
            ([rad], [rad/s], [N.m]).
        lower, upper: position limits.
        velocity: velocity limit (inf: none).
        effort: effort limit (inf: none).
        armature: reflected rotor inertia [kg.m^2 or kg].
    """

    name: str
    prismatic: bool
    lower: float
    upper: float
    velocity: float
    effort: float
    armature: float

    def line(self) -> str:
        """One table row; units in the type column."""
        kind = "P [m,N]" if self.prismatic else "R [rad,N.m]"
        return (
            f"  {self.name:<16s} {kind:<11s}{self.lower:10.4g} {self.upper:10.4g} "
            f"{self.velocity:10.4g} {self.effort:10.4g} {self.armature:10.4g}"
        )


def joint_limits(robot: Robot) -> tuple[JointLimits, ...]:
    """The limits of each actuated joint of ``robot``, in q order."""
    plant = robot.plant
    rows = []
    for i, name in enumerate(plant.joint_names):
        joint = robot.model.joints[i + 1]
        rows.append(
            JointLimits(
                name=name,
                prismatic=joint.shortname().startswith("JointModelP"),
                lower=float(plant.lower_limits[i]),
                upper=float(plant.upper_limits[i]),
                velocity=float(plant.velocity_limits[i]),
                effort=float(plant.effort_limits[i]),
                armature=float(plant.armature[i]),
            )
        )
    return tuple(rows)


def reach(robot: Robot, samples: int = 2000, seed: int = 0) -> float:
    """Largest joint-1-to-tool distance over ``samples`` random q within the limits [m]."""
    model = robot.model
    data = model.createData()
    fid = model.getFrameId(robot.tool_frame)
    rng = np.random.default_rng(seed)
    lo = np.maximum(model.lowerPositionLimit, -np.pi)
    hi = np.minimum(model.upperPositionLimit, np.pi)
    best = 0.0
    for q in rng.uniform(lo, hi, size=(samples, model.nq)):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        best = max(best, float(np.linalg.norm(data.oMf[fid].translation - data.oMi[1].translation)))
    return best


def summarize(robot: Robot, *, samples: int = 2000) -> RobotSummary:
    """Build the :class:`RobotSummary` of ``robot``."""
    return RobotSummary(
        name=robot.name,
        dof=robot.dof,
        total_mass=robot.plant.total_mass,
        joint_names=tuple(robot.plant.joint_names),
        joint_axes=np.array(robot.joint_axes_world()),
        reach=reach(robot, samples=samples),
        tool_frame=robot.tool_frame,
        limits=joint_limits(robot),
    )
