"""Geometry of the composition: mated connector frames meet face to face, at any q."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from conftest import shipped_robot

from modarm.assembly.robot import build_robot
from modarm.assembly.spec import dump_assembly, parse_assembly
from modarm.assembly.summary import summarize
from modarm.cli import main


def test_mated_connectors_coincide_face_to_face(any_shipped_robot):
    robot = any_shipped_robot
    model = robot.model
    data = model.createData()
    rng = np.random.default_rng(2)
    for q in rng.uniform(-1.5, 1.5, size=(5, model.nq)):
        pin.framesForwardKinematics(model, data, q)
        for inst in robot.spec.instances[1:]:
            parent = data.oMf[model.getFrameId(f"{inst.parent}_{inst.parent_connector}_connector")]
            child = data.oMf[model.getFrameId(f"{inst.name}_{inst.connector}_connector")]
            np.testing.assert_allclose(child.translation, parent.translation, atol=1e-12)
            np.testing.assert_allclose(child.rotation[:, 2], -parent.rotation[:, 2], atol=1e-12)
            # the twist: angle from the parent's x axis to the child's x axis about parent z
            # (the face flip Rx(pi) mirrors y), so child x = Rz(twist) parent x
            tw = math.radians(inst.twist_deg)
            expected_x = math.cos(tw) * parent.rotation[:, 0] + math.sin(tw) * parent.rotation[:, 1]
            np.testing.assert_allclose(child.rotation[:, 0], expected_x, atol=1e-12)


def test_names_are_prefixed_and_unique(any_shipped_robot):
    robot = any_shipped_robot
    names = [f.name for f in robot.model.frames]
    assert len(names) == len(set(names))
    for inst in robot.instances:
        assert all(link.startswith(f"{inst.name}_") for link in inst.links)
    assert robot.plant.joint_names == [j for i in robot.instances for j in i.joints]


def test_dump_parse_roundtrip_same_dynamics(any_shipped_robot):
    robot = any_shipped_robot
    again = build_robot(parse_assembly(dump_assembly(robot.spec)))
    q = np.linspace(-1.0, 1.0, robot.dof)
    np.testing.assert_allclose(again.plant.mass_matrix(q), robot.plant.mass_matrix(q), atol=1e-12)
    assert again.spec.digest() == robot.spec.digest()


def test_summary_of_paper_a():
    s = summarize(shipped_robot("paper_a"))
    assert s.dof == 2 and s.total_mass == 8.0
    # parallel axes, both horizontal
    np.testing.assert_allclose(s.joint_axes[0], s.joint_axes[1], atol=1e-12)
    assert abs(s.joint_axes[0][2]) < 1e-12
    # two 0.3 m links and the 0.1 m axial offset of joint 2: sqrt(0.6^2 + 0.1^2)
    assert abs(s.reach - math.hypot(0.6, 0.1)) < 5e-3


def test_paper_b_axes_perpendicular():
    s = summarize(shipped_robot("paper_b"))
    assert abs(s.joint_axes[0] @ s.joint_axes[1]) < 1e-12


def test_modules_command_lists_library(capsys):
    assert main(["modules"]) == 0
    out = capsys.readouterr().out
    for name in (
        "paper_joint",
        "paper_link",
        "joint_m",
        "joint_l",
        "link_m_200",
        "link_m_400",
        "elbow_m",
        "gripper",
    ):
        assert name in out
    assert "output: flange/M male output [0/90/180/270]" in out
    assert "DOF 1" in out and "mass   4.000 kg" in out
