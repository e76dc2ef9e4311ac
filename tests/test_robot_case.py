"""The case ``modarm simulate`` runs: which reference and initial state a robot gets."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import shipped_robot

from modarm.control.trajectories import QuinticPointToPoint, ReferenceKind, paper_reference_b
from modarm.errors import TrajectoryError
from modarm.sim.experiments import default_case, robot_case


def test_the_paper_files_get_the_papers_reference_and_q0():
    robot = shipped_robot("paper_b")
    case = robot_case(robot, None, 20.0, source="somewhere/paper_b.yaml")
    t = np.linspace(0.0, 3.0, 31)
    for a, b in zip(case.reference.sample(t), paper_reference_b().sample(t), strict=True):
        np.testing.assert_array_equal(a, b)
    assert case.q0.tolist() == [2.0, 2.0] and case.qd0.tolist() == [0.0, 0.0]
    other = robot_case(robot, None, 20.0, source="mine.yaml")  # not a paper file: default
    np.testing.assert_array_equal(other.q0, default_case(robot).q0)


def test_quintic_goes_half_way_to_the_envelope_in_half_the_run():
    robot = shipped_robot("arm4")
    case = robot_case(robot, ReferenceKind.QUINTIC, 6.0)
    base = default_case(robot).reference
    y0 = base.evaluate(0.0)[0]
    assert isinstance(case.reference, QuinticPointToPoint) and case.reference.duration == 3.0
    np.testing.assert_array_equal(case.reference.evaluate(0.0)[0], y0)
    np.testing.assert_allclose(case.reference.evaluate(3.0)[0], 0.5 * (y0 + base.bounds()[1]))
    assert robot_case(robot, ReferenceKind.QUINTIC, 0.1).reference.duration == 0.1


def test_bad_requests_are_named_errors():
    robot = shipped_robot("arm4")
    with pytest.raises(TrajectoryError, match="arm4.yaml: the paper references need 2 joints"):
        robot_case(robot, ReferenceKind.PAPER_A, source="arm4.yaml")
    with pytest.raises(TrajectoryError, match="--q0 needs 4 values"):
        robot_case(robot, None, q0=[0.1, 0.2])
    assert robot_case(robot, None, q0=[0.1, 0.2, 0.3, 0.4]).q0.tolist() == [0.1, 0.2, 0.3, 0.4]
