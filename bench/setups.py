"""The closed loops the benchmarks run: paper_a, shipped assemblies, programmatic chains."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.assembly.robot import Robot, build_robot, load_robot
from modarm.assembly.spec import AssemblySpec, InstanceSpec
from modarm.control.decentralized import DecentralizedController
from modarm.control.params import ControllerParams
from modarm.control.trajectories import Trajectory, default_reference, paper_reference_a
from modarm.util.paths import ASSEMBLIES_DIR


@dataclass(frozen=True, eq=False)
class Case:
    """A robot, the paper's controller with a reference, and x0 = [q0, qd0, z0]."""

    name: str
    robot: Robot
    controller: DecentralizedController
    x0: np.ndarray

    @property
    def n(self) -> int:
        return self.robot.plant.n


def _case(
    name: str,
    robot: Robot,
    reference: Trajectory,
    q0: np.ndarray,
    params: ControllerParams | None = None,
) -> Case:
    ctrl = DecentralizedController(reference, params)
    n = robot.plant.n
    x0 = np.concatenate((q0, np.zeros(n), ctrl.initial_state()))
    return Case(name, robot, ctrl, x0)


def paper_a() -> Case:
    """paper_a with the paper's reference, q(0) = [2, 2], qd(0) = 0 (section IV)."""
    robot = load_robot(ASSEMBLIES_DIR / "paper_a.yaml")
    return _case("paper_a", robot, paper_reference_a(), np.array([2.0, 2.0]))


def default_case(name: str, robot: Robot) -> Case:
    """Any robot with the default in-limits reference, starting on it (q0 = y_r(0))."""
    p = robot.plant
    ref = default_reference(p.lower_limits, p.upper_limits)
    return _case(name, robot, ref, ref.evaluate(0.0)[0])


def shipped(name: str) -> Case:
    """A shipped assembly (``assemblies/<name>.yaml``) with the default reference."""
    return default_case(name, load_robot(ASSEMBLIES_DIR / f"{name}.yaml"))


def chain_spec(n: int) -> AssemblySpec:
    """n x (joint_m + link_m_200 mated sideways), alternate links twisted by 90 deg."""
    inst: list[InstanceSpec] = []
    prev = None
    for i in range(n):
        j, link = f"j{i + 1}", f"l{i + 1}"
        if prev is None:
            inst.append(InstanceSpec(j, "joint_m", "input"))
        else:
            inst.append(InstanceSpec(j, "joint_m", "input", prev, "distal_side", 0.0))
        inst.append(InstanceSpec(link, "link_m_200", "proximal_side", j, "output", 90.0 * (i % 2)))
        prev = link
    return AssemblySpec(f"chain{n}", tuple(inst), gravity=(0.0, 0.0, -9.81))


def chain(n: int) -> Case:
    """The n-module chain of :func:`chain_spec` with the default reference."""
    return default_case(f"chain{n}", build_robot(chain_spec(n)))
