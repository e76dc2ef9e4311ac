"""A short description of a built robot: DOF, mass, joint axes, reach."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from modarm.robot import Robot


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
    """

    name: str
    dof: int
    total_mass: float
    joint_names: tuple[str, ...]
    joint_axes: np.ndarray
    reach: float
    tool_frame: str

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
        return out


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
    )
