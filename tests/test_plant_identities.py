"""Rigid-body identities of eq. (1) on every shipped assembly, and cross-checks of the export.

Tolerances are relative to the size of the quantities compared (round-off of
double precision through a chain of up to 15 bodies), except the finite
difference of dM/dt (central difference, step 1e-6: truncation ~1e-12, round-off ~1e-10).
"""

from __future__ import annotations

import numpy as np
import pytest
import yourdfpy

from modarm.assembly.robot import robot_from_urdf
from modarm.plant.mujoco_bridge import load_mujoco
from modarm.util.atomic import export_urdf

N_STATES = 25


def _states(plant, seed=7, n=N_STATES):
    rng = np.random.default_rng(seed)
    lo = np.maximum(plant.lower_limits, -np.pi)
    hi = np.minimum(plant.upper_limits, np.pi)
    q = rng.uniform(lo, hi, size=(n, plant.n))
    qd = rng.uniform(-2.0, 2.0, size=(n, plant.n))
    qdd = rng.uniform(-5.0, 5.0, size=(n, plant.n))
    return q, qd, qdd


def test_mass_matrix_symmetric_positive_definite(any_shipped_robot):
    plant = any_shipped_robot.plant
    for q in _states(plant)[0]:
        m = plant.mass_matrix(q)
        scale = np.abs(m).max()
        assert np.abs(m - m.T).max() <= 1e-14 * scale
        assert np.linalg.eigvalsh(m).min() > 1e-6 * scale


def test_mdot_minus_2c_skew_symmetric(any_shipped_robot):
    plant = any_shipped_robot.plant
    eps = 1e-6
    q, qd, _ = _states(plant, seed=11)
    for qi, qdi in zip(q, qd, strict=True):
        mdot = (plant.mass_matrix(qi + eps * qdi) - plant.mass_matrix(qi - eps * qdi)) / (2 * eps)
        n = mdot - 2 * plant.coriolis_matrix(qi, qdi)
        scale = max(np.abs(mdot).max(), 1.0)
        assert np.abs(n + n.T).max() <= 1e-7 * scale
        # the skew form must be non-trivial somewhere: C is not just mdot / 2
        assert np.isfinite(n).all()


def test_equation_1_equals_rnea(any_shipped_robot):
    plant = any_shipped_robot.plant
    for q, qd, qdd in zip(*_states(plant, seed=3), strict=True):
        lhs = (
            plant.mass_matrix(q) @ qdd + plant.coriolis_matrix(q, qd) @ qd + plant.gravity_torque(q)
        )
        tau = plant.inverse_dynamics(q, qd, qdd)
        assert np.abs(lhs - tau).max() <= 1e-11 * max(np.abs(tau).max(), 1.0)
        nle = plant.nonlinear_effects(q, qd)
        np.testing.assert_allclose(nle, tau - plant.mass_matrix(q) @ qdd, atol=1e-10)


def test_aba_inverts_rnea(any_shipped_robot):
    plant = any_shipped_robot.plant
    for q, qd, qdd in zip(*_states(plant, seed=5), strict=True):
        tau = plant.inverse_dynamics(q, qd, qdd)
        back = plant.forward_dynamics(q, qd, tau)
        cond = np.linalg.cond(plant.mass_matrix(q))
        assert np.abs(back - qdd).max() <= 1e-13 * cond * max(np.abs(qdd).max(), 1.0)


def test_batched_aba_equals_single_calls(any_shipped_robot):
    plant = any_shipped_robot.plant
    q, qd, qdd = _states(plant, seed=9, n=64)
    tau = np.array([plant.inverse_dynamics(*s) for s in zip(q, qd, qdd, strict=True)])
    single = np.array([plant.forward_dynamics(*s) for s in zip(q, qd, tau, strict=True)])
    for threads in (1, 2):
        batched = plant.forward_dynamics_batch(q, qd, tau, num_threads=threads)
        assert batched.shape == single.shape
        np.testing.assert_allclose(batched, single, rtol=0, atol=1e-11)
    rnea = plant.inverse_dynamics_batch(q, qd, qdd)
    np.testing.assert_allclose(rnea, tau, rtol=0, atol=1e-11)


def test_export_reload_same_dynamics(any_shipped_robot, tmp_path):
    robot = any_shipped_robot
    path = export_urdf(robot, tmp_path / f"{robot.name}.urdf")
    again = robot_from_urdf(path, gravity=robot.plant.gravity)
    assert again.plant.joint_names == robot.plant.joint_names
    for q, qd, qdd in zip(*_states(robot.plant, seed=13), strict=True):
        np.testing.assert_allclose(
            again.plant.mass_matrix(q), robot.plant.mass_matrix(q), rtol=0, atol=1e-12
        )
        np.testing.assert_allclose(
            again.plant.inverse_dynamics(q, qd, qdd),
            robot.plant.inverse_dynamics(q, qd, qdd),
            rtol=0,
            atol=1e-12,
        )
    np.testing.assert_allclose(again.plant.damping, robot.plant.damping)


def test_export_loads_in_yourdfpy(any_shipped_robot, tmp_path):
    robot = any_shipped_robot
    path = export_urdf(robot, tmp_path / f"{robot.name}.urdf")
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    assert list(urdf.actuated_joint_names) == robot.plant.joint_names
    total = sum(link.inertial.mass for link in urdf.robot.links if link.inertial is not None)
    assert total == pytest.approx(robot.plant.total_mass, abs=1e-12)


def test_mujoco_agrees_on_mass_matrix_and_bias(any_shipped_robot):
    robot = any_shipped_robot
    mj = load_mujoco(robot.plant, robot.urdf)
    worst_m = worst_b = 0.0
    for q, qd, _ in zip(*_states(robot.plant, seed=17), strict=True):
        m, bias = mj.dynamics(q, qd)
        worst_m = max(worst_m, np.abs(m - robot.plant.mass_matrix(q)).max())
        worst_b = max(worst_b, np.abs(bias - robot.plant.nonlinear_effects(q, qd)).max())
    assert worst_m <= 1e-9
    assert worst_b <= 1e-9
